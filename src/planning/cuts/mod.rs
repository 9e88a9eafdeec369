//! Cutting planes for the tour model on the terminal multigraph (`formulations/README.md`,
//! "Reduced model"), one family a file, each with its reference:
//!
//! - [`subtour`]: subtour elimination (eq. R2), exact by minimum cuts;
//! - [`fast_blossom`]: blossoms (eq. R4 with single-edge teeth) by Padberg and Hong's heuristic;
//! - [`exact_blossom`]: the most violated blossom, exactly (Letchford, Reinelt and Theis);
//! - [`block_comb`]: combs with large teeth on the blocks of the fractional support
//!   (Applegate, Bixby, Chvátal and Cook);
//! - [`tighten`]: combs already in the LP moved node by node to violated ones (the same);
//! - [`local_cut`]: local cuts on chunks of a few groups, by an LP over the closed walks of
//!   the shrunk graph (the same, 2001).
//!
//! A point is read through its [`support::Support`]; [`separate`] runs the families that
//! [`CutFamilies`] turns on, the cheaper first. Every cut is valid for every tour and open
//! walk of the model (`validity_tests.rs` checks each family against every tour of small
//! instances).

pub mod block_comb;
pub mod exact_blossom;
pub mod fast_blossom;
pub mod local_cut;
pub mod shrunk_separation;
pub mod subtour;
pub mod support;
pub mod tighten;
#[cfg(test)]
mod validity_tests;

pub use subtour::component_cuts;

use crate::error::{Error, Result};
use crate::planning::reduction::terminal_graph::TerminalGraph;

/// A set of terminal indices, sorted.
pub type TerminalSet = Vec<usize>;

/// A valid inequality for tours in cut form: the crossings of the sets, each times its
/// weight, sum to at least `rhs` (counting the implicit end-start step of an open walk as a
/// used edge).
#[derive(Debug, Clone, PartialEq)]
pub struct Cut {
    /// The sets whose crossings are summed: a subtour's set, a comb's handle then teeth, or a
    /// local cut's groups and unions of two groups.
    pub sets: Vec<TerminalSet>,
    /// Each set's weight: 1 for subtours and combs; a local cut's may be any integer.
    pub weights: Vec<i32>,
    /// The least weighted sum of crossings.
    pub rhs: f64,
}

impl Cut {
    /// Subtour elimination (eq. R2): `S` is crossed at least twice.
    pub fn subtour(set: TerminalSet) -> Cut {
        Cut {
            sets: vec![set],
            weights: vec![1],
            rhs: 2.0,
        }
    }
    /// Comb (eq. R4): a handle and an odd number `k >= 3` of teeth.
    pub fn comb(handle: TerminalSet, teeth: Vec<TerminalSet>) -> Cut {
        let rhs = 3.0 * teeth.len() as f64 + 1.0;
        let mut sets = vec![handle];
        sets.extend(teeth);
        let weights = vec![1; sets.len()];
        Cut { sets, weights, rhs }
    }
    /// Whether every set has weight 1 (a subtour or a comb, not a local cut).
    pub fn is_unweighted(&self) -> bool {
        self.weights.iter().all(|&w| w == 1)
    }
    /// The sets with their weights as `f64`.
    pub fn weighted_sets(&self) -> impl Iterator<Item = (&TerminalSet, f64)> {
        self.sets
            .iter()
            .zip(self.weights.iter().map(|&w| f64::from(w)))
    }
    /// What tells two cuts apart, whatever their right-hand sides: sets and weights.
    pub fn key(&self) -> (Vec<TerminalSet>, Vec<i32>) {
        (self.sets.clone(), self.weights.clone())
    }
}

/// Which cut families the branch and cut separates beyond subtour elimination (always on:
/// without it the LP bounds nothing).
///
/// Defaults: every family on (see `formulations/README.md`, "Cut families at the root", for
/// what each closes and costs). Exact blossoms stop at the root once they tail off (the
/// branch and cut's `EXACT_TAIL_ROUNDS`): run to the end of the root, they kept pr1002's
/// root from ending within 600 s.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct CutFamilies {
    /// Padberg and Hong's blossom heuristic ([`fast_blossom`]).
    pub fast_blossoms: bool,
    /// Exact blossom separation ([`exact_blossom`]), when the heuristic finds none; at the
    /// branch and cut's root only.
    pub exact_blossoms: bool,
    /// Block combs ([`block_comb`]), with the fast blossoms (both cheap heuristics).
    pub block_combs: bool,
    /// Tightening of the LP's combs ([`tighten`]), when the heuristics find nothing.
    pub tightening: bool,
    /// Local cuts ([`local_cut`]), when every other family finds nothing; at the branch and
    /// cut's root only.
    pub local_cuts: bool,
}

