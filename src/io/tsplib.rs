//! TSPLIB95 symmetric TSP files (`TYPE: TSP`), read as a complete graph on labels `1..n`.
//!
//! Distances follow the TSPLIB95 specification (G. Reinelt, "TSPLIB 95", 1995, section 2):
//! `EUC_2D` rounds to the nearest integer, `CEIL_2D` rounds up, `ATT` is the pseudo-Euclidean
//! distance, `GEO` converts `DDD.MM` degrees-and-minutes with `PI = 3.141592` and
//! `RRR = 6378.388` (degrees truncated toward zero, as in the reference code), and `EXPLICIT`
//! matrices come in `FULL_MATRIX`, `UPPER_ROW`, `LOWER_ROW`, `UPPER_DIAG_ROW` or `LOWER_DIAG_ROW`.

use crate::error::{Error, Location, Result};
use crate::graph::{Edge, Graph, GraphBuilder};
use std::path::PathBuf;

/// Edge weight types supported.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WeightType {
    /// Euclidean, rounded to the nearest integer.
    Euc2d,
    /// Euclidean, rounded up.
    Ceil2d,
    /// Pseudo-Euclidean (att48, att532).
    Att,
    /// Geographical, on the idealised sphere of TSPLIB.
    Geo,
    /// An explicit matrix in one of the layouts.
    Explicit(MatrixFormat),
}

/// Layouts of an `EXPLICIT` matrix.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MatrixFormat {
    /// The whole matrix, row by row.
    FullMatrix,
    /// The strict upper triangle, row by row.
    UpperRow,
    /// The strict lower triangle, row by row.
    LowerRow,
    /// The upper triangle with the diagonal, row by row.
    UpperDiagRow,
    /// The lower triangle with the diagonal, row by row.
    LowerDiagRow,
}

/// `nint` of the TSPLIB reference code: `(int)(x + 0.5)`.
fn nint(x: f64) -> f64 {
    (x + 0.5).floor()
}

/// TSPLIB `EUC_2D`.
pub fn euc_2d(a: [f64; 2], b: [f64; 2]) -> f64 {
    nint(((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt())
}

/// TSPLIB `CEIL_2D`.
pub fn ceil_2d(a: [f64; 2], b: [f64; 2]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2))
        .sqrt()
        .ceil()
}

/// TSPLIB `ATT` (pseudo-Euclidean).
pub fn att(a: [f64; 2], b: [f64; 2]) -> f64 {
    let r = (((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)) / 10.0).sqrt();
    let t = nint(r);
    if t < r {
        t + 1.0
    } else {
        t
    }
}

/// Latitude or longitude in radians from TSPLIB's `DDD.MM` notation.
fn geo_radians(x: f64) -> f64 {
    // TSPLIB's own truncated value, not std's PI: distances depend on it.
    #[allow(clippy::approx_constant)]
    const PI: f64 = 3.141592;
    let deg = x.trunc();
    let min = x - deg;
    PI * (deg + 5.0 * min / 3.0) / 180.0
}

/// TSPLIB `GEO`: coordinates are `(latitude, longitude)` in `DDD.MM`.
pub fn geo(a: [f64; 2], b: [f64; 2]) -> f64 {
    const RRR: f64 = 6378.388;
    let (lat_a, lon_a) = (geo_radians(a[0]), geo_radians(a[1]));
    let (lat_b, lon_b) = (geo_radians(b[0]), geo_radians(b[1]));
    let q1 = (lon_a - lon_b).cos();
    let q2 = (lat_a - lat_b).cos();
    let q3 = (lat_a + lat_b).cos();
    (RRR * (0.5 * ((1.0 + q1) * q2 - (1.0 - q1) * q3)).acos() + 1.0).trunc()
}

enum Section {
    Header,
    Coords,
    Weights,
    Skip,
}

