//! Significance tests for the experiment tables (statrs distributions; p-values from survival
//! functions, so tiny p-values do not round to zero through `1 - cdf`).

use serde::Serialize;
use statrs::distribution::{ChiSquared, ContinuousCDF, StudentsT};

/// A paired t-test of `a - b`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PairedT {
    /// Pairs.
    pub n: usize,
    /// Mean of `a - b`.
    pub mean_difference: f64,
    /// The t statistic.
    pub t: f64,
    /// Degrees of freedom.
    pub df: f64,
    /// Two-sided p-value.
    pub p: f64,
}

/// Paired t-test; `None` with fewer than two pairs. All differences equal gives `t = 0, p = 1`
/// when they are zero and `t = ±inf, p = 0` otherwise.
pub fn paired_t(a: &[f64], b: &[f64]) -> Option<PairedT> {
    assert_eq!(a.len(), b.len(), "paired samples");
    let n = a.len();
    if n < 2 {
        return None;
    }
    let d: Vec<f64> = a.iter().zip(b).map(|(x, y)| x - y).collect();
    let mean = d.iter().sum::<f64>() / n as f64;
    let var = d.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    let df = (n - 1) as f64;
    let se = (var / n as f64).sqrt();
    if se == 0.0 {
        let (t, p) = if mean == 0.0 {
            (0.0, 1.0)
        } else {
            (mean.signum() * f64::INFINITY, 0.0)
        };
        return Some(PairedT {
            n,
            mean_difference: mean,
            t,
            df,
            p,
        });
    }
    let t = mean / se;
    let dist = StudentsT::new(0.0, 1.0, df).expect("df >= 1");
    let p = (2.0 * dist.sf(t.abs())).min(1.0);
    Some(PairedT {
        n,
        mean_difference: mean,
        t,
        df,
        p,
    })
}

/// A chi-square test of homogeneity on a contingency table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ChiSquare {
    /// The chi-square statistic.
    pub statistic: f64,
    /// Degrees of freedom.
    pub df: f64,
    /// Upper-tail p-value.
    pub p: f64,
}

/// Chi-square test of homogeneity of the rows of `table` (counts). Columns whose total is zero
/// are dropped; `None` if fewer than two rows or columns remain.
pub fn chi_square(table: &[Vec<f64>]) -> Option<ChiSquare> {
    let cols = table.first()?.len();
    let keep: Vec<usize> = (0..cols)
        .filter(|&j| table.iter().map(|r| r[j]).sum::<f64>() > 0.0)
        .collect();
    let rows: Vec<&Vec<f64>> = table
        .iter()
        .filter(|r| keep.iter().map(|&j| r[j]).sum::<f64>() > 0.0)
        .collect();
    if rows.len() < 2 || keep.len() < 2 {
        return None;
    }
    let total: f64 = rows
        .iter()
        .map(|r| keep.iter().map(|&j| r[j]).sum::<f64>())
        .sum();
    let mut stat = 0.0;
    for r in &rows {
        let row_total: f64 = keep.iter().map(|&j| r[j]).sum();
        for &j in &keep {
            let col_total: f64 = rows.iter().map(|q| q[j]).sum();
            let expected = row_total * col_total / total;
            stat += (r[j] - expected).powi(2) / expected;
        }
    }
    let df = ((rows.len() - 1) * (keep.len() - 1)) as f64;
    let p = ChiSquared::new(df).expect("df >= 1").sf(stat);
    Some(ChiSquare {
        statistic: stat,
        df,
        p,
    })
}

/// Mean, median and sample standard deviation.
pub fn describe(v: &[f64]) -> (f64, f64, f64) {
    let n = v.len();
    if n == 0 {
        return (f64::NAN, f64::NAN, f64::NAN);
    }
    let mean = v.iter().sum::<f64>() / n as f64;
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let median = if n % 2 == 1 {
        s[n / 2]
    } else {
        0.5 * (s[n / 2 - 1] + s[n / 2])
    };
    let std = if n > 1 {
        (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt()
    } else {
        0.0
    };
    (mean, median, std)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paired_t_matches_a_hand_computation() {
        // d = [1, 2, 3, 4, 5]: mean 3, sd sqrt(2.5), t = 3 / (sqrt(2.5)/sqrt(5)) = 3 sqrt(2) = 4.2426;
        // two-sided p for t(4) = 4.2426 is 0.013236 (reference tables: t(4, 0.01) = 4.604,
        // t(4, 0.02) = 3.747).
        let a = [11.0, 12.0, 13.0, 14.0, 15.0];
        let b = [10.0, 10.0, 10.0, 10.0, 10.0];
        let r = paired_t(&a, &b).unwrap();
        assert!((r.t - 3.0 * 2f64.sqrt()).abs() < 1e-12);
        assert_eq!(r.df, 4.0);
        assert!((r.p - 0.013236).abs() < 2e-6, "{}", r.p);
        assert_eq!(paired_t(&a, &a).unwrap().p, 1.0);
    }

    #[test]
    fn chi_square_matches_a_hand_computation() {
        // [[10, 20], [20, 10]]: expected 15 everywhere, statistic 4 * 25 / 15 = 6.6667, df 1,
        // p = 0.0098232 (upper tail of chi-square(1) at 6.6667).
        let r = chi_square(&[vec![10.0, 20.0], vec![20.0, 10.0]]).unwrap();
        assert!((r.statistic - 20.0 / 3.0).abs() < 1e-12);
        assert_eq!(r.df, 1.0);
        assert!((r.p - 0.0098232).abs() < 1e-6, "{}", r.p);
        // Tiny p-values survive: statistic 200 on df 1 gives about 2e-45, not 0.
        let tiny = chi_square(&[vec![200.0, 0.0], vec![0.0, 200.0]]).unwrap();
        assert!(tiny.p > 0.0 && tiny.p < 1e-80, "{}", tiny.p);
    }

    #[test]
    fn describe_values() {
        let (m, med, sd) = describe(&[1.0, 2.0, 3.0, 10.0]);
        assert_eq!((m, med), (4.0, 2.5));
        assert!((sd - ((9.0f64 + 4.0 + 1.0 + 36.0) / 3.0).sqrt()).abs() < 1e-12);
    }
}
