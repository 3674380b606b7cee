//! Filter parameters: one table ([`PARAMETERS`]) with names, units, defaults and valid ranges,
//! shared by the CLI (`--set NAME=VALUE`), the FMU's parameters and the C ABI's config struct.
//!
//! Defaults are the paper's simulation values (converted once, in [`crate::units`]), and for
//! what the paper leaves open: latitude 37° N, longitude 127° E, initial heading 0 (north),
//! initial velocity 4.572 m/s north known exactly, correlation distance 20 km, IMU at 50 Hz.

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
    /// A count, a code or a flag (an Integer or Boolean parameter or output), dimensionless.
    Count,
}

/// The value type of a parameter: what [`Config`] stores, what the FMU declares
/// (`Real`/`Float64`, `Integer`/`Int32` or `Boolean`) and what the C config holds (`double`,
/// `int32_t` or `bool`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ParamType {
    /// A real number (`f64`).
    Real,
    /// An integer (`i32`); its accessors carry it as an exactly representable `f64`.
    Integer,
    /// A flag (`bool`); its accessors carry it as `0.0` (false) or `1.0` (true), and
    /// [`ParamSpec::assign`] refuses any other value.
    Boolean,
}

/// When a parameter may change.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ParamVariability {
    /// Fixed once the filter is built.
    Fixed,
    /// May change between steps of a running filter ([`crate::Filter::retune`]; the
    /// FMU's `variability="tunable"`): the new value is used from the next time the filter
    /// reads it (the next covariance propagation for the noise densities, the next update for
    /// the log noise and the gate).
    Tunable,
}

/// One parameter: name, unit, description, range and accessors into its target — the
/// filter's [`Config`] (the default, the table [`PARAMETERS`]), or another table's, such as
/// the simulator's trajectory ([`crate::sim::manoeuvre::TRAJECTORY_PARAMETERS`]).
pub struct ParamSpec<T: 'static = Config> {
    /// Dotted name (`init.latitude`), shared by the CLI, the FMU and (with `_`) the C ABI.
    pub name: &'static str,
    /// Value type.
    pub ty: ParamType,
    /// Physical quantity (SI unit).
    pub quantity: Quantity,
    /// Fixed or tunable.
    pub variability: ParamVariability,
    /// One-line description.
    pub description: &'static str,
    /// Smallest valid value (inclusive).
    pub min: f64,
    /// Largest valid value (inclusive).
    pub max: f64,
    /// Reads the field (an Integer exactly, as `f64`; a Boolean as `0.0` or `1.0`).
    pub get: fn(&T) -> f64,
    /// Writes the field, unchecked (an Integer parameter takes `value as i32`, saturating, a
    /// Boolean `value != 0.0`; [`ParamSpec::assign`] refuses a value that is not an integer,
    /// or not 0 or 1).
    pub set: fn(&mut T, f64),
}

// (Not derived: a derive would ask `T: Clone`; the spec holds only plain data and fn pointers.)
impl<T> Clone for ParamSpec<T> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<T> Copy for ParamSpec<T> {}

impl<T> fmt::Debug for ParamSpec<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("ParamSpec")
            .field("name", &self.name)
            .finish()
    }
}

impl<T: Default> ParamSpec<T> {
    /// The default value (of `T::default()`).
    pub fn default_value(&self) -> f64 {
        (self.get)(&T::default())
    }
}

impl<T> ParamSpec<T> {
    /// Checks the value of this parameter in `target`: finite and within `[min, max]`.
    pub fn check(&self, target: &T) -> Result<(), ConfigError> {
        let v = (self.get)(target);
        if !v.is_finite() {
            return Err(ConfigError::NotFinite { name: self.name });
        }
        if v < self.min || v > self.max {
            return Err(self.out_of_range(v));
        }
        Ok(())
    }

    /// The error of a value `v` outside this parameter's valid values.
    pub fn out_of_range(&self, v: f64) -> ConfigError {
        ConfigError::OutOfRange {
            name: self.name,
            value: v,
            min: self.min,
            max: self.max,
        }
    }

