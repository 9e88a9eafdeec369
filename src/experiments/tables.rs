//! Table 1 (distance and interventions per weather group and method) and Table 2 (tests of
//! each method against PCO), as Markdown and CSV.

use super::benchmark::GROUPS;
use super::bootstrap::Bootstrap;
use super::format::{interval, percent, percent_interval};
use super::run_intervals::{run_intervals, RunIntervals};
use super::runs::{method_names, RunRow, RunTime};
use super::stats::{chi_square, describe, paired_t};
use std::fmt::Write;

/// The paper's Table 1 (Osanlou et al. 2019), as restated in the project's issues: weather,
/// method, distance (mean, median, std, m), interventions (mean, median, std).
const PAPER_TABLE1: [(&str, &str, [f64; 3], [f64; 3]); 6] = [
    ("fine", "PCO", [4463.0, 4246.0, 840.0], [1.6, 2.0, 1.1]),
    (
        "fine",
        "NN + PCMCO",
        [4912.0, 5016.0, 954.0],
        [0.1, 0.0, 0.3],
    ),
    ("moderate", "PCO", [4166.0, 4102.0, 675.0], [2.3, 2.0, 1.2]),
    (
        "moderate",
        "NN + PCMCO",
        [5431.0, 5390.0, 1003.0],
        [0.4, 0.0, 0.6],
    ),
    ("difficult", "PCO", [4207.0, 4115.0, 687.0], [4.1, 4.0, 1.2]),
    (
        "difficult",
        "NN + PCMCO",
        [5153.0, 5256.0, 881.0],
        [2.5, 2.0, 1.4],
    ),
];

/// The paper's Table 2 for NN + PCMCO against PCO: weather, paired t on distance and its p,
/// chi-square on interventions and its p.
const PAPER_TABLE2: [(&str, f64, f64, f64, f64); 3] = [
    ("fine", 7.28, 1e-9, 19.1, 0.99),
    ("moderate", 8.18, 1e-9, 19.4, 0.89),
    ("difficult", 6.51, 1e-7, 9.37, 0.99),
];

fn groups() -> Vec<&'static str> {
    GROUPS.iter().copied().chain(["all"]).collect()
}

fn select<'a>(rows: &'a [RunRow], group: &str, method: &str) -> Vec<&'a RunRow> {
    rows.iter()
        .filter(|r| (group == "all" || r.group == group) && r.method == method)
        .collect()
}

/// Table 1's figures for one group and method: (mean, median, std) of distance and of
/// sampled interventions, and the means of the 100-simulation and expected counts.
struct Table1Row {
    group: &'static str,
    method: String,
    n: usize,
    distance: (f64, f64, f64),
    interventions: (f64, f64, f64),
    mean100: f64,
    expected: f64,
    intervals: RunIntervals,
}

fn table1_rows(rows: &[RunRow], bootstrap: &Bootstrap) -> Vec<Table1Row> {
    let mut out = Vec::new();
    let methods = method_names(rows);
    for g in groups() {
        for m in &methods {
            let sel = select(rows, g, m);
            if sel.is_empty() {
                continue;
            }
            let stat = |f: &dyn Fn(&RunRow) -> f64| {
                describe(&sel.iter().map(|r| f(r)).collect::<Vec<f64>>())
            };
            out.push(Table1Row {
                group: g,
                method: m.clone(),
                n: sel.len(),
                distance: stat(&|r| r.distance),
                interventions: stat(&|r| f64::from(r.interventions)),
                mean100: stat(&|r| r.interventions_mean100).0,
                expected: stat(&|r| r.interventions_expected).0,
                intervals: run_intervals(rows, g, m, bootstrap),
            });
        }
    }
    out
}

/// Table 1 as Markdown and CSV, the intervals by `bootstrap` (computed once for both).
pub fn table1(rows: &[RunRow], bootstrap: &Bootstrap) -> (String, String) {
    let table = table1_rows(rows, bootstrap);
    (table1_md(&table, bootstrap), table1_csv(&table))
}

