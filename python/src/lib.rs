//! `agvplan` for Python: the library's graphs, solves, fronts and features, with numpy arrays in
//! and out. A thin layer: every pipeline is the Rust library's; this crate converts arguments,
//! releases the GIL while agvplan works, and maps its errors to Python exceptions.

mod errors;
mod experiment;
mod features;
mod front;
mod graph;
mod interruptible;
mod plan;
mod replan;
mod solve;

use pyo3::prelude::*;

/// The compiled core of the `agvplan` package (import `agvplan`, not this module).
#[pymodule]
fn _agvplan(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<graph::Graph>()?;
    m.add_class::<plan::Plan>()?;
    m.add_class::<front::Front>()?;
    m.add_class::<replan::Replanner>()?;
    m.add_function(wrap_pyfunction!(solve::solve, m)?)?;
    m.add_function(wrap_pyfunction!(solve::solve_many, m)?)?;
    m.add_function(wrap_pyfunction!(front::pareto_front, m)?)?;
    m.add_function(wrap_pyfunction!(features::features, m)?)?;
    m.add_function(wrap_pyfunction!(experiment::experiment, m)?)?;
    m.add_function(wrap_pyfunction!(experiment::merge, m)?)?;
    m.add_function(wrap_pyfunction!(experiment::join_tables, m)?)?;
    m.add_function(wrap_pyfunction!(experiment::experiment_world, m)?)?;
    m.add_function(wrap_pyfunction!(experiment::merge_worlds, m)?)?;
    // PEP 440 with the commit as its local label: 0.2.0+1a2b3c4d5e6f.
    m.add(
        "__version__",
        format!("{}+{}", env!("CARGO_PKG_VERSION"), agvplan::COMMIT),
    )?;
    Ok(())
}
