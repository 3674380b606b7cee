//! The navigation filter: strapdown INS + 17-state indirect-feedback Kalman filter, fed IMU
//! samples and log readings, asked for its solution ([`crate::solution`]).
//!
//! # Schedule
//!
//! Time runs from 0 at construction. The covariance is propagated on a grid of
//! `kf.period / n` with `n = ⌈kf.period / 1 s⌉` (so the grid step is at most 1 s); the log
//! update runs at every `kf.period`, i.e. on every n-th grid point, when the log reading given
//! with the step that reaches it is valid. [`Filter::step`] splits its `dt` into mechanization
//! sub-steps of at most `imu.max_step` and ends a sub-step exactly on every grid point, so the
//! same held inputs give the same filter whatever the caller's step size.
//!
//! # Feedback
//!
//! After each update the estimated errors are fed back — `V ← V − δV`, `Q ← (Q − δq)/|Q − δq|`,
//! sensor, log and current estimates `+=` their residuals — and the error state is reset to
//! zero. The covariance is kept (the reset removes the estimate, not the uncertainty), with its
//! quaternion rows and columns projected onto the tangent space of the new `Q`.
//!
//! # Files, one concern each
//!
//! - this file: the filter's state and its construction;
//! - [`inputs`]: plausibility checks and [`InputError`] (the inputs are [`crate::inputs`]);
//! - `step`: the step as a transaction, its schedule (sub-steps, grid points) and the AVX2
//!   build;
//! - `update`: the gated log update, the recovery rule, the position fix and the feedback;
//! - `health`: covariance health (positive semi-definiteness, repair, tangent projection);
//! - `report`: the solution by group ([`crate::solution`]);
//! - [`codec`]: the versioned, checked state serialisation.

pub mod codec;
mod health;
pub mod inputs;
mod report;
mod step;
mod update;

pub use codec::DecodeError;
pub use inputs::{
    check_step, InputError, INPUT_POLICY_STRICT, INPUT_POLICY_SUBSTITUTE, MAX_CALL_STEP,
    MAX_LATITUDE,
};
pub use step::StepReport;
pub use update::{
    check_fix, FixOutcome, DRIFT_GROWTH, FIX_SIGMA_START, KF_STATUS_BAD_INPUT, KF_STATUS_COASTING,
    KF_STATUS_FIX_REJECTED, KF_STATUS_INFLATED, KF_STATUS_LOG_INCONSISTENT, KF_STATUS_NORMAL,
    KF_STATUS_REACQUIRED, KF_STATUS_REJECTED, KF_STATUS_REPAIRED, KF_STATUS_VALUES, MAX_FIX_SIGMA,
};

use crate::attitude::{quat_from_euler, quat_from_euler_jacobian};
use crate::config::{Config, ConfigError};
use crate::error_model::MatN;
use crate::kalman;
use crate::solution::{AidSolution, KfSolution};
use crate::state::{BAX, BAY, BGX, BGY, BGZ, CE, CN, LB, PE, PN, Q0, SF, VE, VN};
use crate::strapdown::{LatitudeMemo, NavState};
use nalgebra::{Vector2, Vector3};

/// The filter's running estimates of the sensor errors and the current (measured = true +
/// error; for the log, measured = (1 + scale factor)·true + bias).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorEstimates {
    /// Accelerometer bias, body x and y [m/s²].
    pub accel_bias: Vector2<f64>,
    /// Gyro bias, body x, y, z [rad/s].
    pub gyro_bias: Vector3<f64>,
    /// Log scale-factor error [-].
    pub log_scale_factor: f64,
    /// Log bias [m/s].
    pub log_bias: f64,
    /// Sea current, the water's velocity over ground, north and east [m/s].
    pub current: Vector2<f64>,
}

