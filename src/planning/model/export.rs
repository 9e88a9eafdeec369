//! Writing a [`LinearModel`] in CPLEX LP or free MPS format, with its readable names, so that
//! any other solver can solve it.

use super::linear::{LinearModel, Sense};
use std::fmt::Write;

/// Model file formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModelFormat {
    /// CPLEX LP.
    Lp,
    /// Free MPS.
    Mps,
}

impl ModelFormat {
    /// The format implied by `.lp` or `.mps`.
    pub fn from_extension(path: &std::path::Path) -> Option<Self> {
        match path.extension()?.to_str()?.to_ascii_lowercase().as_str() {
            "lp" => Some(Self::Lp),
            "mps" => Some(Self::Mps),
            _ => None,
        }
    }
}

/// Writes the model in the given format.
pub fn write_model(model: &LinearModel, format: ModelFormat, comment: &str) -> String {
    match format {
        ModelFormat::Lp => write_lp(model, comment),
        ModelFormat::Mps => write_mps(model, comment),
    }
}

fn num(x: f64) -> String {
    if x == x.trunc() && x.abs() < 1e15 {
        format!("{}", x as i64)
    } else {
        format!("{x:?}")
    }
}

/// Appends `+ a name` terms, wrapping lines before 255 characters (CPLEX's line limit).
fn push_terms(out: &mut String, model: &LinearModel, terms: &[(super::linear::Col, f64)]) {
    let mut line_len = 0usize;
    if terms.is_empty() {
        out.push_str(" 0 ");
        out.push_str(
            &model
                .columns
                .first()
                .map(|c| c.name.clone())
                .unwrap_or_default(),
        );
    }
    for &(c, a) in terms {
        let sign = if a < 0.0 { "-" } else { "+" };
        let coef = a.abs();
        let term = if coef == 1.0 {
            format!(" {sign} {}", model.columns[c.0].name)
        } else {
            format!(" {sign} {} {}", num(coef), model.columns[c.0].name)
        };
        if line_len + term.len() > 200 {
            out.push_str("\n   ");
            line_len = 3;
        }
        line_len += term.len();
        out.push_str(&term);
    }
}

/// CPLEX LP format.
pub fn write_lp(model: &LinearModel, comment: &str) -> String {
    let mut out = String::new();
    for line in comment.lines() {
        let _ = writeln!(out, "\\ {line}");
    }
    out.push_str("Minimize\n obj:");
    push_terms(&mut out, model, &model.objective.terms);
    out.push_str("\nSubject To\n");
    for row in &model.rows {
        let _ = write!(out, " {}:", row.name);
        push_terms(&mut out, model, &row.terms);
        let op = match row.sense {
            Sense::Le => "<=",
            Sense::Ge => ">=",
            Sense::Eq => "=",
        };
        let _ = writeln!(out, " {op} {}", num(row.rhs));
    }
    out.push_str("Bounds\n");
    for c in &model.columns {
        if c.integer && c.lower == 0.0 && c.upper == 1.0 {
            continue; // declared under Binaries
        }
        match (c.lower.is_finite(), c.upper.is_finite()) {
            (true, true) => {
                let _ = writeln!(out, " {} <= {} <= {}", num(c.lower), c.name, num(c.upper));
            }
            (true, false) => {
                let _ = writeln!(out, " {} >= {}", c.name, num(c.lower));
            }
            (false, true) => {
                let _ = writeln!(out, " -inf <= {} <= {}", c.name, num(c.upper));
            }
            (false, false) => {
                let _ = writeln!(out, " {} free", c.name);
            }
        }
    }
    let binaries: Vec<&str> = model
        .columns
        .iter()
        .filter(|c| c.integer && c.lower == 0.0 && c.upper == 1.0)
        .map(|c| c.name.as_str())
        .collect();
    let generals: Vec<&str> = model
        .columns
        .iter()
        .filter(|c| c.integer && !(c.lower == 0.0 && c.upper == 1.0))
        .map(|c| c.name.as_str())
        .collect();
    for (title, names) in [("Binaries", binaries), ("Generals", generals)] {
        if names.is_empty() {
            continue;
        }
        let _ = writeln!(out, "{title}");
        for chunk in names.chunks(10) {
            let _ = writeln!(out, " {}", chunk.join(" "));
        }
    }
    out.push_str("End\n");
    out
}

