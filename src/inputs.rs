//! What a step takes: **the one table of inputs** ([`INPUTS`]) and the step's input types.
//!
//! Each row of [`INPUTS`] is one input of the filter: its dotted name (`imu.gyro_x`), its type
//! and SI unit, its start value (what an interface holds before a host sets it), how it
//! varies, its range where it has a fixed one, a one-line description, the aiding source it
//! belongs to and the limit it is checked against. The FMU's input variables (names, value
//! references = the row's index, units, starts, descriptions), their setters and the FMU's
//! saved held inputs, the command line's inputs CSV and the Python package's input columns
//! are all this table.
//!
//! A step is given as a [`StepInput`]: the step length, the IMU sample, and one optional
//! field per aiding source (the log, a dual-axis log's lateral reading, a position fix). An
//! interface that holds inputs by name (the FMU, the CSV reader) keeps them as
//! [`InputValues`] and turns them into a [`StepInput`] with [`InputValues::step_input`].
//!
//! Adding an input: a row here (and its [`Input`] variant), then its use in the filter (a
//! field of [`StepInput`] filled in [`InputValues::step_input`]).

use crate::aiding::PositionFix;
use crate::config::{Config, Quantity};
use crate::filter::{check_fix, InputError, MAX_FIX_SIGMA, MAX_LATITUDE};
use std::fmt;

/// The value type of an input.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InputType {
    /// A real number of the given physical quantity (SI unit).
    Real(Quantity),
    /// A Boolean (held as 0.0 / 1.0 in [`InputValues`]).
    Boolean,
}

/// How an input varies over time, as a host must treat it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InputVariability {
    /// A sample of a continuous signal, held over the step (the IMU, the log's speeds).
    Continuous,
    /// A value that changes at instants and is held in between (the Booleans, a position
    /// fix: a host must not interpolate it, every interpolated value would be a new fix).
    Discrete,
}

/// The aiding source (or the IMU) an input belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum InputSource {
    /// The IMU's rates and specific forces.
    Imu,
    /// The E.M. log's forward reading.
    Log,
    /// A position fix (surface GNSS, USBL).
    Fix,
    /// A dual-axis log's lateral reading.
    LogLateral,
}

/// What an input's value is checked against.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InputLimit {
    /// Finite, |value| ≤ `imu.max_gyro`.
    Gyro,
    /// Finite, |value| ≤ `imu.max_accel`.
    Accel,
    /// Finite, |value| ≤ `log.max_speed` (when its reading is valid).
    Speed,
    /// One of a position fix's values ([`check_fix`]: the latitude within ±89.5°, the
    /// longitude within ±π, the σ in (0, 1e5] m).
    Fix,
    /// No check (a Boolean).
    None,
}

/// One input (one row of [`INPUTS`]).
#[derive(Clone, Copy, Debug)]
pub struct InputSpec {
    /// The input it is (its index in [`INPUTS`]).
    pub id: Input,
    /// Dotted name (`imu.gyro_x`): the FMU variable and the inputs CSV column.
    pub name: &'static str,
    /// Value type and quantity.
    pub ty: InputType,
    /// Start value (SI; a Boolean's 0 or 1): what an interface holds before it is set.
    pub start: f64,
    /// How it varies.
    pub variability: InputVariability,
    /// Smallest valid value, where it is fixed (not a parameter) (SI).
    pub min: Option<f64>,
    /// Largest valid value, where it is fixed (not a parameter) (SI).
    pub max: Option<f64>,
    /// The source it belongs to.
    pub source: InputSource,
    /// The check its value passes.
    pub limit: InputLimit,
    /// One-line description (frame, convention, when it is used).
    pub description: &'static str,
}

impl InputSpec {
    /// The SI unit string (`None` for a Boolean).
    pub fn unit(&self) -> Option<&'static str> {
        match self.ty {
            InputType::Real(q) => Some(q.unit()),
            InputType::Boolean => None,
        }
    }

    /// Whether it is a Boolean.
    pub fn is_boolean(&self) -> bool {
        self.ty == InputType::Boolean
    }
}

