//! ESRI ASCII grids (`.asc`): a header (`ncols`, `nrows`, `xllcorner`/`xllcenter`,
//! `yllcorner`/`yllcenter`, `cellsize` or `dx` and `dy`, optional `NODATA_value`), then the rows
//! north to south. The CRS comes from a `.prj` file beside the grid (WKT with an EPSG
//! authority, as GDAL writes it); without one, cell sizes and corners are metres in a local
//! frame.

use super::raster::ElevationRaster;
use crate::error::{Error, Location, Result};
use crate::geo::Crs;
use ndarray::Array2;
use std::path::Path;

/// Largest grid read, in cells.
pub const MAX_CELLS: usize = 100_000_000;

/// Reads an ESRI ASCII grid (and its `.prj`, if any).
pub fn read(path: &Path) -> Result<ElevationRaster> {
    let text = super::files::read_text(path)?;
    let mut raster = parse(&text, Some(path))?;
    let prj = path.with_extension("prj");
    if prj.exists() {
        let wkt = super::files::read_text(&prj)?;
        raster.crs = Some(
            crs_of_wkt(&wkt)
                .map_err(|m| Error::parse(Location::new(Some(prj.clone()), None), m))?,
        );
    }
    Ok(raster)
}

/// Parses the text of a grid; `path` names it in errors.
pub fn parse(text: &str, path: Option<&Path>) -> Result<ElevationRaster> {
    let file = path.map(Path::to_path_buf);
    let at = |line: usize, m: String| Error::parse(Location::new(file.clone(), Some(line)), m);
    let mut header: Vec<(String, f64)> = Vec::new();
    let mut lines = text.lines().enumerate().peekable();
    while let Some(&(i, line)) = lines.peek() {
        let mut words = line.split_whitespace();
        let Some(key) = words.next() else {
            lines.next();
            continue;
        };
        if !key.starts_with(|c: char| c.is_ascii_alphabetic()) {
            break;
        }
        let value = words
            .next()
            .ok_or_else(|| at(i + 1, format!("header '{key}' has no value")))?;
        let value: f64 = value
            .parse()
            .map_err(|_| at(i + 1, format!("header '{key}': '{value}' is not a number")))?;
        header.push((key.to_ascii_lowercase(), value));
        lines.next();
    }
    let get = |k: &str| header.iter().find(|(key, _)| key == k).map(|(_, v)| *v);
    let need =
        |k: &str| get(k).ok_or_else(|| at(header.len().max(1), format!("the header has no '{k}'")));
    let count = |k: &str| -> Result<usize> {
        let v = need(k)?;
        if v >= 2.0 && v.fract() == 0.0 && v <= MAX_CELLS as f64 {
            Ok(v as usize)
        } else {
            Err(at(
                1,
                format!("'{k}' must be a whole number of at least 2, got {v}"),
            ))
        }
    };
    let (cols, rows) = (count("ncols")?, count("nrows")?);
    if cols * rows > MAX_CELLS {
        return Err(at(
            1,
            format!("{cols} x {rows} cells is more than the {MAX_CELLS} agvplan reads"),
        ));
    }
    // Each value is parsed from its text into an f64 (the sample) and then the grid.
    super::raster::check_read(cols as u64, rows as u64, 8).map_err(|m| at(1, m))?;
    let (dx, dy) = match (get("cellsize"), get("dx"), get("dy")) {
        (Some(c), _, _) => (c, c),
        (None, Some(x), Some(y)) => (x, y),
        _ => {
            return Err(at(
                1,
                "the header needs 'cellsize' (or 'dx' and 'dy')".into(),
            ))
        }
    };
    if !(dx > 0.0 && dy > 0.0 && dx.is_finite() && dy.is_finite()) {
        return Err(at(
            1,
            format!("cell sizes must be positive, got {dx} x {dy}"),
        ));
    }
    let west = match (get("xllcorner"), get("xllcenter")) {
        (Some(x), _) => x,
        (None, Some(x)) => x - 0.5 * dx,
        _ => return Err(at(1, "the header needs 'xllcorner' or 'xllcenter'".into())),
    };
    let south = match (get("yllcorner"), get("yllcenter")) {
        (Some(y), _) => y,
        (None, Some(y)) => y - 0.5 * dy,
        _ => return Err(at(1, "the header needs 'yllcorner' or 'yllcenter'".into())),
    };
    let nodata = get("nodata_value");
    // Every value takes at least two bytes of text: the header alone cannot size the buffer.
    let mut values = Vec::with_capacity((cols * rows).min(text.len() / 2 + 1));
    let mut last_line = 1;
    for (i, line) in lines {
        for word in line.split_whitespace() {
            let v: f64 = word
                .parse()
                .map_err(|_| at(i + 1, format!("'{word}' is not a number")))?;
            if values.len() == cols * rows {
                return Err(at(i + 1, format!("more than {cols} x {rows} values")));
            }
            values.push(v);
        }
        last_line = i + 1;
    }
    if values.len() < cols * rows {
        return Err(at(
            last_line,
            format!("{} values for a {cols} x {rows} grid", values.len()),
        ));
    }
    let mut elevation = Array2::from_shape_vec((rows, cols), values)
        .map_err(|e| Error::Internal(format!("grid shape: {e}")))?;
    let missing = ElevationRaster::mask(&mut elevation, nodata);
    let north_west = [west, south + rows as f64 * dy];
    Ok(ElevationRaster {
        elevation,
        missing,
        crs: None,
        north_west,
        cell: [dx, dy],
        source: format!(
            "{} (ESRI ASCII grid {cols} x {rows}, corner {} {}, cell {dx} x {dy})",
            path.and_then(Path::file_name)
                .map_or_else(String::new, |n| n.to_string_lossy().into_owned()),
            north_west[0],
            north_west[1]
        ),
    })
}

