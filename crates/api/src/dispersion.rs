//! The `dispersion` operation: a law's Monte Carlo dispersion over uncertain parameters (the
//! config's `dispersion` section), one shard at a time; merging shard results; replaying one
//! sample as a `simulate` config. A single run and the merge of its shards summarise to the
//! same document, bit for bit.

use tether_optim::dispersion::{
    self, DispersionSettings, DispersionSummary, ImportanceShard, Method, RareEventResult,
    SensitivityResult, Shard, ShardResult,
};
use tether_optim::{Observer, OptimError};
use tether_sim::{InitialState, Param, SimSettings, SystemParams};

use crate::config::Config;
use crate::error::{ApiError, Result};
use crate::input::{self, optimise_error};
use crate::limits;

/// What a dispersion call may override from the config's `dispersion` section (the CLI's
/// `--samples`, `--seed` and `--method`), and which shard it runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct DispersionOptions {
    /// Overrides `dispersion.samples`.
    pub samples: Option<u64>,
    /// Overrides `dispersion.seed`.
    pub seed: Option<u64>,
    /// The shard to run (`None`: all samples).
    pub shard: Option<Shard>,
    /// Overrides `dispersion.method` ([`method_named`] reads one from its name).
    pub method: Option<Method>,
}

/// The dispersion method called `name` (`monte_carlo`, `sobol`, `lhs`, `subset`,
/// `importance`), or an invalid `method` naming them.
pub fn method_named(name: &str) -> Result<Method> {
    serde_json::from_value(serde_json::Value::String(name.to_string())).map_err(|_| {
        ApiError::invalid(
            "method",
            format!(
                "must be one of monte_carlo, sobol, lhs, subset, importance, got {}",
                serde_json::Value::String(name.to_string())
            ),
        )
    })
}

/// The validated settings of a config's dispersion with the options applied.
pub fn dispersion_settings(cfg: &Config, opts: &DispersionOptions) -> Result<DispersionSettings> {
    cfg.refuse_law_plan("a dispersion")?;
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
    if let Some(m) = opts.method {
        s.method = m;
    }
    let system = input::system(&cfg.system)?;
    let initial = cfg.initial_or_default();
    limits::check_initial(&initial).map_err(|e| e.within("initial_state"))?;
    let law = cfg.law_or_default();
    input::law_size(&law).map_err(|e| e.within("law"))?;
    s.validate(&system, &law, &initial).map_err(relative)?;
    check_run_bounds(&s, &system, &initial)?;
    if s.sensitivity.is_some() && opts.shard.is_some() {
        return Err(ApiError::invalid(
            "dispersion.sensitivity",
            "goes with a whole run: its N (d + 2) runs are not split into shards; remove it \
             to run a shard",
        ));
    }
    Ok(s)
}

/// The bounds of `simulate` on every sample's run, at the worst a sample can draw: the step
/// count at the longest t_k (`dispersion.integrator.step_s` / `max_step_s`) and the docking
/// radius below the shortest L0 (`dispersion.requirements.docking_radius_m`, also checked by
/// the library against drawn L0s).
fn check_run_bounds(
    s: &DispersionSettings,
    system: &SystemParams,
    initial: &InitialState,
) -> Result<()> {
    let (_, longest) = s.reachable(Param::Duration, system, initial);
    let (shortest, _) = s.reachable(Param::InitialLength, system, initial);
    let set = s.sample_settings(longest);
    limits::check_steps(&set, longest).map_err(|e| e.within("dispersion.integrator"))?;
    limits::check_docking(set.docking_radius_m, shortest)
        .map_err(|e| e.within("dispersion.requirements"))
}