/// Table 1 as CSV: one row per group and method (empty cells where there is no interval).
fn table1_csv(table: &[Table1Row]) -> String {
    let mut out = String::from(
        "weather,method,instances,distance_mean,distance_median,distance_std,interventions_mean,interventions_median,interventions_std,interventions_mean100_mean,interventions_expected_mean,interventions_expected_low,interventions_expected_high,oracle_cut_captured,oracle_cut_captured_low,oracle_cut_captured_high\n",
    );
    let cell = |x: Option<f64>| x.map_or(String::new(), |v| format!("{v:.4}"));
    for r in table {
        let ((dm, dmed, dsd), (im, imed, isd)) = (r.distance, r.interventions);
        let i = r.intervals;
        let _ = writeln!(
            out,
            "{},{},{},{dm:.3},{dmed:.3},{dsd:.3},{im:.4},{imed:.4},{isd:.4},{:.4},{:.4},{},{},{},{},{}",
            r.group,
            r.method,
            r.n,
            r.mean100,
            r.expected,
            cell(i.expected.map(|x| x.low)),
            cell(i.expected.map(|x| x.high)),
            cell(i.captured),
            cell(i.captured_interval.map(|x| x.low)),
            cell(i.captured_interval.map(|x| x.high)),
        );
    }
    out
}

/// Table 1 as Markdown, with the paper's figures where we have them; `bootstrap` made the
/// intervals.
fn table1_md(table: &[Table1Row], bootstrap: &Bootstrap) -> String {
    let mut out = String::from("# Table 1: distance and interventions\n\n");
    out.push_str(
        "Per weather group and method over the benchmark instances: distance (m) and interventions \
         (one seeded simulation of the walk, as in the paper; the mean of 100 further simulations; \
         the expected count). Generated by `agvplan experiment` (see `results/README.md`).\n\n",
    );
    let _ = write!(
        out,
        "The expected count's mean has its 95 % interval, and the share of the oracle's cut each \
         method captures (PCO minus method over PCO minus Oracle + PCMCO, expected counts) has \
         its own: a paired percentile bootstrap over the group's missions ({} resamples, seed \
         {}; the method, PCO and the oracle read on the same resampled missions).\n\n",
        bootstrap.resamples, bootstrap.seed
    );
    out.push_str(
        "The paper's rows (Osanlou et al. 2019, Table 1, 50 instances per class) stand beside \
         ours, marked *paper*; its PCMCO reading is not stated, ours uses the ordered probe \
         (`formulations/README.md`, \"PCMCO\").\n\n",
    );
    out.push_str("| weather | method | n | distance mean | median | std | interventions mean | median | std | mean of 100 sims | expected | 95 % interval | oracle's cut captured | 95 % interval |\n");
    out.push_str("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for r in table {
        let ((dm, dmed, dsd), (im, imed, isd)) = (r.distance, r.interventions);
        let i = r.intervals;
        let _ = writeln!(
            out,
            "| {} | {} | {} | {dm:.0} | {dmed:.0} | {dsd:.0} | {im:.2} | {imed:.1} | {isd:.2} | {:.2} | {:.2} | {} | {} | {} |",
            r.group,
            r.method,
            r.n,
            r.mean100,
            r.expected,
            interval(i.expected, 2),
            percent(i.captured),
            percent_interval(i.captured_interval)
        );
        if let Some((_, m, d, i)) = PAPER_TABLE1
            .iter()
            .find(|(g, m, _, _)| *g == r.group && *m == r.method)
        {
            let _ = writeln!(
                out,
                "| {} | *paper: {m}* | 50 | {:.0} | {:.0} | {:.0} | {} | {} | {} | - | - | - | - | - |",
                r.group, d[0], d[1], d[2], i[0], i[1], i[2]
            );
        }
    }
    out
}

