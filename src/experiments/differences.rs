//! Each learner against its ceiling and against the NN (issue 43): the difference of the
//! shares of the oracle's cut they capture, with its paired bootstrap interval (the same
//! resampled missions for both, [`super::bootstrap`]). A ceiling bounds the expected capture
//! over worlds drawn like this one, not the capture on one map's missions, so a learner above
//! its ceiling on one map is expected now and then; the table says whether it is by more than
//! the interval, which would mean the ceiling (an estimate for the paper's features) is wrong.

use super::bootstrap::{self, Bootstrap};
use super::ceilings::CEILING_PREFIX;
use super::tradeoff::{by_instance, paired, stream, TradeoffRow, BUDGETS, ORACLE};
use std::fmt::Write;

/// The NN's curve name, the learner every other is compared with.
pub const NN: &str = "NN";

/// The ceiling a learner is held to: `Ceiling-ext` for a learner named `*-ext` (the extended
/// features), `Ceiling` otherwise.
pub fn ceiling_of(learner: &str) -> String {
    if learner.ends_with("-ext") {
        format!("{CEILING_PREFIX}-ext")
    } else {
        CEILING_PREFIX.to_string()
    }
}

/// The paired interval of `a`'s capture minus `b`'s at `budget` in `class`, and the point
/// difference; `None` when either lacks the missions of the other.
fn difference(
    rows: &[TradeoffRow],
    class: &str,
    (a, b): (&str, &str),
    budget: f64,
    settings: &Bootstrap,
) -> Option<(f64, Option<bootstrap::Interval>)> {
    let pco = by_instance(rows, class, ORACLE, 0.0);
    let oracle = by_instance(rows, class, ORACLE, budget);
    let (first, second) = (
        by_instance(rows, class, a, budget),
        by_instance(rows, class, b, budget),
    );
    let v = paired(&[&first, &second, &pco, &oracle])?;
    let all: Vec<usize> = (0..v[0].len()).collect();
    let on = |d: &[usize]| {
        bootstrap::capture_on(&v[0], &v[2], &v[3], d)
            - bootstrap::capture_on(&v[1], &v[2], &v[3], d)
    };
    let point = on(&all);
    if !point.is_finite() {
        return None;
    }
    // The draws of the trade-off table's cell: the same missions as its intervals.
    let stats: Vec<f64> = bootstrap::draws(pco.len(), settings, stream(class, budget))
        .iter()
        .map(|d| on(d))
        .collect();
    Some((
        point,
        bootstrap::percentile(&stats, settings.resamples, settings.level),
    ))
}

/// How a learner's difference from its ceiling reads.
fn reading(point: f64, interval: Option<bootstrap::Interval>) -> &'static str {
    match interval {
        Some(i) if i.low > 0.0 => "above its ceiling beyond the interval",
        Some(i) if i.high < 0.0 => "below its ceiling",
        Some(_) if point >= 0.005 => "above, within the interval: consistent with its ceiling",
        Some(_) => "consistent with its ceiling",
        None => "-",
    }
}

/// Points (hundredths of a share), signed, never `-0`: zero is `0`.
fn points(x: f64) -> String {
    super::format::whole_points(x, "0")
}

/// The Markdown table of `class`: every learner but the NN's own row against the NN, every
/// learner against its ceiling, at every budget above +0 %. Empty without ceilings or NN.
pub fn table(rows: &[TradeoffRow], class: &str, settings: &Bootstrap) -> String {
    let names = super::runs::first_seen(
        rows.iter()
            .filter(|r| r.group == class)
            .map(|r| r.learner.clone()),
    );
    let learners: Vec<&String> = names
        .iter()
        .filter(|n| *n != ORACLE && !n.starts_with(CEILING_PREFIX))
        .collect();
    let has = |n: &str| names.iter().any(|m| m == n);
    let mut out = String::new();
    for budget in BUDGETS.into_iter().filter(|&b| b > 0.0) {
        for name in &learners {
            let ceiling = ceiling_of(name);
            let to_ceiling = has(&ceiling)
                .then(|| difference(rows, class, (name, &ceiling), budget, settings))
                .flatten();
            let to_nn = (has(NN) && name.as_str() != NN)
                .then(|| difference(rows, class, (name, NN), budget, settings))
                .flatten();
            if to_ceiling.is_none() && to_nn.is_none() {
                continue;
            }
            let show = |d: Option<(f64, Option<bootstrap::Interval>)>| match d {
                Some((p, i)) => (
                    format!("{} pts", points(p)),
                    i.map_or("-".into(), |i| {
                        format!("{} .. {} pts", points(i.low), points(i.high))
                    }),
                ),
                None => ("-".into(), "-".into()),
            };
            let (c, ci) = show(to_ceiling);
            let (n, ni) = show(to_nn);
            let reads = to_ceiling.map_or("-", |(p, i)| reading(p, i));
            let _ = writeln!(
                out,
                "| {name} | +{:.0} % | {ceiling} | {c} | {ci} | {reads} | {n} | {ni} |",
                100.0 * budget
            );
        }
    }
    if out.is_empty() {
        return out;
    }
    format!(
        "\nEach learner's capture minus its ceiling's and minus the NN's ({class}), in points, \
         with the paired {:.0} % interval of the difference (the same resampled missions as the \
         table above). A ceiling bounds the expected capture over worlds drawn like this one \
         from features alone, not one map's missions, and the paper features' ceiling is an \
         estimate: a learner above it within the interval is noise. Above it beyond the \
         interval means, on the new-map protocol, that the ceiling is wrong (or a 1-in-40 \
         draw: there are many rows); on the same-map protocol, that the learner remembers the \
         map's edges, which no ceiling of features bounds:\n\n| learner | budget | ceiling | minus ceiling | 95 % interval | reads | \
         minus NN | 95 % interval |\n|---|---|---|---|---|---|---|---|\n{out}",
        100.0 * settings.level
    )
}
