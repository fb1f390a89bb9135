//! The `verify` operation: a law checked over the whole manoeuvre against requirements —
//! exact extrema of the rigid closed form, or every capture scenario × tension form on the
//! viscoelastic tether. A config's `verify` section or a `solve` result's `optimise` section
//! says what is required.

use schemars::JsonSchema;
use serde::Serialize;
use tether_optim::robust::PosterioriCheck;
use tether_optim::{
    first_violation, Check, CheckKind, ElasticProblem, Input, MassBox, Observer, Requirements,
    ScenarioOutcome, Status,
};
use tether_sim::{FieldPath, LawSpec, SystemParams, TensionForm};

use crate::config::{Document, Optimise, SolveResult};
use crate::error::{ApiError, Result};
use crate::input::{self, optimise_error};
use crate::solve::elastic_problem;
use tether_sim::number;

/// A rigid check: the requirements and the outcome of each.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct RigidReport {
    /// The config's name.
    pub config: String,
    /// Every requirement holds.
    pub ok: bool,
    /// The model the requirements were checked against: `rigid` (exact extrema of eq. (10)).
    pub model: String,
    /// What was required.
    pub requirements: Requirements,
    /// Where the requirements came from.
    pub requirements_from: String,
    /// The thrust of the check (N).
    pub thrust_n: f64,
    /// The law checked.
    pub law: LawSpec,
    /// The earliest failing check (with a box of masses: over its corners).
    pub first_violation: Option<Check>,
    /// Every check, failing ones first (with a box of masses: every corner's, corner by
    /// corner, as listed in `corners`).
    pub checks: Vec<Check>,
    /// The box of masses of a robust rigid result: the requirements are checked at its four
    /// corners, which decide the whole box (docs/robust.md, "The corners decide the whole box").
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mass_box: Option<MassBox>,
    /// The check at each corner of `mass_box` (empty without one).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub corners: Vec<CornerCheck>,
}

/// The requirements checked at one corner of a box of masses.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct CornerCheck {
    /// m1 at this corner (kg).
    pub tug_mass_kg: f64,
    /// m2 at this corner (kg).
    pub debris_mass_kg: f64,
    /// Every requirement holds at this corner.
    pub ok: bool,
    /// The earliest failing check at this corner.
    pub first_violation: Option<Check>,
    /// Every check at this corner, failing ones first.
    pub checks: Vec<Check>,
}

/// The first failure of a scenario check.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct ScenarioViolation {
    /// Scenario name.
    pub scenario: String,
    /// Tension form of the failing run.
    pub tension: TensionForm,
    /// Which requirement.
    pub requirement: String,
    /// When it is first broken (s).
    pub time_s: f64,
    /// The offending value.
    pub value: f64,
    /// The limit it broke.
    pub limit: f64,
    /// In words.
    pub message: String,
}

/// A check over capture scenarios on the viscoelastic tether.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct ScenarioReport {
    /// The config's name.
    pub config: String,
    /// Every scenario × form passes.
    pub ok: bool,
    /// The model: `viscoelastic`.
    pub model: String,
    /// Where the requirements came from.
    pub requirements_from: String,
    /// The thrust of the check (N).
    pub thrust_n: f64,
    /// The law checked.
    pub law: LawSpec,
    /// The earliest failure.
    pub first_violation: Option<ScenarioViolation>,
    /// Every run's outcome.
    pub scenarios: Vec<ScenarioOutcome>,
    /// A robust feedback result's a-posteriori check, re-run on its samples (absent for
    /// other results and configs).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub check: Option<CheckVerdict>,
}

/// A result's stated a-posteriori check against the same samples re-run: the same draws and
/// sensor-noise seeds give the same violations, and the stated Clopper–Pearson bound must be
/// at least the one of the re-run count.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct CheckVerdict {
    /// The stated bound holds and the re-run count is the stated one.
    pub ok: bool,
    /// M, the check's samples.
    pub samples: u64,
    /// Their first stream index.
    pub first_index: u64,
    /// Violations the result states.
    pub stated_violations: u64,
    /// Violations of the re-run.
    pub violations: u64,
    /// Level of the bounds.
    pub confidence: f64,
    /// The upper bound on P(violation) the result states.
    pub stated_upper_bound: f64,
    /// The one-sided Clopper–Pearson bound of the re-run count at `confidence`.
    pub upper_bound: f64,
    /// In words.
    pub message: String,
}

