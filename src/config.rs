//! Filter parameters: one table ([`PARAMETERS`]) with names, units, defaults and valid ranges,
//! shared by the CLI (`--set NAME=VALUE`), the FMU's parameters and the C ABI's config struct.
//!
//! Defaults are the paper's simulation values (converted once, in [`crate::units`]), and for
//! what the paper leaves open: latitude 37° N, longitude 127° E, initial heading 0 (north),
//! initial velocity 4.572 m/s north known exactly, correlation distance 20 km, IMU at 50 Hz.

use crate::units::{DEG, DEG_PER_HOUR, FOOT, G0};
use std::fmt;

/// Which quaternion-error block of eq. (12) the error model uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum QuaternionBlock {
    /// The linearisation ½(R(ω_ib^b) − L(ω_in^n)) derived here and checked by finite
    /// differences (the default and the only valid choice for a running filter).
    #[default]
    Derived,
    /// Eq. (12)'s 4×4 block exactly as printed (no ½, entries (2,3) and (3,2) as printed).
    /// Not a valid linearisation; kept to show where the paper's numbers come from.
    AsPrinted,
}

/// All filter parameters, SI units. Field names are the parameter names with `_` for `.`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Config {
    /// Initial geodetic latitude \[rad\].
    pub init_latitude: f64,
    /// Initial longitude \[rad\].
    pub init_longitude: f64,
    /// Initial (and held) height above the ellipsoid \[m\]; negative below the surface.
    pub init_height: f64,
    /// Initial north velocity [m/s].
    pub init_v_north: f64,
    /// Initial east velocity [m/s].
    pub init_v_east: f64,
    /// Initial roll of the INS solution \[rad\].
    pub init_roll: f64,
    /// Initial pitch of the INS solution \[rad\].
    pub init_pitch: f64,
    /// Initial heading of the INS solution \[rad\].
    pub init_heading: f64,
    /// Initial 1σ of the north and east velocity errors [m/s].
    pub sigma0_velocity: f64,
    /// Initial 1σ of the roll error \[rad\].
    pub sigma0_roll: f64,
    /// Initial 1σ of the pitch error \[rad\].
    pub sigma0_pitch: f64,
    /// Initial 1σ of the heading error \[rad\].
    pub sigma0_heading: f64,
    /// Initial 1σ of the accelerometer bias, body x and y [m/s²].
    pub sigma0_accel_bias: f64,
    /// Initial 1σ of the gyro bias, body x, y and z [rad/s].
    pub sigma0_gyro_bias: f64,
    /// Initial 1σ of the log scale-factor error [-].
    pub sigma0_log_scale_factor: f64,
    /// Initial 1σ of the log bias [m/s].
    pub sigma0_log_bias: f64,
    /// Initial (and stationary) 1σ of the sea current, north and east [m/s].
    pub sigma0_current: f64,
    /// Accelerometer white-noise density, each body axis [m/s²/√Hz].
    pub noise_accel: f64,
    /// Gyro white-noise density, each body axis [rad/s/√Hz].
    pub noise_gyro: f64,
    /// Log white noise, 1σ per update per body axis (forward and lateral) [m/s].
    pub noise_log: f64,
    /// Correlation distance d of the sea current, τ = d/v \[m\].
    pub current_correlation_distance: f64,
    /// Speed floor for τ = d/max(v, floor) as the log speed goes to zero [m/s].
    pub current_min_speed: f64,
    /// Kalman update period \[s\].
    pub kf_period: f64,
    /// Largest mechanization sub-step \[s\].
    pub imu_max_step: f64,
    /// Innovation gate: an update whose NIS exceeds it is rejected [-] (χ², 2 dof).
    pub kf_gate: f64,
    /// Gate that ends a run of rejections: while the previous update was rejected, an update
    /// is accepted only with NIS below this (and below `kf_gate`) [-].
    pub kf_recovery_gate: f64,
    /// Consecutive rejections after which the log-bias and current variances are given back
    /// their initial values and the update is retried (the recovery rule) [-].
    pub kf_max_rejections: f64,
    /// Time constant of the low-pass filter on the log reading whose output linearises H and
    /// sets τ = d/v \[s\].
    pub log_smoothing_time: f64,
    /// Largest plausible |ω_ib^b| component; a larger sample is rejected [rad/s].
    pub imu_max_gyro: f64,
    /// Largest plausible |f^b| component; a larger sample is rejected [m/s²].
    pub imu_max_accel: f64,
    /// Largest plausible |log reading|; a larger one is rejected [m/s].
    pub log_max_speed: f64,
    /// Which eq. (12) quaternion block to use (analysis option; not an FMU parameter).
    pub quaternion_block: QuaternionBlock,
}

