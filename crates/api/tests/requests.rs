//! The operations end to end through the request layer: results read back as inputs, the
//! rigid certificate compared with the elastic tether, and field paths of errors.
#![allow(clippy::unwrap_used)]

use approx::assert_relative_eq;
use serde_json::{json, Value};
use tether_api::{simulate, solve, verify, Config, Document};
use tether_optim::{Silent, Status};

fn doc(v: Value) -> Document {
    Document::from_value(v).unwrap()
}

fn err_path(v: Value) -> String {
    let e = match Document::from_value(v.clone()) {
        Err(e) => e,
        Ok(d) => match &d {
            Document::Config(c) if c.optimise.is_some() => solve("t", c, &Silent)
                .map(|_| ())
                .and_then(|()| simulate("t", &d).map(|_| ()))
                .unwrap_err(),
            _ => simulate("t", &d).map(|_| ()).unwrap_err(),
        },
    };
    assert!(e.is_invalid(), "{v}: {e}");
    e.path().unwrap().to_string()
}

#[test]
fn a_solve_result_simulates_and_the_elastic_run_is_compared_with_the_certificate() {
    let r = solve("default", &Config::default(), &Silent).unwrap();
    assert_eq!(r.status(), Status::Optimal);
    let text = serde_json::to_value(&r).unwrap();
    let run = simulate("law.json", &doc(text.clone())).unwrap();
    let cmp = run
        .rigid_certificate
        .expect("a rigid result run elastically is compared");
    // The certified rigid peak of the default solve and the same law on the elastic tether:
    // the certificate is the LP's to 1e-6 N, the elastic run Dormand–Prince at rtol 1e-9.
    assert_relative_eq!(cmp.certified_peak_tension_n, 35.09, epsilon = 0.01);
    assert_relative_eq!(cmp.elastic_peak_tension_n, 53.08, epsilon = 0.01);
    assert_relative_eq!(
        cmp.peak_difference_n,
        cmp.elastic_peak_tension_n - cmp.certified_peak_tension_n,
        epsilon = 1e-12
    );
    // The same law run on the rigid tether reproduces the certified extrema.
    let mut on_rigid = text.clone();
    on_rigid.as_object_mut().unwrap().remove("status");
    let cfg = json!({"system": on_rigid["system"], "law": on_rigid["law"],
                     "simulation": {"model": "rigid"}});
    let rigid = simulate("rigid", &doc(cfg)).unwrap();
    assert!(rigid.rigid_certificate.is_none());
    assert_relative_eq!(
        rigid.summary.peak_tension_n,
        cmp.certified_peak_tension_n,
        max_relative = 1e-6
    );
    // And the result verifies against the settings it was solved for.
    let d = doc(text);
    assert!(matches!(d, Document::Result(_)));
    assert!(verify("law.json", &d, &Silent).unwrap().ok());
}

#[test]
fn a_hand_edited_result_is_refused() {
    let r = serde_json::to_value(solve("d", &Config::default(), &Silent).unwrap()).unwrap();
    type Edit = Box<dyn Fn(&mut Value)>;
    let cases: Vec<(Edit, &str)> = vec![
        (Box::new(|v| v["status"] = json!("bogus")), "status"),
        (Box::new(|v| v["status"] = json!("infeasible")), "status"),
        (
            Box::new(|v| v["optimise"]["min_tension_n"] = json!(-10)),
            "optimise.min_tension_n",
        ),
        (
            Box::new(|v| v["optimise"]["terms"] = json!(0)),
            "optimise.terms",
        ),
        (
            Box::new(|v| {
                v.as_object_mut().unwrap().remove("optimise");
            }),
            "optimise",
        ),
        (Box::new(|v| v["surprise"] = json!(1)), "surprise"),
        (Box::new(|v| v["thrust_n"] = json!(1.0)), "thrust_n"),
    ];
    for (edit, path) in cases {
        let mut v = r.clone();
        edit(&mut v);
        let e = Document::from_value(v.clone())
            .and_then(|d| verify("r", &d, &Silent).map(|_| ()))
            .unwrap_err();
        assert!(e.is_invalid(), "{e}");
        assert_eq!(e.path().unwrap().to_string(), path, "{e}");
    }
}

