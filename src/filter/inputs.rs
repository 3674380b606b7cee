//! What a step accepts: the input names, the plausibility checks and [`InputError`].

use crate::config::Config;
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

/// The input names, in the order of [`crate::Filter::step`]'s arguments.
pub const INPUT_NAMES: [&str; 7] = [
    "imu.gyro_x",
    "imu.gyro_y",
    "imu.gyro_z",
    "imu.accel_x",
    "imu.accel_y",
    "imu.accel_z",
    "log.speed",
];

/// The name of a dual-axis log's lateral reading (the FMU input, [`LateralLog::speed`]).
pub const LATERAL_SPEED_NAME: &str = "log.speed_lateral";

/// The name of the Boolean that says the lateral reading is valid ([`LateralLog::valid`]).
pub const LATERAL_VALID_NAME: &str = "log.lateral_valid";

/// The lateral (athwartships) reading of a dual-axis log, given with a step
/// ([`crate::Filter::step_with_lateral`]).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct LateralLog {
    /// Lateral speed through the water at the log's sensor, body y (starboard) [m/s];
    /// checked like `log.speed` (finite, |value| ≤ `log.max_speed`) whether valid or not.
    pub speed: f64,
    /// While true, the log update's lateral row uses `speed` with the noise
    /// `noise.log_lateral` instead of the zero-lateral-speed constraint; false: a single-axis
    /// log (the default).
    pub valid: bool,
}

/// Checks a lateral log reading without touching any state.
pub fn check_lateral(lateral: &LateralLog, cfg: &Config) -> Result<(), InputError> {
    let (name, value, limit) = (LATERAL_SPEED_NAME, lateral.speed, cfg.log_max_speed);
    if !value.is_finite() {
        return Err(InputError::NotFinite { name, value });
    }
    if value.abs() > limit {
        return Err(InputError::OutOfRange { name, value, limit });
    }
    Ok(())
}

/// `input.policy`: an implausible or non-finite input is substituted ([`crate::Filter::step_with_policy`]).
pub const INPUT_POLICY_SUBSTITUTE: i32 = 0;
/// `input.policy`: an implausible or non-finite input is refused (today's [`crate::Filter::step`]).
pub const INPUT_POLICY_STRICT: i32 = 1;

/// The IMU sample substituted before any was accepted: the start values of the FMU's IMU
/// inputs (`imu.gyro_*` 0, `imu.accel_*` 0, 0, −g0: level and at rest), [`INPUT_NAMES`] order.
pub const IMU_START: [f64; 6] = [0.0, 0.0, 0.0, 0.0, 0.0, -crate::units::G0];

/// Checks a step's inputs without touching any state. The log reading is checked only when
/// `log_valid` (a NaN `log_speed` is the usual "no reading").
pub fn check_inputs(
    dt: f64,
    gyro: &[f64; 3],
    accel: &[f64; 3],
    log_speed: f64,
    log_valid: bool,
    cfg: &Config,
) -> Result<(), InputError> {
    if !(dt > 0.0 && dt <= MAX_CALL_STEP) {
        return Err(InputError::BadStep(dt));
    }
    let values = [
        gyro[0], gyro[1], gyro[2], accel[0], accel[1], accel[2], log_speed,
    ];
    for (k, (name, value)) in INPUT_NAMES.iter().zip(values).enumerate() {
        if k == 6 && !log_valid {
            break;
        }
        if !value.is_finite() {
            return Err(InputError::NotFinite { name, value });
        }
        let limit = match k {
            0..=2 => cfg.imu_max_gyro,
            3..=5 => cfg.imu_max_accel,
            _ => cfg.log_max_speed,
        };
        if value.abs() > limit {
            return Err(InputError::OutOfRange { name, value, limit });
        }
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
