//! Information ceilings: what a perfect learner on a feature set `F` could predict on a map it
//! has never seen, computed from the world itself.
//!
//! The Bayes predictor of `F` is `p_F(edge) = E[p(edge) | the features F of that edge]`, the
//! expectation over every edge of the world with those features. Planning on `p_F` bounds what
//! any learner reading `F` can achieve on a new map (up to the estimate below); on the map it
//! was trained on, a learner can do better by memorising edges.
//!
//! - **Extended features** (`EXTENDED_FEATURES`): they hold every attribute the teacher reads
//!   except loose ground, and loose ground is `(1 - h) S + h u` with `S` a function of them and
//!   the residual `u` uniform and independent of them (`crate::terrain::fields`). So `p_F`
//!   is exact: the teacher's failure probability integrated over `loose` uniform on
//!   `[(1 - h) S, (1 - h) S + h]` ([`FailureModel::failure_over_loose`], a closed form).
//! - **The paper's features** (`rain, fog, wind, max_slope, distance`): the attributes they
//!   leave out (wetness, vegetation, exposure, roughness, streams) vary between edges of equal
//!   slope and length, so `p_F` averages the extended predictor over the edges of the world
//!   with the nearest slope and length: the [`NEIGHBOURS`] nearest edges of the training maps
//!   ([`super::world::training_maps`]) in `(max_slope, distance)`, each scaled by its standard
//!   deviation over them, at the row's own weather (exact in the weather). A k-nearest-neighbour
//!   regression is an estimate: with about 14,000 population edges and 64 neighbours, its
//!   window is a fraction of a degree and a few tens of metres wide in the bulk.

use crate::error::{Error, Result};
use crate::graph::Graph;
use crate::learn::data::{FeatureSet, EXTENDED_FEATURES, FEATURES};
use crate::learn::Predict;
use crate::sim::{EdgeConditions, FailureModel, Weather};
use crate::terrain::fields::LooseGround;
use ndarray::Array2;
use rayon::prelude::*;
use std::collections::HashMap;
use std::sync::{Arc, Mutex};

/// Neighbours of the paper ceiling's regression (the default; `super::ceiling_error` measures
/// 16 and 256 beside it).
pub const NEIGHBOURS: usize = 64;

fn weather_of(row: &[f64]) -> Weather {
    let level = |x: f64| x.round().clamp(0.0, 10.0) as i64;
    Weather::new(level(row[0]), level(row[1]), level(row[2])).expect("clamped to 0..10")
}

/// The expected failure probability of an edge whose loose ground is not known, only its
/// observable attributes (its `loose` is ignored).
fn expected_failure(
    teacher: &FailureModel,
    loose: &LooseGround,
    e: &EdgeConditions,
    weather: Weather,
) -> f64 {
    let [lo, hi] = loose.range(loose.susceptibility(e.max_slope, e.roughness, e.stream));
    teacher.failure_over_loose(e, weather, lo, hi)
}

/// The Bayes predictor of the extended features (exact).
#[derive(Debug, Clone)]
pub struct ExtendedCeiling {
    teacher: FailureModel,
    loose: LooseGround,
}

impl ExtendedCeiling {
    /// The ceiling of a world: its teacher and loose-ground model.
    pub fn new(teacher: FailureModel, loose: LooseGround) -> Self {
        Self { teacher, loose }
    }
}

impl Predict for ExtendedCeiling {
    fn predict_feasible(&self, x: &Array2<f64>) -> Vec<f64> {
        assert_eq!(x.ncols(), EXTENDED_FEATURES.len(), "extended feature rows");
        let rows: Vec<Vec<f64>> = x.rows().into_iter().map(|r| r.to_vec()).collect();
        rows.par_iter()
            .map(|r| {
                let e = EdgeConditions {
                    distance: r[4],
                    max_slope: r[3],
                    wetness: r[5],
                    vegetation: r[6],
                    exposure: r[7],
                    roughness: r[8],
                    loose: 0.0,
                    stream: r[9],
                };
                (1.0 - expected_failure(&self.teacher, &self.loose, &e, weather_of(r)))
                    .clamp(0.0, 1.0)
            })
            .collect()
    }
}

/// The Bayes predictor of the paper's five features, estimated on a population of edges.
#[derive(Debug)]
pub struct PaperCeiling {
    teacher: FailureModel,
    loose: LooseGround,
    population: Vec<EdgeConditions>,
    /// `(max_slope, distance)` of each population edge, scaled.
    keys: Vec<[f64; 2]>,
    scale: [f64; 2],
    /// How many neighbours the regression averages.
    neighbours: usize,
    /// Neighbour lists by the bits of a row's `(max_slope, distance)`: the experiment asks for
    /// the same edges under many weathers.
    cache: Mutex<HashMap<[u64; 2], Arc<Vec<u32>>>>,
}

impl PaperCeiling {
    /// The ceiling on the edges of `population` (terrain graphs) under `teacher` and `loose`,
    /// with [`NEIGHBOURS`] neighbours.
    pub fn new(teacher: FailureModel, loose: LooseGround, population: &[Graph]) -> Result<Self> {
        Self::with_neighbours(teacher, loose, population, NEIGHBOURS)
    }

    /// [`PaperCeiling::new`] with `neighbours` neighbours (at least 1, at most the population).
    pub fn with_neighbours(
        teacher: FailureModel,
        loose: LooseGround,
        population: &[Graph],
        neighbours: usize,
    ) -> Result<Self> {
        let mut edges = Vec::new();
        for g in population {
            for e in g.edge_ids() {
                edges.push(EdgeConditions::of(g.edge(e))?);
            }
        }
        Self::on_edges(teacher, loose, edges, neighbours)
    }

