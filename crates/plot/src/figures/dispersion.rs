//! The `dispersion` figure (histograms of peak tension and docking speed with their limits, a
//! scatter of the two parameters that drive failures most) and the one-line summary the CLI
//! prints after a run.

use tether_api::{Dispersible, DispersionSummary, Mode, RareEventResult, ShardResult};

use crate::engine::{render_svg, Figure, LineStyle, Marker, Panel, Series, VLine};
use crate::error::PlotError;

/// Most samples a dispersion scatter draws (the first ones by index: an unbiased subsample,
/// since every sample's draws are independent).
pub const MAX_SCATTER_POINTS: usize = 5000;

/// Most bins of a histogram; fewer for few samples (about √n).
const MAX_BINS: usize = 40;

/// P(any failure) with its 95 % Clopper–Pearson interval: `P(any failure) = 0.0120
/// (95 % CI 0.0062–0.0209)`.
pub fn failure_probability(summary: &DispersionSummary) -> String {
    let any = summary.mode(Mode::Any);
    format!(
        "P(any failure) = {:.4} (95 % CI {:.4}–{:.4})",
        any.probability, any.ci95.lower, any.ci95.upper
    )
}

/// The one-line summary of a dispersion: samples, P(any failure) with its interval, and the
/// parameter that drives failures most (by name and unit).
pub fn summary_line(summary: &DispersionSummary) -> String {
    // A driver is named only when something failed: with no failure every parameter's
    // failure rate is flat and the first listed says nothing.
    let failed = summary.mode(Mode::Any).count > 0;
    let driver = match summary.drivers.first() {
        Some(d) if failed => format!(", top driver: {}", parameter_label(d)),
        _ => String::new(),
    };
    let plural = if summary.samples == 1 { "" } else { "s" };
    format!(
        "{} sample{plural}, {}{driver}",
        summary.samples,
        failure_probability(summary)
    )
}

/// One line per failure mode of a rare-event dispersion: the estimate with its coefficient of
/// variation and runs, and the most probable failure point in physical units when one was
/// found (`peak_tension: P ≈ 2.120e-6 (CoV 0.25, 11000 runs); most likely failure (β = 4.60):
/// tug_position_m = 25.2000`; values to four decimals).
pub fn rare_summary_lines(result: &RareEventResult) -> Vec<String> {
    result
        .modes
        .iter()
        .map(|m| {
            let s = &m.stats;
            let mode = s.mode.key();
            let cov = s.cov.map_or(String::new(), |c| format!("CoV {c:.2}, "));
            let head = if s.count == 0 {
                format!(
                    "{mode}: no failure found in {} runs (P < {:.2e} at 95 %)",
                    s.runs, s.ci95.upper
                )
            } else {
                format!("{mode}: P ≈ {:.3e} ({cov}{} runs)", s.probability, s.runs)
            };
            match &m.most_probable_failure {
                Some(f) => {
                    let at: Vec<String> = result
                        .parameters
                        .iter()
                        .zip(&f.values)
                        .map(|(k, v)| format!("{k} = {v:.4}"))
                        .collect();
                    format!(
                        "{head}; most likely failure (β = {:.2}): {}",
                        f.design.beta,
                        at.join(", ")
                    )
                }
                None => head,
            }
        })
        .collect()
}

/// The unit suffixes of the registries' names (`_kg`, `_mps2`, …) and the unit each stands
/// for; a test checks that every registered name with a unit ends with the suffix of that unit
/// or is a gain's symbol (`k_t`).
pub(crate) const UNIT_SUFFIXES: &[(&str, &str)] = &[
    ("kg", "kg"),
    ("n", "N"),
    ("ns", "N·s"),
    ("m", "m"),
    ("s", "s"),
    ("mps", "m/s"),
    ("mps2", "m/s²"),
];

/// A parameter key as an axis label: its words, then its unit from the parameter registry
/// (`debris_mass_kg` → `debris mass, kg`; `stiffness_n` → `stiffness, N`; `damping_ns` →
/// `damping, N·s`). A key that is no parameter is shown as words.
pub fn parameter_label(key: &str) -> String {
    let Some(p) = Dispersible::from_name(key) else {
        return key.replace('_', " ");
    };
    let words = match key.rsplit_once('_') {
        Some((stem, suffix)) if UNIT_SUFFIXES.iter().any(|(s, _)| *s == suffix) => {
            stem.replace('_', " ")
        }
        // A name without a unit suffix (`k_t`) is kept as written.
        _ if p.unit().is_empty() => key.replace('_', " "),
        _ => key.to_string(),
    };
    if p.unit().is_empty() {
        words
    } else {
        format!("{words}, {}", p.unit())
    }
}