/// The E.M.-log-aided strapdown INS with its 17-state Kalman filter.
///
/// `REFERENCE` selects the computations: `false` (the default, [`Filter`]) the optimised
/// ones; `true` ([`ReferenceFilter`]) the straightforward reference ones
/// ([`crate::strapdown::step_reference`], dense [`crate::error_model::discretize`] and
/// [`kalman::propagate`], the dense Joseph form): the yardstick of `tests/optimised.rs`,
/// chosen at compile time so that the hot path carries no switch.
#[derive(Clone, Debug, PartialEq)]
pub struct Filter<const REFERENCE: bool = false> {
    cfg: Config,
    nav: NavState,
    est: SensorEstimates,
    p: MatN,
    /// Completed grid points since start.
    grid_index: u64,
    /// Grid points per Kalman update.
    grid_per_update: u64,
    /// Grid step \[s\].
    grid_dt: f64,
    /// Time since the last grid point \[s\].
    acc_dt: f64,
    /// The part of `acc_dt` over which the covariance is already propagated (by a position
    /// fix inside the grid interval) \[s\]; 0 without fixes.
    prop_dt: f64,
    /// ∫ compensated f^b dt since the last propagation (grid point or fix) [m/s].
    acc_f: Vector3<f64>,
    /// ∫ compensated ω_ib^b dt since the last propagation (grid point or fix) \[rad\].
    acc_w: Vector3<f64>,
    /// Low-pass-filtered raw log reading [m/s] (time constant `log.smoothing_time`), fed with
    /// the mean reading of each update interval whose update was accepted; NaN until then.
    log_smoothed: f64,
    /// ∫ log reading dt over the valid samples of the current update interval \[m\].
    log_sum: f64,
    /// Valid-log time in the current update interval \[s\].
    log_time: f64,
    kf: KfSolution,
    /// With `imu.input = 1`: the previous step's compensated mean body rate ω̄_{k−1}
    /// [rad/s] (in body axes), for the two-sample coning and sculling terms of the next step
    /// ([`Filter::step`]); zero otherwise.
    prev_w: Vector3<f64>,
    /// With `imu.input = 1`: the previous step's compensated mean specific force f̄_{k−1}
    /// [m/s²] (body axes); zero otherwise.
    prev_f: Vector3<f64>,
    /// With `imu.input = 1`: the previous step's length h_{k−1} \[s\]; 0 before the first step
    /// (no compensation in it) and with `imu.input = 0`.
    prev_dt: f64,
    /// The last accepted IMU sample (gyro x, y, z, accel x, y, z;
    /// [`IMU_START`](crate::inputs::IMU_START) before any): what [`Filter::step`] substitutes
    /// for an implausible value.
    last_imu: [f64; 6],
    /// The IMU mounting `C_c^b` ([`Config::imu_mounting`]): the inputs are in the IMU's case
    /// axes and are rotated into the body axes before anything else; `None` when the case axes
    /// are the body axes.
    c_cb: Option<nalgebra::Matrix3<f64>>,
    /// The log-aiding history the gate's recovery and re-acquisition read
    /// ([`update`]'s rules).
    aiding: AidingHistory,
    /// Each aiding source's status record ([`crate::solution::AidSolution`]; its
    /// `time_since_used` holds the time of the last fused reading, [`Filter::time`]).
    aid: AidSolution,
    /// The sum of the innovations' log-likelihoods ([`Filter::log_likelihood`]).
    log_likelihood: f64,
    /// sin/cos memo of the mechanization (a pure cache, not serialised).
    memo: LatitudeMemo,
}

/// What the log update's recovery and re-acquisition rules remember of the aiding (times are
/// filter times, [`Filter::time`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct AidingHistory {
    /// Time of the last update accepted by the gate or the recovery rule, or of the last
    /// position fix applied \[s\] (0 at start).
    pub last_aided: f64,
    /// Time of the first accepted update of the current run of accepted updates \[s\].
    pub streak_start: f64,
    /// The free-inertial gap (time without an accepted update) that ended when the current
    /// run of accepted updates began \[s\].
    pub gap_before_streak: f64,
    /// Whether the current run of rejections is taken for INS drift after a free-inertial
    /// gap (re-acquisition) rather than for a wrong log (recovery rule).
    pub drift_run: bool,
    /// Whether the recovery rule found the log inconsistent (no plausible log bias and
    /// current explain it) since the last accepted update.
    pub log_inconsistent: bool,
    /// The norm of the innovation at the first refusal of the current (or last) run of
    /// refusals [m/s]; a run whose innovation grows to [`DRIFT_GROWTH`] times it is
    /// taken for INS drift.
    pub first_rejected_innovation: f64,
}

/// The filter with the reference computations (see [`Filter`]); not serialisable back into
/// itself: a decoded filter is always the optimised one.
#[doc(hidden)]
pub type ReferenceFilter = Filter<true>;

/// The initial error covariance of a configuration, at the initial attitude.
fn initial_covariance(cfg: &Config) -> MatN {
    let euler = Vector3::new(cfg.init_roll, cfg.init_pitch, cfg.init_heading);
    let mut p = MatN::zeros();
    for k in [VN, VE] {
        p[(k, k)] = cfg.sigma0_velocity.powi(2);
    }
    for k in [PN, PE] {
        p[(k, k)] = cfg.sigma0_position.powi(2);
    }
    let jq = quat_from_euler_jacobian(&euler);
    let att = nalgebra::Matrix3::from_diagonal(&Vector3::new(
        cfg.sigma0_roll.powi(2),
        cfg.sigma0_pitch.powi(2),
        cfg.sigma0_heading.powi(2),
    ));
    p.fixed_view_mut::<4, 4>(Q0, Q0)
        .copy_from(&(jq * att * jq.transpose()));
    for k in [BAX, BAY] {
        p[(k, k)] = cfg.sigma0_accel_bias.powi(2);
    }
    for k in [BGX, BGY, BGZ] {
        p[(k, k)] = cfg.sigma0_gyro_bias.powi(2);
    }
    p[(SF, SF)] = cfg.sigma0_log_scale_factor.powi(2);
    p[(LB, LB)] = cfg.sigma0_log_bias.powi(2);
    for k in [CN, CE] {
        p[(k, k)] = cfg.sigma0_current.powi(2);
    }
    kalman::symmetrize(&mut p);
    p
}