    /// The SI unit string of this parameter.
    pub fn unit(&self) -> &'static str {
        self.quantity.unit()
    }

    /// Whether the parameter may change between steps of a running filter.
    pub fn is_tunable(&self) -> bool {
        self.variability == ParamVariability::Tunable
    }

    /// Writes the field, refusing for an Integer parameter a value that is not an integer
    /// representable as `i32`, for a Boolean one a value other than 0 and 1 (no range check:
    /// [`Config::validate`] does that).
    pub fn assign(&self, c: &mut T, value: f64) -> Result<(), ConfigError> {
        if self.ty == ParamType::Boolean && !(value == 0.0 || value == 1.0) {
            return Err(ConfigError::NotBoolean {
                name: self.name,
                value,
            });
        }
        if self.ty == ParamType::Integer
            && !(value.fract() == 0.0
                && value >= f64::from(i32::MIN)
                && value <= f64::from(i32::MAX))
        {
            return Err(ConfigError::NotInteger {
                name: self.name,
                value,
            });
        }
        (self.set)(c, value);
        Ok(())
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
            Quantity::Count => "1",
        }
    }
}

/// The 95 % point of χ²(2): −2 ln(0.05).
pub const CHI2_2DOF_95: f64 = 5.991_464_547_107_979;

/// The 99.9 % point of χ²(2): −2 ln(0.001).
pub const CHI2_2DOF_999: f64 = 13.815_510_557_964_274;

