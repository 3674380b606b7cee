//! State serialisation: the whole filter (configuration and state) as a versioned,
//! self-describing, checked byte string.

use super::inputs::MAX_LATITUDE;
use super::update::KF_STATUS_VALUES;
use super::Filter;
use crate::config::{Config, QuaternionBlock, PARAMETERS};
use crate::state::N;
use std::fmt;

// ---------------------------------------------------------------------------------------
// State serialisation.

const MAGIC: &[u8; 4] = b"EMLI";
/// The format version: 8 since the drift test of a run of refusals (the first refused
/// innovation's norm, the last word); 7 since the dual-axis log's `noise.log_lateral` (one more
/// configuration word); 6 since the input policy (`kf.bad_inputs` and the last accepted IMU
/// sample, the last seven words); 5 since the aiding history of the recovery and
/// re-acquisition rules (five words, and their three parameters); 4 since the IMU's
/// increments (`imu.input` and the previous step's means, seven words); 3 since the IMU's
/// mounting and the log's lever arm (`imu.mount_*`, `log.lever_arm_*`, six more configuration
/// words); 2 since the position states and fixes (version 1 had 15 states).
pub const FORMAT_VERSION: u32 = 8;

/// A byte string that is not a filter state.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum DecodeError {
    /// Wrong length for this format version.
    Length {
        /// Bytes expected.
        expected: usize,
        /// Bytes given.
        got: usize,
    },
    /// Does not start with the magic `EMLI`.
    Magic,
    /// A format version this build cannot read.
    Version(u32),
    /// A field holds an impossible value.
    Invalid(&'static str),
}

impl fmt::Display for DecodeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DecodeError::Length { expected, got } => {
                write!(f, "filter state has {got} bytes, expected {expected}")
            }
            DecodeError::Magic => write!(f, "not a filter state (bad magic)"),
            DecodeError::Version(v) => {
                write!(
                    f,
                    "filter state format version {v} is not supported: this build reads version {FORMAT_VERSION} (a state saved by another version of emlog-ins cannot be restored)"
                )
            }
            DecodeError::Invalid(what) => write!(f, "filter state is corrupt: {what}"),
        }
    }
}

impl std::error::Error for DecodeError {}

struct Writer(Vec<u8>);
impl Writer {
    fn f(&mut self, v: f64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn u(&mut self, v: u64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
}

struct Reader<'a>(&'a [u8]);
impl Reader<'_> {
    fn u(&mut self) -> u64 {
        let (a, b) = self.0.split_at(8);
        self.0 = b;
        u64::from_le_bytes(a.try_into().expect("8 bytes"))
    }
    fn f(&mut self) -> f64 {
        f64::from_bits(self.u())
    }
}

/// Number of 8-byte words after the 8-byte header.
const WORDS: usize = 1
    + PARAMETERS.len()
    + 3
    + 3
    + 4
    + 2
    + 3
    + 2
    + 2
    + N * N
    + 1
    + 2
    + 3
    + 3
    + 3
    + 5
    + 3
    + 2
    + 7
    + 5
    + 1
    + 6
    + 1;

