//! The figures' tests: every label readable (no overlap, inside the figure), the located
//! extrema marked, the solve curves against the certificate, the dispersion histograms.
#![allow(clippy::unwrap_used)]

use tether_api::{Document, EventKind, SimulateResponse};

use super::dispersion::histogram;
use super::format::{at_time, newtons};
use super::*;
use crate::engine::{render_svg, SCALE};

/// A shipped config (`configs/NAME.json`) with its thrust, x1(0) and tension form replaced.
fn run_of(name: &str, thrust: f64, tug_position_m: f64, tension: &str) -> SimulateResponse {
    let path = format!("{}/../../configs/{name}.json", env!("CARGO_MANIFEST_DIR"));
    let mut v: serde_json::Value = serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap();
    v["system"]["thrust_n"] = thrust.into();
    v["system"]["tether"]["tension"] = tension.into();
    v["initial_state"]["tug_position_m"] = tug_position_m.into();
    let doc = Document::from_value(v).unwrap();
    tether_api::simulate(&format!("configs/{name}.json"), &doc).unwrap()
}

/// Fig. 5's case (F = 150 N, x1(0) = 26 m, law (8), RK4) or Fig. 4d's (F = 100 N).
fn fig5(tension: &str) -> SimulateResponse {
    run_of("fig5", 150.0, 26.0, tension)
}
fn fig4d(tension: &str) -> SimulateResponse {
    run_of("fig4d", 100.0, 26.0, tension)
}

/// A `<text>` element: its content and estimated box in viewBox units.
#[derive(Debug)]
struct TextBox {
    text: String,
    x0: f64,
    y0: f64,
    x1: f64,
    y1: f64,
}

fn attr(tag: &str, name: &str) -> Option<String> {
    let key = format!(" {name}=\"");
    let i = tag.find(&key)? + key.len();
    let j = tag[i..].find('"')? + i;
    Some(tag[i..j].to_string())
}

/// Every unrotated text of the SVG with a box estimated from its font size: 0.6 em per
/// character wide, 1 em high, placed by its anchor and `dy`.
fn texts(svg: &str) -> Vec<TextBox> {
    let mut out = Vec::new();
    for part in svg.split("<text").skip(1) {
        let Some(end) = part.find('>') else { continue };
        let tag = &part[..end];
        let body = part[end + 1..].split("</text>").next().unwrap_or("").trim();
        if tag.contains("transform") || body.is_empty() {
            continue;
        }
        let num = |n: &str| attr(tag, n).and_then(|v| v.parse::<f64>().ok()).unwrap();
        let (x, y, fs) = (num("x"), num("y"), num("font-size"));
        let text = body
            .replace("&amp;", "&")
            .replace("&lt;", "<")
            .replace("&gt;", ">");
        let w = text.chars().count() as f64 * 0.6 * fs;
        let x0 = match attr(tag, "text-anchor").as_deref() {
            Some("middle") => x - w / 2.0,
            Some("end") => x - w,
            _ => x,
        };
        let y0 = match attr(tag, "dy").as_deref() {
            Some("0.76em") => y,
            Some("0.5ex") => y - 0.5 * fs,
            _ => y - fs,
        };
        out.push(TextBox {
            text,
            x0,
            y0,
            x1: x0 + w,
            y1: y0 + fs,
        });
    }
    out
}

fn view_box(svg: &str) -> (f64, f64, f64, f64) {
    let head = &svg[..svg.find('>').unwrap()];
    let vb: Vec<f64> = attr(head, "viewBox")
        .unwrap()
        .split(' ')
        .map(|v| v.parse().unwrap())
        .collect();
    let w: f64 = attr(head, "width").unwrap().parse().unwrap();
    let h: f64 = attr(head, "height").unwrap().parse().unwrap();
    (w, h, vb[2], vb[3])
}

/// The first two texts whose boxes overlap, if any.
fn first_overlap(boxes: &[TextBox]) -> Option<(&TextBox, &TextBox)> {
    boxes.iter().enumerate().find_map(|(i, a)| {
        boxes[i + 1..]
            .iter()
            .find(|b| a.x0 < b.x1 && b.x0 < a.x1 && a.y0 < b.y1 && b.y0 < a.y1)
            .map(|b| (a, b))
    })
}