    fn on_edges(
        teacher: FailureModel,
        loose: LooseGround,
        edges: Vec<EdgeConditions>,
        neighbours: usize,
    ) -> Result<Self> {
        if neighbours == 0 || edges.len() < neighbours {
            return Err(Error::setting(
                "population",
                format!(
                    "{} edges; the paper ceiling with {neighbours} neighbours needs at least \
                     {neighbours} (and at least one neighbour)",
                    edges.len()
                ),
            ));
        }
        let sd = |f: &dyn Fn(&EdgeConditions) -> f64| {
            let n = edges.len() as f64;
            let m = edges.iter().map(f).sum::<f64>() / n;
            (edges.iter().map(|e| (f(e) - m).powi(2)).sum::<f64>() / n)
                .sqrt()
                .max(1e-9)
        };
        let scale = [sd(&|e| e.max_slope), sd(&|e| e.distance)];
        let keys = edges
            .iter()
            .map(|e| [e.max_slope / scale[0], e.distance / scale[1]])
            .collect();
        Ok(Self {
            teacher,
            loose,
            population: edges,
            keys,
            scale,
            neighbours,
            cache: Mutex::new(HashMap::new()),
        })
    }

    /// The same estimate on a bootstrap resample of the population: as many edges, drawn with
    /// replacement from a ChaCha8 stream of `seed` (the same for the same seed).
    pub fn resampled(&self, seed: u64) -> Result<Self> {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let n = self.population.len();
        let edges = (0..n)
            .map(|_| self.population[rng.random_range(0..n)])
            .collect();
        Self::on_edges(self.teacher, self.loose, edges, self.neighbours)
    }

    /// Population edges.
    pub fn population_size(&self) -> usize {
        self.population.len()
    }

    /// How many neighbours the regression averages.
    pub fn neighbours_used(&self) -> usize {
        self.neighbours
    }

    /// The `neighbours` population edges nearest to `(max_slope, distance)` (ties by index).
    fn neighbours(&self, max_slope: f64, distance: f64) -> Arc<Vec<u32>> {
        let bits = [max_slope.to_bits(), distance.to_bits()];
        if let Some(n) = self.cache.lock().expect("cache").get(&bits) {
            return n.clone();
        }
        let q = [max_slope / self.scale[0], distance / self.scale[1]];
        let mut d: Vec<(f64, u32)> = self
            .keys
            .iter()
            .enumerate()
            .map(|(i, k)| ((k[0] - q[0]).powi(2) + (k[1] - q[1]).powi(2), i as u32))
            .collect();
        let by = |a: &(f64, u32), b: &(f64, u32)| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1));
        d.select_nth_unstable_by(self.neighbours - 1, by);
        let mut near: Vec<u32> = d[..self.neighbours].iter().map(|x| x.1).collect();
        near.sort_unstable();
        let near = Arc::new(near);
        self.cache.lock().expect("cache").insert(bits, near.clone());
        near
    }
}

impl Predict for PaperCeiling {
    fn predict_feasible(&self, x: &Array2<f64>) -> Vec<f64> {
        assert_eq!(x.ncols(), FEATURES.len(), "paper feature rows");
        let rows: Vec<Vec<f64>> = x.rows().into_iter().map(|r| r.to_vec()).collect();
        rows.par_iter()
            .map(|r| {
                let w = weather_of(r);
                let near = self.neighbours(r[3], r[4]);
                let mean = near
                    .iter()
                    .map(|&i| {
                        expected_failure(
                            &self.teacher,
                            &self.loose,
                            &self.population[i as usize],
                            w,
                        )
                    })
                    .sum::<f64>()
                    / near.len() as f64;
                (1.0 - mean).clamp(0.0, 1.0)
            })
            .collect()
    }
}

/// Both ceilings of a world, with their feature sets and names (`Ceiling` and `Ceiling-ext`).
pub struct Ceilings {
    /// The paper features' ceiling.
    pub paper: PaperCeiling,
    /// The extended features' ceiling.
    pub extended: ExtendedCeiling,
}

/// How every ceiling's curve name starts (the plots draw them dashed).
pub const CEILING_PREFIX: &str = "Ceiling";

/// The trade-off curve name of a feature set's ceiling.
pub fn ceiling_name(set: FeatureSet) -> &'static str {
    match set {
        FeatureSet::Paper => "Ceiling",
        FeatureSet::Extended => "Ceiling-ext",
    }
}

impl Ceilings {
    /// The ceilings of the world of `teacher` and `loose`, the paper ceiling estimated on the
    /// edges of `population`.
    pub fn new(teacher: FailureModel, loose: LooseGround, population: &[Graph]) -> Result<Self> {
        Ok(Self {
            paper: PaperCeiling::new(teacher, loose, population)?,
            extended: ExtendedCeiling::new(teacher, loose),
        })
    }

    /// Builds the training maps of `loose`'s world and the ceilings on them.
    pub fn of_world(teacher: FailureModel, loose: LooseGround) -> Result<Self> {
        let maps = super::world::training_maps(loose);
        let graphs = super::world::build_all(&maps)?;
        Self::new(teacher, loose, &graphs)
    }

    /// The teacher whose ceilings these are.
    pub fn teacher(&self) -> &FailureModel {
        &self.extended.teacher
    }

    /// Each ceiling as a learner of the experiment (name, model, features).
    pub fn learners(&self) -> Vec<super::runs::Learner<'_>> {
        vec![
            super::runs::Learner {
                name: ceiling_name(FeatureSet::Paper).into(),
                model: &self.paper,
                features: FeatureSet::Paper,
            },
            super::runs::Learner {
                name: ceiling_name(FeatureSet::Extended).into(),
                model: &self.extended,
                features: FeatureSet::Extended,
            },
        ]
    }
}
