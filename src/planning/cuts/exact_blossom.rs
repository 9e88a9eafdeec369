//! Exact blossom separation: the most violated blossom inequality at a point that meets eq.
//! R1 and R2, by the method of Letchford, Reinelt and Theis.
//!
//! A blossom with handle `H` and an odd set `F` of edges crossing it reads, under the degree
//! equations, `x(δ(H) \ F) + Σ_{e∈F} (1 - x_e) >= 1` (see [`super::fast_blossom`]). For a
//! fixed handle the best `F` takes each crossing edge with `x_e > 1/2`, and if that makes `F`
//! even, changes the one edge with the least `|1 - 2 x_e|`. Every crossing edge costs at least
//! `w_e = min(x_e, 1 - x_e)`, and Letchford, Reinelt and Theis show that some most violated
//! blossom has for its handle a fundamental cut of the Gomory-Hu tree of the support with
//! capacities `w` ([`crate::algo::gomory_hu`]); so trying those `n - 1` handles, each with its
//! best `F`, is exact. Only handles whose tree weight is below 1 can give a violated blossom.
//!
//! Complexity: `n - 1` maximum flows on the support. Reference: A. N. Letchford, G. Reinelt
//! and D. O. Theis, "Odd minimum cut sets and b-matchings revisited", SIAM J. Discrete Math.
//! 22 (2008), improving M. W. Padberg and M. R. Rao, "Odd minimum cut-sets and b-matchings",
//! Math. Oper. Res. 7 (1982).

use super::support::Support;
use super::Cut;
use crate::algo::gomory_hu::gomory_hu;
use crate::planning::reduction::terminal_graph::TerminalGraph;

/// A blossom is kept only when the point violates it by more than this.
const VIOLATION: f64 = 1e-6;

/// Every blossom violated at `values` by more than `1e-6` among the best blossom of each
/// fundamental cut of the Gomory-Hu tree (deduplicated), most violated first. Empty when no
/// blossom is violated. Blossoms with a single tooth are left out: under eq. R2 they hold.
pub fn exact_blossoms(tg: &TerminalGraph, values: &[f64]) -> Vec<Cut> {
    let support = Support::new(tg, values);
    let n = support.n;
    let clamped: Vec<((usize, usize), f64)> = support
        .pairs
        .iter()
        .map(|(&pair, &v)| (pair, v.clamp(0.0, 1.0)))
        .collect();
    let capacities: Vec<(usize, usize, f64)> = clamped
        .iter()
        .map(|&((a, b), x)| (a, b, x.min(1.0 - x)))
        .collect();
    let tree = gomory_hu(n, &capacities);
    let mut found: Vec<(f64, Cut)> = Vec::new();
    for (weight, side) in tree.fundamental_cuts() {
        if weight >= 1.0 - VIOLATION {
            continue;
        }
        let Some(cut) = best_blossom(&clamped, &side) else {
            continue;
        };
        let shortfall = support.shortfall(&cut);
        if shortfall > VIOLATION && !found.iter().any(|(_, c)| *c == cut) {
            found.push((shortfall, cut));
        }
    }
    found.sort_by(|a, b| b.0.total_cmp(&a.0));
    found.into_iter().map(|(_, c)| c).collect()
}

/// The best blossom with handle `inside`: its teeth `F` chosen as the module says; `None`
/// when no odd `F` of at least 3 edges crosses the handle.
fn best_blossom(pairs: &[((usize, usize), f64)], inside: &[bool]) -> Option<Cut> {
    let crossing: Vec<((usize, usize), f64)> = pairs
        .iter()
        .copied()
        .filter(|&((a, b), _)| inside[a] != inside[b])
        .collect();
    let mut teeth: Vec<bool> = crossing.iter().map(|&(_, x)| x > 0.5).collect();
    if teeth.iter().filter(|&&t| t).count() % 2 == 0 {
        let change = (0..crossing.len()).min_by(|&i, &j| {
            let gap = |k: usize| (1.0 - 2.0 * crossing[k].1).abs();
            gap(i).total_cmp(&gap(j))
        })?;
        teeth[change] = !teeth[change];
    }
    let teeth: Vec<Vec<usize>> = crossing
        .iter()
        .zip(&teeth)
        .filter(|(_, &t)| t)
        .map(|(&((a, b), _), _)| vec![a, b])
        .collect();
    if teeth.len() < 3 {
        return None;
    }
    // The handle's smaller side, for shorter rows (a set and its complement cross alike).
    let members = inside.iter().filter(|&&i| i).count();
    let keep = members * 2 <= inside.len();
    let handle: Vec<usize> = (0..inside.len()).filter(|&v| inside[v] == keep).collect();
    let mut teeth = teeth;
    teeth.sort_unstable();
    Some(Cut::comb(handle, teeth))
}
