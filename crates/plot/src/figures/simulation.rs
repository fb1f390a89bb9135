//! The `simulate` figure (one run, or several overlaid) and the capture-scenario figure of a
//! viscoelastic `solve`.

use tether_api::{EventKind, Model, Sample, ScenarioRuns, SimResult, SimulateResponse};

use super::format::{at_time, newtons, num, stem, time_list};
use crate::engine::{render_svg, Figure, HLine, LineStyle, Marker, Panel, Series, Span, VLine};
use crate::error::PlotError;

const STYLES: [LineStyle; 3] = [LineStyle::Solid, LineStyle::Dotted, LineStyle::Dashed];

/// How the runs of an overlay are told apart: their names, colours and what the top panel
/// draws.
struct Overlay {
    names: Vec<String>,
    many: bool,
    rigid: bool,
}

impl Overlay {
    fn of(runs: &[&SimulateResponse]) -> Self {
        Self {
            names: runs.iter().map(|r| stem(&r.config)).collect(),
            many: runs.len() > 1,
            rigid: runs.iter().all(|r| r.summary.model == Model::Rigid),
        }
    }
    /// `what`, followed by the run's name when several runs are overlaid.
    fn tag(&self, i: usize, what: &str) -> String {
        if self.many {
            format!("{what} ({})", self.names[i])
        } else {
            what.to_string()
        }
    }
    /// Single run: the paper's black x1 and red x2; overlays: one colour per run.
    fn run_color(&self, i: usize) -> usize {
        if self.many {
            i
        } else {
            0
        }
    }
    fn other_color(&self, i: usize) -> usize {
        if self.many {
            i
        } else {
            2
        }
    }
    /// The value the top panel draws: L (rigid) or x1 (viscoelastic).
    fn top_value(&self, s: &Sample) -> f64 {
        if self.rigid {
            s.length_m
        } else {
            s.tug_position_m
        }
    }
}

/// The marks of every run: collision lines and rings, docking rings, slack spans, extrema.
#[derive(Default)]
struct Marks {
    vlines: Vec<VLine>,
    top_markers: Vec<Marker>,
    spans: Vec<Span>,
    extrema: Vec<Marker>,
}

fn collision_times(events: &[tether_api::Event]) -> Vec<f64> {
    events
        .iter()
        .filter(|e| e.kind == EventKind::Collision)
        .map(|e| e.time_s)
        .collect()
}

fn marks(runs: &[&SimulateResponse], o: &Overlay) -> Marks {
    let mut m = Marks::default();
    for (i, r) in runs.iter().enumerate() {
        let collisions = collision_times(&r.events);
        // The rings of a run's collisions share one legend entry listing their times.
        let what = if collisions.len() == 1 {
            "collision at"
        } else {
            "collisions at"
        };
        let listed = o.tag(i, &format!("{what} {}", time_list(&collisions)));
        for (j, &t) in collisions.iter().enumerate() {
            m.vlines.push(VLine {
                label: String::new(),
                x: t,
            });
            m.top_markers.push(Marker {
                label: if j == 0 {
                    listed.clone()
                } else {
                    String::new()
                },
                x: t,
                y: at_time(&r.trajectory, t, |s| o.top_value(s)),
                color: o.run_color(i),
                in_legend: true,
            });
        }
        let s = &r.summary;
        if let Some(d) = &s.docking {
            let docked = format!(
                "docked {:.2} s, {} m/s",
                d.time_s,
                num(d.relative_speed_mps, 3)
            );
            m.top_markers.push(Marker {
                label: o.tag(i, &docked),
                x: d.time_s,
                y: at_time(&r.trajectory, d.time_s, |s| o.top_value(s)),
                color: o.run_color(i),
                // More than two runs dock close together: list them rather than crowd the corner.
                in_legend: runs.len() > 2,
            });
        }
        for iv in &s.slack_intervals {
            m.spans.push(Span {
                label: o.tag(i, if o.rigid { "T < 0 needed" } else { "slack" }),
                start: iv[0],
                end: iv[1],
                color: if o.many { i } else { 5 },
            });
        }
        let extremum = |what: &str, value: f64, time: f64| Marker {
            label: o.tag(i, &format!("{what} {} at {time:.2} s", newtons(value))),
            x: time,
            y: value,
            color: o.run_color(i),
            in_legend: false,
        };
        m.extrema
            .push(extremum("peak", s.peak_tension_n, s.peak_tension_time_s));
        m.extrema
            .push(extremum("min", s.min_tension_n, s.min_tension_time_s));
    }
    m
}