/// The one list of filter parameters, from which [`Config`] (its fields and defaults),
/// [`PARAMETERS`] and the C library's `EmLogInsConfig` are written: calls the macro
/// `$callback` with one row per parameter, in the fixed order of [`PARAMETERS`],
///
/// `(field, "dotted.name", Type, Quantity, variability, min, max, default, "description"),`
///
/// where `field` is the dotted name with `_` for `.`, `Type` a variant of [`ParamType`]
/// (`Real`: the field is an `f64`; `Integer`: an `i32`; `Boolean`: a `bool`, `min` `false`
/// and `max` `true`), `Quantity` a variant of
/// [`Quantity`], `variability` `fixed` or `tunable` ([`ParamVariability`]), and `min`, `max`
/// and `default` SI values of the type (expressions of this crate). The helper macros
/// [`param_type!`](crate::param_type) (the Rust type of a `Type`) and
/// [`param_to_f64!`](crate::param_to_f64) (a value as `f64`) let the table's users
/// write their fields.
#[macro_export]
#[rustfmt::skip]
macro_rules! parameter_table {
    ($callback:ident) => {
        $callback! {
            (init_latitude, "init.latitude", Real, Angle, fixed, -85.0 * $crate::units::DEG, 85.0 * $crate::units::DEG, 37.0 * $crate::units::DEG, "initial geodetic latitude"),
            (init_longitude, "init.longitude", Real, Angle, fixed, -::core::f64::consts::PI, ::core::f64::consts::PI, 127.0 * $crate::units::DEG, "initial longitude"),
            (init_height, "init.height", Real, Length, fixed, -12_000.0, 10_000.0, 0.0, "initial (and held) height above the WGS-84 ellipsoid, negative below the surface"),
            (init_v_north, "init.v_north", Real, Velocity, fixed, -100.0, 100.0, 15.0 * $crate::units::FOOT, "initial north velocity of the INS"),
            (init_v_east, "init.v_east", Real, Velocity, fixed, -100.0, 100.0, 0.0, "initial east velocity of the INS"),
            (init_roll, "init.roll", Real, Angle, fixed, -::core::f64::consts::PI, ::core::f64::consts::PI, 0.0, "initial roll of the INS solution (includes the misalignment to be removed)"),
            (init_pitch, "init.pitch", Real, Angle, fixed, -85.0 * $crate::units::DEG, 85.0 * $crate::units::DEG, 0.0, "initial pitch of the INS solution (includes the misalignment to be removed)"),
            (init_heading, "init.heading", Real, Angle, fixed, -::core::f64::consts::PI, ::core::f64::consts::PI, 0.0, "initial heading of the INS solution, from north, positive east (includes the misalignment to be removed)"),
            (sigma0_velocity, "sigma0.velocity", Real, Velocity, fixed, 0.0, 100.0, 0.0, "initial 1-sigma of the north and east velocity errors"),
            (sigma0_roll, "sigma0.roll", Real, Angle, fixed, 0.0, 30.0 * $crate::units::DEG, 1.0 * $crate::units::DEG, "initial 1-sigma of the roll error"),
            (sigma0_pitch, "sigma0.pitch", Real, Angle, fixed, 0.0, 30.0 * $crate::units::DEG, 1.0 * $crate::units::DEG, "initial 1-sigma of the pitch error"),
            (sigma0_heading, "sigma0.heading", Real, Angle, fixed, 0.0, ::core::f64::consts::PI, 5.0 * $crate::units::DEG, "initial 1-sigma of the heading error"),
            (sigma0_accel_bias, "sigma0.accel_bias", Real, Acceleration, fixed, 0.0, 10.0, 6e-4 * $crate::units::G0, "initial 1-sigma of the accelerometer bias, body x and y"),
            (sigma0_gyro_bias, "sigma0.gyro_bias", Real, AngularRate, fixed, 0.0, 0.1, 4.0 * $crate::units::DEG_PER_HOUR, "initial 1-sigma of the gyro bias, body x, y and z"),
            (sigma0_log_scale_factor, "sigma0.log_scale_factor", Real, Ratio, fixed, 0.0, 0.5, 0.05, "initial 1-sigma of the log scale-factor error"),
            (sigma0_log_bias, "sigma0.log_bias", Real, Velocity, fixed, 0.0, 10.0, 1.0 * $crate::units::FOOT, "initial 1-sigma of the log bias"),
            (sigma0_current, "sigma0.current", Real, Velocity, fixed, 0.0, 10.0, 2.0 * $crate::units::FOOT, "initial and stationary 1-sigma of the sea current, north and east"),
            (noise_accel, "noise.accel", Real, AccelDensity, tunable, 0.0, 1.0, 3e-5 * $crate::units::G0, "accelerometer white-noise density, each body axis"),
            (noise_gyro, "noise.gyro", Real, RateDensity, tunable, 0.0, 0.01, 0.3 * $crate::units::DEG_PER_HOUR, "gyro white-noise density, each body axis"),
            (noise_log, "noise.log", Real, Velocity, tunable, 1e-4, 10.0, 1.0 * $crate::units::FOOT, "log white noise, 1-sigma per update per body axis (forward and lateral)"),
            (current_correlation_distance, "current.correlation_distance", Real, Length, fixed, 1.0, 1e8, 20_000.0, "correlation distance d of the sea current, tau = d/v"),
            (current_min_speed, "current.min_speed", Real, Velocity, fixed, 1e-3, 100.0, 0.5, "speed floor in tau = d/max(v, floor) as the log speed goes to zero"),
            (kf_period, "kf.period", Real, Time, fixed, 0.01, 3600.0, 3.0, "Kalman update period (log measurement)"),
            (kf_gate, "kf.gate", Real, Ratio, tunable, 0.1, 1e6, $crate::config::CHI2_2DOF_999, "innovation gate on the NIS (chi-square, 2 dof): an update whose NIS exceeds it is rejected; default the 99.9 % point"),
            (kf_recovery_gate, "kf.recovery_gate", Real, Ratio, fixed, 0.1, 1e6, $crate::config::CHI2_2DOF_95, "NIS below which an update ends a run of rejections (hysteresis); default the 95 % point"),
            (kf_max_rejections, "kf.max_rejections", Integer, Count, fixed, 1, 1_000_000, 20, "consecutive rejections after which the recovery rule re-inflates the log-bias and current variances by their initial values and retries the update (again after every further kf.max_rejections)"),
            (log_smoothing_time, "log.smoothing_time", Real, Time, fixed, 0.01, 1e5, 30.0, "time constant of the low-pass filter on the log reading that linearises H and sets tau"),
            (imu_max_step, "imu.max_step", Real, Time, fixed, 1e-4, 1.0, 0.02, "largest mechanization sub-step"),
            (imu_max_gyro, "imu.max_gyro", Real, AngularRate, fixed, 1e-3, 1e3, 10.0, "largest plausible gyro sample per axis; larger samples are rejected"),
            (imu_max_accel, "imu.max_accel", Real, Acceleration, fixed, 1.0, 1e4, 160.0, "largest plausible accelerometer sample per axis; larger samples are rejected"),
            (log_max_speed, "log.max_speed", Real, Velocity, fixed, 0.1, 1e3, 50.0, "largest plausible log reading in magnitude; larger readings are rejected"),
            (sigma0_position, "sigma0.position", Real, Length, fixed, 0.0, 1e5, 0.0, "initial 1-sigma of the north and east position errors"),
            (fix_gate, "fix.gate", Real, Ratio, fixed, 0.1, 1e6, $crate::config::CHI2_2DOF_999, "gate on the NIS of a position fix (chi-square, 2 dof): a fix whose NIS exceeds it is refused; default the 99.9 % point"),
            (imu_mount_roll, "imu.mount_roll", Real, Angle, fixed, -::core::f64::consts::PI, ::core::f64::consts::PI, 0.0, "IMU mounting, roll: the rotation from the IMU's case axes (those of the imu.gyro and imu.accel inputs) to the vehicle body axes is yaw, then pitch, then roll, like the attitude's from NED to body"),
            (imu_mount_pitch, "imu.mount_pitch", Real, Angle, fixed, -::core::f64::consts::FRAC_PI_2, ::core::f64::consts::FRAC_PI_2, 0.0, "IMU mounting, pitch of the case axes relative to the body axes (see imu.mount_roll)"),
            (imu_mount_yaw, "imu.mount_yaw", Real, Angle, fixed, -::core::f64::consts::PI, ::core::f64::consts::PI, 0.0, "IMU mounting, yaw of the case axes relative to the body axes, positive from body x towards body y (see imu.mount_roll)"),
            (log_lever_arm_x, "log.lever_arm_x", Real, Length, fixed, -100.0, 100.0, 0.0, "position of the log's sensor relative to the IMU, body x (forward); the log measures the water velocity at its own position, omega_eb^b x r included"),
            (log_lever_arm_y, "log.lever_arm_y", Real, Length, fixed, -100.0, 100.0, 0.0, "position of the log's sensor relative to the IMU, body y (starboard)"),
            (log_lever_arm_z, "log.lever_arm_z", Real, Length, fixed, -100.0, 100.0, 0.0, "position of the log's sensor relative to the IMU, body z (down)"),
            (imu_input, "imu.input", Integer, Count, fixed, 0, 1, 0, "what the IMU inputs are: 0 = rates and specific forces held over the step; 1 = their means over the step (the increments over the step divided by its length), with the two-sample coning and sculling compensation across consecutive steps"),
            (kf_reacquire_gap, "kf.reacquire_gap", Real, Time, fixed, 0.0, 1e6, 120.0, "free-inertial time (no accepted update) after which a run of rejections is taken for INS drift and the log is re-acquired by rescaling the INS covariance (velocity, attitude, position, IMU biases)"),
            (kf_reacquire_rejections, "kf.reacquire_rejections", Integer, Count, fixed, 1, 1_000_000, 3, "rejections in a row after a free-inertial gap of kf.reacquire_gap before the log is re-acquired"),
            (kf_plausibility, "kf.plausibility", Real, Ratio, fixed, 1.0, 1e3, 5.0, "plausibility bound in sigmas: the recovery rule lets the log in only if the log bias and current needed to explain it are within this many prior sigmas; re-acquisition scales the INS sigmas by at most this factor"),
            (input_policy, "input.policy", Integer, Count, fixed, 0, 1, 0, "what the FMU does with an implausible or non-finite input: 0 substitute (an IMU value is replaced by the last accepted one, or before any by its start value, a log reading is treated as invalid; the call returns a warning and kf.bad_inputs counts the step), 1 strict (the value is refused with an error); the C library is always strict"),
            (noise_log_lateral, "noise.log_lateral", Real, Velocity, tunable, 1e-4, 10.0, 1.0 * $crate::units::FOOT, "white noise of a dual-axis log's lateral (athwartships) reading, 1-sigma per update; used instead of noise.log for the lateral axis while log.lateral_valid"),
            (init_heading_unknown, "init.heading_unknown", Boolean, Count, fixed, false, true, false, "no knowledge of the initial heading at all: init.heading is ignored and the filter starts from every heading"),
            (align_heading_sigma, "align.heading_sigma", Real, Angle, fixed, 1e-6, ::core::f64::consts::PI, 1.0 * $crate::units::DEG, "the heading 1-sigma below which kf.aligned is true"),
        }
    };
}

