//! Rows and columns of a kept HiGHS LP changed through HiGHS's C API, for what the `highs`
//! crate does one at a time: a round's cut rows in one `Highs_addRows` call (HiGHS checks and
//! re-indexes its matrix once a call, so row by row cost the root LP of a 318-city instance
//! more than its simplex did), and columns and bounds by index.

use crate::error::{Error, Result};
use highs_sys::HighsInt;

/// A row on the LP's own column indices: terms, lower and upper bound.
pub(super) type LocalRow = (Vec<(usize, f64)>, f64, f64);

/// An index or count as HiGHS's integer, or an error naming `what`.
fn int(n: usize, what: &str) -> Result<HighsInt> {
    HighsInt::try_from(n)
        .map_err(|_| Error::Solver(format!("{what} {n} exceeds HiGHS's index range")))
}

/// HiGHS's status: an error (negative) is the solver's failure at `what`.
fn check(status: HighsInt, what: &str) -> Result<()> {
    if status < 0 {
        Err(Error::Solver(format!(
            "HiGHS failed {what} (status {status})"
        )))
    } else {
        Ok(())
    }
}

/// Appends `rows` to `model`'s LP in one call.
pub(super) fn add_rows(model: &mut highs::Model, rows: &[LocalRow]) -> Result<()> {
    if rows.is_empty() {
        return Ok(());
    }
    let nonzeros: usize = rows.iter().map(|r| r.0.len()).sum();
    let (mut starts, mut index, mut value) = (
        Vec::with_capacity(rows.len()),
        Vec::with_capacity(nonzeros),
        Vec::with_capacity(nonzeros),
    );
    for (terms, _, _) in rows {
        starts.push(int(index.len(), "a row start")?);
        for &(col, a) in terms {
            index.push(int(col, "a column")?);
            value.push(a);
        }
    }
    let lower: Vec<f64> = rows.iter().map(|r| r.1).collect();
    let upper: Vec<f64> = rows.iter().map(|r| r.2).collect();
    // SAFETY: the pointer is the live HiGHS instance of `model`; the arrays hold one entry a
    // row (`lower`, `upper`, `starts`) and one a term (`index`, `value`), as Highs_addRows reads.
    let status = unsafe {
        highs_sys::Highs_addRows(
            model.as_mut_ptr(),
            int(rows.len(), "a row count")?,
            lower.as_ptr(),
            upper.as_ptr(),
            int(nonzeros, "a term count")?,
            starts.as_ptr(),
            index.as_ptr(),
            value.as_ptr(),
        )
    };
    check(status, "adding rows to the LP")
}

/// Appends a column of `cost` within `lower..=upper` with `terms` (row index, coefficient);
/// returns its index.
pub(super) fn add_column(
    model: &mut highs::Model,
    cost: f64,
    (lower, upper): (f64, f64),
    terms: &[(usize, f64)],
) -> Result<usize> {
    let index: Vec<HighsInt> = terms
        .iter()
        .map(|t| int(t.0, "a row"))
        .collect::<Result<_>>()?;
    let value: Vec<f64> = terms.iter().map(|t| t.1).collect();
    // SAFETY: the pointer is the live HiGHS instance of `model`; `index` and `value` hold one
    // entry a term, as Highs_addCol reads.
    let status = unsafe {
        highs_sys::Highs_addCol(
            model.as_mut_ptr(),
            cost,
            lower,
            upper,
            int(terms.len(), "a term count")?,
            index.as_ptr(),
            value.as_ptr(),
        )
    };
    check(status, "adding a column to the LP")?;
    Ok(model.num_cols() - 1)
}

/// Sets the bounds of column `col`.
pub(super) fn change_column_bounds(
    model: &mut highs::Model,
    col: usize,
    lower: f64,
    upper: f64,
) -> Result<()> {
    // SAFETY: the pointer is the live HiGHS instance of `model`.
    let status = unsafe {
        highs_sys::Highs_changeColBounds(model.as_mut_ptr(), int(col, "a column")?, lower, upper)
    };
    check(status, "changing a column's bounds")
}

/// Deletes the rows at `rows` (HiGHS indices, increasing); HiGHS keeps its basis when they
/// are all basic (slack).
pub(super) fn delete_rows(model: &mut highs::Model, rows: &[usize]) -> Result<()> {
    let set: Vec<HighsInt> = rows
        .iter()
        .map(|&r| int(r, "a row"))
        .collect::<Result<_>>()?;
    // SAFETY: the pointer is the live HiGHS instance of `model`; `set` holds the row indices,
    // as Highs_deleteRowsBySet reads.
    let status = unsafe {
        highs_sys::Highs_deleteRowsBySet(
            model.as_mut_ptr(),
            int(set.len(), "a row count")?,
            set.as_ptr(),
        )
    };
    check(status, "deleting rows of the LP")
}

/// Lets HiGHS's next run take at most `iterations` simplex iterations (none: no limit).
pub(super) fn limit_iterations(model: &mut highs::Model, iterations: Option<u32>) -> Result<()> {
    let limit = iterations.map_or(HighsInt::MAX, |i| {
        HighsInt::try_from(i).unwrap_or(HighsInt::MAX)
    });
    let key = c"simplex_iteration_limit";
    // SAFETY: the pointer is the live HiGHS instance of `model`; the option name is a
    // NUL-terminated C string that outlives the call.
    let status =
        unsafe { highs_sys::Highs_setIntOptionValue(model.as_mut_ptr(), key.as_ptr(), limit) };
    check(status, "setting its iteration limit")
}

/// The simplex iterations of HiGHS's last run.
#[cfg(test)]
pub(super) fn iterations(model: &highs::Model) -> Option<u64> {
    let key = c"simplex_iteration_count";
    let mut count: HighsInt = 0;
    // SAFETY: the pointer is the live HiGHS instance of `model`; the name is NUL-terminated.
    let status =
        unsafe { highs_sys::Highs_getIntInfoValue(model.as_ptr(), key.as_ptr(), &mut count) };
    (status == 0).then(|| count.max(0) as u64)
}

/// Lets HiGHS's next run take at most `seconds` (none: no limit). HiGHS's clock adds up over
/// the runs of one instance, so it is zeroed first (HiGHS's C API documents this work-around).
pub(super) fn limit_next_run(model: &mut highs::Model, seconds: Option<f64>) -> Result<()> {
    let limit = seconds.map_or(f64::INFINITY, |s| s.max(0.0));
    let key = c"time_limit";
    // SAFETY: the pointer is the live HiGHS instance of `model`; the option name is a
    // NUL-terminated C string that outlives both calls.
    let (zeroed, set) = unsafe {
        (
            highs_sys::Highs_zeroAllClocks(model.as_mut_ptr()),
            highs_sys::Highs_setDoubleOptionValue(model.as_mut_ptr(), key.as_ptr(), limit),
        )
    };
    check(zeroed, "zeroing its clocks")?;
    check(set, "setting its time limit")
}
