//! Capture scenarios for the viscoelastic tether (docs/elastic.md): the scenario list,
//! the tension forms, the `optimise` section of a `"model": "viscoelastic"` problem, and
//! [`evaluate`], which simulates a law in every scenario × form (in parallel, collected in input
//! order) and checks the requirements: no collision before docking, docking reached, docking
//! speed, peak tension, taut after a settling time, and the reel limits of the commanded length.
//!
//! ```
//! use tether_optim::{evaluate, ElasticSettings, Forms};
//! use tether_sim::{LawSpec, SystemParams, TensionForm};
//! let mut s = ElasticSettings::default(); // the paper's cases (29) a–d
//! s.tension = Forms::Many(vec![TensionForm::Paper, TensionForm::NoCompression]);
//! let p = tether_optim::ElasticProblem { system: SystemParams::table1(), settings: s };
//! let out = evaluate(&p, &LawSpec::paper_law8(), &tether_optim::Silent)?; // F = 100 N
//! assert_eq!(out.len(), 8);
//! // Fig. 4d: law (8) at 100 N collides in case d, under either form; a–c dock.
//! assert!(out.iter().all(|o| o.ok == (o.scenario != "d")));
//! # Ok::<(), tether_optim::OptimError>(())
//! ```

// One capture state and the system fields it overrides.
mod capture;
// The tension form(s) checked.
mod forms;
// The `optimise` section of a viscoelastic problem.
mod settings;
// The problem: system and settings.
mod problem;
// Requirements, violations and reel extrema of one run.
mod outcome;
// Every scenario × form, in parallel.
mod run;

