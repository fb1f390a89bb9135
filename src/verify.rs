//! `tether-opt verify`: check a law over the whole manoeuvre (exact extrema, not samples) and
//! exit 0 when every requirement holds, 1 naming the first violated one, 2 for invalid input.

use serde::Deserialize;
use serde_json::{json, Value};
use tether_optim::ElasticSettings;
use tether_optim::{OptimiseSettings, Requirements};
use tether_sim::{LawSpec, SystemParams};

use crate::config::{parse, read_source, section, Config, SystemConfig, SystemSection};
use crate::elastic::is_viscoelastic;
use crate::exit::Exit;
use crate::output::{self, Output};
use crate::solve::optim_exit;

/// The parts of a `solve` result that `verify` reads (the file is written by `solve`, so other
/// keys are ignored rather than rejected).
#[derive(Debug, Deserialize)]
struct SolveResult {
    /// The optimised system (its `thrust_n` is the solution's thrust).
    system: SystemConfig,
    /// The law; `null` when the solve found none.
    law: Option<LawSpec>,
    /// The settings the law was optimised for: its limits are the requirements (an
    /// [`OptimiseSettings`] or, with `model: viscoelastic`, an `ElasticSettings`).
    #[serde(default)]
    optimise: Option<Value>,
    /// The solve's status.
    status: String,
    /// The solution's thrust (N); `system.thrust_n` must agree with it.
    thrust_n: Option<f64>,
}

/// What to verify: the system (with its thrust), the law, the requirements.
struct Target {
    system: SystemParams,
    law: LawSpec,
    check: Check,
}

/// The requirements, rigid (exact extrema of the closed form) or viscoelastic (scenarios).
enum Check {
    Rigid {
        requirements: Requirements,
        /// Where the requirements came from, for messages.
        origin: &'static str,
    },
    Scenarios {
        settings: Box<ElasticSettings>,
        /// Where the law was written (`law` or `optimise.law`), for error paths.
        law_path: &'static str,
    },
}

fn from_result(name: &str, text: &str) -> Result<Target, Exit> {
    let r: SolveResult = parse(text, name)?;
    let Some(law) = r.law else {
        return Err(Exit::input(format!(
            "{name}: law: the result has no law (status {}): nothing to verify",
            r.status
        )));
    };
    let system = r
        .system
        .params()
        .map_err(|e| Exit::input(format!("{name}: {e}")))?;
    // `solve` writes the thrust twice (top level and `system`); a hand edit of one of them
    // must not go unnoticed: which one was meant cannot be guessed.
    if let Some(f) = r.thrust_n {
        if (f - system.thrust_n).abs() > 1e-12 * f.abs().max(1.0) {
            return Err(Exit::input(format!(
                "{name}: thrust_n: {f} disagrees with system.thrust_n = {}; set both to the \
                 thrust to verify",
                system.thrust_n
            )));
        }
    }
    if is_viscoelastic(r.optimise.as_ref()) {
        let s: ElasticSettings = section(r.optimise.as_ref(), "optimise", name)?;
        return Ok(Target {
            system,
            law,
            check: Check::Scenarios {
                settings: Box::new(s),
                law_path: "law",
            },
        });
    }
    let o: OptimiseSettings = section(r.optimise.as_ref(), "optimise", name)?;
    Ok(Target {
        system,
        law,
        check: Check::Rigid {
            requirements: Requirements {
                min_tension_n: o.min_tension_n,
                reel_in_only: o.reel_in_only,
                max_reel_speed_mps: o.max_reel_speed_mps,
                max_reel_accel_mps2: o.max_reel_accel_mps2,
            },
            origin: "the solve result's optimise section",
        },
    })
}

fn from_config(name: &str, text: &str) -> Result<Target, Exit> {
    let cfg: Config = parse(text, name)?;
    let system = cfg
        .system
        .params()
        .map_err(|e| Exit::input(format!("{name}: {e}")))?;
    if is_viscoelastic(cfg.optimise.as_ref()) {
        let (system, s) = crate::elastic::settings(name, &cfg)?;
        // The config's law, else the one its optimise section names (a min_thrust config).
        let (law, from_optimise) = match (&cfg.law, &s.law) {
            (Some(l), _) => (l.clone(), false),
            (None, Some(l)) => (l.clone(), true),
            (None, None) => {
                return Err(Exit::input(format!(
                    "{name}: law: missing: verify needs the law to check (a `law` section, or \
                     `optimise.law`)"
                )))
            }
        };
        return Ok(Target {
            system,
            law,
            check: Check::Scenarios {
                settings: Box::new(s),
                law_path: if from_optimise { "optimise.law" } else { "law" },
            },
        });
    }
    let requirements: Requirements = section(cfg.verify.as_ref(), "verify", name)?;
    let Some(law) = cfg.law.clone() else {
        return Err(Exit::input(format!(
            "{name}: law: missing: verify needs the law to check"
        )));
    };
    if !law.is_series() {
        return Err(Exit::input(format!(
            "{name}: law.family: verify checks {} against the rigid tether only for \
             cosine-series laws; give an optimise section with \"model\": \"viscoelastic\" \
             and scenarios to check it against the elastic tether",
            law.family_name()
        )));
    }
    Ok(Target {
        system,
        law,
        check: Check::Rigid {
            requirements,
            origin: if cfg.verify.is_some() {
                "the config's verify section"
            } else {
                "the defaults (no verify section): T(t) > 0, no collision, boundary conditions"
            },
        },
    })
}

/// Runs `verify` on `file` and returns the exit code.
pub fn run(file: &str, out: Option<String>) -> anyhow::Result<u8> {
    let name = if file == "-" { "stdin" } else { file }.to_string();
    let text = read_source(file)?;
    let value: Value = parse(&text, &name)?;
    let target = if value.get("status").is_some() {
        from_result(&name, &text)?
    } else {
        from_config(&name, &text)?
    };
    let (requirements, origin) = match target.check {
        Check::Scenarios { settings, law_path } => {
            return crate::elastic::verify(
                &name,
                &target.system,
                &target.law,
                &settings,
                law_path,
                out,
            );
        }
        Check::Rigid {
            requirements,
            origin,
        } => (requirements, origin),
    };
    let v = tether_optim::verify(&target.system, &target.law, &requirements).map_err(|e| {
        let x = optim_exit(&name, e);
        let message = x.message.replacen(
            &format!("{name}: requirements."),
            &format!("{name}: verify."),
            1,
        );
        Exit { message, ..x }
    })?;
    let doc = json!({
        "config": name,
        "ok": v.ok,
        "requirements": requirements,
        "requirements_from": origin,
        "thrust_n": target.system.thrust_n,
        "law": target.law,
        "first_violation": v.first_violation,
        "checks": v.checks,
    });
    output::write_all(&[Output {
        path: out.unwrap_or_else(|| "-".into()),
        contents: output::json(&doc)?,
    }])?;
    match &v.first_violation {
        None => {
            eprintln!(
                "tether-opt: {name}: verified: all {} requirements hold on [0, t_k]",
                v.checks.len()
            );
            Ok(0)
        }
        Some(c) => {
            let at = c.first_failure_s.unwrap_or(c.time_s);
            eprintln!(
                "tether-opt: {name}: FAILED: {} — first fails at t = {at:.6} s; worst value {:.6} \
                 at t = {:.6} s (limit {})",
                c.requirement, c.value, c.time_s, c.limit
            );
            Ok(crate::exit::FAILED)
        }
    }
}
