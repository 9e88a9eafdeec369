//! How the experiment's tables write shares, differences and their intervals, so that every
//! file reads them the same way.

use super::bootstrap::Interval;

/// A share as a whole percentage (`76 %`), `-` when there is none.
pub fn percent(x: Option<f64>) -> String {
    x.map_or("-".to_string(), |x| format!("{:.0} %", 100.0 * x))
}

/// An interval of shares as percentages (`61 .. 88 %`), `-` when there is none.
pub fn percent_interval(i: Option<Interval>) -> String {
    i.map_or("-".to_string(), |i| {
        format!("{:.0} .. {:.0} %", 100.0 * i.low, 100.0 * i.high)
    })
}

/// A share with its interval in brackets (`76 % (61 .. 88)`), or alone without one.
pub fn share_with(x: f64, i: Option<Interval>) -> String {
    match i {
        Some(i) => format!(
            "{:.0} % ({:.0} .. {:.0})",
            100.0 * x,
            100.0 * i.low,
            100.0 * i.high
        ),
        None => format!("{:.0} %", 100.0 * x),
    }
}

/// A share's difference in signed whole points (`+6`, `-2`); one that rounds to zero is
/// `zero`, never `-0`.
pub fn whole_points(x: f64, zero: &str) -> String {
    let p = (100.0 * x).round();
    if p == 0.0 {
        zero.into()
    } else {
        format!("{p:+.0}")
    }
}

/// [`whole_points`] with `+0` for zero.
fn signed_points(x: f64) -> String {
    whole_points(x, "+0")
}

/// A difference of shares in signed points with its interval (`+6 (+1 .. +11)`).
pub fn points_with(x: f64, i: Option<Interval>) -> String {
    match i {
        Some(i) => format!(
            "{} ({} .. {})",
            signed_points(x),
            signed_points(i.low),
            signed_points(i.high)
        ),
        None => signed_points(x),
    }
}

/// An interval of a mean with `precision` decimals (`0.21 .. 0.48`), `-` when there is none.
pub fn interval(i: Option<Interval>, precision: usize) -> String {
    i.map_or("-".to_string(), |i| {
        format!("{:.precision$} .. {:.precision$}", i.low, i.high)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shares_points_and_intervals_read_as_the_tables_print_them() {
        let i = Some(Interval {
            low: 0.61,
            high: 0.884,
        });
        assert_eq!(percent(Some(0.756)), "76 %");
        assert_eq!(percent(None), "-");
        assert_eq!(percent_interval(i), "61 .. 88 %");
        assert_eq!(share_with(0.756, i), "76 % (61 .. 88)");
        assert_eq!(share_with(0.756, None), "76 %");
        assert_eq!(points_with(0.06, i), "+6 (+61 .. +88)");
        let tiny = Some(Interval {
            low: -0.001,
            high: 0.002,
        });
        assert_eq!(points_with(-0.001, tiny), "+0 (+0 .. +0)");
        assert_eq!(interval(i, 2), "0.61 .. 0.88");
        assert_eq!(interval(None, 2), "-");
    }
}