/// The node labels of the `FIXED_EDGES_SECTION` pairs, if any (edges a TSPLIB tour must
/// use). [`parse`] skips the section: a mission is its start, end and mandatory nodes, so a
/// caller that wants the instance's own problem poses it from these (one fixed edge `(a, b)`
/// makes the tour a Hamiltonian path from `a` to `b`, as in `linhp318`).
pub fn fixed_edges(text: &str) -> Vec<(String, String)> {
    let mut edges = Vec::new();
    let mut inside = false;
    for line in text.lines().map(str::trim) {
        if line.starts_with("FIXED_EDGES_SECTION") {
            inside = true;
            continue;
        }
        if !inside {
            continue;
        }
        let words: Vec<&str> = line.split_whitespace().collect();
        match words.as_slice() {
            [a, b] if a.parse::<i64>().is_ok() && b.parse::<i64>().is_ok() => {
                edges.push((a.to_string(), b.to_string()))
            }
            _ => break, // -1, EOF or the next section
        }
    }
    edges
}

/// Parses a TSPLIB95 `.tsp` file into a complete graph.
pub fn parse(text: &str, file: Option<PathBuf>) -> Result<Graph> {
    let at = |line: usize| Location::new(file.clone(), Some(line));
    let whole = || Location::new(file.clone(), None);
    let mut dimension: Option<usize> = None;
    let mut dimension_line = 0usize;
    // Sizes claimed by the header are checked against the body before anything is allocated.
    let lines = text.lines().count();
    let mut weight_type: Option<String> = None;
    let mut weight_format: Option<String> = None;
    let mut coords: Vec<Option<[f64; 2]>> = Vec::new();
    let mut weights: Vec<(f64, usize)> = Vec::new();
    let mut section = Section::Header;

    for (i, raw) in text.lines().enumerate() {
        let line_no = i + 1;
        let line = raw.trim();
        if line.is_empty() {
            continue;
        }
        if line == "EOF" {
            break;
        }
        let upper_key = line
            .split([':', ' ', '\t'])
            .next()
            .unwrap_or("")
            .to_ascii_uppercase();
        let is_keyword = upper_key
            .chars()
            .all(|c| c.is_ascii_uppercase() || c == '_')
            && !upper_key.is_empty();
        if is_keyword {
            match upper_key.as_str() {
                "NODE_COORD_SECTION" => {
                    let n = dimension.ok_or_else(|| {
                        Error::parse(at(line_no), "NODE_COORD_SECTION before DIMENSION")
                    })?;
                    if n > lines - line_no {
                        return Err(Error::parse(
                            at(dimension_line),
                            format!(
                                "DIMENSION {n}, but the {} lines after NODE_COORD_SECTION \
                                 cannot hold {n} coordinates",
                                lines - line_no
                            ),
                        ));
                    }
                    coords = vec![None; n];
                    section = Section::Coords;
                    continue;
                }
                "EDGE_WEIGHT_SECTION" => {
                    section = Section::Weights;
                    continue;
                }
                "DISPLAY_DATA_SECTION" | "FIXED_EDGES_SECTION" | "TOUR_SECTION" => {
                    section = Section::Skip;
                    continue;
                }
                _ => {}
            }
            let value = match line.find(':') {
                Some(p) => line[p + 1..].trim().to_string(),
                None => {
                    return Err(Error::parse(
                        at(line_no),
                        format!("expected 'KEY : value', found '{line}'"),
                    ))
                }
            };
            section = Section::Header;
            match upper_key.as_str() {
                "NAME" | "COMMENT" | "DISPLAY_DATA_TYPE" | "NODE_COORD_TYPE" => {}
                "TYPE" => {
                    // Some published files annotate the type: `TSP (M.~Hofmeister)`.
                    let kind = value.split(|c: char| c.is_whitespace() || c == '(').next();
                    if !kind.is_some_and(|k| k.eq_ignore_ascii_case("TSP")) {
                        return Err(Error::parse(
                            at(line_no),
                            format!("TYPE '{value}' is not supported (only symmetric TSP)"),
                        ));
                    }
                }
                "DIMENSION" => {
                    let n: usize = value.parse().map_err(|_| {
                        Error::parse(at(line_no), format!("DIMENSION '{value}' is not a count"))
                    })?;
                    if n < 2 {
                        return Err(Error::parse(at(line_no), "DIMENSION must be at least 2"));
                    }
                    dimension = Some(n);
                    dimension_line = line_no;
                }
                "EDGE_WEIGHT_TYPE" => weight_type = Some(value.to_ascii_uppercase()),
                "EDGE_WEIGHT_FORMAT" => weight_format = Some(value.to_ascii_uppercase()),
                other => {
                    return Err(Error::parse(
                        at(line_no),
                        format!("unknown TSPLIB keyword '{other}'"),
                    ))
                }
            }
            continue;
        }
        match section {
            Section::Coords => {
                let f: Vec<&str> = line.split_whitespace().collect();
                if f.len() != 3 {
                    return Err(Error::parse(
                        at(line_no),
                        format!("expected 'index x y', found '{line}'"),
                    ));
                }
                let idx: usize = f[0].parse().map_err(|_| {
                    Error::parse(
                        at(line_no),
                        format!("node index '{}' is not a number", f[0]),
                    )
                })?;
                let num = |s: &str| {
                    s.parse::<f64>()
                        .ok()
                        .filter(|x| x.is_finite())
                        .ok_or_else(|| {
                            Error::parse(at(line_no), format!("coordinate '{s}' is not a number"))
                        })
                };
                let (x, y) = (num(f[1])?, num(f[2])?);
                if idx == 0 || idx > coords.len() {
                    return Err(Error::parse(
                        at(line_no),
                        format!("node index {idx} is outside 1..{}", coords.len()),
                    ));
                }
                if coords[idx - 1].is_some() {
                    return Err(Error::parse(
                        at(line_no),
                        format!("node {idx} has two coordinate lines"),
                    ));
                }
                coords[idx - 1] = Some([x, y]);
            }
            Section::Weights => {
                for tok in line.split_whitespace() {
                    let w = tok
                        .parse::<f64>()
                        .ok()
                        .filter(|x| x.is_finite())
                        .ok_or_else(|| {
                            Error::parse(
                                at(line_no),
                                format!("edge weight '{tok}' is not a number"),
                            )
                        })?;
                    weights.push((w, line_no));
                }
            }
            Section::Skip => {}
            Section::Header => {
                return Err(Error::parse(
                    at(line_no),
                    format!("unexpected line outside any section: '{line}'"),
                ))
            }
        }
    }

    let n = dimension.ok_or_else(|| Error::parse(whole(), "missing DIMENSION"))?;
    let wt = weight_type.ok_or_else(|| Error::parse(whole(), "missing EDGE_WEIGHT_TYPE"))?;
    let kind = match wt.as_str() {
        "EUC_2D" => WeightType::Euc2d,
        "CEIL_2D" => WeightType::Ceil2d,
        "ATT" => WeightType::Att,
        "GEO" => WeightType::Geo,
        "EXPLICIT" => {
            let fmt = weight_format.as_deref().ok_or_else(|| {
                Error::parse(whole(), "EXPLICIT weights need an EDGE_WEIGHT_FORMAT")
            })?;
            WeightType::Explicit(match fmt {
                "FULL_MATRIX" => MatrixFormat::FullMatrix,
                "UPPER_ROW" => MatrixFormat::UpperRow,
                "LOWER_ROW" => MatrixFormat::LowerRow,
                "UPPER_DIAG_ROW" => MatrixFormat::UpperDiagRow,
                "LOWER_DIAG_ROW" => MatrixFormat::LowerDiagRow,
                other => {
                    return Err(Error::parse(
                        whole(),
                        format!("EDGE_WEIGHT_FORMAT '{other}' is not supported"),
                    ))
                }
            })
        }
        other => {
            return Err(Error::parse(
                whole(),
                format!(
                "EDGE_WEIGHT_TYPE '{other}' is not supported (EUC_2D, CEIL_2D, ATT, GEO, EXPLICIT)"
            ),
            ))
        }
    };

    if let WeightType::Explicit(fmt) = kind {
        let needed = explicit_entries(fmt, n);
        if weights.len() as u128 != needed {
            return Err(Error::parse(
                at(dimension_line),
                format!(
                    "DIMENSION {n}: the {fmt:?} layout needs {needed} EDGE_WEIGHT_SECTION \
                     entries, the file has {}",
                    weights.len()
                ),
            ));
        }
    } else if coords.is_empty() {
        return Err(Error::parse(whole(), "missing NODE_COORD_SECTION"));
    } else if coords.iter().any(Option::is_none) {
        // Every node needs its coordinates before the n x n matrix is built.
        let missing = coords.iter().position(Option::is_none).map_or(1, |i| i + 1);
        return Err(Error::parse(
            whole(),
            format!("node {missing} has no coordinates"),
        ));
    }
    crate::memory::check(graph_bytes(n), &format!("the complete graph on {n} cities"))
        .map_err(|m| Error::parse(at(dimension_line), m))?;
    // Distance matrix (upper triangle used), with the line each explicit entry came from.
    let mut dist = vec![vec![0.0f64; n]; n];
    let mut origin = vec![vec![None::<usize>; n]; n];
    match kind {
        WeightType::Explicit(fmt) => {
            fill_explicit(&mut dist, &mut origin, fmt, &weights, n)
                .map_err(|m| Error::parse(whole(), m))?;
        }
        _ => {
            let pts: Vec<[f64; 2]> = coords
                .iter()
                .enumerate()
                .map(|(i, c)| {
                    c.ok_or_else(|| {
                        Error::parse(whole(), format!("node {} has no coordinates", i + 1))
                    })
                })
                .collect::<Result<_>>()?;
            if pts.is_empty() {
                return Err(Error::parse(whole(), "missing NODE_COORD_SECTION"));
            }
            let f = match kind {
                WeightType::Euc2d => euc_2d,
                WeightType::Ceil2d => ceil_2d,
                WeightType::Att => att,
                _ => geo,
            };
            for i in 0..n {
                for j in i + 1..n {
                    dist[i][j] = f(pts[i], pts[j]);
                }
            }
        }
    }

    let mut builder = GraphBuilder::new();
    let ids: Vec<_> = (1..=n)
        .map(|i| {
            let c = coords
                .get(i - 1)
                .copied()
                .flatten()
                .map(|[x, y]| [x, y, 0.0]);
            builder
                .add_node(&i.to_string(), c)
                .map_err(|m| Error::parse(whole(), m))
        })
        .collect::<Result<_>>()?;
    for i in 0..n {
        for j in i + 1..n {
            let edge = Edge {
                geometry: Vec::new(),
                distance: dist[i][j],
                ..Edge::default()
            };
            builder
                .add_edge(ids[i], ids[j], edge)
                .map_err(|m| Error::parse(Location::new(file.clone(), origin[i][j]), m))?;
        }
    }
    Ok(builder.build())
}

