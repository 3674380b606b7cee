//! `EmLogInsConfig`: the C mirror of the core [`Config`], one `double` per parameter, and its
//! translation to and from the core type.

use emlog_ins_core::config::{Config, ConfigError, QuaternionBlock};
use std::mem::{offset_of, size_of};

/// The filter parameters, SI units, one field per parameter of the core (and of the FMU),
/// named like the parameter with `_` for `.` (`init.latitude` is `init_latitude`).
///
/// Get one with the paper's defaults from `emlog_ins_config_default()`, change fields, then
/// pass it to `emlog_ins_new()`, which validates every field against its range. Frames: body
/// b (x forward, y starboard, z down), local-level NED n.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EmLogInsConfig {
    /// Size of this struct in bytes, `sizeof(EmLogInsConfig)`; set by
    /// `emlog_ins_config_default()`. Functions taking the struct refuse another value with
    /// `EMLOG_INS_ERROR_VERSION_MISMATCH` (an uninitialised struct or a mismatched header).
    pub struct_size: u32,
    /// `init.latitude`: initial geodetic latitude (WGS-84) [rad], in [-85 deg, 85 deg].
    pub init_latitude: f64,
    /// `init.longitude`: initial longitude [rad], in [-pi, pi].
    pub init_longitude: f64,
    /// `init.height`: initial (and held) height above the WGS-84 ellipsoid [m]; negative
    /// below the surface.
    pub init_height: f64,
    /// `init.v_north`: initial INS velocity over ground, north [m/s].
    pub init_v_north: f64,
    /// `init.v_east`: initial INS velocity over ground, east [m/s].
    pub init_v_east: f64,
    /// `init.roll`: initial roll of the INS solution, body x about NED [rad] (includes the
    /// misalignment the filter is to remove).
    pub init_roll: f64,
    /// `init.pitch`: initial pitch of the INS solution [rad], in [-85 deg, 85 deg].
    pub init_pitch: f64,
    /// `init.heading`: initial heading of the INS solution from north, positive east [rad].
    pub init_heading: f64,
    /// `sigma0.velocity`: initial 1-sigma of the north and east velocity errors [m/s].
    pub sigma0_velocity: f64,
    /// `sigma0.roll`: initial 1-sigma of the roll error [rad].
    pub sigma0_roll: f64,
    /// `sigma0.pitch`: initial 1-sigma of the pitch error [rad].
    pub sigma0_pitch: f64,
    /// `sigma0.heading`: initial 1-sigma of the heading error [rad].
    pub sigma0_heading: f64,
    /// `sigma0.accel_bias`: initial 1-sigma of the accelerometer bias, body x and y [m/s^2].
    pub sigma0_accel_bias: f64,
    /// `sigma0.gyro_bias`: initial 1-sigma of the gyro bias, body x, y and z [rad/s].
    pub sigma0_gyro_bias: f64,
    /// `sigma0.log_scale_factor`: initial 1-sigma of the log scale-factor error [1].
    pub sigma0_log_scale_factor: f64,
    /// `sigma0.log_bias`: initial 1-sigma of the log bias [m/s].
    pub sigma0_log_bias: f64,
    /// `sigma0.current`: initial and stationary 1-sigma of the sea current, north and east
    /// [m/s].
    pub sigma0_current: f64,
    /// `noise.accel`: accelerometer white-noise density, each body axis [m/s^2/sqrt(Hz)].
    pub noise_accel: f64,
    /// `noise.gyro`: gyro white-noise density, each body axis [rad/s/sqrt(Hz)].
    pub noise_gyro: f64,
    /// `noise.log`: log white noise, 1-sigma per update per body axis (forward and lateral)
    /// [m/s].
    pub noise_log: f64,
    /// `current.correlation_distance`: correlation distance d of the sea current, tau = d/v
    /// [m].
    pub current_correlation_distance: f64,
    /// `current.min_speed`: speed floor in tau = d/max(v, floor) as the log speed goes to
    /// zero [m/s].
    pub current_min_speed: f64,
    /// `kf.period`: Kalman update period (log measurement) [s].
    pub kf_period: f64,
    /// `kf.gate`: innovation gate on the normalised innovation squared (NIS): an update whose
    /// NIS exceeds it is rejected [1] (chi-square, 2 degrees of freedom; default its 99.9 %
    /// point).
    pub kf_gate: f64,
    /// `kf.recovery_gate`: after a rejection, an update ends the run of rejections only with
    /// an NIS below this (and below `kf_gate`) [1] (hysteresis; default the chi-square 2-dof
    /// 95 % point).
    pub kf_recovery_gate: f64,
    /// `kf.max_rejections`: consecutive rejections after which the log-bias and current
    /// variances are re-inflated to their initial values and the update retried (the
    /// recovery rule) [1].
    pub kf_max_rejections: f64,
    /// `log.smoothing_time`: time constant of the low-pass filter on the log reading whose
    /// output linearises the measurement model and sets tau = d/v [s].
    pub log_smoothing_time: f64,
    /// `imu.max_step`: largest mechanization sub-step [s]; `emlog_ins_step()` splits longer
    /// steps.
    pub imu_max_step: f64,
    /// `imu.max_gyro`: largest plausible magnitude of each gyro component; a larger sample is
    /// rejected by `emlog_ins_step()` [rad/s].
    pub imu_max_gyro: f64,
    /// `imu.max_accel`: largest plausible magnitude of each accelerometer component; a larger
    /// sample is rejected by `emlog_ins_step()` [m/s^2].
    pub imu_max_accel: f64,
    /// `log.max_speed`: largest plausible magnitude of the log reading; a larger one is
    /// rejected by `emlog_ins_step()` [m/s].
    pub log_max_speed: f64,
}