impl Default for Config {
    fn default() -> Self {
        Config {
            init_latitude: 37.0 * DEG,
            init_longitude: 127.0 * DEG,
            init_height: 0.0,
            init_v_north: 15.0 * FOOT,
            init_v_east: 0.0,
            init_roll: 0.0,
            init_pitch: 0.0,
            init_heading: 0.0,
            sigma0_velocity: 0.0,
            sigma0_roll: 1.0 * DEG,
            sigma0_pitch: 1.0 * DEG,
            sigma0_heading: 5.0 * DEG,
            sigma0_accel_bias: 6e-4 * G0,
            sigma0_gyro_bias: 4.0 * DEG_PER_HOUR,
            sigma0_log_scale_factor: 0.05,
            sigma0_log_bias: 1.0 * FOOT,
            sigma0_current: 2.0 * FOOT,
            noise_accel: 3e-5 * G0,
            noise_gyro: 0.3 * DEG_PER_HOUR,
            noise_log: 1.0 * FOOT,
            current_correlation_distance: 20_000.0,
            current_min_speed: 0.5,
            kf_period: 3.0,
            imu_max_step: 0.02,
            kf_gate: CHI2_2DOF_999,
            kf_recovery_gate: CHI2_2DOF_95,
            kf_max_rejections: 20.0,
            log_smoothing_time: 30.0,
            imu_max_gyro: 10.0,
            imu_max_accel: 160.0,
            log_max_speed: 50.0,
            quaternion_block: QuaternionBlock::Derived,
        }
    }
}

/// What kind of quantity a parameter is (drives FMI units and display units).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    /// Angle \[rad\] (display deg).
    Angle,
    /// Length \[m\].
    Length,
    /// Velocity [m/s].
    Velocity,
    /// Acceleration [m/s²].
    Acceleration,
    /// Angular rate [rad/s] (display deg/h).
    AngularRate,
    /// Acceleration noise density [m/s²/√Hz] = m/s^1.5.
    AccelDensity,
    /// Angular-rate noise density [rad/s/√Hz] = rad/s^0.5.
    RateDensity,
    /// Dimensionless.
    Ratio,
    /// Time \[s\].
    Time,
}

/// One parameter: name, unit, description, range and accessors into [`Config`].
#[derive(Clone, Copy)]
pub struct ParamSpec {
    /// Dotted name (`init.latitude`), shared by the CLI, the FMU and (with `_`) the C ABI.
    pub name: &'static str,
    /// Physical quantity (SI unit).
    pub quantity: Quantity,
    /// One-line description.
    pub description: &'static str,
    /// Smallest valid value (inclusive).
    pub min: f64,
    /// Largest valid value (inclusive).
    pub max: f64,
    /// Reads the field.
    pub get: fn(&Config) -> f64,
    /// Writes the field.
    pub set: fn(&mut Config, f64),
}

impl fmt::Debug for ParamSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("ParamSpec")
            .field("name", &self.name)
            .finish()
    }
}

impl ParamSpec {
    /// The SI unit string of this parameter.
    pub fn unit(&self) -> &'static str {
        self.quantity.unit()
    }
    /// The default value.
    pub fn default_value(&self) -> f64 {
        (self.get)(&Config::default())
    }
}

impl Quantity {
    /// SI unit string (FMI unit name).
    pub fn unit(self) -> &'static str {
        match self {
            Quantity::Angle => "rad",
            Quantity::Length => "m",
            Quantity::Velocity => "m/s",
            Quantity::Acceleration => "m/s2",
            Quantity::AngularRate => "rad/s",
            Quantity::AccelDensity => "m/s2/sqrt(Hz)",
            Quantity::RateDensity => "rad/s/sqrt(Hz)",
            Quantity::Ratio => "1",
            Quantity::Time => "s",
        }
    }
}

macro_rules! param {
    ($name:literal, $field:ident, $q:ident, $min:expr, $max:expr, $desc:literal) => {
        ParamSpec {
            name: $name,
            quantity: Quantity::$q,
            description: $desc,
            min: $min,
            max: $max,
            get: |c| c.$field,
            set: |c, v| c.$field = v,
        }
    };
}

const PI: f64 = std::f64::consts::PI;

/// The 95 % point of χ²(2): −2 ln(0.05).
pub const CHI2_2DOF_95: f64 = 5.991_464_547_107_979;

/// The 99.9 % point of χ²(2): −2 ln(0.001).
pub const CHI2_2DOF_999: f64 = 13.815_510_557_964_274;