impl<const REFERENCE: bool> Filter<REFERENCE> {
    /// Serialises the whole filter (configuration and state) into a self-describing byte
    /// string: magic `EMLI`, a format version, then little-endian words.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut w = Writer(Vec::with_capacity(8 + 8 * WORDS));
        w.0.extend_from_slice(MAGIC);
        w.0.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        w.u(match self.cfg.quaternion_block {
            QuaternionBlock::Derived => 0,
            QuaternionBlock::AsPrinted => 1,
        });
        for p in PARAMETERS {
            w.f((p.get)(&self.cfg));
        }
        w.f(self.nav.lat);
        w.f(self.nav.lon);
        w.f(self.nav.h);
        for k in 0..3 {
            w.f(self.nav.v_n[k]);
        }
        for k in 0..4 {
            w.f(self.nav.q_bn[k]);
        }
        for k in 0..2 {
            w.f(self.est.accel_bias[k]);
        }
        for k in 0..3 {
            w.f(self.est.gyro_bias[k]);
        }
        w.f(self.est.log_scale_factor);
        w.f(self.est.log_bias);
        for k in 0..2 {
            w.f(self.est.current[k]);
        }
        for v in self.p.iter() {
            w.f(*v);
        }
        w.u(self.grid_index);
        w.f(self.acc_dt);
        w.f(self.prop_dt);
        for k in 0..3 {
            w.f(self.acc_f[k]);
        }
        for k in 0..3 {
            w.f(self.acc_w[k]);
        }
        w.f(self.log_smoothed);
        w.f(self.log_sum);
        w.f(self.log_time);
        w.u(self.kf.updates);
        w.u(self.kf.rejected);
        w.u(self.kf.consecutive_rejections);
        w.u(self.kf.repairs);
        w.u(self.kf.status as u64);
        w.f(self.kf.innovation_north);
        w.f(self.kf.innovation_east);
        w.f(self.kf.nis);
        w.u(self.kf.fix_updates);
        w.u(self.kf.fix_rejected);
        for k in 0..3 {
            w.f(self.prev_w[k]);
        }
        for k in 0..3 {
            w.f(self.prev_f[k]);
        }
        w.f(self.prev_dt);
        let a = &self.aiding;
        w.f(a.last_aided);
        w.f(a.streak_start);
        w.f(a.gap_before_streak);
        w.u(a.drift_run as u64);
        w.u(a.log_inconsistent as u64);
        w.u(self.kf.bad_inputs);
        for &x in &self.last_imu {
            w.f(x);
        }
        w.f(a.first_rejected_innovation);
        debug_assert_eq!(w.0.len(), 8 + 8 * WORDS);
        w.0
    }
}

impl Filter {
    /// Rebuilds a filter from [`Filter::to_bytes`]; a truncated, corrupted or foreign byte
    /// string is rejected.
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, DecodeError> {
        let expected = 8 + 8 * WORDS;
        if bytes.len() < 8 || &bytes[..4] != MAGIC {
            return Err(DecodeError::Magic);
        }
        let version = u32::from_le_bytes(bytes[4..8].try_into().expect("4 bytes"));
        if version != FORMAT_VERSION {
            return Err(DecodeError::Version(version));
        }
        if bytes.len() != expected {
            return Err(DecodeError::Length {
                expected,
                got: bytes.len(),
            });
        }
        let mut r = Reader(&bytes[8..]);
        let block = match r.u() {
            0 => QuaternionBlock::Derived,
            1 => QuaternionBlock::AsPrinted,
            _ => return Err(DecodeError::Invalid("error-model variant")),
        };
        let mut cfg = Config {
            quaternion_block: block,
            ..Config::default()
        };
        for p in PARAMETERS {
            p.assign(&mut cfg, r.f())
                .map_err(|_| DecodeError::Invalid("configuration"))?;
        }
        let mut filter = Filter::new(&cfg).map_err(|_| DecodeError::Invalid("configuration"))?;
        filter.nav.lat = r.f();
        filter.nav.lon = r.f();
        filter.nav.h = r.f();
        for k in 0..3 {
            filter.nav.v_n[k] = r.f();
        }
        for k in 0..4 {
            filter.nav.q_bn[k] = r.f();
        }
        for k in 0..2 {
            filter.est.accel_bias[k] = r.f();
        }
        for k in 0..3 {
            filter.est.gyro_bias[k] = r.f();
        }
        filter.est.log_scale_factor = r.f();
        filter.est.log_bias = r.f();
        for k in 0..2 {
            filter.est.current[k] = r.f();
        }
        for v in filter.p.iter_mut() {
            *v = r.f();
        }
        filter.grid_index = r.u();
        filter.acc_dt = r.f();
        filter.prop_dt = r.f();
        for k in 0..3 {
            filter.acc_f[k] = r.f();
        }
        for k in 0..3 {
            filter.acc_w[k] = r.f();
        }
        filter.log_smoothed = r.f();
        filter.log_sum = r.f();
        filter.log_time = r.f();
        filter.kf.updates = r.u();
        filter.kf.rejected = r.u();
        filter.kf.consecutive_rejections = r.u();
        filter.kf.repairs = r.u();
        let status = r.u();
        filter.kf.status = match KF_STATUS_VALUES.iter().find(|&&v| v as u64 == status) {
            Some(&v) => v,
            None => return Err(DecodeError::Invalid("Kalman status")),
        };
        filter.kf.innovation_north = r.f();
        filter.kf.innovation_east = r.f();
        filter.kf.nis = r.f();
        filter.kf.fix_updates = r.u();
        filter.kf.fix_rejected = r.u();
        for k in 0..3 {
            filter.prev_w[k] = r.f();
        }
        for k in 0..3 {
            filter.prev_f[k] = r.f();
        }
        filter.prev_dt = r.f();
        let flag = |v: u64| match v {
            0 => Ok(false),
            1 => Ok(true),
            _ => Err(DecodeError::Invalid("aiding history")),
        };
        filter.aiding.last_aided = r.f();
        filter.aiding.streak_start = r.f();
        filter.aiding.gap_before_streak = r.f();
        filter.aiding.drift_run = flag(r.u())?;
        filter.aiding.log_inconsistent = flag(r.u())?;
        filter.kf.bad_inputs = r.u();
        for x in &mut filter.last_imu {
            *x = r.f();
        }
        filter.aiding.first_rejected_innovation = r.f();
        // The last accepted sample is a plausible one (or the start values).
        let c = &filter.cfg;
        if !filter.last_imu.iter().enumerate().all(|(k, x)| {
            x.abs()
                <= if k < 3 {
                    c.imu_max_gyro
                } else {
                    c.imu_max_accel.max(crate::units::G0)
                }
        }) {
            return Err(DecodeError::Invalid("last accepted IMU sample"));
        }
        filter.check_consistent()?;
        Ok(filter)
    }

