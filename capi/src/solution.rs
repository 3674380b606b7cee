//! `EmLogInsSolution`: the C mirror of the core [`Solution`] (the FMU's outputs).

use emlog_ins_core::solution::Solution;
use std::mem::size_of;

/// Navigation solution of the INS. Angles of the body frame b (x forward, y starboard,
/// z down) relative to local-level NED n.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EmLogInsNav {
    /// `nav.latitude`: geodetic latitude (WGS-84) [rad].
    pub latitude: f64,
    /// `nav.longitude`: longitude [rad].
    pub longitude: f64,
    /// `nav.height`: height above the WGS-84 ellipsoid (held at `init_height`) [m].
    pub height: f64,
    /// `nav.v_north`: velocity over ground, north [m/s].
    pub v_north: f64,
    /// `nav.v_east`: velocity over ground, east [m/s].
    pub v_east: f64,
    /// `nav.v_down`: velocity over ground, down (held at 0) [m/s].
    pub v_down: f64,
    /// `nav.roll`: roll, rotation about body x [rad].
    pub roll: f64,
    /// `nav.pitch`: pitch [rad].
    pub pitch: f64,
    /// `nav.heading`: heading from north, positive east, in (-pi, pi] [rad].
    pub heading: f64,
    /// `nav.q0` ... `nav.q3`: body-to-NED attitude quaternion, scalar part first [1].
    pub q: [f64; 4],
}

/// The filter's estimates of the sensor errors (measured = true + bias; for the log,
/// measured = (1 + scale factor) * true + bias) and of the sea current.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EmLogInsEstimates {
    /// `est.accel_bias_x`: accelerometer bias, body x [m/s^2].
    pub accel_bias_x: f64,
    /// `est.accel_bias_y`: accelerometer bias, body y [m/s^2].
    pub accel_bias_y: f64,
    /// `est.gyro_bias_x`: gyro bias, body x [rad/s].
    pub gyro_bias_x: f64,
    /// `est.gyro_bias_y`: gyro bias, body y [rad/s].
    pub gyro_bias_y: f64,
    /// `est.gyro_bias_z`: gyro bias, body z [rad/s].
    pub gyro_bias_z: f64,
    /// `est.log_scale_factor`: log scale-factor error [1].
    pub log_scale_factor: f64,
    /// `est.log_bias`: log bias [m/s].
    pub log_bias: f64,
    /// `est.current_north`: sea current (water over ground), north [m/s].
    pub current_north: f64,
    /// `est.current_east`: sea current (water over ground), east [m/s].
    pub current_east: f64,
}

/// The filter's 1-sigma of each error, same units as the quantity.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EmLogInsSigma {
    /// `sigma.v_north`: north velocity error [m/s].
    pub v_north: f64,
    /// `sigma.v_east`: east velocity error [m/s].
    pub v_east: f64,
    /// `sigma.roll`: roll error [rad].
    pub roll: f64,
    /// `sigma.pitch`: pitch error [rad].
    pub pitch: f64,
    /// `sigma.heading`: heading error [rad].
    pub heading: f64,
    /// `sigma.accel_bias_x`: accelerometer bias x error [m/s^2].
    pub accel_bias_x: f64,
    /// `sigma.accel_bias_y`: accelerometer bias y error [m/s^2].
    pub accel_bias_y: f64,
    /// `sigma.gyro_bias_x`: gyro bias x error [rad/s].
    pub gyro_bias_x: f64,
    /// `sigma.gyro_bias_y`: gyro bias y error [rad/s].
    pub gyro_bias_y: f64,
    /// `sigma.gyro_bias_z`: gyro bias z error [rad/s].
    pub gyro_bias_z: f64,
    /// `sigma.log_scale_factor`: log scale-factor error [1].
    pub log_scale_factor: f64,
    /// `sigma.log_bias`: log bias error [m/s].
    pub log_bias: f64,
    /// `sigma.current_north`: north current error [m/s].
    pub current_north: f64,
    /// `sigma.current_east`: east current error [m/s].
    pub current_east: f64,
}

/// Kalman-filter counters, status and last innovation.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EmLogInsKf {
    /// `kf.updates`: number of log updates applied.
    pub updates: u64,
    /// `kf.rejected`: number of log updates rejected by the innovation gate.
    pub rejected: u64,
    /// Consecutive rejections so far (reset by an applied update).
    pub consecutive_rejections: u64,
    /// Number of covariance repairs so far.
    pub repairs: u64,
    /// `kf.status`: outcome of the last scheduled update, one of `EMLOG_INS_KF_STATUS_*`:
    /// 0 normal, 1 coasting without log, 2 update rejected, 3 update accepted after the
    /// recovery rule (see `kf_max_rejections`), 4 covariance repaired.
    pub status: i32,
    /// `kf.innovation_north`: last log innovation, north [m/s].
    pub innovation_north: f64,
    /// `kf.innovation_east`: last log innovation, east [m/s].
    pub innovation_east: f64,
    /// `kf.nis`: normalised innovation squared of the last log update [1].
    pub nis: f64,
}