macro_rules! inputs {
    ($(
        $(#[doc = $doc:literal])*
        $id:ident = $name:literal: $ty:ident, start $start:expr, $var:ident,
            range ($min:expr, $max:expr), $source:ident, $limit:ident, $desc:literal;
    )+) => {
        /// The inputs, in the order of [`INPUTS`] (the FMU's value references).
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        #[repr(usize)]
        pub enum Input {
            $($(#[doc = $doc])* $id,)+
        }

        /// Every input, in value-reference order (the FMU's published references are a
        /// contract: new inputs are appended).
        pub const INPUTS: [InputSpec; N_INPUTS] = [$(InputSpec {
            id: Input::$id,
            name: $name,
            ty: inputs!(@ty $ty),
            start: $start,
            variability: InputVariability::$var,
            min: $min,
            max: $max,
            source: InputSource::$source,
            limit: InputLimit::$limit,
            description: $desc,
        },)+];

        /// Number of inputs.
        pub const N_INPUTS: usize = [$(stringify!($id)),+].len();
    };
    (@ty Boolean) => { InputType::Boolean };
    (@ty $q:ident) => { InputType::Real(Quantity::$q) };
}

const PI: f64 = std::f64::consts::PI;

inputs! {
    /// `imu.gyro_x`.
    GyroX = "imu.gyro_x": AngularRate, start 0.0, Continuous, range (None, None), Imu, Gyro,
        "measured angular rate omega_ib about the IMU's x axis (body x, forward, unless imu.mount_roll/pitch/yaw rotate the IMU), held over the step (imu.input = 0) or its mean over the step (imu.input = 1); |value| <= imu.max_gyro";
    /// `imu.gyro_y`.
    GyroY = "imu.gyro_y": AngularRate, start 0.0, Continuous, range (None, None), Imu, Gyro,
        "measured angular rate omega_ib about the IMU's y axis (body y, starboard, unless imu.mount_* rotate the IMU), held over the step (imu.input = 0) or its mean over the step (imu.input = 1); |value| <= imu.max_gyro";
    /// `imu.gyro_z`.
    GyroZ = "imu.gyro_z": AngularRate, start 0.0, Continuous, range (None, None), Imu, Gyro,
        "measured angular rate omega_ib about the IMU's z axis (body z, down, unless imu.mount_* rotate the IMU), held over the step (imu.input = 0) or its mean over the step (imu.input = 1); |value| <= imu.max_gyro";
    /// `imu.accel_x`.
    AccelX = "imu.accel_x": Acceleration, start 0.0, Continuous, range (None, None), Imu, Accel,
        "measured specific force along the IMU's x axis (body x, forward, unless imu.mount_roll/pitch/yaw rotate the IMU), held over the step (imu.input = 0) or its mean over the step (imu.input = 1); |value| <= imu.max_accel";
    /// `imu.accel_y`.
    AccelY = "imu.accel_y": Acceleration, start 0.0, Continuous, range (None, None), Imu, Accel,
        "measured specific force along the IMU's y axis (body y, starboard, unless imu.mount_* rotate the IMU), held over the step (imu.input = 0) or its mean over the step (imu.input = 1); |value| <= imu.max_accel";
    /// `imu.accel_z`.
    AccelZ = "imu.accel_z": Acceleration, start -crate::units::G0, Continuous, range (None, None), Imu, Accel,
        "measured specific force along the IMU's z axis (body z, down, -g0 at rest, unless imu.mount_* rotate the IMU), held over the step (imu.input = 0) or its mean over the step (imu.input = 1); |value| <= imu.max_accel";
    /// `log.speed`.
    LogSpeed = "log.speed": Velocity, start 0.0, Continuous, range (None, None), Log, Speed,
        "E.M. log reading: forward speed through the water, held over the communication step";
    /// `log.valid`.
    LogValid = "log.valid": Boolean, start 0.0, Discrete, range (None, None), Log, None,
        "true while log.speed is a valid reading (start false: a host that connects no log runs the INS without log updates); a Kalman update due while it is false is skipped (coasting)";
    /// `fix.latitude`.
    FixLatitude = "fix.latitude": Angle, start 0.0, Discrete, range (Some(-MAX_LATITUDE), Some(MAX_LATITUDE)), Fix, Fix,
        "position fix (surface GNSS, USBL): geodetic latitude; applied once, at the end of the first step in which fix.valid is true with values different from the last fix applied";
    /// `fix.longitude`.
    FixLongitude = "fix.longitude": Angle, start 0.0, Discrete, range (Some(-PI), Some(PI)), Fix, Fix,
        "position fix: longitude; applied with fix.latitude and fix.sigma (see fix.valid)";
    /// `fix.sigma`.
    FixSigma = "fix.sigma": Length, start crate::filter::FIX_SIGMA_START, Discrete, range (None, Some(MAX_FIX_SIGMA)), Fix, Fix,
        "position fix: 1-sigma of its error per horizontal axis (north, east); 0 < value <= 1e5 m";
    /// `fix.valid`.
    FixValid = "fix.valid": Boolean, start 0.0, Discrete, range (None, None), Fix, None,
        "true while fix.latitude, fix.longitude and fix.sigma hold a position fix: it is applied once, at the end of the first step in which fix.valid is true with values different from the last fix applied (its time of validity is the end of that step), gated by fix.gate (a refused fix counts in kf.fix_rejected)";
    /// `log.speed_lateral`.
    LogSpeedLateral = "log.speed_lateral": Velocity, start 0.0, Continuous, range (None, None), LogLateral, Speed,
        "dual-axis E.M. log: lateral (athwartships, body y to starboard) speed through the water at the log's sensor, held over the step; |value| <= log.max_speed; used only while log.lateral_valid";
    /// `log.lateral_valid`.
    LogLateralValid = "log.lateral_valid": Boolean, start 0.0, Discrete, range (None, None), LogLateral, None,
        "true while log.speed_lateral is a valid reading of a dual-axis log: the log update (which needs log.valid) then uses it, with the noise noise.log_lateral, instead of the zero-lateral-speed constraint; false: a single-axis log";
}

const _: () = {
    let mut i = 0;
    while i < N_INPUTS {
        assert!(INPUTS[i].id as usize == i, "INPUTS out of order");
        i += 1;
    }
};

impl Input {
    /// The input's row.
    pub const fn spec(self) -> &'static InputSpec {
        &INPUTS[self as usize]
    }

    /// The input's name.
    pub const fn name(self) -> &'static str {
        INPUTS[self as usize].name
    }

    /// The input of a name.
    pub fn from_name(name: &str) -> Option<Input> {
        INPUTS.iter().find(|s| s.name == name).map(|s| s.id)
    }
}

/// The IMU inputs, in the order of [`ImuSample`]'s `gyro` then `accel`.
pub const IMU_INPUTS: [Input; 6] = [
    Input::GyroX,
    Input::GyroY,
    Input::GyroZ,
    Input::AccelX,
    Input::AccelY,
    Input::AccelZ,
];

/// A position fix's values, in [`PositionFix`]'s field order (latitude, longitude, σ).
pub const FIX_INPUTS: [Input; 3] = [Input::FixLatitude, Input::FixLongitude, Input::FixSigma];

/// The IMU sample substituted before any was accepted: the start values of the IMU inputs
/// (level and at rest), [`IMU_INPUTS`] order.
pub const IMU_START: [f64; 6] = [
    INPUTS[0].start,
    INPUTS[1].start,
    INPUTS[2].start,
    INPUTS[3].start,
    INPUTS[4].start,
    INPUTS[5].start,
];

/// The position fix that the fix inputs' start values make.
pub const FIX_START: PositionFix = PositionFix {
    latitude: Input::FixLatitude.spec().start,
    longitude: Input::FixLongitude.spec().start,
    sigma: Input::FixSigma.spec().start,
};

/// One IMU sample: in the IMU's case axes (the body axes unless `imu.mount_*` rotate them),
/// held over the step (`imu.input = 0`) or the means over the step (`imu.input = 1`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImuSample {
    /// Angular rate ω_ib, x, y, z [rad/s].
    pub gyro: [f64; 3],
    /// Specific force f, x, y, z [m/s²].
    pub accel: [f64; 3],
}

