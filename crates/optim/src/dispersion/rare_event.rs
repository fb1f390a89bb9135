//! The rare-event entry point: subset simulation, or importance sampling as the merge of its
//! one shard `0/1` (so a sharded run and a whole one are the same computation).

use super::engine::Shard;
use super::importance_shard::{merge_importance, run_importance_shard};
use super::settings::{DispersionSettings, Method};
use super::tail::{check_rare, run_subset, RareEventResult};
use crate::error::Result;
use crate::Observer;
use tether_sim::{InitialState, LawSpec, SystemParams};

/// Runs subset simulation or importance sampling (the settings' `method`) for every mode of
/// `rare_modes`, one run per mode, and searches each mode's most probable failure point
/// (subset simulation: from the failing sample nearest the origin; importance sampling: from
/// the failing cross-entropy stage sample nearest the origin, which every shard has).
/// Importance sampling is exactly [`merge_importance`] of its one shard `0/1`
/// ([`run_importance_shard`]). Deterministic for the seed on any number of threads.
///
/// Errors: invalid settings, a method that is not a rare-event one, a law that cannot be
/// built for the nominal system, [`crate::OptimError::Cancelled`] (checked between modes).
pub fn run_rare_event(
    system: &SystemParams,
    law: &LawSpec,
    initial: &InitialState,
    s: &DispersionSettings,
    observer: &dyn Observer,
) -> Result<RareEventResult> {
    check_rare(system, law, initial, s)?;
    if s.method == Method::Importance {
        let whole = run_importance_shard(system, law, initial, s, Shard::WHOLE, observer)?;
        return merge_importance(std::slice::from_ref(&whole));
    }
    run_subset(system, law, initial, s, observer)
}
