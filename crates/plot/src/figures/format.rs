//! How figures write numbers, times and run names, and read a trajectory between samples.

use tether_api::Sample;

/// A config path's file stem (`configs/fig4d.json` → `fig4d`), for legends.
pub fn stem(path: &str) -> String {
    std::path::Path::new(path)
        .file_stem()
        .map_or_else(|| path.to_string(), |s| s.to_string_lossy().into_owned())
}

/// A number with at most `decimals` decimals, trailing zeros dropped (`150`, `1.3`, `0.05`).
pub(crate) fn num(v: f64, decimals: usize) -> String {
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// A tension value for a label: whole newtons from 100 N up, else two decimals.
pub(crate) fn newtons(v: f64) -> String {
    if v.abs() >= 100.0 {
        format!("{v:.0} N")
    } else {
        format!("{v:.2} N")
    }
}

/// `f(sample)` at time `t`, linearly interpolated in the trajectory (clamped to its ends).
pub(crate) fn at_time(traj: &[Sample], t: f64, f: impl Fn(&Sample) -> f64) -> f64 {
    let i = traj.partition_point(|s| s.time_s < t);
    match (i.checked_sub(1).and_then(|j| traj.get(j)), traj.get(i)) {
        (Some(a), Some(b)) if b.time_s > a.time_s => {
            let w = (t - a.time_s) / (b.time_s - a.time_s);
            f(a) + w * (f(b) - f(a))
        }
        (_, Some(b)) => f(b),
        (Some(a), None) => f(a),
        (None, None) => f64::NAN,
    }
}

/// Times in seconds as a list for a legend note: `13.2, 27.5 s`.
pub(crate) fn time_list(ts: &[f64]) -> String {
    let list: Vec<String> = ts.iter().map(|t| format!("{t:.1}")).collect();
    // A no-break space keeps the unit with the last time when the legend wraps.
    format!("{}\u{a0}s", list.join(", "))
}