    fn check_consistent(&self) -> Result<(), DecodeError> {
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        // Finite is not enough: the bounds are those of a vehicle the filter can navigate
        // (a state outside them would only produce non-finite outputs later).
        let within = |v: &[f64], limit: f64| v.iter().all(|x| x.abs() <= limit);
        if !finite(&[self.nav.lat, self.nav.lon, self.nav.h])
            || self.nav.lat.abs() > MAX_LATITUDE
            || self.nav.lon.abs() > std::f64::consts::PI
            || self.nav.h.abs() > 1e5
        {
            return Err(DecodeError::Invalid("position"));
        }
        if !within(self.nav.v_n.as_slice(), 1e3) {
            return Err(DecodeError::Invalid("velocity"));
        }
        if !finite(self.nav.q_bn.as_slice()) || (self.nav.q_bn.norm() - 1.0).abs() > 1e-6 {
            return Err(DecodeError::Invalid("attitude quaternion"));
        }
        let e = &self.est;
        let estimates_ok = within(e.accel_bias.as_slice(), self.cfg.imu_max_accel)
            && within(e.gyro_bias.as_slice(), self.cfg.imu_max_gyro)
            && e.log_scale_factor > -1.0
            && e.log_scale_factor <= 10.0
            && within(&[e.log_bias], self.cfg.log_max_speed)
            && within(e.current.as_slice(), 100.0);
        if !estimates_ok {
            return Err(DecodeError::Invalid("estimates"));
        }
        if !finite(self.p.as_slice()) || (self.p - self.p.transpose()).amax() != 0.0 {
            return Err(DecodeError::Invalid("covariance"));
        }
        if (0..N).any(|k| !(0.0..=1e12).contains(&self.p[(k, k)])) {
            return Err(DecodeError::Invalid("covariance diagonal"));
        }
        let schedule_ok = (0.0..=self.grid_dt * (1.0 + 1e-9)).contains(&self.acc_dt)
            && (0.0..=self.acc_dt).contains(&self.prop_dt)
            && finite(self.acc_f.as_slice())
            && finite(self.acc_w.as_slice())
            && !self.log_smoothed.is_infinite()
            && self.log_sum.is_finite()
            && (0.0..=self.grid_dt * (1.0 + 1e-9) * self.grid_per_update as f64)
                .contains(&self.log_time);
        if !schedule_ok {
            return Err(DecodeError::Invalid("schedule"));
        }
        // The previous step's compensated means: a rotated input minus a bias, each within
        // its limit, is within (√3 + 1) times it; zero unless imu.input = 1.
        let previous_ok = within(self.prev_w.as_slice(), 3.0 * self.cfg.imu_max_gyro)
            && within(self.prev_f.as_slice(), 3.0 * self.cfg.imu_max_accel)
            && (0.0..=super::MAX_CALL_STEP).contains(&self.prev_dt)
            && (self.cfg.imu_increments() || self.prev_dt == 0.0);
        if !previous_ok {
            return Err(DecodeError::Invalid("previous IMU step"));
        }
        let a = &self.aiding;
        let t = self.time();
        let times_ok = [a.last_aided, a.streak_start]
            .iter()
            .all(|v| (0.0..=t * (1.0 + 1e-12)).contains(v))
            && (0.0..=t * (1.0 + 1e-12)).contains(&a.gap_before_streak);
        let innovation = a.first_rejected_innovation;
        if !(times_ok && innovation.is_finite() && innovation >= 0.0) {
            return Err(DecodeError::Invalid("aiding history"));
        }
        if !finite(&[
            self.kf.innovation_north,
            self.kf.innovation_east,
            self.kf.nis,
        ]) {
            return Err(DecodeError::Invalid("Kalman counters"));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::state::N;

    /// FNV-1a, 64 bits: a fingerprint of a byte string.
    fn fnv1a(bytes: &[u8]) -> u64 {
        bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
            (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
        })
    }

    /// A filter whose every saved field holds a distinct, plausible value (no stepping: the
    /// bytes depend on the codec only).
    fn known_filter() -> Filter {
        let cfg = Config {
            quaternion_block: QuaternionBlock::AsPrinted,
            ..Config::default()
        };
        let mut f = Filter::new(&cfg).unwrap();
        let dt = f.grid_dt;
        f.nav.lat = 0.61;
        f.nav.lon = -2.07;
        f.nav.h = 3.5;
        f.nav.v_n = nalgebra::Vector3::new(4.25, -1.5, 0.125);
        f.nav.q_bn = nalgebra::Vector4::new(0.9, 0.1, -0.2, 0.3).normalize();
        f.est.accel_bias = nalgebra::Vector2::new(1e-3, -2e-3);
        f.est.gyro_bias = nalgebra::Vector3::new(1e-6, -2e-6, 3e-6);
        f.est.log_scale_factor = 0.02;
        f.est.log_bias = -0.03;
        f.est.current = nalgebra::Vector2::new(0.4, -0.6);
        for i in 0..N {
            for j in 0..N {
                f.p[(i, j)] = 1e-3 * ((i + 1) * (j + 1)) as f64 + if i == j { 0.5 } else { 0.0 };
            }
        }
        f.grid_index = 7;
        f.acc_dt = 0.25 * dt;
        f.prop_dt = 0.125 * dt;
        f.acc_f = nalgebra::Vector3::new(0.01, 0.02, -0.98);
        f.acc_w = nalgebra::Vector3::new(1e-4, -2e-4, 3e-4);
        f.log_smoothed = 2.5;
        f.log_sum = 1.25;
        f.log_time = 0.5 * dt;
        f.kf.updates = 11;
        f.kf.rejected = 3;
        f.kf.consecutive_rejections = 2;
        f.kf.repairs = 1;
        f.kf.status = KF_STATUS_VALUES[6];
        f.kf.innovation_north = 0.1;
        f.kf.innovation_east = -0.2;
        f.kf.nis = 1.5;
        f.kf.fix_updates = 4;
        f.kf.fix_rejected = 5;
        f.kf.bad_inputs = 6;
        f.prev_w = nalgebra::Vector3::new(2e-3, -1e-3, 5e-4);
        f.prev_f = nalgebra::Vector3::new(0.3, -0.1, -9.7);
        f.prev_dt = 0.0; // imu.input = 0
        f.last_imu = [0.01, -0.02, 0.03, 0.1, -0.2, -9.7];
        let t = f.time();
        f.aiding.last_aided = 0.9 * t;
        f.aiding.streak_start = 0.5 * t;
        f.aiding.gap_before_streak = 0.25 * t;
        f.aiding.drift_run = true;
        f.aiding.log_inconsistent = false;
        f.aiding.first_rejected_innovation = 0.75;
        f
    }

    /// The format-8 bytes of [`known_filter`], recorded from the codec before it was
    /// restructured around its field table: the byte format must not move.
    #[test]
    fn format_8_bytes_are_unchanged() {
        let f = known_filter();
        let bytes = f.to_bytes();
        assert_eq!(
            (bytes.len(), fnv1a(&bytes)),
            (3176, 10_694_945_830_617_177_550),
            "the format-8 byte string changed"
        );
        assert_eq!(Filter::from_bytes(&bytes).unwrap(), f);
    }
}
