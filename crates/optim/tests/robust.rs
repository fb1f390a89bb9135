//! Tests of the robust designs: the mass-box certificate against a dense grid of masses with
//! exact extrema, the degenerate box against the nominal solve, the least thrust over a box
//! against the corners' own least thrusts, the scenario counts, a robust thrust threshold
//! against the per-scenario thresholds, and field-named errors.
#![allow(clippy::unwrap_used)]

use approx::assert_relative_eq;
use tether_optim::distribution::{Distribution, Lognormal, Normal};
use tether_optim::robust::{solve_robust, MassBox, Uncertainty};
use tether_optim::stats::{campi_garatti_bound, clopper_pearson_upper};
use tether_optim::{evaluate, ElasticObjective, ElasticSettings};
use tether_optim::{
    min_thrust, robust_min_thrust, solve, ElasticProblem, Objective, Problem, Silent, Status,
};
use tether_sim::{InitialState, LawSpec, Param, Rigid, SeriesLaw, SystemParams};

/// Table 1's problem with the debris mass ±20 % and the tug mass ±10 %: the certified box
/// bounds hold at every point of a 21 × 21 grid of masses (exact extrema from the roots of
/// dT/dx), and the grid's extremes are the corners' (the corners are grid points).
#[test]
fn mass_box_certificate_holds_on_a_dense_grid() {
    let p = Problem::table1();
    let b = MassBox::around(&p.system, 0.1, 0.2);
    let r = solve_robust(&p, &b).unwrap();
    assert_eq!(r.status, Status::Optimal, "{:?}", r.message);
    assert!(r.certified);
    let (lower, upper) = (r.min_lower_bound_n.unwrap(), r.peak_upper_bound_n.unwrap());
    assert!(lower >= p.settings.min_tension_n);
    let law = SeriesLaw::new(r.law.as_ref().unwrap(), 20.0, 50.0).unwrap();
    let f = r.thrust_n.unwrap();
    // Exact extrema are roots of a polynomial: their rounding is ~1e-13 of the tension scale,
    // far inside the certificate's allowances.
    let tol = 1e-10 * upper;
    let (mut gmin, mut gmax) = (f64::INFINITY, f64::NEG_INFINITY);
    for i in 0..=20 {
        for j in 0..=20 {
            let m1 = b.tug_mass_kg[0] + (b.tug_mass_kg[1] - b.tug_mass_kg[0]) * i as f64 / 20.0;
            let m2 =
                b.debris_mass_kg[0] + (b.debris_mass_kg[1] - b.debris_mass_kg[0]) * j as f64 / 20.0;
            let sys = SystemParams {
                tug_mass_kg: m1,
                debris_mass_kg: m2,
                thrust_n: f,
                ..p.system
            };
            let ex = Rigid::new(&sys, &law).unwrap().tension_extrema();
            assert!(
                ex.min_n >= lower - tol,
                "({m1}, {m2}): {} < {lower}",
                ex.min_n
            );
            assert!(
                ex.max_n <= upper + tol,
                "({m1}, {m2}): {} > {upper}",
                ex.max_n
            );
            gmin = gmin.min(ex.min_n);
            gmax = gmax.max(ex.max_n);
        }
    }
    assert_relative_eq!(gmin, r.min_tension_n.unwrap(), max_relative = 1e-12);
    assert_relative_eq!(gmax, r.peak_tension_n.unwrap(), max_relative = 1e-12);
    // Every corner verified, with its bounds bracketing its exact extrema.
    assert_eq!(r.corners.len(), 4);
    for c in &r.corners {
        assert!(c.verified && c.min_lower_bound_n <= c.min_tension_n);
        assert!(c.peak_tension_n <= c.peak_upper_bound_n);
    }
}

/// A box of one point is the nominal problem: the same peak as `solve` with the thrust free,
/// to the golden-section tolerance on F (the peak is flat in F at its minimum).
#[test]
fn degenerate_box_is_the_nominal_solve() {
    let p = Problem::table1();
    let b = MassBox::around(&p.system, 0.0, 0.0);
    let r = solve_robust(&p, &b).unwrap();
    let s = solve(&p).unwrap();
    assert_eq!(r.status, Status::Optimal);
    assert_relative_eq!(
        r.peak_tension_n.unwrap(),
        s.peak_tension_n.unwrap(),
        max_relative = 1e-6
    );
    assert_relative_eq!(
        r.thrust_n.unwrap(),
        s.thrust_n.unwrap(),
        max_relative = 1e-4
    );
}