impl ImuSample {
    /// The six values, [`IMU_INPUTS`] order.
    pub fn values(&self) -> [f64; 6] {
        let (g, a) = (self.gyro, self.accel);
        [g[0], g[1], g[2], a[0], a[1], a[2]]
    }

    /// The sample of six values in [`IMU_INPUTS`] order.
    pub fn from_values(v: [f64; 6]) -> Self {
        ImuSample {
            gyro: [v[0], v[1], v[2]],
            accel: [v[3], v[4], v[5]],
        }
    }
}

/// One call's inputs to [`crate::Filter::step`]: the step length, the IMU sample and, per
/// aiding source, its reading when there is a valid one (`None`: none in this step).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepInput {
    /// Step length, in (0, [`crate::filter::MAX_CALL_STEP`]] \[s\].
    pub dt: f64,
    /// The IMU sample held over the step.
    pub imu: ImuSample,
    /// The log's forward speed through the water [m/s], held over the step; used by a Kalman
    /// update that falls in the step.
    pub log_speed: Option<f64>,
    /// A dual-axis log's lateral speed through the water (body y, starboard) [m/s]: used by
    /// the log update in place of the zero-lateral-speed constraint, with the noise
    /// `noise.log_lateral`; `None`: a single-axis log.
    pub log_speed_lateral: Option<f64>,
    /// A position fix whose time of validity is the end of the step: applied there, in the
    /// same transaction as the step.
    pub fix: Option<PositionFix>,
}

