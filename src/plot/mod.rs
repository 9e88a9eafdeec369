//! Pictures: terrain maps (hillshade, graph, walks) and charts, as PNG or SVG with plotters.
//!
//! Text uses DejaVu Sans, shipped in `assets/fonts/` and compiled in, so no system font is
//! needed (plotters' `ab_glyph` backend).

pub mod chart;
pub mod escape;
pub mod frame;
pub mod front;
pub mod geojson;
pub mod map;
pub mod report;

use crate::error::{Error, Result};
use std::path::Path;
use std::sync::Once;

static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// Registers the shipped font as `sans-serif` (once per process).
pub fn register_font() {
    static DONE: Once = Once::new();
    DONE.call_once(|| {
        plotters::style::register_font("sans-serif", plotters::style::FontStyle::Normal, FONT)
            .map_err(|_| ())
            .expect("the shipped font is a valid TrueType file");
    });
}

/// The picture format implied by a file name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ImageFormat {
    /// A bitmap (`.png`).
    Png,
    /// Vector graphics (`.svg`; also what `-`, standard output, receives).
    Svg,
}

impl ImageFormat {
    /// The format of `path` by its extension; `-` (standard output) is SVG.
    pub fn of(path: &Path) -> Result<Self> {
        if crate::io::files::is_stdio(path) {
            return Ok(Self::Svg);
        }
        match path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .as_deref()
        {
            Some("png") => Ok(Self::Png),
            Some("svg") => Ok(Self::Svg),
            _ => Err(Error::setting(
                "picture",
                format!("the file must end in .png or .svg: {}", path.display()),
            )),
        }
    }
}

/// Draws with `draw` on an SVG backend of `size` and writes the SVG to `path` (`-`: standard
/// output).
pub(crate) fn write_svg<E: std::fmt::Display>(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(
        plotters::drawing::DrawingArea<plotters::backend::SVGBackend, plotters::coord::Shift>,
    ) -> std::result::Result<(), E>,
) -> Result<()> {
    use plotters::prelude::IntoDrawingArea;
    let mut text = String::new();
    draw(plotters::backend::SVGBackend::with_string(&mut text, size).into_drawing_area())
        .map_err(|e| draw_error(path, e))?;
    crate::io::files::write_bytes(path, text.as_bytes())
}

/// An I/O error for a picture file.
pub(crate) fn draw_error(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::Io {
        path: path.to_path_buf(),
        source: std::io::Error::other(e.to_string()),
    }
}