/// The Rust type of a parameter type of [`parameter_table!`]: `Real` is `f64`, `Integer`
/// `i32`, `Boolean` `bool`.
#[macro_export]
#[doc(hidden)]
macro_rules! param_type {
    (Real) => {
        f64
    };
    (Integer) => {
        i32
    };
    (Boolean) => {
        bool
    };
}

/// A value of a parameter type of [`parameter_table!`] as `f64` (exact for `Integer`; `0.0`
/// or `1.0` for `Boolean`).
#[macro_export]
#[doc(hidden)]
macro_rules! param_to_f64 {
    (Real, $e:expr) => {
        $e
    };
    (Integer, $e:expr) => {{
        let x: i32 = $e;
        x as f64
    }};
    (Boolean, $e:expr) => {{
        let x: bool = $e;
        x as u8 as f64
    }};
}

/// An `f64` as a value of a parameter type of [`parameter_table!`] (`Integer`: `as i32`,
/// saturating; `Boolean`: `!= 0.0`; [`ParamSpec::assign`] checks first).
#[macro_export]
#[doc(hidden)]
macro_rules! param_from_f64 {
    (Real, $e:expr) => {
        $e
    };
    (Integer, $e:expr) => {
        ($e) as i32
    };
    (Boolean, $e:expr) => {
        ($e) != 0.0
    };
}