/// Objective `work` (least thrust): the law minimising max L̈ does not depend on the masses,
/// so the least thrust for the box is the largest of the four corners' own least thrusts.
#[test]
fn least_thrust_over_the_box_is_the_worst_corner() {
    let mut p = Problem::table1();
    p.settings.objective = Objective::Work;
    let b = MassBox::around(&p.system, 0.1, 0.2);
    let r = solve_robust(&p, &b).unwrap();
    assert_eq!(r.status, Status::Optimal);
    let worst = b
        .corners()
        .iter()
        .map(|&(m1, m2)| {
            let mut q = p.clone();
            q.system.tug_mass_kg = m1;
            q.system.debris_mass_kg = m2;
            solve(&q).unwrap().thrust_n.unwrap()
        })
        .fold(f64::NEG_INFINITY, f64::max);
    // Both sides sit within the solver's T_min tightening (~1e-6 of the tension scale) and
    // the bisection tolerance (1e-7 of the range) of the exact least thrust.
    assert_relative_eq!(r.thrust_n.unwrap(), worst, max_relative = 1e-5);
}

/// A box too heavy for the thrust range is infeasible, not an error; a bad box names the field.
#[test]
fn infeasible_box_and_bad_box() {
    let mut p = Problem::table1();
    p.settings.thrust_n = tether_optim::ThrustSpec::Fixed(10.0); // below the bang-bang 4 m1 L0/t_k² ≈ 24 N
    let r = solve_robust(&p, &MassBox::around(&p.system, 0.0, 0.2)).unwrap();
    assert_eq!(r.status, Status::Infeasible);
    assert!(r.law.is_none());
    let bad = MassBox {
        tug_mass_kg: [756.0, 756.0],
        debris_mass_kg: [-1.0, 2000.0],
    };
    let e = solve_robust(&Problem::table1(), &bad).unwrap_err();
    assert_eq!(
        e.to_string(),
        "mass_box.debris_mass_kg[0]: must be finite and > 0, got -1"
    );
}

/// N for d = 1 is ⌈ln β / ln(1 − ε)⌉ (ε = 0.01, β = 1e-6: 1375); for any d the exact bound
/// is ≤ β at N and > β at N − 1, and the sufficient (2/ε)(ln(1/β) + d) is at least N.
#[test]
fn scenario_counts() {
    let u = Uncertainty::default();
    assert_eq!(u.scenario_count(1).unwrap(), 1375);
    let closed = (1e-6f64.ln() / 0.99f64.ln()).ceil() as u64;
    assert_eq!(closed, 1375);
    for d in [1u64, 2, 4, 8] {
        let n = u.scenario_count(d).unwrap();
        assert!(campi_garatti_bound(n, 0.01, d).unwrap() <= 1e-6);
        assert!(campi_garatti_bound(n - 1, 0.01, d).unwrap() > 1e-6);
        let g = tether_optim::stats::scenario_sample_size(0.01, 1e-6, d).unwrap();
        assert!(g >= n, "d = {d}: sufficient {g} < exact {n}");
    }
    let small = Uncertainty {
        violation_probability: 0.1,
        confidence: 1e-3,
        ..Uncertainty::default()
    };
    // ln(1e-3)/ln(0.9) = 65.56.
    assert_eq!(small.scenario_count(1).unwrap(), 66);
}

fn dispersed() -> Uncertainty {
    let mut u = Uncertainty {
        violation_probability: 0.1,
        confidence: 1e-3,
        check_samples: 120,
        ..Uncertainty::default()
    };
    u.parameters
        .push(Param::DebrisMass, Distribution::Uniform([1500.0, 2000.0]));
    u.parameters
        .push(Param::TugPosition, Distribution::Uniform([20.0, 26.0]));
    u.parameters.push(
        Param::Stiffness,
        Distribution::Lognormal(Lognormal {
            median: 6000.0,
            sigma: 0.2,
        }),
    );
    u
}

