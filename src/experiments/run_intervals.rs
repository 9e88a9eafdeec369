//! Intervals on the figures of Table 1 and the probe table (issue 43): each method's mean
//! expected interventions over a group's missions, and the share of the oracle's cut it
//! captures (PCO minus method over PCO minus `Oracle + PCMCO`), each with its 95 % paired
//! bootstrap interval: every resample draws the group's missions once and reads the method,
//! PCO and the oracle on that draw ([`super::bootstrap`]).

use super::bootstrap::{self, Bootstrap, Interval};
use super::runs::RunRow;
use super::tradeoff::{paired, stream};
use std::collections::BTreeMap;

/// The method whose cut the capture is a share of.
pub const ORACLE_METHOD: &str = "Oracle + PCMCO";

/// The method every capture starts from.
pub const PCO_METHOD: &str = "PCO";

/// A method's uncertain figures in one group.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RunIntervals {
    /// The interval of the mean expected interventions.
    pub expected: Option<Interval>,
    /// The share of the oracle's cut captured (`None` without PCO and oracle rows, or when
    /// the oracle cuts nothing).
    pub captured: Option<f64>,
    /// Its interval.
    pub captured_interval: Option<Interval>,
}

/// Expected interventions of `method`'s runs in `group` (`all`: every group), by instance.
fn expected_by(rows: &[RunRow], group: &str, method: &str) -> BTreeMap<u32, f64> {
    rows.iter()
        .filter(|r| (group == "all" || r.group == group) && r.method == method)
        .map(|r| (r.instance, r.interventions_expected))
        .collect()
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

/// `method`'s figures in `group` with their intervals by `settings` (no intervals when
/// `settings.resamples` is 0). The draws depend on the group only, so every method of a group
/// is read on the same missions.
pub fn run_intervals(
    rows: &[RunRow],
    group: &str,
    method: &str,
    settings: &Bootstrap,
) -> RunIntervals {
    let own = expected_by(rows, group, method);
    let pco = expected_by(rows, group, PCO_METHOD);
    let oracle = expected_by(rows, group, ORACLE_METHOD);
    let at = |s: &[f64]| bootstrap::percentile(s, settings.resamples, settings.level);
    let draws = bootstrap::draws(own.len(), settings, stream(&format!("runs {group}"), 0.0));
    let values: Vec<f64> = own.values().copied().collect();
    let expected = (settings.resamples > 0 && !values.is_empty())
        .then(|| {
            let s: Vec<f64> = draws
                .iter()
                .map(|d| bootstrap::mean_over(&values, d))
                .collect();
            at(&s)
        })
        .flatten();
    let Some(v) = paired(&[&own, &pco, &oracle]) else {
        return RunIntervals {
            expected,
            ..RunIntervals::default()
        };
    };
    let (m, p, o) = (mean(&v[0]), mean(&v[1]), mean(&v[2]));
    let captured = (p - o > 1e-9).then(|| (p - m) / (p - o));
    let captured_interval = (captured.is_some() && settings.resamples > 0)
        .then(|| {
            let s: Vec<f64> = draws
                .iter()
                .map(|d| bootstrap::capture_on(&v[0], &v[1], &v[2], d))
                .collect();
            at(&s)
        })
        .flatten();
    RunIntervals {
        expected,
        captured,
        captured_interval,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(instance: u32, method: &str, expected: f64) -> RunRow {
        RunRow {
            instance,
            group: "fine".into(),
            rain: 0,
            fog: 0,
            wind: 0,
            mandatory: 1,
            method: method.into(),
            status: "optimal".into(),
            engine: "test".into(),
            distance: 1.0,
            interventions: 0,
            interventions_mean100: expected,
            interventions_expected: expected,
            steps: 1,
        }
    }

    fn rows() -> Vec<RunRow> {
        (0..40)
            .flat_map(|i| {
                let x = f64::from(i % 7) / 7.0;
                [
                    row(i, PCO_METHOD, 2.0 + x),
                    row(i, "NN + PCMCO", 1.0 + x),
                    row(i, ORACLE_METHOD, x),
                ]
            })
            .collect()
    }

    #[test]
    fn a_method_halfway_to_the_oracle_captures_half_its_cut_on_every_draw() {
        let r = run_intervals(&rows(), "fine", "NN + PCMCO", &Bootstrap::default());
        assert!((r.captured.unwrap() - 0.5).abs() < 1e-12);
        let i = r.captured_interval.unwrap();
        assert!((i.low - 0.5).abs() < 1e-12 && (i.high - 0.5).abs() < 1e-12);
        let e = r.expected.unwrap();
        assert!(e.low < 1.0 + 3.0 / 7.0 && 1.0 + 3.0 / 7.0 < e.high, "{e:?}");
        assert_eq!(
            run_intervals(&rows(), "fine", "NN + PCMCO", &Bootstrap::default()),
            r,
            "seeded"
        );
    }

    #[test]
    fn no_resamples_no_intervals_and_no_oracle_no_capture() {
        let none = Bootstrap {
            resamples: 0,
            ..Bootstrap::default()
        };
        let r = run_intervals(&rows(), "fine", "NN + PCMCO", &none);
        assert!(r.expected.is_none() && r.captured_interval.is_none());
        assert!(r.captured.is_some());
        let without: Vec<RunRow> = rows()
            .into_iter()
            .filter(|r| r.method != ORACLE_METHOD)
            .collect();
        let r = run_intervals(&without, "fine", "NN + PCMCO", &Bootstrap::default());
        assert!(r.captured.is_none() && r.expected.is_some());
    }
}