/// Everything the filter reports (the FMU's outputs), filled by `emlog_ins_solution()`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EmLogInsSolution {
    /// Size of this struct in bytes: the caller sets it to `sizeof(EmLogInsSolution)` before
    /// calling `emlog_ins_solution()`, which refuses another value with
    /// `EMLOG_INS_ERROR_VERSION_MISMATCH`.
    pub struct_size: u32,
    /// Time since the filter started (the sum of the accepted steps' dt) [s].
    pub time: f64,
    /// Navigation solution (`nav.*`).
    pub nav: EmLogInsNav,
    /// Sensor-error and current estimates (`est.*`).
    pub est: EmLogInsEstimates,
    /// 1-sigma of the errors (`sigma.*`).
    pub sigma: EmLogInsSigma,
    /// Kalman-filter counters and status (`kf.*`).
    pub kf: EmLogInsKf,
}

/// `sizeof(EmLogInsSolution)`.
pub(crate) const SOLUTION_SIZE: u32 = size_of::<EmLogInsSolution>() as u32;

impl EmLogInsSolution {
    /// The C solution of a core solution.
    pub fn from_core(s: &Solution) -> Self {
        let (n, e, g, k) = (&s.nav, &s.est, &s.sigma, &s.kf);
        EmLogInsSolution {
            struct_size: SOLUTION_SIZE,
            time: s.time,
            nav: EmLogInsNav {
                latitude: n.latitude,
                longitude: n.longitude,
                height: n.height,
                v_north: n.v_north,
                v_east: n.v_east,
                v_down: n.v_down,
                roll: n.roll,
                pitch: n.pitch,
                heading: n.heading,
                q: n.q,
            },
            est: EmLogInsEstimates {
                accel_bias_x: e.accel_bias_x,
                accel_bias_y: e.accel_bias_y,
                gyro_bias_x: e.gyro_bias_x,
                gyro_bias_y: e.gyro_bias_y,
                gyro_bias_z: e.gyro_bias_z,
                log_scale_factor: e.log_scale_factor,
                log_bias: e.log_bias,
                current_north: e.current_north,
                current_east: e.current_east,
            },
            sigma: EmLogInsSigma {
                v_north: g.v_north,
                v_east: g.v_east,
                roll: g.roll,
                pitch: g.pitch,
                heading: g.heading,
                accel_bias_x: g.accel_bias_x,
                accel_bias_y: g.accel_bias_y,
                gyro_bias_x: g.gyro_bias_x,
                gyro_bias_y: g.gyro_bias_y,
                gyro_bias_z: g.gyro_bias_z,
                log_scale_factor: g.log_scale_factor,
                log_bias: g.log_bias,
                current_north: g.current_north,
                current_east: g.current_east,
            },
            kf: EmLogInsKf {
                updates: k.updates,
                rejected: k.rejected,
                consecutive_rejections: k.consecutive_rejections,
                repairs: k.repairs,
                status: k.status,
                innovation_north: k.innovation_north,
                innovation_east: k.innovation_east,
                nis: k.nis,
            },
        }
    }

    /// The value of an output by its dotted name (`nav.latitude`, ..., `kf.nis`, as in the
    /// core's output table; also `time`, `kf.consecutive_rejections` and `kf.repairs`), or
    /// `None` for an unknown name. Integers are exact.
    pub fn get(&self, name: &str) -> Option<f64> {
        let (n, e, g, k) = (&self.nav, &self.est, &self.sigma, &self.kf);
        Some(match name {
            "time" => self.time,
            "nav.latitude" => n.latitude,
            "nav.longitude" => n.longitude,
            "nav.height" => n.height,
            "nav.v_north" => n.v_north,
            "nav.v_east" => n.v_east,
            "nav.v_down" => n.v_down,
            "nav.roll" => n.roll,
            "nav.pitch" => n.pitch,
            "nav.heading" => n.heading,
            "nav.q0" => n.q[0],
            "nav.q1" => n.q[1],
            "nav.q2" => n.q[2],
            "nav.q3" => n.q[3],
            "est.accel_bias_x" => e.accel_bias_x,
            "est.accel_bias_y" => e.accel_bias_y,
            "est.gyro_bias_x" => e.gyro_bias_x,
            "est.gyro_bias_y" => e.gyro_bias_y,
            "est.gyro_bias_z" => e.gyro_bias_z,
            "est.log_scale_factor" => e.log_scale_factor,
            "est.log_bias" => e.log_bias,
            "est.current_north" => e.current_north,
            "est.current_east" => e.current_east,
            "sigma.v_north" => g.v_north,
            "sigma.v_east" => g.v_east,
            "sigma.roll" => g.roll,
            "sigma.pitch" => g.pitch,
            "sigma.heading" => g.heading,
            "sigma.accel_bias_x" => g.accel_bias_x,
            "sigma.accel_bias_y" => g.accel_bias_y,
            "sigma.gyro_bias_x" => g.gyro_bias_x,
            "sigma.gyro_bias_y" => g.gyro_bias_y,
            "sigma.gyro_bias_z" => g.gyro_bias_z,
            "sigma.log_scale_factor" => g.log_scale_factor,
            "sigma.log_bias" => g.log_bias,
            "sigma.current_north" => g.current_north,
            "sigma.current_east" => g.current_east,
            "kf.updates" => k.updates as f64,
            "kf.rejected" => k.rejected as f64,
            "kf.consecutive_rejections" => k.consecutive_rejections as f64,
            "kf.repairs" => k.repairs as f64,
            "kf.status" => f64::from(k.status),
            "kf.innovation_north" => k.innovation_north,
            "kf.innovation_east" => k.innovation_east,
            "kf.nis" => k.nis,
            _ => return None,
        })
    }
}
