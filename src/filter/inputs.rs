//! What a step accepts: the plausibility checks and [`InputError`] (the inputs themselves are
//! the table of [`crate::inputs`]).

use crate::config::Config;
use crate::inputs::{check_value, Input, StepInput, IMU_INPUTS};
use crate::strapdown::NavState;
use std::fmt;

/// A sample the filter refuses; the filter is left exactly as it was.
#[derive(Clone, Debug, PartialEq)]
pub enum InputError {
    /// The step is not in (0, [`MAX_CALL_STEP`]] seconds.
    BadStep(f64),
    /// The step would take the solution out of its valid domain: a non-finite value, or a
    /// latitude beyond ±[`MAX_LATITUDE`] (the NED mechanization is singular at the poles).
    Diverged {
        /// What left the domain.
        what: &'static str,
    },
    /// A named input is NaN or infinite.
    NotFinite {
        /// The input's name (`imu.gyro_x`, ..., `log.speed`).
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// A named input that must be positive is not (`fix.sigma`).
    NotPositive {
        /// The input's name.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// A named input is beyond its physical range (`imu.max_gyro`, `imu.max_accel`,
    /// `log.max_speed`).
    OutOfRange {
        /// The input's name.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The limit on its magnitude.
        limit: f64,
    },
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            InputError::Diverged { what } => write!(
                f,
                "the step would take the {what} out of its valid domain (non-finite, or latitude beyond ±{:.1}°); refused",
                MAX_LATITUDE.to_degrees()
            ),
            InputError::BadStep(dt) => {
                write!(f, "step size {dt} s is not in (0, {MAX_CALL_STEP}] s")
            }
            InputError::NotFinite { name, value } => {
                write!(f, "input {name} = {value} is not finite")
            }
            InputError::NotPositive { name, value } => {
                write!(f, "input {name} = {value} must be positive")
            }
            InputError::OutOfRange { name, value, limit } => {
                write!(
                    f,
                    "input {name} = {value} is beyond the plausible range of ±{limit}"
                )
            }
        }
    }
}

impl std::error::Error for InputError {}

/// The longest step one call of [`crate::Filter::step`] accepts \[s\]: one hour (180,000 sub-steps at
/// 50 Hz). A longer `dt` is almost surely a unit or time-base error, and would keep the caller
/// busy for a long time.
pub const MAX_CALL_STEP: f64 = 3600.0;

/// The largest latitude magnitude the mechanization accepts \[rad\] (89.5°): beyond it the
/// transport rate's tan L and 1/cos L blow up.
pub const MAX_LATITUDE: f64 = 89.5 * std::f64::consts::PI / 180.0;

/// `input.policy`: an implausible or non-finite input is substituted ([`crate::Filter::step`]).
pub const INPUT_POLICY_SUBSTITUTE: i32 = 0;
/// `input.policy`: an implausible or non-finite input is refused ([`crate::Filter::step_strict`]).
pub const INPUT_POLICY_STRICT: i32 = 1;

/// Checks a step's inputs without touching any state: the step length, the IMU sample, the
/// readings it has ([`crate::inputs::INPUTS`]' limits; a fix is checked by
/// [`check_fix`](super::check_fix) when it is applied).
pub fn check_step(x: &StepInput, cfg: &Config) -> Result<(), InputError> {
    check_inputs(
        x.dt,
        &x.imu.gyro,
        &x.imu.accel,
        x.log_speed,
        x.log_speed_lateral,
        cfg,
    )
}

/// [`check_step`] on the step's parts.
pub(super) fn check_inputs(
    dt: f64,
    gyro: &[f64; 3],
    accel: &[f64; 3],
    log_speed: Option<f64>,
    lateral: Option<f64>,
    cfg: &Config,
) -> Result<(), InputError> {
    if !(dt > 0.0 && dt <= MAX_CALL_STEP) {
        return Err(InputError::BadStep(dt));
    }
    let imu = [gyro[0], gyro[1], gyro[2], accel[0], accel[1], accel[2]];
    for (input, value) in IMU_INPUTS.iter().zip(imu) {
        check_value(input.spec(), value, cfg)?;
    }
    if let Some(v) = log_speed {
        check_value(Input::LogSpeed.spec(), v, cfg)?;
    }
    if let Some(v) = lateral {
        check_value(Input::LogSpeedLateral.spec(), v, cfg)?;
    }
    Ok(())
}

/// Whether a navigation state is in the valid domain: latitude within ±[`MAX_LATITUDE`],
/// everything finite (one sum checked first; the components only if that sum is not finite).
#[inline(always)]
pub(super) fn nav_in_domain(n: &NavState) -> bool {
    let (v, q) = (&n.v_n, &n.q_bn);
    let sum = n.lon + v[0] + v[1] + v[2] + q[0] + q[1] + q[2] + q[3];
    n.lat.abs() <= MAX_LATITUDE
        && (sum.is_finite()
            || (n.lon.is_finite()
                && v.iter().all(|x| x.is_finite())
                && q.iter().all(|x| x.is_finite())))
}

/// The common case of [`check_inputs`] in a few comparisons: `true` if every check passes
/// (a NaN fails `<=`; an infinite value fails against a finite limit). On `false`,
/// [`check_inputs`] says which check failed.
#[inline(always)]
pub(super) fn inputs_plausible(
    dt: f64,
    gyro: &[f64; 3],
    accel: &[f64; 3],
    log_speed: f64,
    log_valid: bool,
    cfg: &Config,
) -> bool {
    let (lg, la, ll) = (
        cfg.imu_max_gyro.min(f64::MAX),
        cfg.imu_max_accel.min(f64::MAX),
        cfg.log_max_speed.min(f64::MAX),
    );
    (dt > 0.0 && dt <= MAX_CALL_STEP)
        & (gyro[0].abs() <= lg)
        & (gyro[1].abs() <= lg)
        & (gyro[2].abs() <= lg)
        & (accel[0].abs() <= la)
        & (accel[1].abs() <= la)
        & (accel[2].abs() <= la)
        & ((log_speed.abs() <= ll) | !log_valid)
}