fn threshold_settings() -> ElasticSettings {
    ElasticSettings {
        objective: ElasticObjective::MinThrust,
        law: Some(LawSpec::paper_law8()),
        thrust_tolerance_n: 0.5,
        ..ElasticSettings::default()
    }
}

/// Law (8) over 66 drawn scenarios (ε = 0.1, β = 1e-3): the thrust passes every drawn
/// scenario, some scenario fails just below it, the threshold is the largest of the
/// per-scenario thresholds (each found by its own bisection), and the check's bound is the
/// Clopper–Pearson bound of its count.
#[test]
fn robust_threshold_of_law8() {
    let (sys, init) = (SystemParams::table1(), InitialState::at_rest(20.0));
    let u = dispersed();
    let s = threshold_settings();
    let law = LawSpec::paper_law8();
    let p = ElasticProblem {
        system: sys,
        settings: s.clone(),
    };
    let r = robust_min_thrust(&p, &init, &law, &u, &Silent).unwrap();
    assert_eq!(r.status, Status::Optimal, "{:?}", r.message);
    let f = r.thrust_n.unwrap();
    assert_eq!(r.guarantee.scenarios, 66);
    assert!(r.guarantee.a_priori_bound <= 1e-3);
    assert_eq!(r.guarantee.applies, r.non_monotone.is_empty());
    // Every drawn scenario passes at f.
    let drawn = u.scenarios(&init, 0..66);
    let at_f = ElasticSettings {
        scenarios: Some(drawn.clone()),
        ..s.clone()
    };
    let at_f = ElasticProblem {
        system: sys.with_thrust(f),
        settings: at_f,
    };
    assert!(evaluate(&at_f, &law, &Silent).unwrap().iter().all(|o| o.ok));
    assert!(!r.binding.is_empty());
    // Independent: the largest per-scenario threshold, each to the same 0.5 N tolerance.
    let worst = drawn
        .iter()
        .map(|sc| {
            let one = ElasticSettings {
                scenarios: Some(vec![sc.clone()]),
                ..s.clone()
            };
            let one = ElasticProblem {
                system: sys,
                settings: one,
            };
            min_thrust(&one, &law, &Silent).unwrap().thrust_n.unwrap()
        })
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(
        (f - worst).abs() <= 2.0 * s.thrust_tolerance_n,
        "{f} vs {worst}"
    );
    let c = r.check.unwrap();
    assert_eq!((c.samples, c.first_index), (120, 66));
    assert_relative_eq!(c.rate, c.violations as f64 / 120.0, max_relative = 1e-15);
    assert_relative_eq!(
        c.upper_bound,
        clopper_pearson_upper(c.violations, 120, 0.95).unwrap(),
        max_relative = 1e-15
    );
    assert!(c.upper_bound >= c.rate && c.ci95.contains(c.rate));
}