fn assert_readable(svg: &str) {
    let (_, _, vw, vh) = view_box(svg);
    let boxes = texts(svg);
    assert!(boxes.len() > 20, "too few texts: {}", boxes.len());
    for b in &boxes {
        assert!(!b.text.ends_with('…'), "cut text {:?}", b.text);
        assert!(
            b.x0 >= 0.0 && b.y0 >= 0.0 && b.x1 <= vw && b.y1 <= vh,
            "text outside the figure: {b:?}"
        );
    }
    if let Some((a, b)) = first_overlap(&boxes) {
        panic!("overlapping texts {a:?} and {b:?}");
    }
}

#[test]
fn overlap_check_sees_stacked_labels() {
    // Two labels written at the same spot, as the old renderer stacked collision labels.
    let svg = r#"<svg width="10" height="10" viewBox="0 0 80 80">
<text x="5" y="5" dy="0.76em" text-anchor="start" font-size="10">
fig5: collision 13.2 s
</text>
<text x="9" y="9" dy="0.76em" text-anchor="start" font-size="10">
fig5-no-compression: collision 13.2 s
</text>
<text x="5" y="60" dy="0.76em" text-anchor="start" font-size="10">
apart
</text>
</svg>"#;
    let boxes = texts(svg);
    assert_eq!(boxes.len(), 3);
    let (a, b) = first_overlap(&boxes).unwrap();
    assert!(a.text.starts_with("fig5:") && b.text.starts_with("fig5-no"));
    assert!(first_overlap(&boxes[1..]).is_none());
}

#[test]
fn differing_thrusts_are_named_per_run() {
    let mut a = run_of("fig5", 100.0, 26.0, "paper");
    let mut b = fig5("paper");
    a.config = "f100".into();
    b.config = "f150".into();
    let fig = simulation(&[&a, &b]);
    assert!(!fig.title.contains("F ="), "{}", fig.title);
    assert!(fig.title.contains("x1(0) = 26 m"), "{}", fig.title);
    let notes = &fig.panels[0].notes;
    assert!(notes.contains(&"f100: F = 100 N".to_string()), "{notes:?}");
    assert!(notes.contains(&"f150: F = 150 N".to_string()), "{notes:?}");
    assert_readable(&render_svg(&fig).unwrap());
}

#[test]
fn fig5_overlay_is_readable_and_marks_the_extrema() {
    let paper = fig5("paper");
    let nc = fig5("no_compression");
    let fig = simulation(&[&paper, &nc]);
    assert!(fig.title.contains("F = 150 N") && fig.title.contains("x1(0) = 26 m"));
    let svg = render_svg(&fig).unwrap();
    assert_readable(&svg);
    let all: String = texts(&svg).into_iter().map(|b| b.text + "\n").collect();
    for r in [&paper, &nc] {
        let s = &r.summary;
        let peak = format!(
            "peak {} at {:.2} s",
            newtons(s.peak_tension_n),
            s.peak_tension_time_s
        );
        let min = format!(
            "min {} at {:.2} s",
            newtons(s.min_tension_n),
            s.min_tension_time_s
        );
        assert!(all.contains(&peak), "no {peak:?} in\n{all}");
        assert!(all.contains(&min), "no {min:?} in\n{all}");
    }
    // The viewBox is SCALE times finer than the nominal size.
    let (w, h, vw, vh) = view_box(&svg);
    approx::assert_relative_eq!(vw, w * f64::from(SCALE), epsilon = 1e-9);
    approx::assert_relative_eq!(vh, h * f64::from(SCALE), epsilon = 1e-9);
    assert!(vw >= 8.0 * w && vh >= 8.0 * h);
}

#[test]
fn fig4d_overlay_marks_the_located_peak_not_the_sampled_one() {
    let paper = fig4d("paper");
    let nc = fig4d("no_compression");
    let svg = simulation_svg(&[&paper, &nc]).unwrap();
    assert_readable(&svg);
    let s = &nc.summary;
    let label = format!(
        "peak {} at {:.2} s",
        newtons(s.peak_tension_n),
        s.peak_tension_time_s
    );
    assert!(svg.contains(&label), "no {label:?}");
    // Every collision time of both runs is listed.
    for r in [&paper, &nc] {
        for e in r.events.iter().filter(|e| e.kind == EventKind::Collision) {
            assert!(svg.contains(&format!("{:.1}", e.time_s)));
        }
    }
}

