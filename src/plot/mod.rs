//! Pictures: terrain maps (hillshade, graph, walks), as PNG or SVG with plotters.

pub mod map;
