//! The viscoelastic side of `solve` and `verify` (`"optimise": {"model": "viscoelastic", …}`):
//! the thrust threshold of a given law, the winch-limited feedforward design, and the check of
//! a law against capture scenarios, with one figure panel per scenario.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde_json::{json, Value};
use tether_optim::{first_violation, ElasticObjective, ElasticProblem, ElasticSettings};

use tether_sim::{LawSpec, LengthLaw, SimResult, SystemParams};

use crate::config::{section, Config, SystemSection};
use crate::exit::Exit;
use crate::output::{self, Output};
use crate::plot::{Figure, HLine, LineStyle, Panel, Series, VLine};
use crate::solve::{optim_exit, status_exit};

/// Whether a raw `optimise` section asks for the viscoelastic model.
pub fn is_viscoelastic(optimise: Option<&Value>) -> bool {
    optimise
        .and_then(|v| v.get("model"))
        .and_then(Value::as_str)
        == Some("viscoelastic")
}

/// The system (its thrust as written) and the validated `optimise` section.
pub fn settings(name: &str, cfg: &Config) -> Result<(SystemParams, ElasticSettings), Exit> {
    let system = cfg
        .system
        .params()
        .map_err(|e| Exit::input(format!("{name}: {e}")))?;
    let s: ElasticSettings = section(cfg.optimise.as_ref(), "optimise", name)?;
    let problem = ElasticProblem {
        system,
        settings: s,
    };
    problem.validate().map_err(|e| optim_exit(name, e))?;
    Ok((problem.system, problem.settings))
}

/// An indicatif bar as the libraries' progress observer: position/length and the last line.
pub struct Bar<'a>(pub &'a ProgressBar);

impl tether_optim::Observer for Bar<'_> {
    fn progress(&self, done: u64, total: u64) {
        self.0.set_length(total);
        self.0.set_position(done);
    }

    fn message(&self, text: &str) {
        self.0.set_message(text.to_string());
    }
}

fn spinner() -> ProgressBar {
    let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr());
    if let Ok(style) = ProgressStyle::with_template("{spinner} {elapsed} {pos}/{len} {msg}") {
        bar.set_style(style);
    }
    bar
}

/// One panel per scenario: the separation x1 − x2 under each tension form and the commanded
/// length L, with collisions marked, re-simulated at `thrust` with the settings' integrator.
fn scenario_figure(
    title: &str,
    system: &SystemParams,
    law: &LawSpec,
    thrust: f64,
    s: &ElasticSettings,
) -> Result<Figure, Exit> {
    let base = system.with_thrust(thrust);
    let set = s.sim_settings();
    let mut fig = Figure::new(title);
    fig.columns = 2;
    fig.panel_width = 560;
    fig.panel_height = 300;
    for sc in s.scenario_list(system) {
        let p = sc.system(&base);
        let init = sc.initial_state();
        let built = LengthLaw::build(law, &p, &init)
            .map_err(|e| Exit::failed(format!("plot: scenario {}: {e}", sc.name)))?;
        let mut panel = Panel {
            title: format!("scenario {}: x1(0) = {} m", sc.name, sc.tug_position_m),
            x_label: "t, s".into(),
            y_label: "m".into(),
            hlines: vec![HLine {
                label: "contact".into(),
                y: 0.0,
            }],
            ..Panel::default()
        };
        for (k, form) in s.tension.list().into_iter().enumerate() {
            let r: SimResult = tether_sim::simulate(&p, form, &built, &init, &set)
                .map_err(|e| Exit::failed(format!("plot: scenario {}: {e}", sc.name)))?;
            let style = if k == 0 {
                LineStyle::Solid
            } else {
                LineStyle::Dotted
            };
            panel.series.push(Series::new(
                format!("x1 - x2 ({})", form.name()),
                r.trajectory
                    .iter()
                    .map(|x| (x.time_s, x.tug_position_m - x.debris_position_m))
                    .collect(),
                style,
            ));
            if k == 0 {
                panel.series.push(Series::new(
                    "L (commanded)",
                    r.trajectory
                        .iter()
                        .map(|x| (x.time_s, x.length_m))
                        .collect(),
                    LineStyle::Dashed,
                ));
            }
            for e in r
                .events
                .iter()
                .filter(|e| e.kind == tether_sim::EventKind::Collision)
            {
                panel.vlines.push(VLine {
                    label: format!("collision {:.1} s ({})", e.time_s, form.name()),
                    x: e.time_s,
                });
            }
        }
        fig = fig.panel(panel);
    }
    Ok(fig)
}