#[test]
fn slack_and_docking_are_marked() {
    let r = fig5("paper");
    let fig = simulation(&[&r]);
    let tension = &fig.panels[1];
    assert_eq!(tension.spans.len(), r.summary.slack_intervals.len());
    assert!(!tension.spans.is_empty());
    let d = r.summary.docking.unwrap();
    let docked = fig.panels[0]
        .markers
        .iter()
        .find(|m| m.label.starts_with("docked"))
        .unwrap();
    approx::assert_relative_eq!(docked.x, d.time_s, epsilon = 1e-12);
    assert_readable(&render_svg(&fig).unwrap());
}

#[test]
fn scenario_figure_is_readable() {
    let path = format!(
        "{}/../../configs/threshold-law8-both.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let cfg = tether_api::Config::from_bytes(&std::fs::read(path).unwrap()).unwrap();
    let Some(tether_api::Optimise::Viscoelastic(s)) = &cfg.optimise else {
        panic!("a viscoelastic config")
    };
    let law = s.law.clone().unwrap();
    let runs = tether_api::scenario_runs(&cfg.system, &law, 100.0, s).unwrap();
    let fig = scenarios("tether-opt solve: scenarios", &runs);
    assert_eq!(fig.panels.len(), runs.len());
    assert!(fig.panels[0].y_label.contains("x1 − x2"));
    // One separation per form, and the commanded length once.
    assert_eq!(fig.panels[0].series.len(), runs[0].runs.len() + 1);
    assert_readable(&render_svg(&fig).unwrap());
}

#[test]
fn at_time_interpolates_linearly() {
    let s = |t: f64, x: f64| tether_api::Sample {
        time_s: t,
        tug_position_m: x,
        debris_position_m: 0.0,
        tug_velocity_mps: 0.0,
        debris_velocity_mps: 0.0,
        length_m: 0.0,
        tension_n: 0.0,
        kind: tether_api::SampleKind::Output,
    };
    let traj = [s(0.0, 1.0), s(1.0, 3.0), s(2.0, 7.0)];
    let x = |t| at_time(&traj, t, |s| s.tug_position_m);
    approx::assert_relative_eq!(x(0.25), 1.5, epsilon = 1e-12);
    approx::assert_relative_eq!(x(1.5), 5.0, epsilon = 1e-12);
    approx::assert_relative_eq!(x(-1.0), 1.0, epsilon = 1e-12);
    approx::assert_relative_eq!(x(9.0), 7.0, epsilon = 1e-12);
}

/// The curves a rigid solve carries hold the certificate: T stays within [certified min,
/// certified peak] at every point (the certificate bounds the whole interval), touches the
/// peak where the certificate places it, and L runs from L0 to 0.
#[test]
fn solve_figure_draws_the_certified_curves() {
    let cfg =
        tether_api::Config::from_bytes(br#"{"optimise": {"terms": 6, "samples": 200}}"#).unwrap();
    let r = tether_api::solve("small", &cfg, &tether_api::Silent).unwrap();
    let tether_api::SolveResponse::Rigid(rs) = &r else {
        panic!("a rigid solve")
    };
    let c = rs.curve.as_ref().unwrap();
    let sol = &rs.solution;
    let (peak, min) = (sol.peak_tension_n.unwrap(), sol.min_tension_n.unwrap());
    assert_eq!(c.time_s.len(), tether_api::RIGID_CURVE_POINTS);
    for &t in &c.tension_n {
        assert!(
            t <= peak + 1e-6 * peak.abs() && t >= min - 1e-6 * peak.abs(),
            "{t}"
        );
    }
    let drawn_peak = c.tension_n.iter().copied().fold(f64::MIN, f64::max);
    // 801 points 0.0625 s apart: the sampled peak is within a hair of the located one.
    assert!(peak - drawn_peak < 1e-2 * peak, "{drawn_peak} vs {peak}");
    approx::assert_relative_eq!(c.length_m[0], rs.system.initial_length_m, epsilon = 1e-9);
    assert!(c.length_m.last().unwrap().abs() < 1e-9);
    let fig = solve(&cfg, &r).unwrap();
    assert_eq!(fig.panels.len(), 3);
    assert_eq!(fig.panels[2].series[0].points.len(), c.time_s.len());
    let svg = solve_svg(&cfg, &r).unwrap();
    assert!(
        svg.contains(&format!("peak {peak:.2} N at")),
        "no peak label"
    );
    assert_readable(&svg);
}

#[test]
fn a_solve_without_a_law_is_a_titled_empty_figure() {
    // A margin above any reachable tension: infeasible.
    let cfg = tether_api::Config::from_bytes(
        br#"{"optimise": {"terms": 6, "samples": 200, "min_tension_n": 1e6}}"#,
    )
    .unwrap();
    let r = tether_api::solve("infeasible", &cfg, &tether_api::Silent).unwrap();
    assert!(r.law_and_thrust().is_none(), "{:?}", r.status());
    let fig = solve(&cfg, &r).unwrap();
    assert!(
        fig.title.starts_with("tether-opt solve: no law ("),
        "{}",
        fig.title
    );
    assert!(render_svg(&fig).unwrap().contains("no law to draw"));
}

#[test]
fn histogram_bins_the_data_range() {
    // All equal: one bin centred on the value, not a spike on a stretched axis.
    let h = histogram(&[0.063; 10]);
    assert_eq!(h.len(), 4);
    assert!(h[0].0 < 0.063 && h[3].0 > 0.063 && h[3].0 - h[0].0 < 1e-4);
    approx::assert_relative_eq!(h[1].1, 10.0);
    // 100 values: √100 = 10 bins over [min, max], every value counted once.
    let v: Vec<f64> = (0..100).map(|i| f64::from(i) / 99.0).collect();
    let h = histogram(&v);
    assert_eq!(h.len(), 2 * 10 + 2);
    approx::assert_relative_eq!(h[0].0, 0.0);
    approx::assert_relative_eq!(h.last().unwrap().0, 1.0, epsilon = 1e-12);
    let total: f64 = h[1..h.len() - 1].iter().step_by(2).map(|p| p.1).sum();
    approx::assert_relative_eq!(total, 100.0);
}

#[test]
fn parameter_labels_name_the_unit() {
    assert_eq!(parameter_label("debris_mass_kg"), "debris mass, kg");
    assert_eq!(parameter_label("tug_position_m"), "tug position, m");
    assert_eq!(parameter_label("thrust_n"), "thrust, N");
    assert_eq!(parameter_label("stiffness_n"), "stiffness, N");
    assert_eq!(parameter_label("damping_ns"), "damping, N·s");
    assert_eq!(parameter_label("tug_velocity_mps"), "tug velocity, m/s");
    assert_eq!(parameter_label("duration_s"), "duration, s");
    assert_eq!(
        parameter_label("winch_max_speed_mps"),
        "winch max speed, m/s"
    );
    assert_eq!(
        parameter_label("winch_max_accel_mps2"),
        "winch max accel, m/s²"
    );
    assert_eq!(parameter_label("tension_noise_n"), "tension noise, N");
    assert_eq!(parameter_label("tension_bias"), "tension bias");
    assert_eq!(parameter_label("k_t"), "k_t, m/s per N");
    assert_eq!(parameter_label("weird"), "weird");
}

/// Every registered parameter with a unit is labelled by its words and its unit: its name
/// ends with the suffix of that unit, which the label strips, or is a gain's symbol kept as
/// written. A new
/// parameter with another suffix (`_hz`) fails here until the suffix list has it.
#[test]
fn every_registered_name_with_a_unit_has_a_known_suffix() {
    use tether_api::Dispersible;
    const SYMBOLS: &[&str] = &["k_t", "k_l"];
    for p in Dispersible::all() {
        let (name, unit) = (p.name(), p.unit());
        if unit.is_empty() {
            assert_eq!(parameter_label(name), name.replace('_', " "), "{name}");
            continue;
        }
        let suffix = name.rsplit_once('_').map(|(_, s)| s);
        let known = super::dispersion::UNIT_SUFFIXES
            .iter()
            .find(|(s, _)| Some(*s) == suffix);
        assert!(
            SYMBOLS.contains(&name) || known.is_some_and(|(_, u)| *u == unit),
            "{name} ({unit}): its suffix is not that unit's in UNIT_SUFFIXES"
        );
        assert!(
            parameter_label(name).ends_with(&format!(", {unit}")),
            "{name}"
        );
    }
}

/// The demo dispersion (its docking speeds all far below the 0.1 m/s limit): the speed axis
/// stays on the data with the limit pointed at from the edge, the scatter's axes are named
/// with units, and the title and the summary line carry P(any) with its interval.
#[test]
fn dispersion_figure_keeps_the_axes_on_the_data() {
    let path = format!(
        "{}/../../configs/dispersion-demo.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let cfg = tether_api::Config::from_bytes(&std::fs::read(path).unwrap()).unwrap();
    let opts = tether_api::DispersionOptions {
        samples: Some(64),
        seed: None,
        shard: None,
        method: None,
    };
    let run = tether_api::dispersion_run(&cfg, &opts, &tether_api::Silent).unwrap();
    let summary = tether_api::dispersion_summary(&run);
    let fig = dispersion(&run, &summary);
    let any = summary.mode(tether_api::Mode::Any);
    let p = format!(
        "P(any failure) = {:.4} (95 % CI {:.4}–{:.4})",
        any.probability, any.ci95.lower, any.ci95.upper
    );
    assert!(
        fig.title.replace('\u{a0}', " ").contains(&p),
        "{}",
        fig.title
    );
    assert!(summary_line(&summary).contains(&p));
    let speed = &fig.panels[1];
    let max_speed = run
        .samples
        .iter()
        .filter_map(|r| r.docking_speed_mps)
        .fold(f64::MIN, f64::max);
    let limit = run.settings.requirements.max_docking_speed_mps.unwrap();
    assert!(max_speed < limit, "the demo docks below its limit");
    let right_edge = speed.series[0].points.last().unwrap().0;
    approx::assert_relative_eq!(right_edge, max_speed, epsilon = 1e-12);
    assert!(
        speed.vlines.is_empty(),
        "the limit line would stretch the axis"
    );
    let m = &speed.markers[0];
    assert!(
        m.label.contains("limit") && m.label.ends_with('→'),
        "{}",
        m.label
    );
    approx::assert_relative_eq!(m.x, max_speed, epsilon = 1e-12);
    let scatter = &fig.panels[2];
    assert_eq!(scatter.x_label, parameter_label(&summary.drivers[0]));
    assert!(scatter.x_label.contains(", "), "{}", scatter.x_label);
    assert_readable(&render_svg(&fig).unwrap());
}

/// A viscoelastic solve response carries its scenario runs, and its figure draws them: with a
/// config that holds no viscoelastic settings (so nothing could be re-run) it is still the
/// scenario figure, and it is byte-identical to the figure of the same response read back
/// without its runs, which re-runs them from the config.
#[test]
fn viscoelastic_solve_figure_draws_the_runs_it_carries() {
    let path = format!(
        "{}/../../configs/threshold-law8-no-compression.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let cfg = tether_api::Config::from_bytes(&std::fs::read(path).unwrap()).unwrap();
    let r = tether_api::solve("t", &cfg, &tether_api::Silent).unwrap();
    let tether_api::SolveResponse::Threshold(t) = &r else {
        panic!("a min_thrust config")
    };
    let (law, f) = r.law_and_thrust().unwrap();
    let carried = t.runs.as_ref().unwrap();
    let Some(tether_api::Optimise::Viscoelastic(s)) = &cfg.optimise else {
        panic!("a viscoelastic config")
    };
    // The runs carried are the runs of the result's law at its thrust.
    assert_eq!(
        carried,
        &tether_api::scenario_runs(&cfg.system, law, f, s).unwrap()
    );
    let no_settings = tether_api::Config::default();
    let from_carried = solve_svg(&no_settings, &r).unwrap();
    assert!(from_carried.contains("min_thrust at F ="));
    assert!(from_carried.contains("scenario "));
    let mut read_back = r.clone();
    if let tether_api::SolveResponse::Threshold(t) = &mut read_back {
        t.runs = None;
    }
    assert_eq!(solve_svg(&cfg, &read_back).unwrap(), from_carried);
    // Without runs and without the settings to re-run them, the figure says it has no law.
    assert!(solve_svg(&no_settings, &read_back)
        .unwrap()
        .contains("no law"));
}

/// A solve response read back from its JSON document draws the same figure as the response
/// itself: the rigid curves are made again from the law, the viscoelastic runs re-run.
#[test]
fn solve_figure_of_a_read_back_result_is_the_same() {
    let path = format!(
        "{}/../../configs/threshold-law8-no-compression.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let elastic = tether_api::Config::from_bytes(&std::fs::read(path).unwrap()).unwrap();
    for cfg in [tether_api::Config::default(), elastic] {
        let r = tether_api::solve("t", &cfg, &tether_api::Silent).unwrap();
        let doc = serde_json::to_value(&r).unwrap();
        let back = tether_api::solve_response_of(&cfg, doc).unwrap();
        assert_eq!(
            solve_svg(&cfg, &back).unwrap(),
            solve_svg(&cfg, &r).unwrap()
        );
    }
    // A document that is not a solve result of the config is refused with its path.
    let bad = serde_json::json!({"status": "optimal", "config": 3});
    let e = tether_api::solve_response_of(&tether_api::Config::default(), bad).unwrap_err();
    assert!(e.to_string().contains("not a solve result"), "{e}");
}

/// The one-line summary names a driver only when something failed, and counts in words.
#[test]
fn the_summary_line_names_a_driver_only_for_failures() {
    let cfg = tether_api::Config::from_bytes(
        br#"{"dispersion": {"parameters": {"tug_position_m": {"uniform": [20, 20.5]}}}}"#,
    )
    .unwrap();
    let opts = |n| tether_api::DispersionOptions {
        samples: Some(n),
        seed: None,
        shard: None,
        method: None,
    };
    for n in [1, 3] {
        let run = tether_api::dispersion_run(&cfg, &opts(n), &tether_api::Silent).unwrap();
        let summary = tether_api::dispersion_summary(&run);
        assert_eq!(summary.mode(tether_api::Mode::Any).count, 0);
        let line = summary_line(&summary);
        let count = if n == 1 { "1 sample," } else { "3 samples," };
        assert!(line.starts_with(count), "{line}");
        assert!(!line.contains("driver"), "{line}");
    }
}

/// The trade figure draws each feedback law's P(collision) at its winch limits with an
/// interval bar per limit, and each open-loop law as a horizontal line, from the table's JSON
/// as the trade example writes it; a key the table does not have is refused.
#[test]
fn the_trade_figure_draws_the_tables_rows() {
    let json = serde_json::json!({"samples": 1000, "rows": [
        {"law": "law (8)", "winch_speed_mps": null, "winch_accel_mps2": null,
         "collisions": 128, "p_collision": 0.128, "ci95": [0.1079, 0.1503], "note": ""},
        {"law": "feedback, designed", "winch_speed_mps": 1.0, "winch_accel_mps2": 0.5,
         "collisions": 43, "p_collision": 0.043, "ci95": [0.0313, 0.0575], "note": "k_T"},
        {"law": "feedback, untuned", "winch_speed_mps": 1.0, "winch_accel_mps2": 0.5,
         "collisions": 45, "p_collision": 0.045, "ci95": [0.033, 0.06], "note": ""},
        {"law": "feedback, designed", "winch_speed_mps": 2.0, "winch_accel_mps2": 1.0,
         "collisions": 17, "p_collision": 0.017, "ci95": [0.0099, 0.0271], "note": ""}
    ]});
    let t: TradeTable = serde_json::from_value(json.clone()).unwrap();
    let fig = trade(&t);
    let p = &fig.panels[0];
    let designed: Vec<_> = p
        .series
        .iter()
        .filter(|s| s.label == "feedback, designed")
        .collect();
    assert_eq!(designed.len(), 1);
    assert_eq!(designed[0].points, vec![(1.0, 0.043), (2.0, 0.017)]);
    let colour = designed[0].color;
    // One bar per row with limits, in its curve's colour, spanning the interval.
    let bars: Vec<_> = p
        .series
        .iter()
        .filter(|s| s.label.is_empty() && s.style == crate::LineStyle::Solid)
        .collect();
    assert_eq!(bars.len(), 3);
    assert!(bars
        .iter()
        .any(|b| b.points == vec![(2.0, 0.0099), (2.0, 0.0271)] && b.color == colour));
    assert_eq!(p.hlines.len(), 1);
    assert_eq!(p.hlines[0].y, 0.128);
    assert!(p.hlines[0]
        .label
        .starts_with("law (8): 0.1280 [0.1079, 0.1503]"));
    let svg = trade_svg(&t).unwrap();
    assert!(
        svg.starts_with("<svg") && svg.contains("feedback, untuned"),
        "{svg}"
    );
    assert!(svg.contains("1000 samples"));
    let mut bad = json;
    bad["rows"][0]["speed"] = 1.0.into();
    assert!(serde_json::from_value::<TradeTable>(bad).is_err());
}
