//! The collision benchmark of docs/performance.md: P(collision) ≈ 10⁻⁶ on a two-parameter
//! tether case by each config's rare-event method (subset simulation or importance sampling,
//! with the config's settings), then plain Monte Carlo's rate on the same dispersion
//! (`samples` of the first config) and the runs and time it would need for each estimate's
//! CoV from the binomial formula N = (1 − P)/(P · CoV²).
//!
//! Law (8) at Table 1 (the configs' `law` and the default system), each config's `dispersion`
//! section as written.
//!
//! cargo run --profile wheel-test -p tether-optim --example rare_collision_2d -- \
//!     configs/rare-collision-2d-subset.json configs/rare-collision-2d.json

use std::time::Instant;
use tether_optim::dispersion::{
    run_dispersion, run_rare_event, summarize, DispersionSettings, Method, Mode, Shard,
};
use tether_optim::Silent;
use tether_sim::{InitialState, LawSpec, SystemParams};

fn settings(path: &str) -> Result<DispersionSettings, Box<dyn std::error::Error>> {
    let doc: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path)?)?;
    Ok(serde_json::from_value(doc["dispersion"].clone())?)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let paths: Vec<String> = std::env::args().skip(1).collect();
    if paths.is_empty() {
        return Err("give one or more configs".into());
    }
    let (p, init, law) = (
        SystemParams::table1(),
        InitialState::at_rest(20.0),
        LawSpec::paper_law8(),
    );
    let mut estimates = Vec::new();
    for path in &paths {
        let s = settings(path)?;
        let t = Instant::now();
        let r = run_rare_event(&p, &law, &init, &s, &Silent)?;
        let secs = t.elapsed().as_secs_f64();
        let m = r
            .modes
            .iter()
            .find(|m| m.stats.mode == Mode::Collision)
            .ok_or("no collision mode in rare_modes")?;
        let cov = m.stats.cov.unwrap_or(f64::NAN);
        let detail = match (&m.subset, &m.importance) {
            (Some(sub), _) => format!(
                "levels {} reached {} cov_bound {:.3}",
                sub.levels.len(),
                sub.reached_failure,
                sub.cov_bound.unwrap_or(f64::NAN)
            ),
            (_, Some(imp)) => format!(
                "stages {} ess {:.0} warnings {:?}",
                imp.stages.len(),
                imp.effective_sample_size,
                imp.warnings
            ),
            _ => String::new(),
        };
        let mpp = m.most_probable_failure.as_ref();
        println!(
            "{path}: {:?} P {:.4e} ci95 [{:.3e}, {:.3e}] cov {cov:.4} runs {} ({detail}) \
             time {secs:.1} s (with the design point: beta {:?}, values {:?})",
            s.method,
            m.stats.probability,
            m.stats.ci95.lower,
            m.stats.ci95.upper,
            m.stats.runs,
            mpp.map(|f| f.design.beta),
            mpp.map(|f| f.values.clone())
        );
        estimates.push((path.clone(), m.stats.probability, cov, m.stats.runs, secs));
    }
    // Plain Monte Carlo's rate on the same dispersion.
    let mut mc = settings(&paths[0])?;
    mc.method = Method::MonteCarlo;
    mc.subset = None;
    mc.importance = None;
    let t = Instant::now();
    let run = run_dispersion(&p, &law, &init, &mc, Shard::WHOLE, &Silent)?;
    let secs = t.elapsed().as_secs_f64();
    let rate = mc.samples as f64 / secs;
    let col = summarize(&run).mode(Mode::Collision);
    println!(
        "monte carlo: {} samples in {secs:.2} s, {rate:.0} samples/s, {} collisions",
        mc.samples, col.count
    );
    for (path, prob, cov, runs, secs) in estimates {
        let n = (1.0 - prob) / (prob * cov * cov);
        let n10 = (1.0 - prob) / (prob * 0.01);
        println!(
            "{path}: Monte Carlo for CoV {cov:.4}: {n:.3e} runs, {:.3e} s; for 10 %: {n10:.3e} \
             runs, {:.3e} s; ratio of runs {:.0}, of wall time {:.0}",
            n / rate,
            n10 / rate,
            n / runs as f64,
            n / rate / secs
        );
    }
    Ok(())
}