/// Every filter parameter, in a fixed order (the FMU's value references follow it).
#[rustfmt::skip]
pub const PARAMETERS: &[ParamSpec] = &[
    param!("init.latitude", init_latitude, Angle, -85.0 * DEG, 85.0 * DEG, "initial geodetic latitude"),
    param!("init.longitude", init_longitude, Angle, -PI, PI, "initial longitude"),
    param!("init.height", init_height, Length, -12_000.0, 10_000.0, "initial (and held) height above the WGS-84 ellipsoid, negative below the surface"),
    param!("init.v_north", init_v_north, Velocity, -100.0, 100.0, "initial north velocity of the INS"),
    param!("init.v_east", init_v_east, Velocity, -100.0, 100.0, "initial east velocity of the INS"),
    param!("init.roll", init_roll, Angle, -PI, PI, "initial roll of the INS solution (includes the misalignment to be removed)"),
    param!("init.pitch", init_pitch, Angle, -85.0 * DEG, 85.0 * DEG, "initial pitch of the INS solution (includes the misalignment to be removed)"),
    param!("init.heading", init_heading, Angle, -PI, PI, "initial heading of the INS solution (includes the misalignment to be removed)"),
    param!("sigma0.velocity", sigma0_velocity, Velocity, 0.0, 100.0, "initial 1-sigma of the north and east velocity errors"),
    param!("sigma0.roll", sigma0_roll, Angle, 0.0, 30.0 * DEG, "initial 1-sigma of the roll error"),
    param!("sigma0.pitch", sigma0_pitch, Angle, 0.0, 30.0 * DEG, "initial 1-sigma of the pitch error"),
    param!("sigma0.heading", sigma0_heading, Angle, 0.0, PI, "initial 1-sigma of the heading error"),
    param!("sigma0.accel_bias", sigma0_accel_bias, Acceleration, 0.0, 10.0, "initial 1-sigma of the accelerometer bias, body x and y"),
    param!("sigma0.gyro_bias", sigma0_gyro_bias, AngularRate, 0.0, 0.1, "initial 1-sigma of the gyro bias, body x, y and z"),
    param!("sigma0.log_scale_factor", sigma0_log_scale_factor, Ratio, 0.0, 0.5, "initial 1-sigma of the log scale-factor error"),
    param!("sigma0.log_bias", sigma0_log_bias, Velocity, 0.0, 10.0, "initial 1-sigma of the log bias"),
    param!("sigma0.current", sigma0_current, Velocity, 0.0, 10.0, "initial and stationary 1-sigma of the sea current, north and east"),
    param!("noise.accel", noise_accel, AccelDensity, 0.0, 1.0, "accelerometer white-noise density, each body axis"),
    param!("noise.gyro", noise_gyro, RateDensity, 0.0, 0.01, "gyro white-noise density, each body axis"),
    param!("noise.log", noise_log, Velocity, 1e-4, 10.0, "log white noise, 1-sigma per update per body axis (forward and lateral)"),
    param!("current.correlation_distance", current_correlation_distance, Length, 1.0, 1e8, "correlation distance d of the sea current, tau = d/v"),
    param!("current.min_speed", current_min_speed, Velocity, 1e-3, 100.0, "speed floor in tau = d/max(v, floor) as the log speed goes to zero"),
    param!("kf.period", kf_period, Time, 0.01, 3600.0, "Kalman update period (log measurement)"),
    param!("kf.gate", kf_gate, Ratio, 0.1, 1e6, "innovation gate on the NIS (chi-square, 2 dof); default the 99.9 % point"),
    param!("kf.recovery_gate", kf_recovery_gate, Ratio, 0.1, 1e6, "NIS below which an update ends a run of rejections (hysteresis); default the 95 % point"),
    param!("kf.max_rejections", kf_max_rejections, Ratio, 1.0, 1e6, "consecutive rejections after which the log-bias and current variances are re-inflated to their initial values and the update retried"),
    param!("log.smoothing_time", log_smoothing_time, Time, 0.01, 1e5, "time constant of the low-pass filter on the log reading that linearises H and sets tau"),
    param!("imu.max_step", imu_max_step, Time, 1e-4, 1.0, "largest mechanization sub-step"),
    param!("imu.max_gyro", imu_max_gyro, AngularRate, 1e-3, 1e3, "largest plausible gyro sample per axis; larger samples are rejected"),
    param!("imu.max_accel", imu_max_accel, Acceleration, 1.0, 1e4, "largest plausible accelerometer sample per axis; larger samples are rejected"),
    param!("log.max_speed", log_max_speed, Velocity, 0.1, 1e3, "largest plausible log reading in magnitude; larger readings are rejected"),
];

