//! A solver-neutral linear model: named columns with bounds and integrality, named rows with a
//! sense and a right-hand side. The formulation builds one; backends (HiGHS through good_lp,
//! clarabel, the LP/MPS writers) read it.

/// Index of a column in a [`LinearModel`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Col(pub usize);

/// A column (variable).
#[derive(Debug, Clone, PartialEq)]
pub struct Column {
    /// Readable name (for LP/MPS export).
    pub name: String,
    /// Lower bound.
    pub lower: f64,
    /// Upper bound (`f64::INFINITY`: none).
    pub upper: f64,
    /// Whether the column is integer.
    pub integer: bool,
}

/// Sense of a row.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sense {
    /// `<=`.
    Le,
    /// `>=`.
    Ge,
    /// `=`.
    Eq,
}

/// A row `sum coef * col (sense) rhs`.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Readable name (for LP/MPS export).
    pub name: String,
    /// Coefficients by column.
    pub terms: Vec<(Col, f64)>,
    /// The row's sense.
    pub sense: Sense,
    /// Right-hand side.
    pub rhs: f64,
}

/// A linear expression: terms summed, no constant.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LinExpr {
    /// Coefficients by column.
    pub terms: Vec<(Col, f64)>,
}

impl LinExpr {
    /// The zero expression.
    pub fn new() -> Self {
        Self::default()
    }
    /// Adds `coef * col`.
    pub fn add(&mut self, col: Col, coef: f64) -> &mut Self {
        if coef != 0.0 {
            self.terms.push((col, coef));
        }
        self
    }
    /// `self + factor * other`.
    pub fn plus_scaled(&self, other: &LinExpr, factor: f64) -> LinExpr {
        let mut out = self.clone();
        for &(c, a) in &other.terms {
            out.add(c, factor * a);
        }
        out.normalized()
    }
    /// Terms merged by column and sorted by column index.
    pub fn normalized(mut self) -> LinExpr {
        self.terms.sort_by_key(|t| t.0);
        let mut merged: Vec<(Col, f64)> = Vec::with_capacity(self.terms.len());
        for (c, a) in self.terms {
            match merged.last_mut() {
                Some((lc, la)) if *lc == c => *la += a,
                _ => merged.push((c, a)),
            }
        }
        merged.retain(|t| t.1 != 0.0);
        LinExpr { terms: merged }
    }
    /// Value at a point.
    pub fn eval(&self, x: &[f64]) -> f64 {
        self.terms.iter().map(|&(c, a)| a * x[c.0]).sum()
    }
}

/// A minimisation problem.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LinearModel {
    /// The model's name.
    pub name: String,
    /// Columns, by index.
    pub columns: Vec<Column>,
    /// Rows.
    pub rows: Vec<Row>,
    /// The expression minimised.
    pub objective: LinExpr,
}

impl LinearModel {
    /// An empty model called `name`.
    pub fn new(name: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            ..Self::default()
        }
    }
    /// Adds a column; returns its index.
    pub fn column(&mut self, name: String, lower: f64, upper: f64, integer: bool) -> Col {
        self.columns.push(Column {
            name,
            lower,
            upper,
            integer,
        });
        Col(self.columns.len() - 1)
    }
    /// Adds a row.
    pub fn row(&mut self, name: String, expr: LinExpr, sense: Sense, rhs: f64) {
        self.rows.push(Row {
            name,
            terms: expr.normalized().terms,
            sense,
            rhs,
        });
    }
    /// Sets the expression minimised.
    pub fn set_objective(&mut self, expr: LinExpr) {
        self.objective = expr.normalized();
    }
    /// Objective coefficient of every column (dense).
    pub fn dense_objective(&self) -> Vec<f64> {
        let mut c = vec![0.0; self.columns.len()];
        for &(col, a) in &self.objective.terms {
            c[col.0] += a;
        }
        c
    }
    /// The same model with every integrality requirement dropped.
    pub fn relaxed(&self) -> LinearModel {
        let mut m = self.clone();
        for c in &mut m.columns {
            c.integer = false;
        }
        m
    }
    /// Integer columns.
    pub fn integer_count(&self) -> usize {
        self.columns.iter().filter(|c| c.integer).count()
    }
    /// Non-zero coefficients of the rows.
    pub fn nonzero_count(&self) -> usize {
        self.rows.iter().map(|r| r.terms.len()).sum()
    }
}