/// The response of `verify`.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
#[serde(untagged)]
pub enum VerifyReport {
    /// Against the rigid tether.
    Rigid(Box<RigidReport>),
    /// Against capture scenarios on the viscoelastic tether.
    Scenarios(Box<ScenarioReport>),
}

impl VerifyReport {
    /// Every requirement holds.
    pub fn ok(&self) -> bool {
        match self {
            Self::Rigid(r) => r.ok,
            Self::Scenarios(s) => s.ok,
        }
    }

    /// The name of the checked document.
    pub fn config(&self) -> &str {
        match self {
            Self::Rigid(r) => &r.config,
            Self::Scenarios(s) => &s.config,
        }
    }

    /// One line per requirement checked: (requirement, passed, message). For scenarios, one
    /// per scenario × form.
    pub fn cases(&self) -> Vec<(String, bool, String)> {
        match self {
            Self::Rigid(r) if !r.corners.is_empty() => r
                .corners
                .iter()
                .flat_map(|k| {
                    let at = corner_name(k);
                    k.checks
                        .iter()
                        .map(move |c| (format!("{} at {at}", c.requirement), c.ok, check_words(c)))
                })
                .collect(),
            Self::Rigid(r) => r
                .checks
                .iter()
                .map(|c| (c.requirement.clone(), c.ok, check_words(c)))
                .collect(),
            Self::Scenarios(s) => s
                .scenarios
                .iter()
                .map(|o| {
                    let name = format!("scenario {} ({})", o.scenario, o.tension.name());
                    match o.first_violation() {
                        None => (name, true, "every requirement holds".into()),
                        Some(v) => (
                            name,
                            false,
                            format!("{} (requirement {})", v.message, v.requirement.name()),
                        ),
                    }
                })
                .chain(
                    s.check
                        .iter()
                        .map(|c| ("a-posteriori check".to_string(), c.ok, c.message.clone())),
                )
                .collect(),
        }
    }

    /// The first failure in words, or `None` when all hold.
    pub fn failure(&self) -> Option<String> {
        match self {
            Self::Rigid(r) => r.first_violation.as_ref().map(|c| {
                let at = r
                    .corners
                    .iter()
                    .find(|k| k.first_violation.as_ref() == Some(c))
                    .map(|k| format!(" at {}", corner_name(k)))
                    .unwrap_or_default();
                format!("{}{at} — {}", c.requirement, check_words(c))
            }),
            Self::Scenarios(s) => match (&s.first_violation, &s.check) {
                (Some(v), _) => Some(format!(
                    "scenario {} under {}: {} (requirement {})",
                    v.scenario,
                    v.tension.name(),
                    v.message,
                    v.requirement
                )),
                (None, Some(c)) if !c.ok => Some(format!("a-posteriori check: {}", c.message)),
                (None, _) => None,
            },
        }
    }
}

/// What a rigid check compared, in words, for a pass or a failure: the quantity with its unit,
/// the limit it was held to and when (the collision check's value is the time L first
/// reaches 0, or t_k when it never does before docking).
fn check_words(c: &Check) -> String {
    let n = number;
    let (v, lim, at) = (n(c.value), n(c.limit), n(c.time_s));
    let from = n(c.first_failure_s.unwrap_or(c.time_s));
    match (c.kind, c.ok) {
        (CheckKind::StartLength, true) => format!("L(0) = {v} m, equal to L0 = {lim} m"),
        (CheckKind::StartLength, false) => format!("L(0) = {v} m, not L0 = {lim} m"),
        (CheckKind::EndLength, true) => format!("L(t_k) = {v} m at t_k = {at} s"),
        (CheckKind::EndLength, false) => format!("L(t_k) = {v} m at t_k = {at} s, not 0"),
        (CheckKind::Tension, true) => {
            format!("the least tension is {v} N at t = {at} s, above T_min = {lim} N")
        }
        (CheckKind::Tension, false) => format!(
            "the tension falls to T_min = {lim} N at t = {from} s; its least value is {v} N at \
             t = {at} s"
        ),
        (CheckKind::Collision, true) => {
            format!("L(t) stays above 0 until docking at t_k = {lim} s")
        }
        (CheckKind::Collision, false) => {
            format!("L(t) reaches 0 at t = {v} s, before docking at t_k = {lim} s")
        }
        (CheckKind::ReelIn, true) => {
            format!("reels in throughout: the largest L̇ is {v} m/s, at t = {at} s")
        }
        (CheckKind::ReelIn, false) => {
            format!("pays out from t = {from} s: L̇ reaches {v} m/s at t = {at} s (limit 0 m/s)")
        }
        (CheckKind::ReelSpeed, true) => {
            format!("the largest |L̇| is {v} m/s at t = {at} s, within the limit {lim} m/s")
        }
        (CheckKind::ReelSpeed, false) => format!(
            "|L̇| exceeds the limit {lim} m/s from t = {from} s; the largest is {v} m/s at \
             t = {at} s"
        ),
        (CheckKind::ReelAccel, true) => {
            format!("the largest |L̈| is {v} m/s² at t = {at} s, within the limit {lim} m/s²")
        }
        (CheckKind::ReelAccel, false) => format!(
            "|L̈| exceeds the limit {lim} m/s² from t = {from} s; the largest is {v} m/s² at \
             t = {at} s"
        ),
        (_, true) => format!("holds: value {v} at t = {at} s (limit {lim})"),
        (_, false) => format!("first fails at t = {from} s; value {v} at t = {at} s (limit {lim})"),
    }
}