/// Histogram of intervention counts in bins 0, 1, ..., 5, 6+.
fn histogram(sel: &[&RunRow]) -> Vec<f64> {
    let mut h = vec![0.0; 7];
    for r in sel {
        h[(r.interventions as usize).min(6)] += 1.0;
    }
    h
}

/// Table 2: for each method against PCO and each group, a paired t-test on distance, a
/// chi-square test of homogeneity on the intervention counts (bins 0..5, 6+), and paired
/// t-tests on the sampled and expected interventions. Returns (Markdown, CSV).
pub fn table2(rows: &[RunRow]) -> (String, String) {
    let mut md = String::from("# Table 2: each method against PCO\n\n");
    md.push_str(
        "Paired t-test on distance (method - PCO), chi-square test of homogeneity on the \
         distribution of intervention counts (bins 0, 1, ..., 5, 6 or more), and paired t-tests on \
         interventions (sampled once, and expected). p-values are two-sided (t) or upper-tail \
         (chi-square), computed from survival functions.\n\n",
    );
    md.push_str("| weather | method | n | distance diff (m) | t | p | chi-square | df | p | interventions diff | t | p | expected diff | t | p |\n");
    md.push_str("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    let mut csv = String::from(
        "weather,method,n,distance_diff,distance_t,distance_p,chi_square,chi_square_df,chi_square_p,interventions_diff,interventions_t,interventions_p,expected_diff,expected_t,expected_p\n",
    );
    let f = |x: Option<f64>, prec: usize| x.map_or("-".to_string(), |v| format!("{v:.prec$}"));
    let p = |x: Option<f64>| x.map_or("-".to_string(), |v| format!("{v:.3e}"));
    let methods = method_names(rows);
    for g in groups() {
        let Some(first) = methods.first() else { break };
        let base = select(rows, g, first);
        for m in &methods[1..] {
            let sel = select(rows, g, m);
            if sel.is_empty() || sel.len() != base.len() {
                continue;
            }
            let pair = |key: &dyn Fn(&RunRow) -> f64| {
                let a: Vec<f64> = sel.iter().map(|r| key(r)).collect();
                let b: Vec<f64> = base.iter().map(|r| key(r)).collect();
                paired_t(&a, &b)
            };
            let td = pair(&|r| r.distance);
            let ti = pair(&|r| f64::from(r.interventions));
            let te = pair(&|r| r.interventions_expected);
            let chi = chi_square(&[histogram(&base), histogram(&sel)]);
            // Twelve figures: (difference, t, p) for distance, chi-square (statistic, df, p),
            // then interventions and expected interventions; p-values in scientific notation.
            let figures = [
                td.map(|t| t.mean_difference),
                td.map(|t| t.t),
                td.map(|t| t.p),
                chi.as_ref().map(|c| c.statistic),
                chi.as_ref().map(|c| c.df),
                chi.as_ref().map(|c| c.p),
                ti.map(|t| t.mean_difference),
                ti.map(|t| t.t),
                ti.map(|t| t.p),
                te.map(|t| t.mean_difference),
                te.map(|t| t.t),
                te.map(|t| t.p),
            ];
            let render = |precision: [usize; 12]| -> Vec<String> {
                figures
                    .iter()
                    .zip(precision)
                    .enumerate()
                    .map(|(i, (x, prec))| if i % 3 == 2 { p(*x) } else { f(*x, prec) })
                    .collect()
            };
            let head = [g.to_string(), m.clone(), sel.len().to_string()];
            let md_cells: Vec<String> = head
                .iter()
                .cloned()
                .chain(render([0, 2, 0, 2, 0, 0, 2, 2, 0, 3, 2, 0]))
                .collect();
            let csv_cells: Vec<String> = head
                .into_iter()
                .chain(render([3, 4, 0, 4, 0, 0, 4, 4, 0, 4, 4, 0]))
                .collect();
            let _ = writeln!(md, "| {} |", md_cells.join(" | "));
            if let Some((_, t, tp, chi, chip)) = PAPER_TABLE2
                .iter()
                .find(|(w, ..)| *w == g && m == "NN + PCMCO")
            {
                let _ = writeln!(
                    md,
                    "| {g} | *paper: NN + PCMCO* | 50 | - | {t} | {tp:.0e} | {chi} | - | {chip} | - | - | - | - | - | - |"
                );
            }
            let _ = writeln!(csv, "{}", csv_cells.join(","));
        }
    }
    (md, csv)
}

