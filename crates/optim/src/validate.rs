//! The field validators of every settings type in this crate, with one wording: each returns
//! [`OptimError::InvalidSetting`] naming the field (relative to the validated input), the value
//! as a user writes it in JSON, and the requirement with its unit.

use crate::error::{OptimError, Result};
use tether_sim::FieldPath;

/// A number as written in JSON: `100`, `0.5`, `1e300` (the workspace's one formatter).
pub(crate) use tether_sim::number as num;

/// `unit` with a leading space, or nothing.
fn with_unit(unit: &str) -> String {
    if unit.is_empty() {
        String::new()
    } else {
        format!(" {unit}")
    }
}

/// `v` is finite and > 0.
pub(crate) fn positive(field: impl Into<FieldPath>, v: f64, unit: &str) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(OptimError::invalid(
            field,
            num(v),
            format!("must be finite and > 0{}", with_unit(unit)),
        ))
    }
}

/// `v` is finite and ≥ 0.
pub(crate) fn non_negative(field: impl Into<FieldPath>, v: f64, unit: &str) -> Result<()> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(OptimError::invalid(
            field,
            num(v),
            format!("must be finite and >= 0{}", with_unit(unit)),
        ))
    }
}

/// `v` is finite.
pub(crate) fn finite(field: impl Into<FieldPath>, v: f64, unit: &str) -> Result<()> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(OptimError::invalid(
            field,
            num(v),
            format!("must be finite{}", with_unit(unit)),
        ))
    }
}

/// `v ≤ max`, with the reason for the limit.
pub(crate) fn at_most(
    field: impl Into<FieldPath>,
    v: f64,
    max: f64,
    unit: &str,
    why: &str,
) -> Result<()> {
    if v <= max {
        Ok(())
    } else {
        Err(OptimError::invalid(
            field,
            num(v),
            format!("must be <= {}{} ({why})", num(max), with_unit(unit)),
        ))
    }
}

/// `v` is finite and `≥ min`.
pub(crate) fn at_least(field: impl Into<FieldPath>, v: f64, min: f64, unit: &str) -> Result<()> {
    if v.is_finite() && v >= min {
        Ok(())
    } else {
        Err(OptimError::invalid(
            field,
            num(v),
            format!("must be finite and >= {}{}", num(min), with_unit(unit)),
        ))
    }
}

/// `lo ≤ n ≤ hi` for a count.
pub(crate) fn count_in(field: impl Into<FieldPath>, n: usize, lo: usize, hi: usize) -> Result<()> {
    if (lo..=hi).contains(&n) {
        Ok(())
    } else {
        Err(OptimError::invalid(
            field,
            n,
            format!("must be in {lo}..={hi}"),
        ))
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_as_json() {
        assert_eq!(num(100.0), "100");
        assert_eq!(num(0.5), "0.5");
        assert_eq!(num(1e300), "1e300");
        assert_eq!(num(-2.5e-9), "-2.5e-9");
        let e = positive("max_reel_speed_mps", -1.0, "m/s").unwrap_err();
        assert_eq!(
            e.to_string(),
            "max_reel_speed_mps: must be finite and > 0 m/s, got -1"
        );
    }
}