pub use capture::Scenario;
pub use forms::Forms;
pub use outcome::{
    first_violation, reel_extrema, ReelExtrema, Requirement, ScenarioOutcome, Violation,
    REEL_LIMIT_REL_TOL,
};
pub(crate) use problem::settings_law_path;
pub use problem::ElasticProblem;
pub use run::evaluate;
pub(crate) use run::{evaluate_at, evaluate_candidates};
pub use settings::{
    DesignSettings, ElasticObjective, ElasticSettings, FeedbackDesignSettings, FeedbackObjective,
    MAX_DESIGN_ITERATIONS, MAX_DESIGN_STARTS, MAX_EXTRA_HARMONICS, MAX_FEEDBACK_SCENARIOS,
    MAX_THRESHOLD_CANDIDATES, MIN_THRUST_TOLERANCE_N, OUTPUT_STEP_S,
};

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use tether_sim::{LawSpec, LengthLaw, SystemParams, TensionForm};

    /// Law (8): L = L0/2 (1 + cos ωt), so max |L̇| = L0 ω/2 at t_k/2 and max |L̈| = L0 ω²/2
    /// at t = 0; a three-term law's exact extrema bound a 100,000-point sampling from above and
    /// meet it to the sampling's O(h²) (h = t_k/1e5).
    #[test]
    fn series_reel_extrema_are_exact() {
        let p = SystemParams::table1();
        let (l0, tk) = (p.initial_length_m, p.duration_s);
        let w = std::f64::consts::PI / tk;
        let law8 = LengthLaw::from_spec(&LawSpec::paper_law8(), l0, tk).unwrap();
        let r = reel_extrema(&law8, tk);
        approx::assert_relative_eq!(r.max_speed_mps, l0 * w / 2.0, max_relative = 1e-12);
        approx::assert_relative_eq!(r.max_speed_time_s, tk / 2.0, max_relative = 1e-9);
        approx::assert_relative_eq!(r.max_accel_mps2, l0 * w * w / 2.0, max_relative = 1e-12);
        let spec = LawSpec::OddCosine {
            coefficients: vec![0.8, 0.15, 0.05],
        };
        let law = LengthLaw::from_spec(&spec, l0, tk).unwrap();
        let t_end = 0.7 * tk;
        let r = reel_extrema(&law, t_end);
        let (mut v, mut a) = (0.0_f64, 0.0_f64);
        for i in 0..=100_000 {
            let e = law.eval(t_end * i as f64 / 100_000.0);
            v = v.max(e.ldot.abs());
            a = a.max(e.lddot.abs());
        }
        assert!(r.max_speed_mps >= v * (1.0 - 1e-12) && r.max_accel_mps2 >= a * (1.0 - 1e-12));
        approx::assert_relative_eq!(r.max_speed_mps, v, max_relative = 1e-8);
        approx::assert_relative_eq!(r.max_accel_mps2, a, max_relative = 1e-8);
        assert!(r.max_speed_time_s <= t_end && r.max_accel_time_s <= t_end);
    }

    /// The docking window and the slack allowance: the violation's value is the run's own
    /// |t_dock − t_k| and slack time after the settling time, and the limit decides.
    #[test]
    fn docking_window_and_slack_allowance() {
        let run = |f: &dyn Fn(&mut ElasticSettings)| {
            let mut s = ElasticSettings::default();
            f(&mut s);
            let p = ElasticProblem {
                system: SystemParams::table1(),
                settings: s,
            };
            evaluate(&p, &LawSpec::paper_law8(), &crate::Silent).unwrap()
        };
        let tk = SystemParams::table1().duration_s;
        let base = run(&|_| {});
        // Case b (x1(0) = 17 m) starts slack: its slack after t = 0 is the whole first interval.
        let b = base.iter().find(|o| o.scenario == "b").unwrap();
        let slack: f64 = b
            .slack_intervals
            .iter()
            .map(|[a, e]| e.min(b.docking_time_s.unwrap_or(b.end_time_s)) - a)
            .sum();
        assert!(slack > 0.0, "{b:?}");
        let find = |outs: &[ScenarioOutcome], name: &str, r: Requirement| {
            outs.iter()
                .find(|o| o.scenario == name)
                .unwrap()
                .violations
                .iter()
                .find(|v| v.requirement == r)
                .cloned()
        };
        let taut = run(&|s| s.settle_time_s = Some(0.0));
        let v = find(&taut, "b", Requirement::Taut).unwrap();
        approx::assert_relative_eq!(v.value, slack, max_relative = 1e-12);
        let allowed = run(&|s| {
            s.settle_time_s = Some(0.0);
            s.max_slack_time_s = Some(slack * 1.01);
        });
        assert!(find(&allowed, "b", Requirement::Taut).is_none());
        let short = run(&|s| {
            s.settle_time_s = Some(0.0);
            s.max_slack_time_s = Some(slack * 0.99);
        });
        assert_eq!(
            find(&short, "b", Requirement::Taut).unwrap().limit,
            slack * 0.99
        );
        // Case a docks; a window tighter than its offset from t_k breaks, a wider one holds.
        let a = base.iter().find(|o| o.scenario == "a").unwrap();
        let off = (a.docking_time_s.unwrap() - tk).abs();
        let tight = run(&|s| s.docking_window_s = Some(off * 0.5 + 1e-12));
        let v = find(&tight, "a", Requirement::DockingWindow).unwrap();
        approx::assert_relative_eq!(v.value, off, max_relative = 1e-12);
        let wide = run(&|s| s.docking_window_s = Some(off + 1.0));
        assert!(find(&wide, "a", Requirement::DockingWindow).is_none());
    }

    #[test]
    fn json_forms_and_defaults() {
        let s: ElasticSettings = serde_json::from_str(
            r#"{"model": "viscoelastic", "objective": "min_thrust",
                "law": {"family": "odd_cosine", "coefficients": [1.0]},
                "tension": "paper", "thrust_n": {"min": 0, "max": 500},
                "docking_radius_m": 0.05, "max_docking_speed_mps": null,
                "scenarios": [{"name": "d", "tug_position_m": 26, "debris_position_m": 0,
                               "tug_velocity_mps": 0, "debris_velocity_mps": 0}]}"#,
        )
        .unwrap();
        assert_eq!(s.objective, ElasticObjective::MinThrust);
        assert_eq!(s.tension.list(), vec![TensionForm::Paper]);
        assert_eq!(s.scenarios.as_ref().unwrap()[0].tug_position_m, 26.0);
        s.validate(&SystemParams::table1()).unwrap();
        let s: ElasticSettings =
            serde_json::from_str(r#"{"tension": ["paper", "no_compression"]}"#).unwrap();
        assert_eq!(s.tension, Forms::both());
        let sc = s.scenario_list(&SystemParams::table1());
        let x: Vec<f64> = sc.iter().map(|c| c.tug_position_m).collect();
        approx::assert_relative_eq!(
            x.as_slice(),
            [20.0, 17.0, 23.0, 26.0].as_slice(),
            max_relative = 1e-15
        );
        assert!(serde_json::from_str::<ElasticSettings>(r#"{"bogus": 1}"#).is_err());
        assert!(serde_json::from_str::<Scenario>(r#"{"name": "x"}"#).is_err());
        assert!(serde_json::from_str::<Scenario>(
            r#"{"name": "x", "tug_position_m": 3, "mass": 1}"#
        )
        .is_err());
    }

    #[test]
    fn validation_names_the_field() {
        let sys = SystemParams::table1();
        let check = |f: &dyn Fn(&mut ElasticSettings), want: &str| {
            let mut s = ElasticSettings::default();
            f(&mut s);
            let e = s.validate(&sys).unwrap_err().to_string();
            assert!(e.starts_with(want), "{e} (wanted {want})");
        };
        check(
            &|s| s.objective = ElasticObjective::MinThrust,
            "law: is required",
        );
        check(&|s| s.model = "rigid".into(), "model");
        check(&|s| s.tension = Forms::Many(vec![]), "tension");
        check(
            &|s| s.tension = Forms::Many(vec![TensionForm::Paper, TensionForm::Paper]),
            "tension[1]: is listed twice",
        );
        check(&|s| s.docking_radius_m = 0.0, "docking_radius_m");
        check(&|s| s.rtol = -1.0, "rtol");
        check(&|s| s.settle_time_s = Some(-1.0), "settle_time_s");
        check(
            &|s| s.max_slack_time_s = Some(1.0),
            "max_slack_time_s: needs settle_time_s",
        );
        check(
            &|s| s.min_tension_n = Some(10.0),
            "min_tension_n: needs settle_time_s",
        );
        check(
            &|s| {
                s.settle_time_s = Some(1.0);
                s.min_tension_n = Some(0.0);
            },
            "min_tension_n: must be finite and > 0",
        );
        check(&|s| s.docking_window_s = Some(0.0), "docking_window_s");
        check(
            &|s| s.feedback.k_t = [0.01, 0.01],
            "feedback.k_t[1]: must be finite and > k_t[0] (0.01), got 0.01",
        );
        check(
            &|s| s.feedback.k_l = [-1.0, 1.0],
            "feedback.k_l[0]: must be finite and >= 0",
        );
        check(
            &|s| s.feedback.schedule_s = vec![0.0],
            "feedback.schedule_s[0]: must be finite and > 0, got 0",
        );
        check(
            &|s| s.feedback.schedule_s = vec![10.0, 10.0],
            "feedback.schedule_s[1]: must be finite and > schedule_s[0] (10), got 10",
        );
        check(
            &|s| s.feedback.schedule_s = vec![1.0; 65],
            "feedback.schedule_s: must be in 0..=64",
        );
        check(
            &|s| s.feedback.scenarios = 0,
            "feedback.scenarios: must be in 1..=10000",
        );
        check(
            &|s| s.feedback.search.initial_step = 0.0,
            "feedback.search.initial_step: must be in (0, 1]",
        );
        check(
            &|s| {
                let mut v = Scenario::paper_cases(20.0);
                v[1].damping_ns = Some(-3.0);
                s.scenarios = Some(v);
            },
            "scenarios[1].damping_ns: must be finite and >= 0 N·s, got -3",
        );
        check(
            &|s| {
                let mut v = Scenario::paper_cases(20.0);
                v[3].name = "a".into();
                s.scenarios = Some(v);
            },
            "scenarios[3].name: must be unique (also scenarios[0].name)",
        );
        check(&|s| s.scenarios = Some(vec![]), "scenarios: must list");
    }
}