/// A corner of a box of masses, named by its masses.
fn corner_name(k: &CornerCheck) -> String {
    format!(
        "corner m1 = {} kg, m2 = {} kg",
        crate::number(k.tug_mass_kg),
        crate::number(k.debris_mass_kg)
    )
}

/// Checks requirements are meaningful for a gate (paths relative to the requirements).
fn check_requirements(r: &Requirements) -> Result<()> {
    if !(r.min_tension_n.is_finite() && r.min_tension_n >= 0.0) {
        return Err(ApiError::invalid(
            "min_tension_n",
            format!(
                "must be finite and >= 0 N (a tether that pushes is slack), got {}",
                r.min_tension_n
            ),
        ));
    }
    Ok(())
}

/// A rigid check of `law`, at `system` or, given a box of masses, at each of its four corners.
fn rigid(
    name: &str,
    system: &SystemParams,
    law: &LawSpec,
    requirements: Requirements,
    section: &str,
    origin: String,
    mass_box: Option<MassBox>,
) -> Result<VerifyReport> {
    check_requirements(&requirements).map_err(|e| e.within(section))?;
    if !law.is_series() {
        return Err(ApiError::invalid(
            "law.family",
            format!(
                "verify checks {} against the rigid tether only for cosine-series laws; give an \
                 optimise section with \"model\": \"viscoelastic\" and scenarios to check it \
                 against the elastic tether",
                law.family_name()
            ),
        ));
    }
    input::law_size(law).map_err(|e| e.within("law"))?;
    let check = |system: &SystemParams| {
        tether_optim::verify(system, law, &requirements).map_err(|e| {
            input::placed(e, |i| match i {
                Some(Input::Requirements) => section.into(),
                other => input::config_place(other, false),
            })
        })
    };
    let mut report = RigidReport {
        config: name.to_string(),
        ok: true,
        model: "rigid".into(),
        requirements: requirements.clone(),
        requirements_from: origin,
        thrust_n: system.thrust_n,
        law: law.clone(),
        first_violation: None,
        checks: Vec::new(),
        mass_box,
        corners: Vec::new(),
    };
    match mass_box {
        None => {
            let v = check(system)?;
            report.ok = v.ok;
            report.first_violation = v.first_violation;
            report.checks = v.checks;
        }
        Some(b) => {
            b.validate()
                .map_err(|e| ApiError::from(e).within("mass_box"))?;
            for (m1, m2) in b.corners() {
                let v = check(&SystemParams {
                    tug_mass_kg: m1,
                    debris_mass_kg: m2,
                    ..*system
                })?;
                report.checks.extend(v.checks.iter().cloned());
                report.corners.push(CornerCheck {
                    tug_mass_kg: m1,
                    debris_mass_kg: m2,
                    ok: v.ok,
                    first_violation: v.first_violation,
                    checks: v.checks,
                });
            }
            report.ok = report.corners.iter().all(|k| k.ok);
            report.first_violation = report
                .corners
                .iter()
                .filter_map(|k| k.first_violation.clone())
                .min_by(|a, b| {
                    let at = |c: &Check| c.first_failure_s.unwrap_or(c.time_s);
                    at(a).total_cmp(&at(b))
                });
        }
    }
    crate::finite::checked(VerifyReport::Rigid(Box::new(report)))
}

