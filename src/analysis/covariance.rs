//! The paper's method: the filter's covariance along the exact truth (ideal sensors, the
//! filter started on the truth), the paper's figures and the estimation percentage, and the
//! quantities the reports use.

use super::sigma_quantities;
use crate::config::{Config, ConfigError};
use crate::filter::Filter;
use crate::sim::manoeuvre::Manoeuvre;
use crate::sim::{SensorErrors, SensorSim, TrajectorySpec, Truth};
use crate::solution::{SigmaSolution, Solution};
use crate::state::StateGroup;

/// The state groups of the paper's table, in its order.
const PAPER_GROUP_ORDER: [StateGroup; 5] = [
    StateGroup::GyroBias,
    StateGroup::AccelBias,
    StateGroup::Current,
    StateGroup::Log,
    StateGroup::Attitude,
];

/// The quantities the reports use (`summary.json` keys, the paper's table): the sigmas of the
/// paper's state groups in the paper's order, by short name (`gyro_bias_x`).
pub fn summary_keys() -> Vec<&'static str> {
    PAPER_GROUP_ORDER
        .iter()
        .flat_map(|&g| sigma_quantities().filter(move |q| q.state_group == Some(g)))
        .map(|q| q.short_name())
        .collect()
}

/// Reads a sigma by its short name (`heading` for `sigma.heading`).
pub fn sigma_by_key(s: &SigmaSolution, key: &str) -> Option<f64> {
    let q = sigma_quantities().find(|q| q.short_name() == key)?;
    Some((q.get)(&Solution {
        sigma: *s,
        ..Solution::default()
    }))
}

/// The paper's figures, `(key, time \[s\], percent)`; its text gives "accelerometer bias",
/// "gyro x, y", "sea current" without an axis, so both axes carry the same figure.
pub const PAPER_PERCENT: [(&str, u32, f64); 8] = [
    ("gyro_bias_x", 500, 90.0),
    ("gyro_bias_y", 500, 90.0),
    ("current_north", 500, 50.0),
    ("current_east", 500, 50.0),
    ("accel_bias_x", 500, 33.0),
    ("accel_bias_y", 500, 33.0),
    ("gyro_bias_z", 500, 10.0),
    ("gyro_bias_z", 1200, 50.0),
];

/// Estimation percentage `100·(1 − σ(t)/σ(0))`.
pub fn estimation_percent(sigma0: f64, sigma_t: f64) -> f64 {
    100.0 * (1.0 - sigma_t / sigma0)
}

/// One row of a sigma time series.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SigmaRecord {
    /// Time \[s\].
    pub t: f64,
    /// The filter's sigmas at `t`.
    pub sigma: SigmaSolution,
}

/// The paper's scenario for a configuration: its truth and the filter configuration whose
/// initial velocity is the truth's (speed 4.572 m/s along `init.heading`).
pub fn paper_truth(cfg: &Config, duration: f64) -> (Truth, Config) {
    scenario_truth(cfg, &Manoeuvre::default(), duration)
}

/// The exact truth of a manoeuvre ([`Manoeuvre`]) and the filter configuration whose initial
/// velocity is the truth's (the manoeuvre's speed along `init.heading`).
pub fn scenario_truth(cfg: &Config, manoeuvre: &Manoeuvre, duration: f64) -> (Truth, Config) {
    let spec = TrajectorySpec::with_manoeuvre(cfg, manoeuvre, duration);
    let mut filter_cfg = *cfg;
    filter_cfg.init_v_north = spec.speed * spec.heading0.cos();
    filter_cfg.init_v_east = spec.speed * spec.heading0.sin();
    (Truth::new(spec), filter_cfg)
}

/// The paper's method: the filter's covariance along the exact truth (ideal sensors, the
/// filter started on the truth), recorded every `record_every` seconds from 0 to `duration`.
pub fn covariance_analysis(
    cfg: &Config,
    duration: f64,
    record_every: f64,
) -> Result<Vec<SigmaRecord>, ConfigError> {
    covariance_analysis_with(cfg, &Manoeuvre::default(), duration, record_every)
}

/// [`covariance_analysis`] along the trajectory of a manoeuvre (the paper's at
/// [`Manoeuvre::default`]).
pub fn covariance_analysis_with(
    cfg: &Config,
    manoeuvre: &Manoeuvre,
    duration: f64,
    record_every: f64,
) -> Result<Vec<SigmaRecord>, ConfigError> {
    manoeuvre.validate()?;
    let (truth, filter_cfg) = scenario_truth(cfg, manoeuvre, duration);
    let mut filter = Filter::new(&filter_cfg)?;
    let rate = 1.0 / cfg.imu_max_step;
    let samples = SensorSim::new(&truth, SensorErrors::default(), rate, 0);
    let every = (record_every * rate).round().max(1.0) as u64;
    let total = (duration * rate).round() as u64;
    let mut out = vec![SigmaRecord {
        t: 0.0,
        sigma: filter.solution().sigma,
    }];
    for (k, s) in samples.take(total as usize).enumerate() {
        filter
            .step_strict(&s.step_input())
            .expect("simulated samples are finite");
        if (k as u64 + 1) % every == 0 {
            out.push(SigmaRecord {
                t: (k as u64 + 1) as f64 / rate,
                sigma: filter.solution().sigma,
            });
        }
    }
    Ok(out)
}

/// The record closest to time `t`.
pub fn record_at(records: &[SigmaRecord], t: f64) -> &SigmaRecord {
    records
        .iter()
        .min_by(|a, b| (a.t - t).abs().total_cmp(&(b.t - t).abs()))
        .expect("non-empty records")
}
