//! A bound on the branch and cut's LP that floating point cannot have made up.
//!
//! For any row multipliers `y`, the LP `min c x` subject to `lo_i <= a_i x <= hi_i` and
//! `l <= x <= u` (with `l >= 0`) has the Lagrangian bound
//!
//! ```text
//! L(y) = sum_i y_i (lo_i if y_i > 0, hi_i if y_i < 0)  +  sum_j min(r_j l_j, r_j u_j),
//! r_j = c_j - sum_i y_i a_ij,
//! ```
//!
//! since `c x >= y (A x) + r x` for every `x` of the LP. It holds for *every* `y`, so the duals
//! HiGHS returns need not be exact, nor even optimal: only `L` must be computed without
//! rounding error in the wrong direction. Here it is, in interval arithmetic
//! (`solvers::directed`), after projecting `y` on the signs the rows allow (a row without a
//! finite lower side gets no positive multiplier). This is the safe bound of Neumaier and
//! Shcherbina ("Safe bounds in linear and mixed-integer linear programming", Math.
//! Programming 99, 2004), what Concorde does with fixed-point pricing (Applegate, Bixby,
//! Chvátal and Cook, "The Traveling Salesman Problem: A Computational Study", 2006, sec. 16.1).
//! A perturbed dual gives a lower, still valid, bound: the certificate then fails rather than
//! lies.

use super::directed::{add_down, add_up, mul_down, mul_up};
use super::tour_lp::{CutRow, Lp};

/// The safe Lagrangian bound of one LP, with the reduced costs it rests on.
#[derive(Debug, Clone, PartialEq)]
pub struct SafeBound {
    /// Every point of the LP under the bounds it was computed for costs at least this much
    /// (exact arithmetic, rounded down).
    pub value: f64,
    /// `r_j` rounded down, by column: a point with column `j` one above the lower bound the
    /// bound was computed at costs at least `value + reduced_low[j]` (when it is positive).
    pub reduced_low: Vec<f64>,
    /// `r_j` rounded up, by column: a point with column `j` one below its upper bound costs at
    /// least `value - reduced_high[j]` (when it is negative).
    pub reduced_high: Vec<f64>,
}

impl Lp {
    /// The safe bound of the row multipliers `duals` (by row of [`Lp::rows`]; missing ones
    /// count as zero) for the LP with every column's bounds as under `fixes`. `None` if some
    /// column has a negative lower or an infinite upper bound (the model's columns have
    /// neither), or if the bound is not finite.
    pub(super) fn safe_bound(
        &self,
        duals: &[f64],
        fixes: &[(usize, f64, f64)],
    ) -> Option<SafeBound> {
        let n = self.costs.len();
        let (mut low, mut high) = (self.costs.clone(), self.costs.clone());
        let mut rows_part = 0.0;
        for (i, ((terms, lo, hi), cut)) in self.rows.iter().zip(&self.cut_of).enumerate() {
            let y = projected(duals.get(i).copied().unwrap_or(0.0), *lo, *hi);
            if y == 0.0 {
                continue;
            }
            let side = if y > 0.0 { *lo } else { *hi };
            rows_part = add_down(rows_part, mul_down(y, side));
            let mut subtract = |j: usize, a: f64| {
                low[j] = add_down(low[j], -mul_up(a, y));
                high[j] = add_up(high[j], -mul_down(a, y));
            };
            for &(j, a) in terms {
                subtract(j, a);
            }
            // A cut row's terms are on the core: the columns outside from its sets, once a
            // set crossed (as in `Lp::reduced_costs`).
            if let Some(CutRow { sets, .. }) = cut {
                let outside = |j: usize| !self.in_core[j] && !self.fixed_at_zero(j);
                sets.for_each_crossing(&self.incident, &self.ends, outside, &mut subtract);
            }
        }
        let mut value = rows_part;
        let mut bounds: Vec<(f64, f64)> = (0..n).map(|j| (self.lower[j], self.upper[j])).collect();
        for &(j, lo, hi) in fixes {
            bounds[j] = (lo, hi);
        }
        for (j, &(l, u)) in bounds.iter().enumerate() {
            if l < 0.0 || !u.is_finite() {
                return None;
            }
            let r = low[j];
            value = add_down(
                value,
                if r >= 0.0 {
                    mul_down(r, l)
                } else {
                    mul_down(r, u)
                },
            );
        }
        value.is_finite().then_some(SafeBound {
            value,
            reduced_low: low,
            reduced_high: high,
        })
    }
}