/// Invalid uncertainty settings name the field inside the section.
#[test]
fn invalid_uncertainty_names_the_path() {
    let (sys, init) = (SystemParams::table1(), InitialState::at_rest(20.0));
    let law = LawSpec::paper_law8();
    let s = threshold_settings();
    let fails = |f: &dyn Fn(&mut Uncertainty), want: &str| {
        let mut u = dispersed();
        f(&mut u);
        let p = ElasticProblem {
            system: sys,
            settings: s.clone(),
        };
        let e = robust_min_thrust(&p, &init, &law, &u, &Silent)
            .unwrap_err()
            .to_string();
        let want = format!("uncertainty.{want}");
        assert!(e.starts_with(&want), "{e} (wanted {want})");
    };
    fails(
        &|u| u.violation_probability = 0.0,
        "violation_probability: must be in (0, 1), got 0",
    );
    fails(
        &|u| u.confidence = 0.999,
        "confidence: is the residual risk",
    );
    fails(&|u| u.check_samples = 0, "check_samples: must be in");
    fails(
        &|u| u.check_confidence = 1.0,
        "check_confidence: must be in",
    );
    fails(
        &|u| {
            u.parameters
                .push(Param::Thrust, Distribution::Uniform([90.0, 110.0]))
        },
        "parameters.thrust_n: is the decision variable",
    );
    fails(
        &|u| {
            u.parameters
                .push(Param::Duration, Distribution::Uniform([45.0, 55.0]))
        },
        "parameters.duration_s: cannot vary",
    );
    fails(
        &|u| {
            u.parameters.push(
                Param::TugMass,
                Distribution::Normal(Normal {
                    mean: 756.0,
                    std: 50.0,
                    min: None,
                    max: None,
                }),
            )
        },
        "parameters.tug_mass_kg: every draw must be > 0",
    );
    fails(
        &|u| {
            u.violation_probability = 1e-6;
        },
        "violation_probability: needs",
    );
    let listed = ElasticSettings {
        scenarios: Some(tether_optim::Scenario::paper_cases(20.0)),
        ..s.clone()
    };
    let p = ElasticProblem {
        system: sys,
        settings: listed,
    };
    let e = robust_min_thrust(&p, &init, &law, &dispersed(), &Silent)
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("settings.scenarios: must be null"), "{e}");
    // JSON: unknown keys are rejected, defaults documented.
    let u: Uncertainty = serde_json::from_str("{}").unwrap();
    assert_eq!(u, Uncertainty::default());
    assert!(serde_json::from_str::<Uncertainty>(r#"{"epsilon": 0.1}"#).is_err());
    let schema = serde_json::to_value(schemars::schema_for!(Uncertainty)).unwrap();
    for key in [
        "parameters",
        "violation_probability",
        "confidence",
        "check_samples",
    ] {
        assert!(
            schema["properties"].get(key).is_some(),
            "{key} missing from the schema"
        );
    }
}

fn config(name: &str) -> serde_json::Value {
    let path = format!("{}/../../configs/{name}", env!("CARGO_MANIFEST_DIR"));
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// `configs/dispersion-law8-f100.json`: its `dispersion` section is the engine's settings.
fn dispersion_inputs() -> (SystemParams, LawSpec, tether_optim::DispersionSettings) {
    let c = config("dispersion-law8-f100.json");
    (
        serde_json::from_value(c["system"].clone()).unwrap(),
        serde_json::from_value(c["law"].clone()).unwrap(),
        serde_json::from_value(c["dispersion"].clone()).unwrap(),
    )
}

/// `configs/robust-feedforward-eps0.01.json`: the `optimise` section without `uncertainty`
/// is the design's settings, `optimise.uncertainty` the [`Uncertainty`].
fn robust_design_inputs() -> (SystemParams, ElasticSettings, Uncertainty) {
    let c = config("robust-feedforward-eps0.01.json");
    let mut opt = c["optimise"].clone();
    let u = opt.as_object_mut().unwrap().remove("uncertainty").unwrap();
    (
        serde_json::from_value(c["system"].clone()).unwrap(),
        serde_json::from_value(opt).unwrap(),
        serde_json::from_value(u).unwrap(),
    )
}

/// The dispersion config runs through the engine (a 200-sample prefix here; the full 10⁴
/// samples are the ignored test below, quoted in docs/robust.md): law (8) at about 100 N
/// collides for the stretched captures, as Fig. 4d does in case d.
#[test]
fn dispersion_config_runs() {
    let (sys, law, mut d) = dispersion_inputs();
    assert_eq!(d.samples, 10_000);
    d.samples = 200;
    let init = InitialState::at_rest(sys.initial_length_m);
    let run =
        tether_optim::run_dispersion(&sys, &law, &init, &d, tether_optim::Shard::WHOLE, &Silent)
            .unwrap();
    let s = tether_optim::summarize(&run);
    let any = s.mode(tether_optim::dispersion::Mode::Any);
    let collided = s.mode(tether_optim::dispersion::Mode::Collision);
    assert!(collided.count > 0 && any.count >= collided.count);
    assert_eq!(s.drivers[0], "tug_position_m");
}

/// The robust feedforward config parses into the design's settings and an [`Uncertainty`]
/// with d = 3 (one extra harmonic, the shaping time, the free thrust).
#[test]
fn robust_design_config_parses() {
    let (sys, s, u) = robust_design_inputs();
    s.validate(&sys).unwrap();
    u.validate(&sys, &InitialState::at_rest(sys.initial_length_m))
        .unwrap();
    let d = tether_optim::robust::design_decision_variables(&s);
    assert_eq!(d, 3);
    assert_eq!(u.scenario_count(d).unwrap(), 1905);
}

/// The full dispersion of the config (10⁴ samples), printed for docs/robust.md:
/// `cargo test --release -p tether-optim --test robust -- --ignored --nocapture full_dispersion`.
#[test]
#[ignore]
fn full_dispersion_of_the_config() {
    let (sys, law, d) = dispersion_inputs();
    let init = InitialState::at_rest(sys.initial_length_m);
    let t = std::time::Instant::now();
    let run =
        tether_optim::run_dispersion(&sys, &law, &init, &d, tether_optim::Shard::WHOLE, &Silent)
            .unwrap();
    let s = tether_optim::summarize(&run);
    println!("{:.1} s", t.elapsed().as_secs_f64());
    let mut v = serde_json::to_value(&s).unwrap();
    v["worst"] = serde_json::Value::Null;
    println!("{}", serde_json::to_string_pretty(&v).unwrap());
}

/// The robust feedforward design of the config, printed for docs/robust.md:
/// `cargo test --release -p tether-optim --test robust -- --ignored --nocapture full_robust`.
#[test]
#[ignore]
fn full_robust_design_of_the_config() {
    let (sys, s, u) = robust_design_inputs();
    let init = InitialState::at_rest(sys.initial_length_m);
    let t = std::time::Instant::now();
    let p = ElasticProblem {
        system: sys,
        settings: s,
    };
    let r = tether_optim::robust_design(&p, &init, &u, &Silent).unwrap();
    println!("{:.1} s", t.elapsed().as_secs_f64());
    assert!(r.check.is_some());
    let mut v = serde_json::to_value(&r).unwrap();
    v["check"]["failed"] = serde_json::Value::Null;
    println!("{}", serde_json::to_string_pretty(&v).unwrap());
}

/// Table 1 over the box m1 ±10 %, m2 ±20 %, printed for docs/robust.md:
/// `cargo test -p tether-optim --test robust -- --ignored --nocapture table1_box`.
#[test]
#[ignore]
fn table1_box_figures() {
    let p = Problem::table1();
    let nominal = solve(&p).unwrap();
    println!(
        "nominal: F {:.4} N, peak {:.4} N, min {:.6} N",
        nominal.thrust_n.unwrap(),
        nominal.peak_tension_n.unwrap(),
        nominal.min_tension_n.unwrap()
    );
    for (t, d) in [(0.0, 0.2), (0.1, 0.2)] {
        let r = solve_robust(&p, &MassBox::around(&p.system, t, d)).unwrap();
        println!(
            "box tug ±{t}, debris ±{d}: F {:.4} N, peak {:.4} N (bound {:.4}), min {:.6} N (bound {:.6}), {} solves",
            r.thrust_n.unwrap(),
            r.peak_tension_n.unwrap(),
            r.peak_upper_bound_n.unwrap(),
            r.min_tension_n.unwrap(),
            r.min_lower_bound_n.unwrap(),
            r.solves
        );
        for c in &r.corners {
            println!(
                "  ({:.1}, {:.1}): min {:.6} peak {:.4}",
                c.tug_mass_kg, c.debris_mass_kg, c.min_tension_n, c.peak_tension_n
            );
        }
        // The nominal law at its own thrust over the same box.
        let law = SeriesLaw::new(nominal.law.as_ref().unwrap(), 20.0, 50.0).unwrap();
        let b = MassBox::around(&p.system, t, d);
        let worst = b
            .corners()
            .iter()
            .map(|&(m1, m2)| {
                let sys = SystemParams {
                    tug_mass_kg: m1,
                    debris_mass_kg: m2,
                    thrust_n: nominal.thrust_n.unwrap(),
                    ..p.system
                };
                Rigid::new(&sys, &law).unwrap().tension_extrema()
            })
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), e| {
                (lo.min(e.min_n), hi.max(e.max_n))
            });
        println!(
            "  nominal law over the box: min {:.4}, peak {:.4}",
            worst.0, worst.1
        );
    }
}

