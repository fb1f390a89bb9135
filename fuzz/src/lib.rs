//! The fuzzed request: any bytes are parsed as a document, validated and, within a small work
//! budget, run through `verify`, rigid `solve` and `simulate`. The promises of docs/limits.md
//! hold for every input: no panic, parse and validation errors are invalid input naming where
//! (never a failed run), and a response holds only finite numbers. A broken promise panics,
//! which is what libFuzzer (`fuzz_targets/request.rs`) and the corpus run of the normal test
//! suite (`tests/hardening.rs`) report.

use tether_api::{finite, ApiError, Config, Document, Optimise};
use tether_sim::Model;

/// Most integration steps a fuzzed simulation may take (`simulation.max_steps` is capped to
/// it): a run that needs more ends as a failed run, quickly.
pub const STEP_BUDGET: u64 = 20_000;

/// Largest rigid LP a fuzzed `solve` runs (`samples` × `terms`); larger ones are skipped.
pub const LP_BUDGET: usize = 1_000;

/// Checks an error's promises: it says what is wrong, and an invalid input's message starts
/// with its path (keys may hold any text, spaces too).
fn check_error(e: &ApiError) {
    assert!(!e.message().is_empty(), "an error without a message: {e:?}");
    if let Some(p) = e.path() {
        let p = p.to_string();
        assert!(
            e.to_string().starts_with(&p),
            "the message names its path: {e}"
        );
    }
}

/// Runs one fuzzed request (see the module docs). Panics on a broken promise.
///
/// ```
/// tether_fuzz::request(br#"{"simulation": {"model": "rigid"}}"#);
/// tether_fuzz::request(b"{\"system\": {\"thrust_n\": 1, \"thrust_n\": 2}}");
/// tether_fuzz::request(b"\xff not even text");
/// ```
pub fn request(data: &[u8]) {
    let doc = match Document::from_bytes(data) {
        Ok(d) => d,
        Err(e) => {
            check_error(&e);
            assert!(e.is_invalid(), "reading a document never fails a run: {e}");
            return;
        }
    };
    let silent = &tether_optim::Silent;
    if cheap_to_verify(&doc) {
        let _ = outcome(tether_api::verify("fuzz", &doc, silent));
    }
    let Document::Config(cfg) = &doc else {
        return;
    };
    if let Some(small) = small_rigid_problem(cfg) {
        let _ = outcome(tether_api::solve("fuzz", &small, silent));
    }
    // The trajectory's size is bounded by the api's limits; the steps by the budget.
    let mut capped = cfg.as_ref().clone();
    capped.simulation.max_steps = capped.simulation.max_steps.min(STEP_BUDGET);
    let doc = Document::Config(Box::new(capped));
    if let Ok(r) = outcome(tether_api::simulate("fuzz", &doc)) {
        if r.summary.model == Model::Viscoelastic {
            assert!(
                r.summary.steps <= STEP_BUDGET,
                "the step budget was exceeded"
            );
        }
    }
}

/// A response's promises: finite numbers throughout; an error's, see [`check_error`].
fn outcome<T: serde::Serialize>(r: tether_api::Result<T>) -> Result<T, ()> {
    match r {
        Ok(v) => {
            if let Err(e) = finite::check(&v) {
                panic!("a response with a non-finite number: {e}");
            }
            Ok(v)
        }
        Err(e) => {
            check_error(&e);
            Err(())
        }
    }
}

/// `verify` against the rigid tether costs O(terms³); against scenarios it runs many
/// viscoelastic simulations, skipped here.
fn cheap_to_verify(doc: &Document) -> bool {
    let optimise = match doc {
        Document::Config(c) => c.optimise.as_ref(),
        Document::Result(r) => r.optimise.as_ref(),
    };
    !matches!(optimise, Some(Optimise::Viscoelastic(_)))
}

/// The config when its `optimise` section is a rigid problem within [`LP_BUDGET`].
fn small_rigid_problem(cfg: &Config) -> Option<Config> {
    let s = match &cfg.optimise {
        None => return None,
        Some(Optimise::Rigid(s)) => s,
        Some(Optimise::Viscoelastic(_)) => return None,
    };
    (s.samples.saturating_mul(s.terms) <= LP_BUDGET).then(|| cfg.clone())
}
