//! The records of `configs/dispersion-demo.json`'s dispersion (Table 1, law (8), x1(0) = 20 m
//! nominal, its `dispersion` section) with a given number of samples, as JSON lines of
//! (index, outcome, collision time, docking time, docking speed, peak tension), and the count
//! of each failure mode on stderr: the input of the before/after comparison and of the
//! instruction counts in docs/performance.md. With `feedback` after the count, the same draws
//! run the tension feedback law of `configs/feedback-law8-f100.json` (law (8) as its
//! reference) instead of law (8).
//!
//! `cargo run --release -p tether-optim --example dispersion_records -- SAMPLES [feedback] > records.jsonl`

use tether_optim::dispersion::{run_dispersion, DispersionSettings, Mode, Shard};
use tether_optim::Silent;
use tether_sim::{InitialState, LawSpec, SystemParams};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let samples: u64 = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "1000".into())
        .parse()?;
    let root = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../configs/dispersion-demo.json"
    );
    let cfg: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(root)?)?;
    let mut s: DispersionSettings = serde_json::from_value(cfg["dispersion"].clone())?;
    s.samples = samples;
    let p = SystemParams::table1();
    let init = InitialState::at_rest(p.initial_length_m);
    let law = match std::env::args().nth(2).as_deref() {
        Some("feedback") => {
            let path = concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/../../configs/feedback-law8-f100.json"
            );
            let fb: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path)?)?;
            serde_json::from_value(fb["law"].clone())?
        }
        Some(other) => return Err(format!("unknown law {other:?} (only `feedback`)").into()),
        None => LawSpec::paper_law8(),
    };
    let run = run_dispersion(&p, &law, &init, &s, Shard::WHOLE, &Silent)?;
    let mut counts = [0u64; 6];
    for r in &run.samples {
        for (k, m) in Mode::ALL.iter().enumerate() {
            counts[k] += u64::from(r.fails(*m, &s.requirements));
        }
        println!(
            "{}",
            serde_json::json!([
                r.index,
                r.outcome,
                r.collision_time_s,
                r.docking_time_s,
                r.docking_speed_mps,
                r.peak_tension_n
            ])
        );
    }
    let names = Mode::ALL.map(|m| format!("{m:?}"));
    eprintln!("{samples} samples: {names:?} = {counts:?}");
    Ok(())
}