/// The [`ParamVariability`] of a table row's `fixed` / `tunable`.
macro_rules! param_variability {
    (fixed) => {
        ParamVariability::Fixed
    };
    (tunable) => {
        ParamVariability::Tunable
    };
}

/// Writes [`Config`], its [`Default`] and [`PARAMETERS`] from the rows of [`parameter_table!`].
macro_rules! define_parameters {
    ($(($field:ident, $name:literal, $ty:ident, $q:ident, $var:ident, $min:expr, $max:expr, $default:expr, $desc:literal)),+ $(,)?) => {
        /// All filter parameters, SI units: one field per row of [`PARAMETERS`], named like
        /// the parameter with `_` for `.`, plus the analysis-only `quaternion_block`.
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct Config {
            $(
                #[doc = concat!("`", $name, "` (", stringify!($ty), ", ", stringify!($q), ", ", stringify!($var), "): ", $desc, ".")]
                pub $field: $crate::param_type!($ty),
            )+
            /// Which eq. (12) quaternion block to use (analysis option; not an FMU parameter).
            pub quaternion_block: QuaternionBlock,
        }

        impl Default for Config {
            fn default() -> Self {
                Config {
                    $($field: $default,)+
                    quaternion_block: QuaternionBlock::Derived,
                }
            }
        }

        /// Every filter parameter, in a fixed order (the FMU's value references follow it).
        pub const PARAMETERS: &[ParamSpec] = &[$(
            ParamSpec {
                name: $name,
                ty: ParamType::$ty,
                quantity: Quantity::$q,
                variability: param_variability!($var),
                description: $desc,
                min: $crate::param_to_f64!($ty, $min),
                max: $crate::param_to_f64!($ty, $max),
                get: |c| $crate::param_to_f64!($ty, c.$field),
                set: |c, v| c.$field = $crate::param_from_f64!($ty, v),
            },
        )+];
    };
}