fn scenarios(
    name: &str,
    problem: &ElasticProblem,
    law: &LawSpec,
    law_path: &str,
    origin: String,
    observer: &dyn Observer,
) -> Result<VerifyReport> {
    input::law_size(law).map_err(|e| e.within(law_path))?;
    let system = &problem.system;
    let outcomes = tether_optim::evaluate(problem, law, observer).map_err(|e| {
        input::placed(e, |i| match i {
            Some(Input::Law) => FieldPath::parse(law_path),
            other => input::config_place(other, false),
        })
    })?;
    let first = first_violation(&outcomes).map(|(o, v)| ScenarioViolation {
        scenario: o.scenario.clone(),
        tension: o.tension,
        requirement: v.requirement.name().to_string(),
        time_s: v.time_s,
        value: v.value,
        limit: v.limit,
        message: v.message.clone(),
    });
    crate::finite::checked(VerifyReport::Scenarios(Box::new(ScenarioReport {
        config: name.to_string(),
        ok: first.is_none(),
        model: "viscoelastic".into(),
        requirements_from: origin,
        thrust_n: system.thrust_n,
        law: law.clone(),
        first_violation: first,
        scenarios: outcomes,
        check: None,
    })))
}

/// Re-runs the a-posteriori check a robust feedback result states (`problem`: its system and
/// `optimise` section) and compares: paths name the result's keys.
fn recheck(
    r: &SolveResult,
    problem: &ElasticProblem,
    law: &LawSpec,
    stated: &PosterioriCheck,
    observer: &dyn Observer,
) -> Result<CheckVerdict> {
    let Some(u) = &r.uncertainty else {
        return Err(ApiError::invalid(
            "uncertainty",
            "missing: a result that states a feedback design's check holds the uncertainty \
             its samples were drawn from",
        ));
    };
    let Some(initial) = &r.initial_state else {
        return Err(ApiError::invalid(
            "initial_state",
            "missing: a result that states a feedback design's check holds the capture state \
             its samples were drawn about",
        ));
    };
    let Some(peak) = r.peak_tension_n else {
        return Err(ApiError::invalid(
            "peak_tension_n",
            "missing: the check's peak cap is the design's largest drawn peak",
        ));
    };
    if stated.confidence != u.check_confidence {
        return Err(ApiError::invalid(
            "check.confidence",
            format!(
                "{} disagrees with uncertainty.check_confidence = {}",
                number(stated.confidence),
                number(u.check_confidence)
            ),
        ));
    }
    let again = tether_optim::robust::rerun_feedback_check(
        problem,
        initial,
        u,
        law,
        problem.system.thrust_n,
        stated.first_index,
        stated.samples,
        peak,
        observer,
    )
    .map_err(|e| optimise_error(e, true))?;
    let (k, m) = (again.violations, again.samples);
    let bound_holds = stated.upper_bound >= again.upper_bound;
    let count_holds = stated.violations == k;
    let words = format!(
        "{k} of {m} re-run samples (indices {}..{}) violate, Clopper–Pearson bound {} at {}",
        stated.first_index,
        stated.first_index + m,
        number(again.upper_bound),
        number(again.confidence)
    );
    let message = match (count_holds, bound_holds) {
        (true, true) => format!(
            "{words}: the stated bound {} holds",
            number(stated.upper_bound)
        ),
        (true, false) => format!(
            "{words}: the stated bound {} is below it",
            number(stated.upper_bound)
        ),
        (false, _) => format!(
            "{words}: the result states {} violations",
            stated.violations
        ),
    };
    Ok(CheckVerdict {
        ok: count_holds && bound_holds,
        samples: m,
        first_index: stated.first_index,
        stated_violations: stated.violations,
        violations: k,
        confidence: again.confidence,
        stated_upper_bound: stated.upper_bound,
        upper_bound: again.upper_bound,
        message,
    })
}