/// Law (8)'s robust threshold at the default ε = 0.01, β = 1e-6 (N = 1375) for the config's
/// dispersion without the thrust, docking speed limited, no peak limit (with the 2000 N limit no
/// thrust passes: a stretched capture starts at T(0) = EA ε0 above it), printed for
/// docs/robust.md:
/// `cargo test --release -p tether-optim --test robust -- --ignored --nocapture full_threshold`.
#[test]
#[ignore]
fn full_threshold_of_law8() {
    let (sys, _, u) = robust_design_inputs();
    let u = Uncertainty {
        confidence: 1e-6,
        ..u
    };
    let init = InitialState::at_rest(sys.initial_length_m);
    let s = ElasticSettings {
        max_docking_speed_mps: Some(0.1),
        ..threshold_settings()
    };
    let t = std::time::Instant::now();
    let p = ElasticProblem {
        system: sys,
        settings: s,
    };
    let r = robust_min_thrust(&p, &init, &LawSpec::paper_law8(), &u, &Silent).unwrap();
    println!("{:.1} s", t.elapsed().as_secs_f64());
    let mut v = serde_json::to_value(&r).unwrap();
    v["check"]["failed"] = serde_json::Value::Null;
    println!("{}", serde_json::to_string_pretty(&v).unwrap());
}