impl StepInput {
    /// A step of `dt` with the IMU sample `gyro`, `accel` and no aiding.
    pub fn imu(dt: f64, gyro: [f64; 3], accel: [f64; 3]) -> Self {
        StepInput {
            dt,
            imu: ImuSample { gyro, accel },
            log_speed: None,
            log_speed_lateral: None,
            fix: None,
        }
    }

    /// The step with the log reading `speed` when `valid` (and none otherwise).
    pub fn with_log(self, speed: f64, valid: bool) -> Self {
        StepInput {
            log_speed: valid.then_some(speed),
            ..self
        }
    }

    /// The step with a dual-axis log's lateral reading `speed` when `valid`.
    pub fn with_lateral(self, speed: f64, valid: bool) -> Self {
        StepInput {
            log_speed_lateral: valid.then_some(speed),
            ..self
        }
    }

    /// The step with a position fix at its end.
    pub fn with_fix(self, fix: Option<PositionFix>) -> Self {
        StepInput { fix, ..self }
    }
}

/// What a step substituted under `input.policy` = 0 (substitute), input by input.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Substituted {
    /// IMU values replaced by the last accepted sample's ([`IMU_INPUTS`] order).
    pub imu: [bool; 6],
    /// The log reading was implausible: the step used no log reading.
    pub log_speed: bool,
    /// The lateral reading was implausible: the step used no lateral reading.
    pub log_speed_lateral: bool,
}

impl Substituted {
    /// Whether anything was substituted.
    pub fn any(&self) -> bool {
        self.imu.contains(&true) || self.log_speed || self.log_speed_lateral
    }

    /// The substituted inputs.
    pub fn inputs(&self) -> impl Iterator<Item = Input> + '_ {
        IMU_INPUTS
            .iter()
            .zip(self.imu)
            .filter(|(_, s)| *s)
            .map(|(i, _)| *i)
            .chain(self.log_speed.then_some(Input::LogSpeed))
            .chain(self.log_speed_lateral.then_some(Input::LogSpeedLateral))
    }
}

impl fmt::Display for Substituted {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let names: Vec<&str> = self.inputs().map(Input::name).collect();
        f.write_str(&names.join(", "))
    }
}

/// Every input held by value, [`INPUTS`] order (a Boolean as 0.0 / 1.0): what the FMU holds
/// between its setters and its step, and a row of the inputs CSV.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InputValues(pub [f64; N_INPUTS]);

impl Default for InputValues {
    /// The start values.
    fn default() -> Self {
        InputValues(INPUTS.map(|s| s.start))
    }
}

impl InputValues {
    /// The value of `input`.
    #[inline]
    pub fn get(&self, input: Input) -> f64 {
        self.0[input as usize]
    }

    /// A Boolean input's value (any non-zero value is true).
    #[inline]
    pub fn flag(&self, input: Input) -> bool {
        self.0[input as usize] != 0.0
    }

    /// Sets `input` to `value` (a Boolean: 0.0 or 1.0).
    #[inline]
    pub fn set(&mut self, input: Input, value: f64) {
        self.0[input as usize] = value;
    }

    /// Sets a Boolean input.
    #[inline]
    pub fn set_flag(&mut self, input: Input, value: bool) {
        self.set(input, if value { 1.0 } else { 0.0 });
    }

    /// The held position fix's values (valid or not).
    pub fn fix(&self) -> PositionFix {
        PositionFix {
            latitude: self.get(Input::FixLatitude),
            longitude: self.get(Input::FixLongitude),
            sigma: self.get(Input::FixSigma),
        }
    }

    /// The IMU sample.
    #[inline]
    pub fn imu(&self) -> ImuSample {
        ImuSample::from_values(IMU_INPUTS.map(|i| self.get(i)))
    }

    /// The step of `dt` with these held inputs and `fix` at its end (the held fix when an
    /// apply-once rule says it is due, [`crate::fix_input::HeldFix`]).
    #[inline]
    pub fn step_input(&self, dt: f64, fix: Option<PositionFix>) -> StepInput {
        StepInput {
            dt,
            imu: self.imu(),
            log_speed: self
                .flag(Input::LogValid)
                .then(|| self.get(Input::LogSpeed)),
            log_speed_lateral: self
                .flag(Input::LogLateralValid)
                .then(|| self.get(Input::LogSpeedLateral)),
            fix,
        }
    }