/// `solve` with `optimise.model = viscoelastic`: `min_thrust` (the threshold of the given
/// law) or `peak_tension` (a feedforward design). Returns the exit code.
pub fn solve(
    name: &str,
    cfg: &Config,
    out: Option<String>,
    plot: Option<String>,
) -> anyhow::Result<u8> {
    let (system, s) = settings(name, cfg)?;
    let bar = spinner();
    let progress = Bar(&bar);
    let (mut doc, status, message, law, thrust) = match s.objective {
        ElasticObjective::MinThrust => {
            let Some(law) = s.law.clone() else {
                return Err(Exit::input(format!(
                    "{name}: optimise.law: min_thrust needs the law whose threshold is sought"
                ))
                .into());
            };
            let problem = ElasticProblem {
                system,
                settings: s.clone(),
            };
            // The law argument is the section's own `optimise.law`.
            let t = tether_optim::min_thrust(&problem, &law, &progress).map_err(|e| {
                let law_error = e
                    .field()
                    .is_some_and(|f| f.starts_with(&tether_sim::FieldPath::root().key("law")));
                optim_exit(name, if law_error { e.within("optimise") } else { e })
            })?;
            let mut doc = serde_json::to_value(&t).unwrap_or(Value::Null);
            if let Value::Object(m) = &mut doc {
                m.insert("law".into(), json!(law));
            }
            (doc, t.status, t.message.clone(), Some(law), t.thrust_n)
        }
        ElasticObjective::PeakTension => {
            let problem = ElasticProblem {
                system,
                settings: s.clone(),
            };
            let d = tether_optim::design(&problem, &progress).map_err(|e| optim_exit(name, e))?;
            let doc = serde_json::to_value(&d).unwrap_or(Value::Null);
            (doc, d.status, d.message.clone(), d.law.clone(), d.thrust_n)
        }
        other => {
            return Err(Exit::input(format!(
                "{name}: optimise.objective: {:?} is not supported by this CLI",
                other.name()
            ))
            .into())
        }
    };
    bar.finish_and_clear();
    let mut sys_out = cfg.system;
    if let Some(f) = thrust {
        sys_out.thrust_n = f;
    }
    if let Value::Object(m) = &mut doc {
        m.insert("config".into(), json!(name));
        m.insert("system".into(), json!(sys_out));
        m.insert("optimise".into(), json!(s));
    }
    let mut outputs = vec![Output {
        path: out.unwrap_or_else(|| "-".into()),
        contents: output::json(&doc)?,
    }];
    if let Some(path) = plot {
        let fig = match (&law, thrust) {
            (Some(law), Some(f)) => scenario_figure(
                &format!("tether-opt solve: {} at F = {f:.2} N", s.objective.name()),
                &system,
                law,
                f,
                &s,
            )?,
            _ => Figure::new(format!(
                "tether-opt solve: no design ({})",
                message.clone().unwrap_or_default()
            )),
        };
        let svg = crate::plot::render_svg(&fig).map_err(|e| Exit::failed(e.to_string()))?;
        outputs.push(Output {
            path,
            contents: svg,
        });
    }
    output::write_all(&outputs)?;
    Ok(status_exit(name, status, message.as_deref()))
}

/// `verify` against scenarios: every scenario × form simulated at `system.thrust_n`; exit 0
/// when all pass, 1 naming the first failure (scenario, form, requirement, time).
pub fn verify(
    name: &str,
    system: &SystemParams,
    law: &LawSpec,
    s: &ElasticSettings,
    law_path: &str,
    out: Option<String>,
) -> anyhow::Result<u8> {
    let problem = ElasticProblem {
        system: *system,
        settings: s.clone(),
    };
    let outcomes = tether_optim::evaluate(&problem, law, &tether_optim::Silent).map_err(|e| {
        let x = optim_exit(name, e);
        // The library names the law `law.…`; say where it was written.
        let message =
            x.message
                .replacen(&format!("{name}: law"), &format!("{name}: {law_path}"), 1);
        Exit { message, ..x }
    })?;
    let first = first_violation(&outcomes);
    let doc = json!({
        "config": name,
        "ok": first.is_none(),
        "model": "viscoelastic",
        "thrust_n": system.thrust_n,
        "law": law,
        "first_violation": first.map(|(o, v)| json!({
            "scenario": o.scenario,
            "tension": o.tension,
            "requirement": v.requirement.name(),
            "time_s": v.time_s,
            "value": v.value,
            "limit": v.limit,
            "message": v.message,
        })),
        "scenarios": outcomes,
    });
    output::write_all(&[Output {
        path: out.unwrap_or_else(|| "-".into()),
        contents: output::json(&doc)?,
    }])?;
    match first {
        None => {
            eprintln!(
                "tether-opt: {name}: verified: {} scenario runs pass every requirement at F = {} N",
                outcomes.len(),
                system.thrust_n
            );
            Ok(0)
        }
        Some((o, v)) => {
            eprintln!(
                "tether-opt: {name}: FAILED: scenario {} under {}: {} (requirement {})",
                o.scenario,
                o.tension.name(),
                v.message,
                v.requirement.name(),
            );
            Ok(crate::exit::FAILED)
        }
    }
}