/// A configuration that cannot build a filter.
#[derive(Clone, Debug, PartialEq)]
pub enum ConfigError {
    /// A value is NaN or infinite.
    NotFinite {
        /// Parameter name.
        name: &'static str,
    },
    /// A value is outside its valid range.
    OutOfRange {
        /// Parameter name.
        name: &'static str,
        /// The offending value (SI).
        value: f64,
        /// Smallest valid value.
        min: f64,
        /// Largest valid value.
        max: f64,
    },
    /// `--set` or a setter named no parameter.
    UnknownParameter(String),
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ConfigError::NotFinite { name } => write!(f, "parameter {name} is not finite"),
            ConfigError::OutOfRange {
                name,
                value,
                min,
                max,
            } => {
                write!(f, "parameter {name} = {value} is outside [{min}, {max}]")
            }
            ConfigError::UnknownParameter(n) => write!(f, "unknown parameter {n:?}"),
        }
    }
}

impl std::error::Error for ConfigError {}

/// Finds a parameter by its dotted name.
pub fn find_parameter(name: &str) -> Option<&'static ParamSpec> {
    PARAMETERS.iter().find(|p| p.name == name)
}

impl Config {
    /// Checks every parameter against its range; the first failure names the field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        for p in PARAMETERS {
            let v = (p.get)(self);
            if !v.is_finite() {
                return Err(ConfigError::NotFinite { name: p.name });
            }
            if v < p.min || v > p.max {
                return Err(ConfigError::OutOfRange {
                    name: p.name,
                    value: v,
                    min: p.min,
                    max: p.max,
                });
            }
        }
        Ok(())
    }

    /// Sets a parameter by name (no range check: [`Config::validate`] does that).
    pub fn set(&mut self, name: &str, value: f64) -> Result<(), ConfigError> {
        let p =
            find_parameter(name).ok_or_else(|| ConfigError::UnknownParameter(name.to_owned()))?;
        (p.set)(self, value);
        Ok(())
    }

    /// Reads a parameter by name.
    pub fn get(&self, name: &str) -> Option<f64> {
        find_parameter(name).map(|p| (p.get)(self))
    }

    /// Sea-current correlation time τ = d / max(|v|, floor) \[s\] for the speed `v` [m/s].
    pub fn current_tau(&self, v: f64) -> f64 {
        self.current_correlation_distance / v.abs().max(self.current_min_speed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_names_unique() {
        Config::default().validate().unwrap();
        for (i, a) in PARAMETERS.iter().enumerate() {
            for b in &PARAMETERS[i + 1..] {
                assert_ne!(a.name, b.name);
            }
            assert!(
                a.min <= a.default_value() && a.default_value() <= a.max,
                "{}",
                a.name
            );
        }
    }

    #[test]
    fn validation_names_the_bad_field() {
        let mut c = Config::default();
        c.set("kf.period", f64::NAN).unwrap();
        assert_eq!(
            c.validate(),
            Err(ConfigError::NotFinite { name: "kf.period" })
        );
        let mut c = Config::default();
        c.set("noise.log", 0.0).unwrap();
        assert!(matches!(
            c.validate(),
            Err(ConfigError::OutOfRange {
                name: "noise.log",
                ..
            })
        ));
        assert!(matches!(
            c.set("no.such", 1.0),
            Err(ConfigError::UnknownParameter(_))
        ));
    }

    #[test]
    fn every_config_field_is_in_the_table() {
        let debug = format!("{:?}", Config::default());
        // All fields but the analysis-only `quaternion_block` are parameters.
        assert_eq!(debug.matches(": ").count() - 1, PARAMETERS.len(), "{debug}");
        for p in PARAMETERS {
            assert!(
                debug.contains(&format!("{}: ", p.name.replace('.', "_"))),
                "{}",
                p.name
            );
        }
    }

    #[test]
    fn setters_and_getters_address_the_same_field() {
        for (i, p) in PARAMETERS.iter().enumerate() {
            let mut c = Config::default();
            let v = 0.5 * (p.min + p.max) + 1e-3 * i as f64;
            (p.set)(&mut c, v);
            assert_eq!((p.get)(&c), v, "{}", p.name);
            for q in PARAMETERS.iter().filter(|q| q.name != p.name) {
                assert_eq!(
                    (q.get)(&c),
                    q.default_value(),
                    "{} changed {}",
                    p.name,
                    q.name
                );
            }
        }
    }
}