/// The title (with F and x1(0) when every run shares them) and, for what differs, a legend
/// note per run.
fn title_and_notes(runs: &[&SimulateResponse], o: &Overlay) -> (String, Vec<String>) {
    let model = if o.rigid {
        "rigid tether"
    } else {
        "viscoelastic tether"
    };
    let thrust = |r: &SimulateResponse| r.input.system.thrust_n;
    let x1 = |r: &SimulateResponse| r.input.initial_state.tug_position_m;
    let same = |f: &dyn Fn(&SimulateResponse) -> f64| runs.windows(2).all(|w| f(w[0]) == f(w[1]));
    let mut title = format!("tether-opt simulate: {model}");
    let (mut per_run_f, mut per_run_x1) = (false, false);
    if let Some(first) = runs.first() {
        if same(&thrust) {
            title.push_str(&format!(", F = {} N", num(thrust(first), 3)));
        } else {
            per_run_f = true;
        }
        if same(&x1) {
            title.push_str(&format!(", x1(0) = {} m", num(x1(first), 3)));
        } else {
            per_run_x1 = true;
        }
    }
    let mut notes = Vec::new();
    if per_run_f || per_run_x1 {
        for (i, r) in runs.iter().enumerate() {
            let mut parts = Vec::new();
            if per_run_f {
                parts.push(format!("F = {} N", num(thrust(r), 3)));
            }
            if per_run_x1 {
                parts.push(format!("x1(0) = {} m", num(x1(r), 3)));
            }
            notes.push(format!("{}: {}", o.names[i], parts.join(", ")));
        }
    }
    (title, notes)
}

/// One series per run of `f` against t.
fn per_run(
    runs: &[&SimulateResponse],
    o: &Overlay,
    what: &str,
    f: &dyn Fn(&Sample) -> f64,
    style: &dyn Fn(usize) -> LineStyle,
    color: &dyn Fn(usize) -> usize,
) -> Vec<Series> {
    runs.iter()
        .enumerate()
        .map(|(i, r)| {
            Series::new(
                o.tag(i, what),
                r.trajectory.iter().map(|s| (s.time_s, f(s))).collect(),
                style(i),
            )
            .with_color(color(i))
        })
        .collect()
}

/// The figure that fits a set of simulation runs (one per config, overlaid): with the rigid
/// model, L and T against t (the paper's Figs. 2–3, tension by eq. (10)); with the viscoelastic
/// model, x1 and x2 against t (Figs. 4–5, eqs. (24)–(26)) with the tension below.
///
/// The title carries F and x1(0) (per run in a legend note when the runs differ). Each run has
/// its own colour. On the tension panel the peak and the minimum tension of each run are marked
/// with their values and times, taken from the run's summary (located extrema, not the output
/// samples), and its slack intervals are shaded. Collisions are thin grey vertical lines with a
/// ring where the bodies meet, their times listed in the legend; docking is a ring, labelled
/// (in the legend when more than two runs are overlaid).
pub fn simulation(runs: &[&SimulateResponse]) -> Figure {
    let o = Overlay::of(runs);
    let m = marks(runs, &o);
    let (title, notes) = title_and_notes(runs, &o);
    let t_style = |i: usize| STYLES[i % STYLES.len()];
    let run_color = |i: usize| o.run_color(i);
    let mut tension_series = per_run(runs, &o, "T", &|s| s.tension_n, &t_style, &run_color);
    tension_series.extend(measured_tension(runs, &o));
    let tension = Panel {
        title: if o.rigid {
            "Tension force T(t), rigid tether (eq. 10)".into()
        } else {
            "Tether tension T(t)".into()
        },
        x_label: "t, s".into(),
        y_label: "tension T, N".into(),
        series: tension_series,
        hlines: vec![HLine {
            label: "T = 0".into(),
            y: 0.0,
        }],
        vlines: m.vlines.clone(),
        spans: m.spans,
        markers: m.extrema,
        notes: Vec::new(),
    };
    let (top_title, y_label, series) = if o.rigid {
        (
            "Tether length control law L(t)",
            "length L, m",
            per_run(runs, &o, "L", &|s| s.length_m, &t_style, &run_color),
        )
    } else {
        let solid = |_| LineStyle::Solid;
        let dashed = |_| LineStyle::Dashed;
        let mut pos = per_run(
            runs,
            &o,
            "x1 (tug)",
            &|s| s.tug_position_m,
            &solid,
            &run_color,
        );
        pos.extend(per_run(
            runs,
            &o,
            "x2 (debris)",
            &|s| s.debris_position_m,
            &dashed,
            &|i| o.other_color(i),
        ));
        (
            "Coordinates x1 (tug) and x2 (debris)",
            "position x1, x2, m",
            pos,
        )
    };
    let top = Panel {
        title: top_title.into(),
        x_label: "t, s".into(),
        y_label: y_label.into(),
        series,
        vlines: m.vlines,
        markers: m.top_markers,
        notes,
        ..Panel::default()
    };
    let figure = Figure::new(title).panel(top).panel(tension);
    match payout_panel(runs, &o) {
        Some(p) => figure.panel(p),
        None => figure,
    }
}