/// The CRS of a WKT1 definition: the last `AUTHORITY["EPSG", "code"]` (the whole CRS's, in
/// WKT1 order), or for ESRI's WKT (what GDAL writes beside an `.asc`), WGS84 geographic or a
/// WGS84 UTM zone by name.
pub fn crs_of_wkt(wkt: &str) -> std::result::Result<Crs, String> {
    let upper = wkt.to_ascii_uppercase();
    if !upper.contains("AUTHORITY[") {
        return crs_of_esri_wkt(&upper);
    }
    let mut code = None;
    let mut rest = upper.as_str();
    while let Some(i) = rest.find("AUTHORITY[\"EPSG\"") {
        rest = &rest[i + 16..];
        let digits: String = rest
            .chars()
            .skip_while(|c| !c.is_ascii_digit())
            .take_while(|c| c.is_ascii_digit())
            .collect();
        code = digits.parse::<u32>().ok();
    }
    let code = code.ok_or("the .prj names no EPSG authority; agvplan cannot tell its CRS")?;
    Crs::from_epsg(code).map_err(|e| e.to_string())
}

/// ESRI WKT: `PROJCS["WGS_1984_UTM_Zone_16N", ...]` or `GEOGCS["GCS_WGS_1984", ...]`.
fn crs_of_esri_wkt(upper: &str) -> std::result::Result<Crs, String> {
    let unsupported = || {
        format!(
            "the .prj names no EPSG authority and is not a WGS84 UTM zone or WGS84 geographic CRS: {}",
            &upper[..upper.len().min(80)]
        )
    };
    if let Some(rest) = upper.strip_prefix("PROJCS[\"WGS_1984_UTM_ZONE_") {
        let zone: String = rest.chars().take_while(char::is_ascii_digit).collect();
        let hemisphere = rest[zone.len()..].chars().next();
        let zone: u32 = zone.parse().map_err(|_| unsupported())?;
        let code = match hemisphere {
            Some('N') => 32600 + zone,
            Some('S') => 32700 + zone,
            _ => return Err(unsupported()),
        };
        return Crs::from_epsg(code).map_err(|e| e.to_string());
    }
    if upper.starts_with("GEOGCS[\"GCS_WGS_1984\"") {
        return Ok(Crs::Geographic { epsg: 4326 });
    }
    Err(unsupported())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_variants_and_errors() {
        let g = parse(
            "ncols 3\nnrows 2\nxllcenter 10\nyllcenter 20\ncellsize 5\nNODATA_value -9999\n1 2 3\n4 -9999 6\n",
            None,
        )
        .unwrap();
        assert_eq!(g.north_west, [7.5, 27.5]);
        assert_eq!(g.elevation[[0, 2]], 3.0);
        assert!(g.missing.unwrap()[[1, 1]]);
        let e = parse(
            "ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 5\n1 2 3\n4 x 6\n",
            None,
        )
        .unwrap_err();
        assert!(e.to_string().contains("line 7"), "{e}");
        assert!(parse(
            "ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 5\n1 2 3\n",
            None
        )
        .is_err());
        let wkt = r#"PROJCS["WGS 84 / UTM zone 35N",GEOGCS["WGS 84",AUTHORITY["EPSG","4326"]],AUTHORITY["EPSG","32635"]]"#;
        assert_eq!(crs_of_wkt(wkt).unwrap().epsg(), 32635);
        let esri = r#"PROJCS["WGS_1984_UTM_Zone_16N",GEOGCS["GCS_WGS_1984",DATUM["D_WGS_1984"]]]"#;
        assert_eq!(crs_of_wkt(esri).unwrap().epsg(), 32616);
        assert!(crs_of_wkt(r#"PROJCS["ETRS89_TM35FIN",GEOGCS["GCS_ETRS_1989"]]"#).is_err());
    }
}
