//! The fuzzed request: any bytes are parsed as a document, validated and, within a small work
//! budget, run through `verify`, rigid `solve`, `simulate` and the settings of a `dispersion`
//! (with its replay, and a small rigid run); bytes that read as a dispersion shard go through
//! `dispersion merge`'s reader instead. The promises of docs/limits.md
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
    if let Some(shard) = shard_of(data) {
        merge(shard);
        return;
    }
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
    if cfg.dispersion.is_some() {
        dispersion(cfg);
    }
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

/// Most samples a fuzzed dispersion runs (rigid model only: closed form, no steps).
pub const SAMPLE_BUDGET: u64 = 4;

/// A dispersion's settings: validated (an error names its path and is invalid input), sample
/// 0 replayed as a `simulate` config that is itself valid, and a rigid dispersion run over
/// at most [`SAMPLE_BUDGET`] samples whose shard reads back through the merge.
fn dispersion(cfg: &Config) {
    let opts = tether_api::DispersionOptions {
        samples: cfg
            .dispersion
            .as_ref()
            .map(|d| d.samples.min(SAMPLE_BUDGET)),
        ..Default::default()
    };
    let Ok(settings) = outcome(tether_api::dispersion_settings(cfg, &opts)) else {
        return;
    };
    if let Ok(replay) = outcome(tether_api::dispersion_replay(cfg, &opts, 0)) {
        let doc = Document::Config(Box::new(replay));
        let e = tether_api::dispersion_settings(cfg, &opts).err();
        assert!(e.is_none(), "settings validated twice differ: {e:?}");
        if let Err(e) = tether_api::simulate("fuzz", &doc) {
            assert!(
                !e.is_invalid(),
                "a replayed sample of valid settings is a valid config: {e}"
            );
        }
    }
    if settings.model != Model::Rigid {
        return;
    }
    if let Ok(run) = outcome(tether_api::dispersion_run(
        cfg,
        &opts,
        &tether_optim::Silent,
    )) {
        let _ = outcome(Ok(tether_api::dispersion_summary(&run)));
        let merged = tether_api::dispersion_merge(std::slice::from_ref(&run));
        assert!(merged.is_ok(), "a run's own shard merges: {merged:?}");
    }
}

/// The bytes as a dispersion shard file, if they read as one.
fn shard_of(data: &[u8]) -> Option<tether_api::ShardResult> {
    let v = tether_api::parse::document(data).ok()?;
    tether_api::parse::typed(v).ok()
}

/// `dispersion merge` of one shard read from the fuzzer: refused as invalid input naming its
/// path, or merged into a summary with only finite numbers whose every record checks out.
fn merge(shard: tether_api::ShardResult) {
    if shard.settings.samples > 10_000 {
        return;
    }
    let Ok(run) = outcome(tether_api::dispersion_merge(std::slice::from_ref(&shard))) else {
        return;
    };
    for r in &run.samples {
        let c = tether_optim::check_record(&run.settings, run.shard, r);
        assert!(c.is_ok(), "a merged record is consistent: {c:?}");
    }
    let _ = outcome(Ok(tether_api::dispersion_summary(&run)));
}
