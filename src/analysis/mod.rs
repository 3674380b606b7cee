//! Analysis: the paper's covariance analysis, estimation percentages, and the Monte Carlo of
//! the full nonlinear filter on simulated sensors with consistency statistics.
//!
//! One module per job, every item re-exported here (callers use `analysis::…`):
//!
//! - `covariance`: the paper's method — the filter's covariance along the exact truth
//!   ([`covariance_analysis`]), the paper's figures and the estimation percentage, the
//!   quantities of the reports ([`summary_keys`]).
//! - `scenario`: one Monte Carlo draw ([`draw_scenario_with`]: truth with current and
//!   sideslip, sensor errors, initial errors, position fixes, log outages and faults).
//! - `runs`: running the filter on drawn scenarios ([`run_scenario`], [`monte_carlo_run`],
//!   [`monte_carlo`]) and what a run records ([`McRecord`]: errors, sigmas, NEES per group).
//! - `statistics`: the consistency statistics of a campaign ([`consistency`],
//!   [`ConsistencyAccumulator`]: rms(error/σ), the mean NEES against its χ² band).

use crate::solution::{quantities_of, Group, QuantitySpec};

mod covariance;
mod runs;
mod scenario;
mod statistics;

pub use covariance::{
    covariance_analysis, covariance_analysis_with, estimation_percent, paper_truth, record_at,
    scenario_truth, sigma_by_key, summary_keys, SigmaRecord, PAPER_PERCENT,
};
pub use runs::{
    mc_components, mc_groups, monte_carlo, monte_carlo_run, position_error, rms_normalized_at,
    run_scenario, run_seed, McRecord, McSettings, MC_GROUPS_N, MC_N,
};
pub use scenario::{
    campaign_trajectories, draw_scenario, draw_scenario_with, McScenario, ScenarioOptions,
    Trajectory,
};
pub use statistics::{chi2_quantile, consistency, Consistency, ConsistencyAccumulator, GroupNees};

/// The sigma quantities of [`crate::solution::QUANTITIES`], in table order.
pub fn sigma_quantities() -> impl Iterator<Item = &'static QuantitySpec> {
    quantities_of(Group::Sigma)
}