/// `sizeof(EmLogInsConfig)` as stored in [`EmLogInsConfig::struct_size`].
pub(crate) const CONFIG_SIZE: u32 = size_of::<EmLogInsConfig>() as u32;

/// One `double` field of [`EmLogInsConfig`]: its dotted parameter name, its C field name,
/// its byte offset, and accessors.
#[derive(Clone, Copy)]
pub struct ConfigField {
    /// Dotted parameter name (`init.latitude`), as in the core's parameter table.
    pub name: &'static str,
    /// The C field name (`init_latitude`).
    pub field: &'static str,
    /// Byte offset of the field in [`EmLogInsConfig`].
    pub offset: usize,
    /// Reads the field.
    pub get: fn(&EmLogInsConfig) -> f64,
    /// Writes the field.
    pub set: fn(&mut EmLogInsConfig, f64),
}

impl std::fmt::Debug for ConfigField {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ConfigField")
            .field("name", &self.name)
            .field("offset", &self.offset)
            .finish()
    }
}

macro_rules! field {
    ($name:literal, $field:ident) => {
        ConfigField {
            name: $name,
            field: stringify!($field),
            offset: offset_of!(EmLogInsConfig, $field),
            get: |c| c.$field,
            set: |c, v| c.$field = v,
        }
    };
}

/// Every parameter field of [`EmLogInsConfig`], in struct order (the order of the core's
/// parameter table).
pub const CONFIG_FIELDS: &[ConfigField] = &[
    field!("init.latitude", init_latitude),
    field!("init.longitude", init_longitude),
    field!("init.height", init_height),
    field!("init.v_north", init_v_north),
    field!("init.v_east", init_v_east),
    field!("init.roll", init_roll),
    field!("init.pitch", init_pitch),
    field!("init.heading", init_heading),
    field!("sigma0.velocity", sigma0_velocity),
    field!("sigma0.roll", sigma0_roll),
    field!("sigma0.pitch", sigma0_pitch),
    field!("sigma0.heading", sigma0_heading),
    field!("sigma0.accel_bias", sigma0_accel_bias),
    field!("sigma0.gyro_bias", sigma0_gyro_bias),
    field!("sigma0.log_scale_factor", sigma0_log_scale_factor),
    field!("sigma0.log_bias", sigma0_log_bias),
    field!("sigma0.current", sigma0_current),
    field!("noise.accel", noise_accel),
    field!("noise.gyro", noise_gyro),
    field!("noise.log", noise_log),
    field!("current.correlation_distance", current_correlation_distance),
    field!("current.min_speed", current_min_speed),
    field!("kf.period", kf_period),
    field!("kf.gate", kf_gate),
    field!("kf.recovery_gate", kf_recovery_gate),
    field!("kf.max_rejections", kf_max_rejections),
    field!("log.smoothing_time", log_smoothing_time),
    field!("imu.max_step", imu_max_step),
    field!("imu.max_gyro", imu_max_gyro),
    field!("imu.max_accel", imu_max_accel),
    field!("log.max_speed", log_max_speed),
];

/// Finds a field by its dotted parameter name (`init.latitude`) or its C field name
/// (`init_latitude`).
pub fn find_field(name: &str) -> Option<&'static ConfigField> {
    CONFIG_FIELDS
        .iter()
        .find(|f| f.name == name || f.field == name)
}

impl EmLogInsConfig {
    /// The C config of a core configuration (the analysis-only `quaternion_block` is not
    /// carried: the C ABI always uses the derived linearisation).
    pub fn from_core(c: &Config) -> Self {
        // Exhaustive destructuring: a field added to the core fails to compile here.
        let Config {
            init_latitude,
            init_longitude,
            init_height,
            init_v_north,
            init_v_east,
            init_roll,
            init_pitch,
            init_heading,
            sigma0_velocity,
            sigma0_roll,
            sigma0_pitch,
            sigma0_heading,
            sigma0_accel_bias,
            sigma0_gyro_bias,
            sigma0_log_scale_factor,
            sigma0_log_bias,
            sigma0_current,
            noise_accel,
            noise_gyro,
            noise_log,
            current_correlation_distance,
            current_min_speed,
            kf_period,
            imu_max_step,
            kf_gate,
            kf_recovery_gate,
            kf_max_rejections,
            log_smoothing_time,
            imu_max_gyro,
            imu_max_accel,
            log_max_speed,
            quaternion_block: _,
        } = *c;
        EmLogInsConfig {
            struct_size: CONFIG_SIZE,
            init_latitude,
            init_longitude,
            init_height,
            init_v_north,
            init_v_east,
            init_roll,
            init_pitch,
            init_heading,
            sigma0_velocity,
            sigma0_roll,
            sigma0_pitch,
            sigma0_heading,
            sigma0_accel_bias,
            sigma0_gyro_bias,
            sigma0_log_scale_factor,
            sigma0_log_bias,
            sigma0_current,
            noise_accel,
            noise_gyro,
            noise_log,
            current_correlation_distance,
            current_min_speed,
            kf_period,
            imu_max_step,
            kf_gate,
            kf_recovery_gate,
            kf_max_rejections,
            log_smoothing_time,
            imu_max_gyro,
            imu_max_accel,
            log_max_speed,
        }
    }