/// The measured tension of each feedback run, at its controller's samples.
fn measured_tension(runs: &[&SimulateResponse], o: &Overlay) -> Vec<Series> {
    runs.iter()
        .enumerate()
        .filter_map(|(i, r)| {
            let c = r.control.as_ref()?;
            let points = c.samples.iter().map(|k| (k.time_s, k.measured_tension_n));
            Some(
                Series::new(o.tag(i, "T measured"), points.collect(), LineStyle::Dotted)
                    .with_color(o.other_color(i) + 1),
            )
        })
        .collect()
}

/// For feedback runs: the winch's rate command against its actual payout rate.
fn payout_panel(runs: &[&SimulateResponse], o: &Overlay) -> Option<Panel> {
    let mut series = Vec::new();
    for (i, r) in runs.iter().enumerate() {
        let Some(c) = &r.control else { continue };
        let at = |f: fn(&tether_api::ControlSample) -> f64| -> Vec<(f64, f64)> {
            c.samples.iter().map(|k| (k.time_s, f(k))).collect()
        };
        series.push(
            Series::new(
                o.tag(i, "commanded u"),
                at(|k| k.command_mps),
                LineStyle::Dashed,
            )
            .with_color(o.other_color(i) + 1),
        );
        series.push(
            Series::new(
                o.tag(i, "payout w"),
                at(|k| k.payout_rate_mps),
                LineStyle::Solid,
            )
            .with_color(o.run_color(i)),
        );
    }
    if series.is_empty() {
        return None;
    }
    Some(Panel {
        title: "Winch: commanded rate u and payout rate w = dL/dt".into(),
        x_label: "t, s".into(),
        y_label: "rate, m/s".into(),
        series,
        hlines: vec![HLine {
            label: "w = 0".into(),
            y: 0.0,
        }],
        ..Panel::default()
    })
}

/// [`simulation`] as SVG text.
pub fn simulation_svg(runs: &[&SimulateResponse]) -> Result<String, PlotError> {
    render_svg(&simulation(runs))
}

/// The capture-scenario figure of a viscoelastic `solve`/`verify`: one panel per scenario
/// (its runs per tension form, from [`tether_api::scenario_runs`]), the separation x1 − x2 of
/// every form, the commanded length L of the first, the contact line x1 − x2 = 0, and
/// collisions as rings on the separation curve with their times in the legend.
pub fn scenarios(title: &str, panels: &[ScenarioRuns]) -> Figure {
    let mut fig = Figure::new(title);
    fig.columns = 2;
    fig.panel_width = 560;
    fig.panel_height = 300;
    for sc in panels {
        let mut panel = Panel {
            title: format!(
                "scenario {}: x1(0) = {} m",
                sc.name,
                num(sc.tug_position_m, 3)
            ),
            x_label: "t, s".into(),
            y_label: "separation x1 − x2 and L, m".into(),
            hlines: vec![HLine {
                label: "contact (x1 = x2)".into(),
                y: 0.0,
            }],
            ..Panel::default()
        };
        for (k, (form, r)) in sc.runs.iter().enumerate() {
            scenario_run(&mut panel, k, form.name(), r);
        }
        fig = fig.panel(panel);
    }
    fig
}

/// The separation of one run (the `k`-th form), with the commanded L for the first form and
/// its collisions.
fn scenario_run(panel: &mut Panel, k: usize, form: &str, r: &SimResult) {
    let sep = |s: &Sample| s.tug_position_m - s.debris_position_m;
    panel.series.push(
        Series::new(
            format!("x1 − x2 ({form})"),
            r.trajectory.iter().map(|s| (s.time_s, sep(s))).collect(),
            if k == 0 {
                LineStyle::Solid
            } else {
                LineStyle::Dotted
            },
        )
        .with_color(k),
    );
    if k == 0 {
        panel.series.push(
            Series::new(
                "L (commanded)",
                r.trajectory
                    .iter()
                    .map(|s| (s.time_s, s.length_m))
                    .collect(),
                LineStyle::Dashed,
            )
            .with_color(2),
        );
    }
    let collisions = collision_times(&r.events);
    let listed = format!("collisions at {} ({form})", time_list(&collisions));
    for (j, &t) in collisions.iter().enumerate() {
        panel.vlines.push(VLine {
            label: String::new(),
            x: t,
        });
        panel.markers.push(Marker {
            label: if j == 0 {
                listed.clone()
            } else {
                String::new()
            },
            x: t,
            y: at_time(&r.trajectory, t, sep),
            color: k,
            in_legend: true,
        });
    }
}