/// Scales tried along a dual ray ([`Lp::safe_ray_bound`]).
const RAY_SCALES: [f64; 6] = [1.0, 1e2, 1e4, 1e6, 1e9, 1e12];

impl Lp {
    /// A safe bound on an infeasible LP from HiGHS's dual ray `ray` (a Farkas certificate:
    /// along it the Lagrangian bound grows without limit): the best safe bound at points along
    /// it, either way (conventions of sign differ), under the column bounds `fixes`. A ray that
    /// is not one only gives a weak bound, which then closes nothing.
    pub(super) fn safe_ray_bound(&self, ray: &[f64], fixes: &[(usize, f64, f64)]) -> Option<f64> {
        let mut best: Option<f64> = None;
        for sign in [1.0, -1.0] {
            for t in RAY_SCALES {
                let y: Vec<f64> = ray.iter().map(|r| sign * t * r).collect();
                if let Some(b) = self.safe_bound(&y, fixes) {
                    best = Some(best.map_or(b.value, |v| v.max(b.value)));
                }
            }
        }
        best
    }
}

/// `y` where the row `lo <= a x <= hi` can take it (a positive multiplier needs a finite lower
/// side, a negative one a finite upper side), else 0.
fn projected(y: f64, lo: f64, hi: f64) -> f64 {
    if !y.is_finite() || (y > 0.0 && !lo.is_finite()) || (y < 0.0 && !hi.is_finite()) {
        0.0
    } else {
        y
    }
}

/// Whether `bound` (a safe lower bound on every solution of a minimisation) proves that no
/// solution is better than the incumbent `value`: with `integral` costs (every cost an integer,
/// exactly) by more than `value - 1`, as every solution then costs an integer; otherwise within
/// the branch and cut's relative tolerance of `1e-9`.
pub fn certifies(bound: f64, value: f64, integral: bool) -> bool {
    if integral {
        bound > value - 1.0
    } else {
        bound >= value - 1e-9 * value.abs().max(1.0)
    }
}

/// Whether every cost is exactly an integer (the rule under which [`certifies`] allows a bound
/// within 1 of the incumbent).
pub fn exactly_integral(costs: &[f64]) -> bool {
    costs.iter().all(|c| c.fract() == 0.0)
}

/// `sum c_j x_j` rounded up: an incumbent's cost that rounding cannot have made too low.
pub fn value_up(costs: &[f64], x: &[f64]) -> f64 {
    costs
        .iter()
        .zip(x)
        .filter(|(_, v)| **v != 0.0)
        .fold(0.0, |s, (c, v)| add_up(s, mul_up(*c, *v)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn multipliers_are_projected_on_the_signs_a_row_allows() {
        assert_eq!(projected(2.0, 1.0, f64::INFINITY), 2.0);
        assert_eq!(projected(-2.0, 1.0, f64::INFINITY), 0.0);
        assert_eq!(projected(2.0, f64::NEG_INFINITY, 4.0), 0.0);
        assert_eq!(projected(-2.0, f64::NEG_INFINITY, 4.0), -2.0);
        assert_eq!(projected(-2.0, 2.0, 2.0), -2.0);
        assert_eq!(projected(f64::NAN, 2.0, 2.0), 0.0);
    }

    #[test]
    fn integral_costs_certify_within_one() {
        assert!(certifies(7541.2, 7542.0, true));
        assert!(!certifies(7541.0, 7542.0, true));
        assert!(certifies(7542.0 - 1e-6, 7542.0, false));
        assert!(!certifies(7541.9, 7542.0, false));
    }

    #[test]
    fn an_incumbent_value_is_rounded_up() {
        let v = value_up(&[0.1, 0.2], &[1.0, 1.0]);
        assert!(v >= 0.1 + 0.2 && v <= (0.1f64 + 0.2).next_up());
        assert_eq!(value_up(&[3.0, 4.0, 1e300], &[2.0, 1.0, 0.0]), 10.0);
    }
}
