//! Axes: ranges from data (padded, widened, rescaled when tiny) and tick labels.

use crate::error::PlotError;

/// One axis: its range in plotted units and the factor from data to plotted units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Axis {
    pub(crate) lo: f64,
    pub(crate) hi: f64,
    /// Plotted value = data value * `scale` (a power of ten, 1 unless the span is tiny).
    pub(crate) scale: f64,
    /// `scale == 10^-exp`; 0 when unscaled.
    pub(crate) exp: i32,
}

impl Axis {
    pub(crate) fn span(&self) -> f64 {
        self.hi - self.lo
    }
    pub(crate) fn mag(&self) -> f64 {
        self.lo.abs().max(self.hi.abs())
    }
    pub(crate) fn desc(&self, label: &str) -> String {
        if self.exp == 0 {
            label.to_string()
        } else if label.is_empty() {
            format!("×1e{}", self.exp)
        } else {
            format!("{label}  [×1e{}]", self.exp)
        }
    }
}

/// Min and max of the finite values; `None` if there are none.
pub(crate) fn finite_bounds(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
}

/// Turns data bounds into a plottable axis: pads by `pad` of the span on both
/// sides, widens a (near-)zero span, and rescales a tiny span by a power of ten
/// (plotters' tick generator loops for very long on spans near 1e-16).
pub(crate) fn make_axis(
    bounds: Option<(f64, f64)>,
    pad: f64,
    what: &'static str,
) -> Result<Axis, PlotError> {
    let (lo, hi) = bounds.unwrap_or((0.0, 1.0));
    let span = hi - lo;
    if !span.is_finite() {
        return Err(PlotError::RangeTooWide { axis: what, lo, hi });
    }
    let mag = lo.abs().max(hi.abs());
    let (mut lo, mut hi) = if span <= mag * 1e-9 || span < 1e-290 {
        let c = 0.5 * lo + 0.5 * hi;
        let half = if c.abs() > 1e-290 {
            c.abs() * 0.05
        } else {
            1.0
        };
        (c - half, c + half)
    } else {
        let (l, h) = (lo - span * pad, hi + span * pad);
        if l.is_finite() && h.is_finite() {
            (l, h)
        } else {
            (lo, hi)
        }
    };
    let span = hi - lo;
    if !span.is_finite() {
        return Err(PlotError::RangeTooWide { axis: what, lo, hi });
    }
    let mut scale = 1.0;
    let mut exp = 0;
    if span < 1e-12 {
        // span >= ~1e-291 here, so exp is in a safe i32 range.
        exp = span.log10().floor() as i32;
        scale = 10f64.powi(-exp);
        lo *= scale;
        hi *= scale;
    }
    Ok(Axis { lo, hi, scale, exp })
}

/// Tick label for value `v` on an axis with the given span and magnitude.
pub(crate) fn format_tick(v: f64, span: f64, mag: f64) -> String {
    if !v.is_finite() || span.is_nan() || span <= 0.0 {
        return String::new();
    }
    let step = span / 10.0;
    let v = if v.abs() < step * 1e-6 { 0.0 } else { v };
    if !(1e-3..1e6).contains(&mag) {
        let digits = (mag.log10().floor() - step.log10().floor()).clamp(0.0, 10.0) as usize;
        format!("{v:.digits$e}")
    } else {
        let decimals = (-step.log10().floor()).clamp(0.0, 12.0) as usize;
        format!("{v:.decimals$}")
    }
}
