//! The `dispersion` operation: a law's Monte Carlo dispersion over uncertain parameters (the
//! config's `dispersion` section), one shard at a time; merging shard results; replaying one
//! sample as a `simulate` config. A single run and the merge of its shards summarise to the
//! same document, bit for bit.

use tether_optim::dispersion::{self, DispersionSettings, DispersionSummary, Shard, ShardResult};
use tether_optim::Observer;
use tether_sim::SimSettings;

use crate::config::Config;
use crate::error::{ApiError, Result};
use crate::input::{self, optimise_error};

/// What a dispersion call may override from the config's `dispersion` section (the CLI's
/// `--samples` and `--seed`), and which shard it runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct DispersionOptions {
    /// Overrides `dispersion.samples`.
    pub samples: Option<u64>,
    /// Overrides `dispersion.seed`.
    pub seed: Option<u64>,
    /// The shard to run (`None`: all samples).
    pub shard: Option<Shard>,
}

/// The validated settings of a config's dispersion with the options applied.
pub fn dispersion_settings(cfg: &Config, opts: &DispersionOptions) -> Result<DispersionSettings> {
    let Some(mut s) = cfg.dispersion.clone() else {
        return Err(ApiError::invalid(
            "dispersion",
            "missing: a dispersion needs a `dispersion` section naming the uncertain parameters",
        ));
    };
    if let Some(n) = opts.samples {
        s.samples = n;
    }
    if let Some(seed) = opts.seed {
        s.seed = seed;
    }
    let system = input::system(&cfg.system)?;
    let law = cfg.law_or_default();
    input::law_size(&law).map_err(|e| e.within("law"))?;
    s.validate(&system, &cfg.initial_or_default())
        .map_err(|e| relative(e.into()))?;
    Ok(s)
}

/// Setting errors name paths inside the section; the nominal system's already name theirs.
fn relative(e: ApiError) -> ApiError {
    match e.path().map(ToString::to_string) {
        Some(p)
            if p.starts_with("system")
                || p.starts_with("initial_state")
                || p.starts_with("law") =>
        {
            e
        }
        Some(_) => e.within("dispersion"),
        None => e,
    }
}

/// Runs the dispersion of a config (its `system`, `law`, `initial_state` are the nominal
/// values; its `dispersion` section the uncertainty) over one shard of the samples. The
/// result keeps one record per sample, no trajectories; [`dispersion_summary`] summarises it.
pub fn dispersion_run(
    cfg: &Config,
    opts: &DispersionOptions,
    observer: &dyn Observer,
) -> Result<ShardResult> {
    let s = dispersion_settings(cfg, opts)?;
    let shard = opts.shard.unwrap_or(Shard::WHOLE);
    dispersion::run_dispersion(
        &cfg.system,
        &cfg.law_or_default(),
        &cfg.initial_or_default(),
        &s,
        shard,
        observer,
    )
    .map_err(|e| relative(optimise_error(e, false)))
}

/// The summary of a whole run or of merged shards (failure probabilities with their
/// Clopper–Pearson intervals, quantiles, worst samples, sensitivities).
pub fn dispersion_summary(run: &ShardResult) -> DispersionSummary {
    dispersion::summarize(run)
}

/// Merges the shard results of one dispersion (every shard exactly once) into the result of a
/// single run over all samples.
pub fn dispersion_merge(shards: &[ShardResult]) -> Result<ShardResult> {
    dispersion::merge_shards(shards).map_err(ApiError::from)
}

/// Sample `index` of a config's dispersion as a `simulate` config: the drawn system and
/// initial state, the law, and the simulation settings every sample runs with.
pub fn dispersion_replay(cfg: &Config, opts: &DispersionOptions, index: u64) -> Result<Config> {
    let s = dispersion_settings(cfg, opts)?;
    let (system, initial) = dispersion::replay(&cfg.system, &cfg.initial_or_default(), &s, index)
        .map_err(|e| {
        let e = ApiError::from(e);
        if e.path().is_some_and(|p| *p == "index") {
            ApiError::invalid("index", e.message())
        } else {
            relative(e)
        }
    })?;
    let law = cfg.law_or_default();
    // The run's own settings, with the default output step so the replay can be plotted.
    let simulation: SimSettings = s.sim_settings(SimSettings::default().output_step_s);
    Ok(Config {
        system,
        law: Some(law),
        initial_state: Some(initial),
        simulation,
        ..Config::default()
    })
}