#[test]
fn errors_name_the_config_path() {
    for (v, path) in [
        (json!({"system": {"tug_mass_kg": -3}}), "system.tug_mass_kg"),
        (
            json!({"system": {"tether": {"stiffness_n": -1}}}),
            "system.tether.stiffness_n",
        ),
        (
            json!({"system": {"tug_mass_kg": 1e308}}),
            "system.tug_mass_kg",
        ),
        (json!({"optimise": {"terms": 0}}), "optimise.terms"),
        (json!({"optimise": {"bogus": 1}}), "optimise.bogus"),
        (
            json!({"optimise": {"model": "Viscoelastic"}}),
            "optimise.model",
        ),
        (
            json!({"optimise": {"model": "viscoelastic", "scenarios": [
                {"name": "a", "tug_position_m": 20}, {"name": "b", "tug_position_m": -1}]}}),
            "optimise.scenarios[1].tug_position_m",
        ),
        (
            json!({"optimise": {"model": "viscoelastic", "objective": "min_thrust",
                   "law": {"family": "odd_cosine", "coefficients": [0.5]}}}),
            "optimise.law.coefficients",
        ),
        (
            json!({"law": {"family": "odd_cosine", "coefficients": vec![0.0; 1000]}}),
            "law.coefficients",
        ),
        (
            json!({"simulation": {"output_step_s": 5e-6}}),
            "simulation.output_step_s",
        ),
    ] {
        assert_eq!(err_path(v.clone()), path, "{v}");
    }
}

#[test]
fn an_infeasible_solve_is_an_answer_not_an_error() {
    let cfg = Config::from_value(json!({"optimise": {"thrust_n": 10}})).unwrap();
    let r = solve("low", &cfg, &Silent).unwrap();
    assert_eq!(r.status(), Status::Infeasible);
    assert!(r.message().unwrap().contains("below"), "{:?}", r.message());
}

#[test]
fn a_robust_rigid_solve_holds_at_every_corner_of_the_mass_box() {
    let cfg = Config::from_value(json!({"optimise": {"terms": 8, "uncertainty":
        {"tug_mass_kg": [700, 800], "debris_mass_kg": [1376, 2064]}}}))
    .unwrap();
    let r = solve("box", &cfg, &Silent).unwrap();
    assert_eq!(r.status(), Status::Optimal, "{:?}", r.message());
    let (law, thrust) = r.law_and_thrust().unwrap();
    // Independently: the exact rigid extrema at each corner keep T above T_min = 1 N
    // (exact extrema, so the tolerance is the certificate's, 1e-6 N).
    for m1 in [700.0, 800.0] {
        for m2 in [1376.0, 2064.0] {
            let mut p = tether_sim::SystemParams::table1().with_thrust(thrust);
            p.tug_mass_kg = m1;
            p.debris_mass_kg = m2;
            let req = tether_optim::Requirements {
                min_tension_n: 1.0 - 1e-6,
                ..tether_optim::Requirements::default()
            };
            let v = tether_optim::verify(&p, law, &req).unwrap();
            assert!(v.ok, "corner ({m1}, {m2}): {:?}", v.first_violation);
        }
    }
    let doc = serde_json::to_value(&r).unwrap();
    assert_eq!(doc["corners"].as_array().unwrap().len(), 4);
    // A box given the wrong way round is named.
    let e = Config::from_value(json!({"optimise": {"uncertainty":
        {"tug_mass_kg": [800, 700], "debris_mass_kg": [1376, 2064]}}}))
    .and_then(|c| solve("bad", &c, &Silent).map(|_| ()))
    .unwrap_err();
    assert_eq!(
        e.path().unwrap().to_string(),
        "optimise.uncertainty.tug_mass_kg[0]",
        "{e}"
    );
}
