//! Paired, seeded bootstrap intervals over missions (issue 43): the learners' figures of a
//! weather class and budget are statistics of mean expected interventions over the same
//! missions, so each resample draws the missions once and every learner, PCO and the oracle
//! are read on that draw. Differences between two learners then come with their own interval,
//! which is what the comparison of a learner with its ceiling needs.
//!
//! Percentile intervals (Efron and Tibshirani, "An Introduction to the Bootstrap", 1993, ch.
//! 13): the `(1 - level) / 2` and `(1 + level) / 2` quantiles of the statistic over the
//! resamples. Deterministic for a seed: the draws are a ChaCha8 stream.

use rand::{Rng, SeedableRng};

/// How many resamples, from which seed, at which level. Defaults: 2,000 resamples, seed 0,
/// level 0.95.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bootstrap {
    /// Resamples (`0`: no intervals).
    pub resamples: usize,
    /// Seed of the draws.
    pub seed: u64,
    /// Coverage of each interval.
    pub level: f64,
}

impl Default for Bootstrap {
    fn default() -> Self {
        Bootstrap {
            resamples: 2000,
            seed: 0,
            level: 0.95,
        }
    }
}

/// A confidence interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    /// Lower end.
    pub low: f64,
    /// Upper end.
    pub high: f64,
}

impl Interval {
    /// Whether `x` lies in it.
    pub fn holds(&self, x: f64) -> bool {
        self.low <= x && x <= self.high
    }
}

/// The resampled missions: `resamples` draws of `n` indices with replacement, from `seed`
/// (the same for the same arguments).
pub fn draws(n: usize, settings: &Bootstrap, stream: u64) -> Vec<Vec<usize>> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(settings.seed);
    rng.set_stream(stream);
    (0..settings.resamples)
        .map(|_| (0..n).map(|_| rng.random_range(0..n)).collect())
        .collect()
}

/// The mean of `values` over the missions of one draw.
pub fn mean_over(values: &[f64], draw: &[usize]) -> f64 {
    draw.iter().map(|&i| values[i]).sum::<f64>() / draw.len().max(1) as f64
}

/// The percentile interval of the finite values in `stats` at `level`; `None` when fewer than
/// half the resamples gave one (the statistic is undefined on most draws).
pub fn percentile(stats: &[f64], resamples: usize, level: f64) -> Option<Interval> {
    let mut v: Vec<f64> = stats.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() || 2 * v.len() < resamples {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let at = |q: f64| -> f64 {
        // The nearest-rank quantile: no interpolation, so no value outside the resamples.
        let k = ((q * v.len() as f64).ceil() as usize).clamp(1, v.len()) - 1;
        v[k]
    };
    Some(Interval {
        low: at((1.0 - level) / 2.0),
        high: at((1.0 + level) / 2.0),
    })
}

/// The share of the oracle's cut captured on one draw: `(PCO - learner) / (PCO - oracle)` of
/// the draw's means; not finite when the oracle cuts nothing there.
pub fn capture_on(learner: &[f64], pco: &[f64], oracle: &[f64], draw: &[usize]) -> f64 {
    let (l, p, o) = (
        mean_over(learner, draw),
        mean_over(pco, draw),
        mean_over(oracle, draw),
    );
    if p - o > 1e-9 {
        (p - l) / (p - o)
    } else {
        f64::NAN
    }
}

/// Normalised regret on one draw: `(learner - oracle) / oracle` of the draw's means (the
/// decision-focused learning benchmarks' measure, PyEPO's `regret`); not finite when the
/// oracle's mean is zero.
pub fn regret_on(learner: &[f64], oracle: &[f64], draw: &[usize]) -> f64 {
    let (l, o) = (mean_over(learner, draw), mean_over(oracle, draw));
    if o > 1e-12 {
        (l - o) / o
    } else {
        f64::NAN
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_same_seed_draws_the_same_missions_and_another_seed_others() {
        let s = Bootstrap {
            resamples: 50,
            ..Bootstrap::default()
        };
        assert_eq!(draws(30, &s, 7), draws(30, &s, 7));
        assert_ne!(draws(30, &s, 7), draws(30, &s, 8));
        let other = Bootstrap { seed: 1, ..s };
        assert_ne!(draws(30, &s, 7), draws(30, &other, 7));
    }

    /// A synthetic comparison with a known difference: two learners on 50 missions whose
    /// expected interventions differ by `delta` in the mean (plus mission noise shared by
    /// both, as on real missions). The paired interval of the difference covers `delta` in
    /// about 95 % of 200 seeded repeats.
    #[test]
    fn the_paired_interval_covers_a_known_difference_in_about_95_percent_of_repeats() {
        let delta = 0.1;
        let mut covered = 0;
        for repeat in 0..200u64 {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(10_000 + repeat);
            let missions = 50;
            let base: Vec<f64> = (0..missions).map(|_| rng.random_range(0.5..2.0)).collect();
            let a: Vec<f64> = base
                .iter()
                .map(|b| b + rng.random_range(-0.3..0.3))
                .collect();
            let b: Vec<f64> = base
                .iter()
                .map(|b| b + delta + rng.random_range(-0.3..0.3))
                .collect();
            let settings = Bootstrap {
                resamples: 1000,
                seed: repeat,
                ..Bootstrap::default()
            };
            let stats: Vec<f64> = draws(missions, &settings, 0)
                .iter()
                .map(|d| mean_over(&b, d) - mean_over(&a, d))
                .collect();
            let interval = percentile(&stats, settings.resamples, settings.level).unwrap();
            covered += usize::from(interval.holds(delta));
        }
        // Binomial(200, 0.95): 4 standard deviations either side of 190, and the percentile
        // bootstrap of a mean of 50 undercovers a little.
        assert!((178..=199).contains(&covered), "covered {covered} of 200");
    }

    #[test]
    fn an_undefined_statistic_gives_no_interval() {
        let stats = vec![f64::NAN; 10];
        assert!(percentile(&stats, 10, 0.95).is_none());
        let some = [1.0, 2.0, 3.0, f64::NAN];
        let i = percentile(&some, 4, 0.5).unwrap();
        assert!(i.low >= 1.0 && i.high <= 3.0);
    }
}