/// A step-line histogram of `values` binned over their own range: (x, count) corners. About
/// √n bins (at most [`MAX_BINS`]); values that are all equal fill one bin of width 1e-3 of
/// their magnitude (or 1e-3 at zero) centred on them.
pub(super) fn histogram(values: &[f64]) -> Vec<(f64, f64)> {
    let Some((lo, hi)) = values
        .iter()
        .filter(|v| v.is_finite())
        .fold(None, |acc: Option<(f64, f64)>, &v| {
            Some(acc.map_or((v, v), |(a, b)| (a.min(v), b.max(v))))
        })
    else {
        return Vec::new();
    };
    let n = values.len();
    let (lo, bins, width) = if hi > lo {
        let bins = ((n as f64).sqrt().ceil() as usize).clamp(1, MAX_BINS);
        (lo, bins, (hi - lo) / bins as f64)
    } else {
        let w = if lo == 0.0 { 1e-3 } else { lo.abs() * 1e-3 };
        (lo - w / 2.0, 1, w)
    };
    let mut counts = vec![0u64; bins];
    for v in values.iter().filter(|v| v.is_finite()) {
        let k = (((v - lo) / width) as usize).min(bins - 1);
        counts[k] += 1;
    }
    let mut pts = vec![(lo, 0.0)];
    for (k, c) in counts.iter().enumerate() {
        let x0 = lo + width * k as f64;
        pts.push((x0, *c as f64));
        pts.push((x0 + width, *c as f64));
    }
    pts.push((lo + width * bins as f64, 0.0));
    pts
}

/// A histogram panel of `values` with its limit: a labelled vertical line when the limit lies
/// within the histogram's range; otherwise, so that the axis stays on the data, a marker at
/// the nearer edge of the range whose label points the way to the limit.
fn histogram_panel(
    title: String,
    x_label: &str,
    values: &[f64],
    limit: Option<(String, f64)>,
) -> Panel {
    let points = histogram(values);
    let range = points.first().zip(points.last()).map(|(a, b)| (a.0, b.0));
    let mut panel = Panel {
        title,
        x_label: x_label.into(),
        y_label: "samples".into(),
        series: vec![Series::new("samples per bin", points, LineStyle::Solid)],
        ..Panel::default()
    };
    match (limit, range) {
        (Some((label, x)), Some((_, hi))) if x > hi => panel.markers.push(Marker {
            label: format!("{label} →"),
            x: hi,
            y: 0.0,
            color: 2,
            in_legend: false,
        }),
        (Some((label, x)), Some((lo, _))) if x < lo => panel.markers.push(Marker {
            label: format!("← {label}"),
            x: lo,
            y: 0.0,
            color: 2,
            in_legend: false,
        }),
        (Some((label, x)), _) => panel.vlines.push(VLine { label, x }),
        (None, _) => {}
    }
    panel
}

/// The figure of a dispersion: histograms of peak tension and docking speed binned from the
/// data with their limits marked, and a scatter of the two parameters that drive failures most,
/// by outcome (axes named with their units). The title gives P(any failure) with its 95 %
/// interval.
pub fn dispersion(run: &ShardResult, summary: &DispersionSummary) -> Figure {
    let req = &run.settings.requirements;
    let peaks: Vec<f64> = run
        .samples
        .iter()
        .filter_map(|r| r.peak_tension_n)
        .collect();
    let speeds: Vec<f64> = run
        .samples
        .iter()
        .filter_map(|r| r.docking_speed_mps)
        .collect();
    let peak = histogram_panel(
        format!("peak tension over {} samples", peaks.len()),
        "peak tension T, N",
        &peaks,
        req.max_peak_tension_n.map(|l| (format!("limit {l} N"), l)),
    );
    let speed = histogram_panel(
        format!("docking speed over {} docked samples", speeds.len()),
        "docking speed, m/s",
        &speeds,
        req.max_docking_speed_mps
            .map(|l| (format!("limit {l} m/s"), l)),
    );
    // No-break spaces keep the interval on one line when the title wraps.
    let p = failure_probability(summary).replace(" (95 % CI ", " (95\u{a0}%\u{a0}CI\u{a0}");
    let mut fig = Figure::new(format!(
        "tether-opt dispersion: {} samples, {p}",
        summary.samples
    ))
    .panel(peak)
    .panel(speed);
    if let Some(scatter) = driver_scatter(run, summary) {
        fig = fig.panel(scatter);
    }
    fig
}

/// The scatter of the summary's two drivers (one driver: against itself), passed and failed
/// samples apart; `None` without a driver.
fn driver_scatter(run: &ShardResult, summary: &DispersionSummary) -> Option<Panel> {
    let x = summary.drivers.first()?;
    let y = summary.drivers.get(1).unwrap_or(x);
    let points = tether_api::scatter(run, x, y).ok()?;
    let shown = &points[..points.len().min(MAX_SCATTER_POINTS)];
    let part = |failed: bool| -> Vec<(f64, f64)> {
        shown
            .iter()
            .filter(|p| p.failed == failed)
            .map(|p| (p.x, p.y))
            .collect()
    };
    Some(Panel {
        title: format!(
            "the two parameters that drive failures most ({} of {} samples)",
            shown.len(),
            points.len()
        ),
        x_label: parameter_label(x),
        y_label: parameter_label(y),
        series: vec![
            Series::new("passed", part(false), LineStyle::Markers).with_color(1),
            Series::new("failed", part(true), LineStyle::Markers).with_color(2),
        ],
        ..Panel::default()
    })
}

/// [`dispersion`] as SVG text.
pub fn dispersion_svg(run: &ShardResult, summary: &DispersionSummary) -> Result<String, PlotError> {
    render_svg(&dispersion(run, summary))
}