/// Setting errors name paths inside the section; errors of the nominal system, state and law
/// (from tether-sim) already name theirs.
fn relative(e: OptimError) -> ApiError {
    match e {
        OptimError::InvalidSetting { .. } => ApiError::from(e).within("dispersion"),
        other => optimise_error(other, false),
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
    .map_err(relative)
}

/// Whether a config's dispersion (with the options' method, if any) is a rare-event run (`dispersion.method` `subset` or
/// `importance`: [`dispersion_rare`]) rather than a run of samples ([`dispersion_run`]).
pub fn is_rare_event(cfg: &Config, opts: &DispersionOptions) -> bool {
    opts.method
        .or_else(|| cfg.dispersion.as_ref().map(|s| s.method))
        .is_some_and(|m| m.is_rare_event())
}

/// Runs a rare-event dispersion (`dispersion.method` `subset` or `importance`): per failure
/// mode of `dispersion.rare_modes` the estimate with its coefficient of variation and runs,
/// and the most probable failure point in physical units. This is the whole run
/// (`opts.shard` must be `None` or 0/1): importance sampling runs a shard with
/// [`dispersion_importance_shard`], and subset simulation, which runs level by level, does not
/// shard. `samples` is ignored (each method's own settings say how many runs it makes).
pub fn dispersion_rare(
    cfg: &Config,
    opts: &DispersionOptions,
    observer: &dyn Observer,
) -> Result<RareEventResult> {
    if opts.shard.is_some_and(|s| s.count > 1) {
        return Err(ApiError::invalid(
            "shard",
            "a whole rare-event run takes no shard: importance sampling runs one with \
             dispersion_importance_shard, subset simulation runs level by level and does not \
             shard",
        ));
    }
    let s = dispersion_settings(cfg, opts)?;
    dispersion::run_rare_event(
        &cfg.system,
        &cfg.law_or_default(),
        &cfg.initial_or_default(),
        &s,
        observer,
    )
    .map_err(relative)
    .and_then(crate::finite::checked)
}

/// Runs shard `opts.shard` (`None`: 0/1) of an importance-sampling dispersion: every shard
/// repeats the cross-entropy adaptation and the design-point search, and runs its share of
/// the final samples; [`dispersion_importance_merge`] of all shards equals
/// [`dispersion_rare`] bit for bit. Any other method is an invalid `dispersion.method`.
pub fn dispersion_importance_shard(
    cfg: &Config,
    opts: &DispersionOptions,
    observer: &dyn Observer,
) -> Result<ImportanceShard> {
    let s = dispersion_settings(cfg, opts)?;
    dispersion::run_importance_shard(
        &cfg.system,
        &cfg.law_or_default(),
        &cfg.initial_or_default(),
        &s,
        opts.shard.unwrap_or(Shard::WHOLE),
        observer,
    )
    .map_err(relative)
    .and_then(crate::finite::checked)
}

/// Merges the shards of one importance-sampling dispersion (every shard exactly once, all
/// with the same adaptation) into the result of the whole run.
pub fn dispersion_importance_merge(shards: &[ImportanceShard]) -> Result<RareEventResult> {
    dispersion::merge_importance(shards)
        .map_err(ApiError::from)
        .and_then(crate::finite::checked)
}

/// The Sobol indices `dispersion.sensitivity` asks for (`None` when it asks none): N (d + 2)
/// runs of the samples' model beside the run of samples, deterministic for the seed.
/// `dispersion.sensitivity` goes with a whole run only (checked by
/// [`dispersion_settings`]).
pub fn dispersion_sensitivity(
    cfg: &Config,
    opts: &DispersionOptions,
    observer: &dyn Observer,
) -> Result<Option<SensitivityResult>> {
    let s = dispersion_settings(cfg, opts)?;
    dispersion::run_sensitivity(
        &cfg.system,
        &cfg.law_or_default(),
        &cfg.initial_or_default(),
        &s,
        observer,
    )
    .map_err(relative)
    .and_then(crate::finite::checked)
}

/// The summary of a whole `run` of a config's dispersion with the Sobol indices of its
/// `dispersion.sensitivity` ([`dispersion_sensitivity`]), as the CLI, Python and the service
/// give it.
pub fn dispersion_whole_summary(
    cfg: &Config,
    opts: &DispersionOptions,
    run: &ShardResult,
    observer: &dyn Observer,
) -> Result<DispersionSummary> {
    let mut summary = dispersion::summarize(run);
    summary.sobol_indices = dispersion_sensitivity(cfg, opts, observer)?;
    Ok(summary)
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
/// initial state, the sample's law (a feedback law with its drawn fields and the sample's
/// sensor-noise seed), its `law_plan` (the nominal values of the drawn masses, thrust, EA and
/// C, which the law planned with), and the simulation settings every sample runs with.
pub fn dispersion_replay(cfg: &Config, opts: &DispersionOptions, index: u64) -> Result<Config> {
    let s = dispersion_settings(cfg, opts)?;
    let nominal = cfg.law_or_default();
    let sample = dispersion::replay(&cfg.system, &nominal, &cfg.initial_or_default(), &s, index)
        .map_err(|e| match e.field() {
            Some(p) if *p == "index" => ApiError::invalid("index", ApiError::from(e).message()),
            _ => relative(e),
        })?;
    let system = sample.system;
    // The sample's own settings (the default output step up to t_k = 1000 s), so the replay
    // reproduces its record and can be plotted.
    let simulation: SimSettings = s.sample_settings(system.duration_s);
    Ok(Config {
        system,
        law: Some(sample.law),
        initial_state: Some(sample.initial),
        simulation,
        // What the sample's law planned with where it differs from the run's system.
        law_plan: crate::plan::LawPlan::between(&sample.plan, &system),
        ..Config::default()
    })
}