    /// The core configuration of this C config (not validated).
    pub fn to_core(&self) -> Config {
        let c = self;
        Config {
            init_latitude: c.init_latitude,
            init_longitude: c.init_longitude,
            init_height: c.init_height,
            init_v_north: c.init_v_north,
            init_v_east: c.init_v_east,
            init_roll: c.init_roll,
            init_pitch: c.init_pitch,
            init_heading: c.init_heading,
            sigma0_velocity: c.sigma0_velocity,
            sigma0_roll: c.sigma0_roll,
            sigma0_pitch: c.sigma0_pitch,
            sigma0_heading: c.sigma0_heading,
            sigma0_accel_bias: c.sigma0_accel_bias,
            sigma0_gyro_bias: c.sigma0_gyro_bias,
            sigma0_log_scale_factor: c.sigma0_log_scale_factor,
            sigma0_log_bias: c.sigma0_log_bias,
            sigma0_current: c.sigma0_current,
            noise_accel: c.noise_accel,
            noise_gyro: c.noise_gyro,
            noise_log: c.noise_log,
            current_correlation_distance: c.current_correlation_distance,
            current_min_speed: c.current_min_speed,
            kf_period: c.kf_period,
            imu_max_step: c.imu_max_step,
            kf_gate: c.kf_gate,
            kf_recovery_gate: c.kf_recovery_gate,
            kf_max_rejections: c.kf_max_rejections,
            log_smoothing_time: c.log_smoothing_time,
            imu_max_gyro: c.imu_max_gyro,
            imu_max_accel: c.imu_max_accel,
            log_max_speed: c.log_max_speed,
            quaternion_block: QuaternionBlock::Derived,
        }
    }
}

/// Validates a C config (the core's range checks) and returns its core configuration.
pub fn validate(c: &EmLogInsConfig) -> Result<Config, ConfigError> {
    let core = c.to_core();
    core.validate()?;
    Ok(core)
}

#[cfg(test)]
mod tests {
    use super::*;
    use emlog_ins_core::config::PARAMETERS;

    #[test]
    fn fields_are_the_struct_in_order_and_named_like_the_parameters() {
        let mut offset = offset_of!(EmLogInsConfig, init_latitude);
        for f in CONFIG_FIELDS {
            assert_eq!(f.offset, offset, "{}", f.name);
            assert_eq!(f.field, f.name.replacen('.', "_", 1), "{}", f.name);
            offset += size_of::<f64>();
        }
        assert_eq!(offset, size_of::<EmLogInsConfig>());
    }

    #[test]
    fn fields_are_the_core_parameters_in_order() {
        let names: Vec<&str> = CONFIG_FIELDS.iter().map(|f| f.name).collect();
        let params: Vec<&str> = PARAMETERS.iter().map(|p| p.name).collect();
        assert_eq!(names, params);
    }

    #[test]
    fn every_field_converts_to_the_core_parameter_of_its_name() {
        let d = EmLogInsConfig::from_core(&Config::default());
        for (i, f) in CONFIG_FIELDS.iter().enumerate() {
            let mut c = d;
            let v = 1000.0 + i as f64;
            (f.set)(&mut c, v);
            let core = c.to_core();
            assert_eq!(core.get(f.name), Some(v), "{}", f.name);
            assert_eq!(EmLogInsConfig::from_core(&core), c, "{}", f.name);
            for g in CONFIG_FIELDS.iter().filter(|g| g.name != f.name) {
                assert_eq!((g.get)(&c), (g.get)(&d), "{} changed {}", f.name, g.name);
            }
        }
    }

    #[test]
    fn defaults_are_the_core_defaults() {
        let d = EmLogInsConfig::from_core(&Config::default());
        assert_eq!(d.struct_size as usize, size_of::<EmLogInsConfig>());
        for p in PARAMETERS {
            let f = find_field(p.name).unwrap();
            assert_eq!((f.get)(&d), p.default_value(), "{}", p.name);
            assert_eq!(find_field(f.field).unwrap().name, p.name);
        }
        assert!(validate(&d).is_ok());
        assert!(find_field("no.such").is_none());
    }
}
