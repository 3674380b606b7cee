//! The table of reported quantities: one row per output of the FMU and column of the tools'
//! time series, with name, kind, unit, description and accessor into [`Solution`].

use crate::config::Quantity;
use crate::filter::Solution;

/// How an output is represented.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutputKind {
    /// A real number of the given quantity.
    Real(Quantity),
    /// An integer counter or code.
    Integer,
}

/// One output.
#[derive(Clone, Copy)]
pub struct OutputSpec {
    /// Dotted name (`nav.latitude`).
    pub name: &'static str,
    /// Real (with its quantity) or integer.
    pub kind: OutputKind,
    /// One-line description (frame and convention).
    pub description: &'static str,
    /// Reads the value from a solution (integers are exact in an f64).
    pub get: fn(&Solution) -> f64,
}

impl std::fmt::Debug for OutputSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("OutputSpec")
            .field("name", &self.name)
            .finish()
    }
}

macro_rules! out {
    ($name:literal, int, $($path:ident).+, $desc:literal) => {
        OutputSpec { name: $name, kind: OutputKind::Integer, description: $desc, get: |s| s.$($path).+ as f64 }
    };
    ($name:literal, $q:ident, |$s:ident| $e:expr, $desc:literal) => {
        OutputSpec { name: $name, kind: OutputKind::Real(Quantity::$q), description: $desc, get: |$s| $e }
    };
    ($name:literal, $q:ident, $($path:ident).+, $desc:literal) => {
        OutputSpec { name: $name, kind: OutputKind::Real(Quantity::$q), description: $desc, get: |s| s.$($path).+ }
    };
}

/// Every output, in a fixed order (the FMU's value references follow it).
pub const OUTPUTS: &[OutputSpec] = &[
    out!("nav.latitude", Angle, nav.latitude, "INS geodetic latitude"),
    out!("nav.longitude", Angle, nav.longitude, "INS longitude"),
    out!("nav.height", Length, nav.height, "INS height above the WGS-84 ellipsoid (held)"),
    out!("nav.v_north", Velocity, nav.v_north, "INS velocity over ground, north"),
    out!("nav.v_east", Velocity, nav.v_east, "INS velocity over ground, east"),
    out!("nav.v_down", Velocity, nav.v_down, "INS velocity over ground, down (held at 0)"),
    out!("nav.roll", Angle, nav.roll, "INS roll (body x about NED)"),
    out!("nav.pitch", Angle, nav.pitch, "INS pitch"),
    out!("nav.heading", Angle, nav.heading, "INS heading from north, in (-pi, pi]"),
    out!("nav.q0", Ratio, |s| s.nav.q[0], "body-to-NED attitude quaternion, scalar part"),
    out!("nav.q1", Ratio, |s| s.nav.q[1], "body-to-NED attitude quaternion, x part"),
    out!("nav.q2", Ratio, |s| s.nav.q[2], "body-to-NED attitude quaternion, y part"),
    out!("nav.q3", Ratio, |s| s.nav.q[3], "body-to-NED attitude quaternion, z part"),
    out!("est.accel_bias_x", Acceleration, est.accel_bias_x, "estimated accelerometer bias, body x (measured = true + bias)"),
    out!("est.accel_bias_y", Acceleration, est.accel_bias_y, "estimated accelerometer bias, body y (measured = true + bias)"),
    out!("est.gyro_bias_x", AngularRate, est.gyro_bias_x, "estimated gyro bias, body x (measured = true + bias)"),
    out!("est.gyro_bias_y", AngularRate, est.gyro_bias_y, "estimated gyro bias, body y (measured = true + bias)"),
    out!("est.gyro_bias_z", AngularRate, est.gyro_bias_z, "estimated gyro bias, body z (measured = true + bias)"),
    out!("est.log_scale_factor", Ratio, est.log_scale_factor, "estimated log scale-factor error (measured = (1 + sf) true + bias)"),
    out!("est.log_bias", Velocity, est.log_bias, "estimated log bias (measured = (1 + sf) true + bias)"),
    out!("est.current_north", Velocity, est.current_north, "estimated sea current (water over ground), north"),
    out!("est.current_east", Velocity, est.current_east, "estimated sea current (water over ground), east"),
    out!("sigma.v_north", Velocity, sigma.v_north, "1-sigma of the north velocity error"),
    out!("sigma.v_east", Velocity, sigma.v_east, "1-sigma of the east velocity error"),
    out!("sigma.roll", Angle, sigma.roll, "1-sigma of the roll error"),
    out!("sigma.pitch", Angle, sigma.pitch, "1-sigma of the pitch error"),
    out!("sigma.heading", Angle, sigma.heading, "1-sigma of the heading error"),
    out!("sigma.accel_bias_x", Acceleration, sigma.accel_bias_x, "1-sigma of the accelerometer bias x error"),
    out!("sigma.accel_bias_y", Acceleration, sigma.accel_bias_y, "1-sigma of the accelerometer bias y error"),
    out!("sigma.gyro_bias_x", AngularRate, sigma.gyro_bias_x, "1-sigma of the gyro bias x error"),
    out!("sigma.gyro_bias_y", AngularRate, sigma.gyro_bias_y, "1-sigma of the gyro bias y error"),
    out!("sigma.gyro_bias_z", AngularRate, sigma.gyro_bias_z, "1-sigma of the gyro bias z error"),
    out!("sigma.log_scale_factor", Ratio, sigma.log_scale_factor, "1-sigma of the log scale-factor error"),
    out!("sigma.log_bias", Velocity, sigma.log_bias, "1-sigma of the log bias error"),
    out!("sigma.current_north", Velocity, sigma.current_north, "1-sigma of the north current error"),
    out!("sigma.current_east", Velocity, sigma.current_east, "1-sigma of the east current error"),
    out!("kf.updates", int, kf.updates, "number of log updates applied"),
    out!("kf.rejected", int, kf.rejected, "number of log updates rejected by the innovation gate"),
    out!("kf.status", int, kf.status, "0 normal, 1 coasting without log, 2 update rejected, 3 update accepted after the recovery rule re-inflated the log-bias and current variances, 4 covariance repaired"),
    out!("kf.innovation_north", Velocity, kf.innovation_north, "last log innovation, north"),
    out!("kf.innovation_east", Velocity, kf.innovation_east, "last log innovation, east"),
    out!("kf.nis", Ratio, kf.nis, "normalised innovation squared of the last log update"),
];

/// Finds an output by name.
pub fn find_output(name: &str) -> Option<&'static OutputSpec> {
    OUTPUTS.iter().find(|o| o.name == name)
}
