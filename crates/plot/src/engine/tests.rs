//! The engine's tests: layout, degenerate data, errors, text wrapping, ticks.
#![allow(clippy::unwrap_used)]

use super::axis::format_tick;
use super::model::*;
use super::plan::plan_panel;
use super::render::render_svg;
use super::style::{wrap, CHAR_EM};

fn wave(f: fn(f64) -> f64) -> Vec<(f64, f64)> {
    (0..=200)
        .map(|i| i as f64 * 0.05)
        .map(|t| (t, f(t)))
        .collect()
}

fn one_series(points: Vec<(f64, f64)>, style: LineStyle) -> Figure {
    Figure::new("t").panel(Panel {
        title: "p".into(),
        series: vec![Series::new("s", points, style)],
        ..Panel::default()
    })
}

fn example() -> Figure {
    Figure::new("Tether length law")
        .panel(Panel {
            title: "Trig & friends".into(),
            x_label: "time [s]".into(),
            y_label: "value [-]".into(),
            series: vec![
                Series::new("sine", wave(f64::sin), LineStyle::Solid),
                Series::new("cosine", wave(f64::cos), LineStyle::Dashed),
                Series::new(
                    "0.5 sin(2t)",
                    wave(|t| 0.5 * (2.0 * t).sin()),
                    LineStyle::Dotted,
                ),
                Series::new(
                    "samples",
                    wave(f64::sin).into_iter().step_by(10).collect(),
                    LineStyle::Markers,
                ),
            ],
            hlines: vec![HLine {
                label: "T_min = 0.8".into(),
                y: 0.8,
            }],
            vlines: vec![
                VLine {
                    label: "release 2.0 s".into(),
                    x: 2.0,
                },
                VLine {
                    label: "collision 9.9 s".into(),
                    x: 9.9,
                },
            ],
            ..Panel::default()
        })
        .panel(Panel {
            title: "Tension".into(),
            x_label: "time [s]".into(),
            y_label: "T [N]".into(),
            series: vec![Series::new(
                "tension",
                wave(|t| 1e4 * (1.0 + t.cos())),
                LineStyle::Solid,
            )],
            hlines: vec![HLine {
                label: "T_max".into(),
                y: 2.1e4,
            }],
            ..Panel::default()
        })
}

#[test]
fn two_panels_render() {
    let fig = Figure::new("Waves")
        .panel(Panel {
            title: "Sine panel".into(),
            x_label: "t".into(),
            y_label: "y".into(),
            series: vec![Series::new("sine curve", wave(f64::sin), LineStyle::Solid)],
            ..Panel::default()
        })
        .panel(Panel {
            title: "Cosine panel".into(),
            series: vec![Series::new(
                "cosine curve",
                wave(f64::cos),
                LineStyle::Dashed,
            )],
            ..Panel::default()
        });
    let svg = render_svg(&fig).unwrap();
    assert!(svg.starts_with("<svg"), "{}", &svg[..50]);
    for s in [
        "sine curve",
        "cosine curve",
        "Sine panel",
        "Cosine panel",
        "Waves",
    ] {
        assert!(svg.contains(s), "missing {s}");
    }
    assert!(svg.contains("sans-serif"));
    assert!(svg.trim_end().ends_with("</svg>"));
}

#[test]
fn example_svg_written() {
    let svg = render_svg(&example()).unwrap();
    assert!(svg.contains("Trig &amp; friends"));
    assert!(svg.contains("collision 9.9 s"));
    assert!(svg.contains("T_min = 0.8"));
    // Set PLOT_EXAMPLE_SVG=/some/path.svg to keep the picture for a look.
    if let Ok(path) = std::env::var("PLOT_EXAMPLE_SVG") {
        std::fs::write(path, svg).unwrap();
    }
}

#[test]
fn zero_panels_is_error() {
    assert!(render_svg(&Figure::new("empty")).is_err());
}

#[test]
fn bad_sizes_are_errors() {
    let mut f = one_series(vec![(0.0, 1.0), (1.0, 2.0)], LineStyle::Solid);
    f.panel_width = 0;
    assert!(render_svg(&f).is_err());
    f.panel_width = 800;
    f.panel_height = 10;
    assert!(render_svg(&f).is_err());
    f.panel_height = u32::MAX;
    assert!(render_svg(&f).is_err());
    f.panel_height = 320;
    f.columns = 0;
    assert!(render_svg(&f).is_ok());
    f.columns = usize::MAX;
    assert!(render_svg(&f).is_ok());
}

#[test]
fn degenerate_inputs_never_panic() {
    let nan = f64::NAN;
    let inf = f64::INFINITY;
    let cases: Vec<Vec<(f64, f64)>> = vec![
        vec![],
        vec![(1.0, 2.0)],
        vec![(nan, nan)],
        vec![(nan, 1.0), (2.0, inf), (-inf, 3.0)],
        vec![(0.0, 5.0), (1.0, 5.0), (2.0, 5.0)],
        vec![(3.0, 0.0), (3.0, 1.0)],
        vec![(0.0, 0.0), (0.0, 0.0)],
        vec![(0.0, 1.0), (1.0, nan), (2.0, 3.0), (3.0, 4.0)],
        vec![(0.0, 1e10), (1.0, 1e10 + 1e-3)],
        vec![(0.0, 1e10), (1.0, 1e10 + 1e-6)],
        vec![(0.0, 1.0), (1.0, 1.0 + 1e-12)],
        vec![(0.0, 0.0), (1.0, 1e-280)],
        vec![(0.0, 0.0), (1.0, 1e-12)],
        vec![(0.0, 1e-310), (1.0, 1e-310)],
        vec![(0.0, -8e307), (1.0, 8e307)],
        vec![(-1e300, 0.0), (1e300, 1.0)],
        vec![(0.0, f64::MIN_POSITIVE), (f64::MIN_POSITIVE, 0.0)],
        vec![(1e9, 1.0), (1e9 + 1.0, 2.0)],
    ];
    for pts in cases {
        for style in [
            LineStyle::Solid,
            LineStyle::Dashed,
            LineStyle::Dotted,
            LineStyle::Markers,
        ] {
            let r = render_svg(&one_series(pts.clone(), style));
            if let Ok(svg) = r {
                assert!(svg.starts_with("<svg"));
            }
        }
    }
}