/// Free MPS format.
pub fn write_mps(model: &LinearModel, comment: &str) -> String {
    let mut out = String::new();
    for line in comment.lines() {
        let _ = writeln!(out, "* {line}");
    }
    let _ = writeln!(out, "NAME {}", model.name);
    out.push_str("ROWS\n N obj\n");
    for row in &model.rows {
        let t = match row.sense {
            Sense::Le => "L",
            Sense::Ge => "G",
            Sense::Eq => "E",
        };
        let _ = writeln!(out, " {t} {}", row.name);
    }
    // Column-major entries.
    let mut by_col: Vec<Vec<(String, f64)>> = vec![Vec::new(); model.columns.len()];
    for &(c, a) in &model.objective.terms {
        by_col[c.0].push(("obj".into(), a));
    }
    for row in &model.rows {
        for &(c, a) in &row.terms {
            by_col[c.0].push((row.name.clone(), a));
        }
    }
    out.push_str("COLUMNS\n");
    let mut in_integer = false;
    let mut marker = 0usize;
    for (j, col) in model.columns.iter().enumerate() {
        if col.integer != in_integer {
            let kind = if col.integer { "'INTORG'" } else { "'INTEND'" };
            let _ = writeln!(out, " MARKER{marker} 'MARKER' {kind}");
            marker += 1;
            in_integer = col.integer;
        }
        if by_col[j].is_empty() {
            let _ = writeln!(out, " {} obj 0", col.name);
        }
        for (row, a) in &by_col[j] {
            let _ = writeln!(out, " {} {row} {}", col.name, num(*a));
        }
    }
    if in_integer {
        let _ = writeln!(out, " MARKER{marker} 'MARKER' 'INTEND'");
    }
    out.push_str("RHS\n");
    for row in &model.rows {
        if row.rhs != 0.0 {
            let _ = writeln!(out, " rhs {} {}", row.name, num(row.rhs));
        }
    }
    out.push_str("BOUNDS\n");
    for col in &model.columns {
        if col.integer && col.lower == 0.0 && col.upper == 1.0 {
            let _ = writeln!(out, " BV bnd {}", col.name);
            continue;
        }
        if col.lower != 0.0 {
            if col.lower.is_finite() {
                let _ = writeln!(out, " LO bnd {} {}", col.name, num(col.lower));
            } else {
                let _ = writeln!(out, " MI bnd {}", col.name);
            }
        }
        if col.upper.is_finite() {
            let _ = writeln!(out, " UP bnd {} {}", col.name, num(col.upper));
        }
    }
    out.push_str("ENDATA\n");
    out
}

/// The model of a mission's stage 1 (minimise distance) or, given `distance_cap`, stage 2
/// (minimise preference subject to distance <= cap), in the given format. Cut-round
/// connectivity exports the model without cuts (its first round).
pub fn export_mission(
    graph: &crate::graph::Graph,
    mission: &crate::mission::Mission,
    max_passes: Option<u32>,
    connectivity: super::formulation::ConnectivityChoice,
    distance_cap: Option<f64>,
    format: ModelFormat,
) -> crate::Result<String> {
    use super::formulation::{Criterion, FlowFormulation, StageObjective};
    if let Some(v) = mission.unreachable_node(graph) {
        return Err(crate::Error::InvalidMission(format!(
            "node '{}' is not reachable from the start '{}'",
            graph.label(v),
            graph.label(mission.start)
        )));
    }
    let conn = connectivity.resolve(mission.targets().count());
    let mut f = FlowFormulation::new(graph, mission)
        .max_passes(max_passes)
        .connectivity(conn);
    let objective = match distance_cap {
        Some(cap) => {
            if !graph.has_preferences() {
                return Err(crate::Error::InvalidGraph(
                    "stage 2 minimises preference: every edge needs one".into(),
                ));
            }
            f = f.cap(Criterion::Distance, cap);
            StageObjective::Preference
        }
        None => StageObjective::Distance,
    };
    let compiled = f.minimise(objective);
    let mut comment = format!(
        "agvplan flow MILP, {}\nnodes are named by their index in the graph file (0-based)\nstart {} ({}), end {} ({}), {} mandatory\n",
        if distance_cap.is_some() { "stage 2: minimise preference, distance capped" } else { "stage 1: minimise distance" },
        mission.start.index(),
        graph.label(mission.start),
        mission.end.index(),
        graph.label(mission.end),
        mission.mandatory.len()
    );
    if conn.uses_cuts() {
        comment.push_str(
            "connectivity by cut rounds: this is the first round's model, without cuts\n",
        );
    }
    Ok(write_model(&compiled.model, format, &comment))
}