/// A short robust feedforward design (ε = 0.3, β = 0.1, d = 3: N = 16, the bound being 0.0994
/// there and 0.127 at 15): it passes every drawn
/// scenario, claims no a-priori guarantee, and its check counts agree with a recount from
/// `evaluate` on the same fresh samples (a failure, or a peak above the design's drawn peak).
#[test]
fn robust_design_passes_its_scenarios_and_recounts() {
    let (sys, init) = (SystemParams::table1(), InitialState::at_rest(20.0));
    let u = Uncertainty {
        violation_probability: 0.3,
        confidence: 0.1,
        check_samples: 30,
        ..dispersed()
    };
    let mut s = ElasticSettings {
        thrust_n: tether_optim::ThrustSpec::Range(tether_optim::ThrustRange {
            min: 50.0,
            max: 150.0,
        }),
        max_docking_speed_mps: Some(0.1),
        ..ElasticSettings::default()
    };
    s.design.starts = 1;
    s.design.max_iterations = 1;
    s.design.rigid_seeds = false;
    let d = tether_optim::robust::design_decision_variables(&s);
    let n = u.scenario_count(d).unwrap();
    assert_eq!((d, n), (3, 16));
    let p = ElasticProblem {
        system: sys,
        settings: s.clone(),
    };
    let r = tether_optim::robust_design(&p, &init, &u, &Silent).unwrap();
    assert!(matches!(r.status, Status::Optimal | Status::NotConverged));
    assert!(!r.guarantee.applies && r.guarantee.scenarios == n);
    let (law, f, peak) = (
        r.law.clone().unwrap(),
        r.thrust_n.unwrap(),
        r.peak_tension_n.unwrap(),
    );
    let run = |scenarios| {
        let e = ElasticProblem {
            system: sys.with_thrust(f),
            settings: ElasticSettings {
                scenarios: Some(scenarios),
                ..s.clone()
            },
        };
        evaluate(&e, &law, &Silent).unwrap()
    };
    let drawn = run(u.scenarios(&init, 0..n));
    assert!(drawn.iter().all(|o| o.ok));
    let drawn_peak = drawn
        .iter()
        .map(|o| o.peak_tension_n)
        .fold(f64::NEG_INFINITY, f64::max);
    assert_relative_eq!(drawn_peak, peak, max_relative = 1e-12);
    let fresh = run(u.scenarios(&init, n..n + 30));
    let bad = fresh
        .iter()
        .filter(|o| !o.ok || o.peak_tension_n > peak)
        .count() as u64;
    let c = r.check.unwrap();
    assert_eq!(c.violations, bad);
    assert_eq!(
        c.requirement_failures,
        fresh.iter().filter(|o| !o.ok).count() as u64
    );
}