impl Default for CutFamilies {
    fn default() -> Self {
        CutFamilies {
            fast_blossoms: true,
            exact_blossoms: true,
            block_combs: true,
            tightening: true,
            local_cuts: true,
        }
    }
}

impl CutFamilies {
    /// Every family.
    pub const ALL: CutFamilies = CutFamilies {
        fast_blossoms: true,
        exact_blossoms: true,
        block_combs: true,
        tightening: true,
        local_cuts: true,
    };

    /// Subtour elimination alone.
    pub const SUBTOURS: CutFamilies = CutFamilies {
        fast_blossoms: false,
        exact_blossoms: false,
        block_combs: false,
        tightening: false,
        local_cuts: false,
    };

    /// The families named in `text`, comma-separated, from `subtours`, `fast-blossoms`,
    /// `exact-blossoms`, `block-combs`, `tightening`, `local-cuts`, `default` and `all` (both
    /// every family; subtours are always separated, and `subtours` alone turns the others
    /// off).
    ///
    /// ```
    /// use agvplan::planning::cuts::CutFamilies;
    /// let only_fast = CutFamilies::parse("subtours,fast-blossoms").unwrap();
    /// assert!(only_fast.fast_blossoms && !only_fast.exact_blossoms);
    /// assert_eq!(CutFamilies::parse("default").unwrap(), CutFamilies::default());
    /// assert_eq!(CutFamilies::parse("all").unwrap(), CutFamilies::ALL);
    /// assert!(CutFamilies::parse("odd-cycles").is_err());
    /// ```
    pub fn parse(text: &str) -> Result<CutFamilies> {
        let mut families = CutFamilies::SUBTOURS;
        for name in text.split(',').map(str::trim) {
            match name {
                "subtours" => {}
                "fast-blossoms" => families.fast_blossoms = true,
                "exact-blossoms" => families.exact_blossoms = true,
                "block-combs" => families.block_combs = true,
                "tightening" => families.tightening = true,
                "local-cuts" => families.local_cuts = true,
                "default" => families = CutFamilies::default(),
                "all" => families = CutFamilies::ALL,
                other => {
                    return Err(Error::InvalidSetting {
                        setting: "cuts".into(),
                        message: format!(
                            "unknown cut family {other:?} (known: subtours, fast-blossoms, exact-blossoms, block-combs, tightening, local-cuts, default, all)"
                        ),
                    })
                }
            }
        }
        Ok(families)
    }

    /// The families' names, as [`CutFamilies::parse`] reads them.
    pub fn name(&self) -> String {
        let mut names = vec!["subtours"];
        if self.fast_blossoms {
            names.push("fast-blossoms");
        }
        if self.exact_blossoms {
            names.push("exact-blossoms");
        }
        if self.block_combs {
            names.push("block-combs");
        }
        if self.tightening {
            names.push("tightening");
        }
        if self.local_cuts {
            names.push("local-cuts");
        }
        names.join(",")
    }
}

/// Cuts violated at a fractional point: subtours ([`subtour::subtour_cuts`]) first; when the
/// point meets every one, the heuristic combs that `families` turns on (fast blossoms and
/// block combs, together), and exact blossoms only if those found none.
pub fn separate(tg: &TerminalGraph, values: &[f64], families: CutFamilies) -> Vec<Cut> {
    let subtours = subtour::subtour_cuts(tg, values);
    if !subtours.is_empty() {
        return subtours;
    }
    let mut combs: Vec<Cut> = Vec::new();
    if families.fast_blossoms {
        combs.extend(
            fast_blossom::blossoms(tg, values)
                .into_iter()
                .map(fast_blossom::Blossom::into_cut),
        );
    }
    if families.block_combs {
        for cut in block_comb::block_combs(tg, values) {
            if !combs.contains(&cut) {
                combs.push(cut);
            }
        }
    }
    if !combs.is_empty() {
        return combs;
    }
    if families.exact_blossoms {
        return exact_blossom::exact_blossoms(tg, values);
    }
    Vec::new()
}