/// Bytes of reading a TSPLIB file of `n` cities: the distance matrix and the line of each
/// entry (24 bytes a pair), then the complete graph's edges (128 bytes each, with petgraph's
/// links and the edge's attribute map). The body may be small: coordinates are 2 numbers a city.
fn graph_bytes(n: usize) -> u64 {
    let n = n as u64;
    let pairs = n.saturating_mul(n);
    let edges = pairs / 2;
    pairs
        .saturating_mul(24)
        .saturating_add(edges.saturating_mul(128))
}

/// Entries of an explicit matrix of dimension `n` in layout `fmt` (in `u128`: a header may
/// claim any size).
fn explicit_entries(fmt: MatrixFormat, n: usize) -> u128 {
    let n = n as u128;
    match fmt {
        MatrixFormat::FullMatrix => n * n,
        MatrixFormat::UpperRow | MatrixFormat::LowerRow => n * (n - 1) / 2,
        MatrixFormat::UpperDiagRow | MatrixFormat::LowerDiagRow => n * (n + 1) / 2,
    }
}

fn fill_explicit(
    dist: &mut [Vec<f64>],
    origin: &mut [Vec<Option<usize>>],
    fmt: MatrixFormat,
    weights: &[(f64, usize)],
    n: usize,
) -> std::result::Result<(), String> {
    // The (row, column) pairs the entries stand for, in file order.
    let cells: Vec<(usize, usize)> = match fmt {
        MatrixFormat::FullMatrix => (0..n).flat_map(|i| (0..n).map(move |j| (i, j))).collect(),
        MatrixFormat::UpperRow => (0..n)
            .flat_map(|i| (i + 1..n).map(move |j| (i, j)))
            .collect(),
        MatrixFormat::LowerRow => (0..n).flat_map(|i| (0..i).map(move |j| (i, j))).collect(),
        MatrixFormat::UpperDiagRow => (0..n).flat_map(|i| (i..n).map(move |j| (i, j))).collect(),
        MatrixFormat::LowerDiagRow => (0..n).flat_map(|i| (0..=i).map(move |j| (i, j))).collect(),
    };
    if weights.len() != cells.len() {
        return Err(format!(
            "EDGE_WEIGHT_SECTION has {} entries, the {fmt:?} layout of dimension {n} needs {}",
            weights.len(),
            cells.len()
        ));
    }
    let mut seen = vec![vec![None::<f64>; n]; n];
    for (&(i, j), &(w, line)) in cells.iter().zip(weights) {
        if i == j {
            continue;
        }
        let (a, b) = (i.min(j), i.max(j));
        if let Some(prev) = seen[a][b] {
            if prev != w {
                return Err(format!(
                    "matrix is not symmetric: d({},{}) = {prev} but d({},{}) = {w} (line {line})",
                    a + 1,
                    b + 1,
                    b + 1,
                    a + 1
                ));
            }
            continue;
        }
        seen[a][b] = Some(w);
        dist[a][b] = w;
        origin[a][b] = Some(line);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rounding_rules() {
        assert_eq!(euc_2d([0.0, 0.0], [3.0, 4.0]), 5.0);
        assert_eq!(euc_2d([0.0, 0.0], [1.0, 1.0]), 1.0); // 1.414 -> 1
        assert_eq!(euc_2d([0.0, 0.0], [1.5, 1.5]), 2.0); // 2.121 -> 2
        assert_eq!(ceil_2d([0.0, 0.0], [1.0, 1.0]), 2.0);
        // ATT: sqrt(200/10) = 4.47 -> nint 4 < 4.47 -> 5.
        assert_eq!(att([0.0, 0.0], [10.0, 10.0]), 5.0);
        // sqrt(1000/10) = 10 exactly -> 10.
        assert_eq!(att([0.0, 0.0], [30.0, 10.0]), 10.0);
    }

    #[test]
    fn an_annotated_type_is_read_and_another_type_refused() {
        let body = "DIMENSION: 3\nEDGE_WEIGHT_TYPE: EXPLICIT\nEDGE_WEIGHT_FORMAT: UPPER_ROW\n\
                    EDGE_WEIGHT_SECTION\n1 2\n3\nEOF\n";
        let g = parse(&format!("NAME: x\nTYPE: TSP (M.~Hofmeister)\n{body}"), None).unwrap();
        assert_eq!(g.node_count(), 3);
        let e = parse(&format!("NAME: x\nTYPE: TSPX\n{body}"), None).unwrap_err();
        assert!(e.to_string().contains("TSPX"), "{e}");
    }

    #[test]
    fn fixed_edges_are_read_up_to_their_terminator() {
        let text = "NAME: x\nTYPE: TSP\nDIMENSION: 3\nEDGE_WEIGHT_TYPE: EUC_2D\n\
                    FIXED_EDGES_SECTION\n1 3\n-1\nNODE_COORD_SECTION\n1 0 0\n2 3 4\n3 6 8\nEOF\n";
        assert_eq!(fixed_edges(text), vec![("1".to_string(), "3".to_string())]);
        assert_eq!(parse(text, None).unwrap().node_count(), 3);
        assert!(fixed_edges("NAME: x\nNODE_COORD_SECTION\n1 0 0\n").is_empty());
    }
}
