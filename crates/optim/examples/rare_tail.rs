//! The rare-event benchmark of docs/performance.md: P(peak tension over a limit) ≈ 10⁻⁶ on a
//! two-parameter tether case (x1(0) and the debris mass normal), by subset simulation and
//! importance sampling, against plain Monte Carlo's cost for the same coefficient of
//! variation measured from its sample rate here.
//!
//! cargo run --release -p tether-optim --example rare_tail

use std::time::Instant;
use tether_optim::dispersion::{
    run_dispersion, run_rare_event, DispersionSettings, Method, Mode, Shard,
};
use tether_optim::distribution::{Distribution, Normal};
use tether_optim::rare::{ImportanceSettings, SubsetSettings};
use tether_optim::Silent;
use tether_sim::{simulate, InitialState, LawSpec, LengthLaw, Param, SystemParams, TensionForm};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (p, init) = (SystemParams::table1(), InitialState::at_rest(20.0));
    let law = LawSpec::paper_law8();
    let (mean, std) = (22.0, 0.5);
    let mass = p.debris_mass_kg;
    let mut s = DispersionSettings {
        seed: 11,
        rare_modes: Some(vec![Mode::PeakTension]),
        ..DispersionSettings::default()
    };
    s.requirements.max_docking_speed_mps = None;
    let normal = |mean: f64, std: f64| {
        Distribution::Normal(Normal {
            mean,
            std,
            min: Some(mean - 7.0 * std),
            max: Some(mean + 7.0 * std),
        })
    };
    s.parameters.push(Param::TugPosition, normal(mean, std));
    s.parameters
        .push(Param::DebrisMass, normal(mass, 0.02 * mass));
    // The limit: the peak tension at x1(0) = mean + 4.6 σ with the nominal mass.
    let sys = p.with_tension(TensionForm::Paper);
    let x = InitialState::at_rest(mean + 4.6 * std);
    let built = LengthLaw::build(&law, &sys, &InitialState::at_rest(20.0))?;
    let limit = simulate(&sys, &built, &x, &s.sample_settings(sys.duration_s))?
        .summary
        .peak_tension_n;
    s.requirements.max_peak_tension_n = Some(limit);
    println!("limit {limit:.3} N");

    let mut sub = s.clone();
    sub.method = Method::Subset;
    sub.subset = Some(SubsetSettings {
        samples_per_level: 2000,
        ..SubsetSettings::default()
    });
    let t = Instant::now();
    let r = run_rare_event(&p, &law, &init, &sub, &Silent)?;
    let m = &r.modes[0];
    let mpp = m.most_probable_failure.as_ref();
    println!(
        "subset: P {:.3e} cov {:.3} runs {} levels {} time {:.1} s; MPP {:?} beta {:?}",
        m.stats.probability,
        m.stats.cov.unwrap_or(f64::NAN),
        m.stats.runs,
        m.subset.as_ref().map_or(0, |x| x.levels.len()),
        t.elapsed().as_secs_f64(),
        mpp.map(|f| f.values.clone()),
        mpp.map(|f| f.design.beta)
    );
    let p_ref = m.stats.probability;

    let mut imp = s.clone();
    imp.method = Method::Importance;
    imp.importance = Some(ImportanceSettings::default());
    let t = Instant::now();
    let r = run_rare_event(&p, &law, &init, &imp, &Silent)?;
    let m = &r.modes[0];
    println!(
        "importance: P {:.3e} cov {:.3} runs {} ess {:.0} warnings {:?} time {:.1} s",
        m.stats.probability,
        m.stats.cov.unwrap_or(f64::NAN),
        m.stats.runs,
        m.importance
            .as_ref()
            .map_or(0.0, |x| x.effective_sample_size),
        m.importance.as_ref().map(|x| x.warnings.clone()),
        t.elapsed().as_secs_f64()
    );

    let mut mc = s.clone();
    mc.samples = 4000;
    mc.rare_modes = None;
    let t = Instant::now();
    run_dispersion(&p, &law, &init, &mc, Shard::WHOLE, &Silent)?;
    let rate = mc.samples as f64 / t.elapsed().as_secs_f64();
    let n = (1.0 - p_ref) / (p_ref * 0.01);
    println!(
        "monte carlo: {rate:.0} samples/s; a 10 % CoV at P {p_ref:.3e} needs {n:.3e} runs, {:.1} h",
        n / rate / 3600.0
    );
    Ok(())
}
