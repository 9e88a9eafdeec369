//! Numbers for people: human-readable summaries round away float noise (`0.7999999999999999`
//! reads `0.8`); JSON and CSV outputs keep full precision.

/// `x` with at most six significant digits (never fewer than its integer digits), trailing
/// zeros dropped.
///
/// ```
/// use agvplan::display::number;
/// assert_eq!(number(0.7999999999999999), "0.8");
/// assert_eq!(number(7541.999995191418), "7542");
/// assert_eq!(number(1234567.89), "1234568");
/// assert_eq!(number(0.000123456789), "0.000123457");
/// assert_eq!(number(-0.0), "0");
/// ```
pub fn number(x: f64) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    if x == 0.0 {
        return "0".into();
    }
    let exponent = x.abs().log10().floor() as i32;
    let decimals = (5 - exponent).clamp(0, 15) as usize;
    let text = format!("{x:.decimals$}");
    let text = if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        text
    };
    if text == "-0" {
        "0".into()
    } else {
        text
    }
}

/// [`number`] of an optional value, `-` for none.
pub fn optional(x: Option<f64>) -> String {
    x.map_or_else(|| "-".to_string(), number)
}

/// A size in bytes for people: kB below a megabyte, MB (one decimal below ten) up to ten
/// gigabytes, GB (one decimal) above.
///
/// ```
/// use agvplan::display::bytes;
/// assert_eq!(bytes(131_072), "131 kB");
/// assert_eq!(bytes(4_250_000), "4.2 MB");
/// assert_eq!(bytes(2_575_360_000), "2575 MB");
/// assert_eq!(bytes(35_200_000_000), "35.2 GB");
/// ```
pub fn bytes(b: u64) -> String {
    match b {
        0..=999_499 => format!("{} kB", (b + 500) / 1000),
        999_500..=9_999_999 => format!("{:.1} MB", b as f64 / 1e6),
        10_000_000..=9_999_999_999 => format!("{} MB", b / 1_000_000),
        _ => format!("{:.1} GB", b as f64 / 1e9),
    }
}