    /// Checks the inputs in `set` as a host sets them, against `cfg`: a position fix's value
    /// always ([`check_fix`] on the held fix, so that the fix held is always a valid one);
    /// the IMU's and the log's speeds only under `input.policy` = 1 (strict), whatever their
    /// Boolean (under 0 every value is taken and the step substitutes what is implausible).
    pub fn check_set(&self, set: &[bool; N_INPUTS], cfg: &Config) -> Result<(), InputError> {
        let strict = cfg.input_policy == crate::filter::INPUT_POLICY_STRICT;
        let mut fix_set = false;
        for (spec, _) in INPUTS.iter().zip(set).filter(|(_, s)| **s) {
            let value = self.get(spec.id);
            match spec.limit {
                InputLimit::Fix => fix_set = true,
                InputLimit::None => {}
                _ if strict => check_value(spec, value, cfg)?,
                _ => {}
            }
        }
        if fix_set {
            check_fix(&self.fix())?;
        }
        Ok(())
    }
}

/// The magnitude limit of a checked real input under `cfg` (`None` for a fix's value and a
/// Boolean).
pub fn limit_of(limit: InputLimit, cfg: &Config) -> Option<f64> {
    match limit {
        InputLimit::Gyro => Some(cfg.imu_max_gyro),
        InputLimit::Accel => Some(cfg.imu_max_accel),
        InputLimit::Speed => Some(cfg.log_max_speed),
        InputLimit::Fix | InputLimit::None => None,
    }
}

/// Checks one real input against its limit: finite and within it.
pub fn check_value(spec: &InputSpec, value: f64, cfg: &Config) -> Result<(), InputError> {
    let name = spec.name;
    if !value.is_finite() {
        return Err(InputError::NotFinite { name, value });
    }
    if let Some(limit) = limit_of(spec.limit, cfg) {
        if value.abs() > limit {
            return Err(InputError::OutOfRange { name, value, limit });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_and_prefixed_by_their_source() {
        for (i, a) in INPUTS.iter().enumerate() {
            assert_eq!(Input::from_name(a.name), Some(a.id));
            for b in &INPUTS[i + 1..] {
                assert_ne!(a.name, b.name);
            }
            let prefix = match a.source {
                InputSource::Imu => "imu.",
                InputSource::Log | InputSource::LogLateral => "log.",
                InputSource::Fix => "fix.",
            };
            assert!(a.name.starts_with(prefix), "{}", a.name);
            assert_eq!(a.is_boolean(), a.limit == InputLimit::None, "{}", a.name);
        }
    }

    #[test]
    fn held_values_make_the_step_input() {
        let mut v = InputValues::default();
        assert_eq!(v.imu().values(), IMU_START);
        assert_eq!(v.fix(), FIX_START);
        let x = v.step_input(0.02, None);
        assert_eq!((x.log_speed, x.log_speed_lateral), (None, None));
        v.set(Input::LogSpeed, 4.5);
        v.set_flag(Input::LogValid, true);
        v.set(Input::LogSpeedLateral, 0.25);
        assert_eq!(v.step_input(0.02, None).log_speed, Some(4.5));
        assert_eq!(v.step_input(0.02, None).log_speed_lateral, None);
        v.set_flag(Input::LogLateralValid, true);
        assert_eq!(v.step_input(0.02, None).log_speed_lateral, Some(0.25));
    }

    #[test]
    fn a_set_value_is_checked_by_its_limit() {
        let mut cfg = Config::default();
        let mut v = InputValues::default();
        let mut set = [false; N_INPUTS];
        v.set(Input::GyroX, 1e3);
        set[Input::GyroX as usize] = true;
        // Substitute (the default) takes any IMU value; strict refuses it.
        assert!(v.check_set(&set, &cfg).is_ok());
        cfg.input_policy = crate::filter::INPUT_POLICY_STRICT;
        assert!(matches!(
            v.check_set(&set, &cfg),
            Err(InputError::OutOfRange {
                name: "imu.gyro_x",
                ..
            })
        ));
        // A fix is always checked.
        let mut set = [false; N_INPUTS];
        v.set(Input::FixSigma, 0.0);
        set[Input::FixSigma as usize] = true;
        assert!(matches!(
            v.check_set(&set, &Config::default()),
            Err(InputError::NotPositive {
                name: "fix.sigma",
                ..
            })
        ));
    }
}
