//! Sweeps the manoeuvre time t_k for Table 1 (cosine family, F free in [0, 500] N, T_min 1 N)
//! and prints t_k, the optimal thrust F*, the certified peak, the physical bound and the gap;
//! then the acceptance figures of docs/optimisation.md.
//!
//! `cargo run --release -p tether-optim --example sweep`

use tether_optim::{peak_lower_bound_range, solve, Family, Problem, Status, ThrustSpec};
use tether_sim::{LawSpec, Rigid, SeriesLaw, SystemParams};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let terms = 22;
    println!("Table 1, cosine family, {terms} terms, F free in [0, 500] N, T_min = 1 N");
    println!(
        "{:>6} {:>10} {:>10} {:>10} {:>8} {:>6}",
        "t_k/s", "F*/N", "peak/N", "bound/N", "gap/%", "ms"
    );
    for tk in [30.0, 40.0, 50.0, 60.0, 80.0, 100.0, 120.0] {
        let mut p = Problem::table1();
        p.system.duration_s = tk;
        p.settings.terms = terms;
        let t0 = std::time::Instant::now();
        let s = solve(&p)?;
        let ms = t0.elapsed().as_secs_f64() * 1e3;
        if s.status != Status::Optimal {
            println!("{tk:>6} {:?}: {:?}", s.status, s.message);
            continue;
        }
        println!(
            "{:>6} {:>10.4} {:>10.4} {:>10.4} {:>8.3} {:>6.1}",
            tk,
            s.thrust_n.unwrap_or(f64::NAN),
            s.peak_tension_n.unwrap_or(f64::NAN),
            s.lower_bound_peak_tension_n.unwrap_or(f64::NAN),
            s.gap_to_bound_percent.unwrap_or(f64::NAN),
            ms
        );
    }

    println!("\nAcceptance figures (Table 1, T_min = 0 unless stated):");
    let t1 = SystemParams::table1();
    let b = tether_optim::peak_lower_bound_fixed(&t1, 100.0, 0.0).ok_or("no bound")?;
    println!("  bound at F = 100 N:            {:.4} N", b.peak_tension_n);
    let b = peak_lower_bound_range(&t1, 0.0, 500.0, 0.0).ok_or("no bound")?;
    println!(
        "  bound, F free:                 {:.4} N at F = {:.4} N",
        b.peak_tension_n, b.thrust_n
    );
    let o = tether_optim::odd_cosine_peak_limit(&t1, 100.0, 0.0).ok_or("no bound")?;
    println!("  odd-cosine limit at F = 100 N: {:.4} N", o.peak_tension_n);
    let law8 = SeriesLaw::new(&LawSpec::paper_law8(), 20.0, 50.0)?;
    println!(
        "  law (8) peak at F = 100 N:     {:.4} N",
        Rigid::new(&t1, &law8)?.tension_extrema().max_n
    );
    for (family, terms, thrust) in [
        (Family::OddCosine, 4, Some(100.0)),
        (Family::OddCosine, 8, Some(100.0)),
        (Family::OddCosine, 16, Some(100.0)),
        (Family::Cosine, 12, Some(100.0)),
        (Family::Cosine, 20, Some(100.0)),
        (Family::Cosine, 30, Some(100.0)),
        (Family::Cosine, 12, None),
        (Family::Cosine, 20, None),
        (Family::Cosine, 30, None),
    ] {
        let mut p = Problem::table1();
        p.settings.family = family;
        p.settings.terms = terms;
        p.settings.min_tension_n = 0.0;
        if let Some(f) = thrust {
            p.settings.thrust_n = ThrustSpec::Fixed(f);
        }
        let t0 = std::time::Instant::now();
        let s = solve(&p)?;
        println!(
            "  {:<10} {:>2} terms, F {:<5}: {:?} peak {:.4} N at F = {:.4} N, bound {:.4} N, gap {:.3} %, {} LPs, {} Newton steps, {:.1} ms",
            family.name(),
            terms,
            thrust.map_or("free".to_string(), |f| f.to_string()),
            s.status,
            s.peak_tension_n.unwrap_or(f64::NAN),
            s.thrust_n.unwrap_or(f64::NAN),
            s.lower_bound_peak_tension_n.unwrap_or(f64::NAN),
            s.gap_to_bound_percent.unwrap_or(f64::NAN),
            s.lp_solves,
            s.newton_steps,
            t0.elapsed().as_secs_f64() * 1e3
        );
    }
    Ok(())
}
