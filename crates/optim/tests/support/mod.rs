//! What several integration tests share: the located collision edge of law (8).
#![allow(clippy::unwrap_used, dead_code)]

use tether_sim::{
    simulate, InitialState, LawSpec, LengthLaw, SimSettings, StopAt, SystemParams, TensionForm,
};

/// The x1(0) beyond which law (8) at Table 1 (F = 100 N, viscoelastic, paper form) collides,
/// by bisection on [20, 27] m to 1e-9 m (26 m, Fig. 4d, collides; 20 m does not).
pub fn collision_edge() -> f64 {
    let p = SystemParams::table1();
    let law = LengthLaw::build(&LawSpec::paper_law8(), &p, &InitialState::at_rest(20.0)).unwrap();
    let set = SimSettings {
        stop_at: StopAt::Collision,
        ..SimSettings::default()
    };
    let collides = |x: f64| {
        simulate(
            &p.with_tension(TensionForm::Paper),
            &law,
            &InitialState::at_rest(x),
            &set,
        )
        .unwrap()
        .summary
        .collided
    };
    let (mut lo, mut hi) = (20.0, 27.0);
    assert!(!collides(lo) && collides(hi));
    while hi - lo > 1e-9 {
        let mid = 0.5 * (lo + hi);
        if collides(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    0.5 * (lo + hi)
}