#[test]
fn too_wide_range_is_error() {
    let f = one_series(vec![(0.0, -1e308), (1.0, 1e308)], LineStyle::Solid);
    assert!(render_svg(&f).is_err());
    let f = one_series(vec![(-f64::MAX, 0.0), (f64::MAX, 1.0)], LineStyle::Solid);
    assert!(render_svg(&f).is_err());
}

#[test]
fn odd_panels_never_panic() {
    let crowded = Panel {
        series: (0..40)
            .map(|i| {
                Series::new(
                    format!("series number {i}"),
                    wave(f64::sin),
                    LineStyle::Solid,
                )
            })
            .collect(),
        hlines: vec![
            HLine {
                label: "".into(),
                y: 0.0,
            },
            HLine {
                label: "nan".into(),
                y: f64::NAN,
            },
        ],
        vlines: (0..20)
            .map(|i| VLine {
                label: format!("event {i} with a long name"),
                x: i as f64 * 0.1,
            })
            .chain([VLine {
                label: "inf".into(),
                x: f64::INFINITY,
            }])
            .collect(),
        ..Panel::default()
    };
    let only_refs = Panel {
        hlines: vec![HLine {
            label: "h".into(),
            y: 1.0,
        }],
        vlines: vec![VLine {
            label: "v".into(),
            x: -1.0,
        }],
        ..Panel::default()
    };
    let long_label = Panel {
        series: vec![Series::new(
            "x".repeat(500),
            vec![(0.0, 0.0), (1.0, 1.0)],
            LineStyle::Dotted,
        )],
        vlines: vec![VLine {
            label: "y".repeat(500),
            x: 1.0,
        }],
        ..Panel::default()
    };
    let mut f = Figure::new("")
        .panel(Panel::default())
        .panel(crowded)
        .panel(only_refs)
        .panel(long_label);
    f.columns = 3;
    for (w, h) in [
        (MIN_PANEL_WIDTH, MIN_PANEL_HEIGHT),
        (800, 320),
        (3000, 2000),
    ] {
        f.panel_width = w;
        f.panel_height = h;
        let svg = render_svg(&f).unwrap();
        assert!(svg.starts_with("<svg"));
    }
}

#[test]
fn long_legend_entries_are_wrapped_not_cut() {
    let long = "physical lower bound on the peak tension of the optimal law: 34.61 N";
    let fig = Figure::new("t").panel(Panel {
        series: vec![Series::new("T", wave(f64::sin), LineStyle::Solid)],
        hlines: vec![HLine {
            label: long.into(),
            y: 0.5,
        }],
        ..Panel::default()
    });
    let svg = render_svg(&fig).unwrap();
    assert!(!svg.contains('…'));
    // Every word of the label is written, in order, over one or more lines.
    let texts: Vec<&str> = svg
        .split("<text")
        .skip(1)
        .filter_map(|p| p.split('>').nth(1))
        .map(|b| b.trim_end_matches("</text").trim())
        .collect();
    let joined = texts.join(" ");
    assert!(joined.contains(long), "{joined}");
    assert!(texts
        .iter()
        .all(|t| t.chars().count() < long.chars().count()));
}

#[test]
fn wrap_keeps_every_character() {
    for text in ["", "a", "one two three four five six", &"x".repeat(50)] {
        let lines = wrap(text, 60.0, 12.0);
        assert!(!lines.is_empty());
        assert_eq!(lines.join(" ").replace(' ', ""), text.replace(' ', ""));
        assert!(lines
            .iter()
            .all(|l| l.chars().count() <= (60.0 / (CHAR_EM * 12.0)) as usize));
    }
}

#[test]
fn markers_widen_the_x_range_and_viewbox_is_fine() {
    let f = one_series(vec![(0.0, 1.0), (1.0, 2.0)], LineStyle::Markers);
    let plan = plan_panel(&f.panels[0], 800.0).unwrap();
    assert!(plan.xa.lo < 0.0 && plan.xa.hi > 1.0);
    let svg = render_svg(&f).unwrap();
    let expect = format!(
        "<svg width=\"800\" height=\"{}\" viewBox=\"0 0 {} ",
        svg.split('"').nth(3).unwrap(),
        800 * SCALE
    );
    assert!(svg.starts_with(&expect), "{}", &svg[..80]);
}

#[test]
fn tick_format() {
    assert_eq!(format_tick(0.5, 2.0, 1.0), "0.5");
    assert_eq!(format_tick(-1e-17, 2.0, 1.0), "0.0");
    assert_eq!(format_tick(20000.0, 2e4, 2e4), "20000");
    assert_eq!(format_tick(1.5e6, 2e6, 2e6), "1.5e6");
    assert_eq!(format_tick(f64::NAN, 1.0, 1.0), "");
}