impl Filter {
    /// Builds a filter from a configuration, after validating it.
    pub fn new(cfg: &Config) -> Result<Self, ConfigError> {
        Self::build(cfg)
    }
}

impl ReferenceFilter {
    /// A filter that runs the reference computations (see [`Filter`]).
    pub fn new_reference(cfg: &Config) -> Result<Self, ConfigError> {
        Self::build(cfg)
    }
}

impl<const REFERENCE: bool> Filter<REFERENCE> {
    fn build(cfg: &Config) -> Result<Self, ConfigError> {
        cfg.validate()?;
        let euler = Vector3::new(cfg.init_roll, cfg.init_pitch, cfg.init_heading);
        let nav = NavState {
            lat: cfg.init_latitude,
            lon: cfg.init_longitude,
            h: cfg.init_height,
            v_n: Vector3::new(cfg.init_v_north, cfg.init_v_east, 0.0),
            q_bn: quat_from_euler(&euler),
        };
        let grid_per_update = (cfg.kf_period - 1e-9).ceil().max(1.0) as u64;
        Ok(Filter {
            cfg: *cfg,
            nav,
            est: SensorEstimates {
                accel_bias: Vector2::zeros(),
                gyro_bias: Vector3::zeros(),
                log_scale_factor: 0.0,
                log_bias: 0.0,
                current: Vector2::zeros(),
            },
            p: initial_covariance(cfg),
            grid_index: 0,
            grid_per_update,
            grid_dt: cfg.kf_period / grid_per_update as f64,
            acc_dt: 0.0,
            prop_dt: 0.0,
            acc_f: Vector3::zeros(),
            acc_w: Vector3::zeros(),
            log_smoothed: f64::NAN,
            log_sum: 0.0,
            log_time: 0.0,
            kf: KfSolution::default(),
            prev_w: Vector3::zeros(),
            prev_f: Vector3::zeros(),
            prev_dt: 0.0,
            last_imu: crate::inputs::IMU_START,
            c_cb: cfg.imu_mounting(),
            aiding: AidingHistory::default(),
            aid: AidSolution::default(),
            log_likelihood: 0.0,
            memo: LatitudeMemo::default(),
        })
    }

    /// The configuration in use: the one the filter was built with, with the tunable
    /// parameters as last changed by [`Filter::retune`].
    pub fn config(&self) -> &Config {
        &self.cfg
    }

    /// Changes the tunable parameters ([`crate::config::ParamVariability::Tunable`]: the
    /// noise densities `noise.*` and the gate `kf.gate`) of the running filter to those of
    /// `cfg`: all of it or, when refused, none of it. `cfg` must be valid and agree with the
    /// configuration in use on every other parameter (bit for bit, and on the analysis-only
    /// `quaternion_block`); otherwise the error names the first parameter at fault. The new
    /// values are used from the next time the filter reads them: the process noise from the
    /// next covariance propagation (grid point), the log noise and the gate from the next log
    /// update. Nothing else changes (the state, the covariance, the schedule).
    pub fn retune(&mut self, cfg: &Config) -> Result<(), ConfigError> {
        cfg.validate()?;
        for p in crate::config::PARAMETERS {
            if !p.is_tunable() && (p.get)(cfg).to_bits() != (p.get)(&self.cfg).to_bits() {
                return Err(ConfigError::NotTunable { name: p.name });
            }
        }
        if cfg.quaternion_block != self.cfg.quaternion_block {
            return Err(ConfigError::NotTunable {
                name: "quaternion_block",
            });
        }
        self.cfg = *cfg;
        Ok(())
    }

    /// Time since start \[s\].
    pub fn time(&self) -> f64 {
        self.grid_index as f64 * self.grid_dt + self.acc_dt
    }

    /// The INS navigation state.
    pub fn nav(&self) -> &NavState {
        &self.nav
    }

    /// The sensor-error and current estimates.
    pub fn estimates(&self) -> &SensorEstimates {
        &self.est
    }

    /// The N×N error covariance (state order of [`crate::state`]).
    pub fn covariance(&self) -> &MatN {
        &self.p
    }
}
