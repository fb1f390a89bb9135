//! The one number formatter of every message in the workspace (errors, reasons, reports):
//! shortest round-trip digits, exponent form for large and small magnitudes.

/// A number as a message shows it: plain decimals for 1e-4 <= |v| < 1e15 (and 0), exponent
/// form outside (`1e-300`, not three hundred digits; `2.5e20`). Shortest round-trip digits
/// either way, so the value shown is the value read; `NaN`, `Infinity` and `-Infinity` as a
/// JSON reader writes them. A negative zero is shown as `0` (a reel rate of "-0 m/s" reads as
/// a sign that is not there).
///
/// ```
/// use tether_sim::number;
/// assert_eq!(number(1e-300), "1e-300");
/// assert_eq!(number(-2.5e20), "-2.5e20");
/// assert_eq!(number(-1e308), "-1e308");
/// assert_eq!(number(0.05), "0.05");
/// assert_eq!(number(1720.0), "1720");
/// assert_eq!(number(0.0), "0");
/// assert_eq!(number(-0.0), "0");
/// assert_eq!(number(-1.9984014443252818e-15), "-1.9984014443252818e-15");
/// assert_eq!(number(f64::NAN), "NaN");
/// assert_eq!(number(f64::NEG_INFINITY), "-Infinity");
/// ```
pub fn number(v: f64) -> String {
    if v.is_nan() {
        return "NaN".into();
    }
    if v.is_infinite() {
        return if v > 0.0 { "Infinity" } else { "-Infinity" }.into();
    }
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if (1e-4..1e15).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

#[cfg(test)]
mod tests {
    use super::number;

    /// Every shown number reads back to the same value, and none is longer than the longest
    /// shortest round-trip form in exponent notation (`-d.dddddddddddddddde-ddd`, 24 chars).
    #[test]
    fn shown_numbers_round_trip_and_stay_short() {
        let mut v = f64::MIN_POSITIVE * std::f64::consts::PI;
        while v.is_finite() {
            for x in [v, -v, v * 0.999_999_999_7] {
                let s = number(x);
                assert_eq!(s.parse::<f64>().ok(), Some(x), "{s}");
                assert!(s.len() <= 24, "{s} is {} characters", s.len());
            }
            v *= 7.3;
        }
    }
}