parameter_table!(define_parameters);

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
    /// An Integer parameter was given a value that is not an integer (or beyond `i32`).
    NotInteger {
        /// Parameter name.
        name: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A Boolean parameter was given a value other than 0 (false) and 1 (true).
    NotBoolean {
        /// Parameter name.
        name: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A parameter that is not tunable was to be changed in a running filter.
    NotTunable {
        /// Parameter name.
        name: &'static str,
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
            ConfigError::NotInteger { name, value } => {
                write!(f, "parameter {name} = {value} is not an integer")
            }
            ConfigError::NotBoolean { name, value } => {
                write!(f, "parameter {name} = {value} is not a Boolean (0 or 1)")
            }
            ConfigError::NotTunable { name } => write!(
                f,
                "parameter {name} is fixed: it cannot change once the filter is built"
            ),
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
        PARAMETERS.iter().try_for_each(|p| p.check(self))
    }

    /// Sets a parameter by name (no range check: [`Config::validate`] does that; an Integer
    /// parameter refuses a value that is not an integer, a Boolean one a value other than 0
    /// and 1, [`ParamSpec::assign`]).
    pub fn set(&mut self, name: &str, value: f64) -> Result<(), ConfigError> {
        let p =
            find_parameter(name).ok_or_else(|| ConfigError::UnknownParameter(name.to_owned()))?;
        p.assign(self, value)
    }

    /// Reads a parameter by name.
    pub fn get(&self, name: &str) -> Option<f64> {
        find_parameter(name).map(|p| (p.get)(self))
    }

    /// The IMU mounting `C_c^b`, the rotation from the IMU's case axes to the vehicle body
    /// axes (`ω_ib^b = C_c^b ω_ib^c`), from `imu.mount_roll`, `imu.mount_pitch` and
    /// `imu.mount_yaw` as the body's attitude is from roll, pitch and heading
    /// (`C_c^b = R_z(yaw) R_y(pitch) R_x(roll)`, [`crate::attitude::quat_from_euler`]); `None`
    /// when all three are zero (the case axes are the body axes and the inputs are used as
    /// given, bit for bit).
    pub fn imu_mounting(&self) -> Option<nalgebra::Matrix3<f64>> {
        let m = nalgebra::Vector3::new(
            self.imu_mount_roll,
            self.imu_mount_pitch,
            self.imu_mount_yaw,
        );
        (m != nalgebra::Vector3::zeros())
            .then(|| crate::attitude::dcm(&crate::attitude::quat_from_euler(&m)))
    }

    /// Whether the IMU inputs are increments (`imu.input = 1`: mean rates and specific
    /// forces over each step, with coning and sculling compensation) rather than samples held
    /// over the step (`imu.input = 0`, the default).
    pub fn imu_increments(&self) -> bool {
        self.imu_input == 1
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

    /// docs/parameters.md has a row for every parameter, in the table's order (its rows are
    /// written by hand, with display units and links; this keeps them complete).
    #[test]
    fn the_parameters_page_lists_every_parameter_in_order() {
        let page = include_str!("../docs/parameters.md");
        let table = &page[..page
            .find("## Trajectory parameters")
            .expect("the trajectory section")];
        let mut last = 0;
        for p in PARAMETERS {
            let row = format!("`{}`", p.name);
            let at = table
                .find(&format!("| {row}"))
                .or_else(|| table.find(&format!(", {row}")))
                .unwrap_or_else(|| panic!("docs/parameters.md has no row for {}", p.name));
            assert!(at >= last, "{} is out of the table's order", p.name);
            last = at;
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
    fn integer_parameters_take_integers_only() {
        let p = find_parameter("kf.max_rejections").unwrap();
        assert_eq!(p.ty, ParamType::Integer);
        assert_eq!(p.quantity, Quantity::Count);
        assert_eq!(p.default_value(), 20.0);
        let mut c = Config::default();
        c.set("kf.max_rejections", 7.0).unwrap();
        assert_eq!(c.kf_max_rejections, 7);
        for bad in [2.5, f64::NAN, f64::INFINITY, 3e9, -3e9] {
            let mut d = Config::default();
            let e = d.set("kf.max_rejections", bad).unwrap_err();
            assert!(matches!(e, ConfigError::NotInteger { .. }), "{bad}: {e}");
            assert_eq!(d, Config::default(), "{bad} changed the config");
        }
        // Real parameters take any value (the range is checked by validate).
        c.set("kf.gate", 2.5).unwrap();
        assert_eq!(c.kf_gate, 2.5);
    }

    #[test]
    fn boolean_parameters_take_0_and_1_only() {
        let p = find_parameter("init.heading_unknown").unwrap();
        assert_eq!(p.ty, ParamType::Boolean);
        assert_eq!((p.min, p.max, p.default_value()), (0.0, 1.0, 0.0));
        assert!(!p.is_tunable());
        let mut c = Config::default();
        assert!(!c.init_heading_unknown);
        c.set("init.heading_unknown", 1.0).unwrap();
        assert!(c.init_heading_unknown);
        assert_eq!(c.get("init.heading_unknown"), Some(1.0));
        c.validate().unwrap();
        c.set("init.heading_unknown", 0.0).unwrap();
        assert!(!c.init_heading_unknown);
        assert_eq!(c.get("init.heading_unknown"), Some(0.0));
        for bad in [0.5, 2.0, -1.0, f64::NAN, f64::INFINITY] {
            let mut d = Config::default();
            let e = d.set("init.heading_unknown", bad).unwrap_err();
            assert!(matches!(e, ConfigError::NotBoolean { .. }), "{bad}: {e}");
            assert!(e.to_string().contains("init.heading_unknown"), "{e}");
            assert_eq!(d, Config::default(), "{bad} changed the config");
        }
        // Validation of a Boolean: its accessor is 0 or 1, within [false, true].
        let mut c = Config::default();
        (p.set)(&mut c, 1.0);
        assert_eq!(p.check(&c), Ok(()));
    }

    #[test]
    fn the_alignment_threshold_is_an_angle_in_0_pi() {
        let p = find_parameter("align.heading_sigma").unwrap();
        assert_eq!((p.ty, p.quantity), (ParamType::Real, Quantity::Angle));
        assert_eq!(p.default_value(), crate::units::DEG);
        assert!(p.min > 0.0 && p.max == std::f64::consts::PI);
        let mut c = Config::default();
        c.set("align.heading_sigma", 0.0).unwrap();
        assert!(matches!(
            c.validate(),
            Err(ConfigError::OutOfRange {
                name: "align.heading_sigma",
                ..
            })
        ));
    }

    #[test]
    fn the_noise_densities_and_the_gate_are_tunable_and_nothing_else() {
        let tunable: Vec<&str> = PARAMETERS
            .iter()
            .filter(|p| p.is_tunable())
            .map(|p| p.name)
            .collect();
        assert_eq!(
            tunable,
            [
                "noise.accel",
                "noise.gyro",
                "noise.log",
                "kf.gate",
                "noise.log_lateral"
            ]
        );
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
    fn the_mounting_rotates_case_axes_into_body_axes_as_documented() {
        use crate::units::DEG;
        use nalgebra::Vector3;
        assert!(Config::default().imu_mounting().is_none());
        let c_cb = |roll: f64, pitch: f64, yaw: f64| {
            let mut c = Config::default();
            (c.imu_mount_roll, c.imu_mount_pitch, c.imu_mount_yaw) = (roll, pitch, yaw);
            c.imu_mounting().unwrap()
        };
        let (x, y, z) = (Vector3::x(), Vector3::y(), Vector3::z());
        // The rows of docs/sensors.md: where the case's x, y, z axes point in body axes.
        for (angles, axes) in [
            ((0.0, 0.0, 90.0), [y, -x, z]),
            ((0.0, 0.0, -90.0), [-y, x, z]),
            ((180.0, 0.0, 0.0), [x, -y, -z]),
            ((0.0, 0.0, 180.0), [-x, -y, z]),
        ] {
            let c = c_cb(angles.0 * DEG, angles.1 * DEG, angles.2 * DEG);
            for (k, axis) in axes.iter().enumerate() {
                assert!((c.column(k) - axis).norm() < 1e-15, "{angles:?} axis {k}");
            }
        }
        // Pitch nose down tilts the case's x axis below the body's x–y plane (towards +z_b);
        // roll positive takes the case's y axis down.
        let c = c_cb(1.0 * DEG, -2.0 * DEG, 0.0);
        assert!((c.column(0)[2] - (2.0 * DEG).sin()).abs() < 1e-15);
        assert!(c.column(1)[2] > 0.0);
        assert!((c * c.transpose() - nalgebra::Matrix3::identity()).norm() < 1e-15);
    }

    #[test]
    fn setters_and_getters_address_the_same_field() {
        for (i, p) in PARAMETERS.iter().enumerate() {
            let mut c = Config::default();
            let mut v = 0.5 * (p.min + p.max) + 1e-3 * i as f64;
            if p.ty == ParamType::Integer {
                v = v.round();
            }
            if p.ty == ParamType::Boolean {
                v = 1.0 - p.default_value();
            }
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