fn from_result(name: &str, r: &SolveResult, observer: &dyn Observer) -> Result<VerifyReport> {
    if r.status != Status::Optimal {
        return Err(ApiError::invalid(
            "status",
            format!(
                "is {}: verify gates on results whose status is \"optimal\"; to check this law \
                 anyway, put it in a config's `law` section",
                serde_json::to_value(r.status).unwrap_or_default()
            ),
        ));
    }
    let Some(law) = &r.law else {
        return Err(ApiError::invalid(
            "law",
            "missing: an optimal result holds its law",
        ));
    };
    let system = input::system(&r.system)?;
    // `solve` writes the thrust twice (top level and `system`); a hand edit of one of them
    // must not go unnoticed: which one was meant cannot be guessed.
    if let Some(f) = r.thrust_n {
        if (f - system.thrust_n).abs() > 1e-12 * f.abs().max(1.0) {
            return Err(ApiError::invalid(
                "thrust_n",
                format!(
                    "{f} disagrees with system.thrust_n = {}; set both to the thrust to verify",
                    system.thrust_n
                ),
            ));
        }
    }
    let Some(optimise) = &r.optimise else {
        return Err(ApiError::invalid(
            "optimise",
            "missing: a result holds the settings it was solved for, and they are the \
             requirements a check uses",
        ));
    };
    match optimise {
        Optimise::Rigid(o) => {
            o.validate().map_err(|e| optimise_error(e, false))?;
            let req = Requirements {
                min_tension_n: o.min_tension_n,
                reel_in_only: o.reel_in_only,
                max_reel_speed_mps: o.max_reel_speed_mps,
                max_reel_accel_mps2: o.max_reel_accel_mps2,
            };
            let origin = match r.mass_box {
                None => {
                    "the result's optimise section, checked against the rigid tether (the \
                         model it was solved for)"
                }
                Some(_) => {
                    "the result's optimise section, checked against the rigid tether at \
                            the four corners of its mass_box (they decide the whole box)"
                }
            };
            rigid(
                name,
                &system,
                law,
                req,
                "optimise",
                origin.into(),
                r.mass_box,
            )
        }
        Optimise::Viscoelastic(_) if r.mass_box.is_some() => Err(ApiError::invalid(
            "mass_box",
            "a box of masses belongs to a rigid result (a viscoelastic robust result lists its \
             drawn parameters instead)",
        )),
        Optimise::Viscoelastic(s) => {
            let cfg = crate::Config {
                system,
                ..crate::Config::default()
            };
            let problem = elastic_problem(&cfg, s)?;
            let mut report = scenarios(
                name,
                &problem,
                law,
                "law",
                "the result's optimise section, checked on the viscoelastic tether in every \
                 scenario × tension form"
                    .into(),
                observer,
            )?;
            // A robust feedback design states its check: re-run it on the same samples.
            if let (Some(stated), true) = (&r.check, crate::solve::is_feedback_design(s)) {
                let verdict = recheck(r, &problem, law, stated, observer)?;
                if let VerifyReport::Scenarios(sr) = &mut report {
                    sr.ok &= verdict.ok;
                    sr.check = Some(verdict);
                }
                report = crate::finite::checked(report)?;
            }
            Ok(report)
        }
    }
}

/// Runs `verify` on a document named `name`: a config (its `law` against its `verify`
/// section, or with a viscoelastic `optimise` section against its scenarios) or a `solve`
/// result (its law against the settings it was solved for).
///
/// ```
/// use tether_api::{verify, Document};
/// let doc = Document::from_bytes(br#"{"law": {"family": "odd_cosine", "coefficients": [0.6, 0.4]}}"#)?;
/// let r = verify("fig3", &doc, &tether_optim::Silent)?;
/// assert!(!r.ok()); // Fig. 3: a1 = 0.6 lets the tension reach zero at 46.32 s
/// # Ok::<(), tether_api::ApiError>(())
/// ```
pub fn verify(name: &str, doc: &Document, observer: &dyn Observer) -> Result<VerifyReport> {
    let cfg = match doc {
        Document::Result(r) => return from_result(name, r, observer),
        Document::Config(c) => c,
    };
    cfg.refuse_law_plan("verify")?;
    let system = input::system(&cfg.system)?;
    if let Some(Optimise::Viscoelastic(s)) = &cfg.optimise {
        let problem = elastic_problem(cfg, s)?;
        // The config's law, else the one its optimise section names (a min_thrust config).
        let (law, law_path) =
            match (&cfg.law, &problem.settings.law) {
                (Some(l), _) => (l.clone(), "law"),
                (None, Some(l)) => (l.clone(), "optimise.law"),
                (None, None) => return Err(ApiError::invalid(
                    "law",
                    "missing: verify needs the law to check (a `law` section, or `optimise.law`)",
                )),
            };
        return scenarios(
            name,
            &problem,
            &law,
            law_path,
            "the config's optimise section, checked on the viscoelastic tether in every \
             scenario × tension form"
                .into(),
            observer,
        );
    }
    let Some(law) = &cfg.law else {
        return Err(ApiError::invalid(
            "law",
            "missing: verify needs the law to check",
        ));
    };
    let (req, origin) = match &cfg.verify {
        Some(r) => (
            r.clone(),
            "the config's verify section, checked against the rigid tether",
        ),
        None => (
            Requirements::default(),
            "the defaults (no verify section): T(t) > 0, no collision, boundary conditions, \
             checked against the rigid tether",
        ),
    };
    rigid(name, &system, law, req, "verify", origin.into(), None)
}