/// Solve time per method (median and max) and the statuses: this file is not reproducible
/// byte for byte (times vary between runs), the tables are.
pub fn solve_times_md(rows: &[RunRow], times: &[RunTime]) -> String {
    let mut out = String::from("# Solve times per method\n\n");
    out.push_str("Wall-clock time of each solve (preferences filled beforehand; no LP bound), over all instances. Times vary between runs.\n\n");
    out.push_str(
        "| method | solves | optimal | engines | median | max |\n|---|---|---|---|---|---|\n",
    );
    for m in method_names(rows) {
        let t: Vec<f64> = times
            .iter()
            .filter(|t| t.method == m)
            .map(|t| t.solve_seconds)
            .collect();
        let r: Vec<&RunRow> = rows.iter().filter(|r| r.method == m).collect();
        let optimal = r.iter().filter(|r| r.status == "optimal").count();
        let mut engines: Vec<&str> = r.iter().map(|r| r.engine.as_str()).collect();
        engines.sort_unstable();
        engines.dedup();
        let (_, med, _) = describe(&t);
        let max = t.iter().cloned().fold(0.0, f64::max);
        let _ = writeln!(
            out,
            "| {} | {} | {optimal} | {} | {:.2} ms | {:.2} ms |",
            m,
            r.len(),
            engines.join(", "),
            med * 1e3,
            max * 1e3
        );
    }
    out
}

/// How often each PCMCO method returns a shortest walk (distance equal to PCO's on the same
/// instance, within 1e-9 relative): where the probe's cap changes nothing; the mean expected
/// interventions with their interval by `bootstrap`.
pub fn probes_md(rows: &[RunRow], bootstrap: &Bootstrap) -> String {
    let mut out = String::from("# PCMCO: how often the probe's cap changes nothing\n\n");
    out.push_str(
        "Per weather group, the instances where a PCMCO method returns a walk as short as PCO's \
         (the probe's preference cap P0 is at least that of a distance-optimal walk), and the \
         mean expected interventions with their 95 % interval (a percentile bootstrap over the \
         group's missions, the same draws as Table 1's). Probes: `formulations/README.md`, \
         \"PCMCO\".\n\n",
    );
    out.push_str("| weather | method | n | returns a shortest walk | expected interventions | 95 % interval |\n|---|---|---|---|---|---|\n");
    let methods = method_names(rows);
    for g in groups() {
        let base = select(rows, g, "PCO");
        for m in methods.iter().filter(|m| m.contains("PCMCO")) {
            let sel = select(rows, g, m);
            if sel.is_empty() || sel.len() != base.len() {
                continue;
            }
            let same = sel
                .iter()
                .zip(&base)
                .filter(|(a, b)| (a.distance - b.distance).abs() <= 1e-9 * b.distance.max(1.0))
                .count();
            let e = sel.iter().map(|r| r.interventions_expected).sum::<f64>() / sel.len() as f64;
            let _ = writeln!(
                out,
                "| {g} | {m} | {} | {same} ({:.0} %) | {e:.2} | {} |",
                sel.len(),
                100.0 * same as f64 / sel.len() as f64,
                interval(run_intervals(rows, g, m, bootstrap).expected, 2)
            );
        }
    }
    out
}
