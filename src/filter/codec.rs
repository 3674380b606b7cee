//! State serialisation: the whole filter (configuration and state) as a versioned,
//! self-describing, checked byte string.
//!
//! # Format
//!
//! The magic `EMLI`, the format version ([`FORMAT_VERSION`], a little-endian `u32`), then
//! little-endian 8-byte words: the saved fields, in the order of the one field table of this
//! module (the `saved_fields!` invocation). Each row of the table names one field once — its
//! label, its encoding and its accessor:
//!
//! ```text
//! "velocity": Vector3<f64> = |s| s.nav.v_n;
//! ```
//!
//! and the byte length, [`Filter::to_bytes`] and [`Filter::from_bytes`] all follow from the
//! table. The encoding (a private `Codec` type: `f64`, `u64`, a fixed-size `f64` array or
//! matrix, a `Flag`, the Kalman status, the error-model variant, the configuration's
//! parameters) gives the number of words and how they are written and read back; a word that
//! is not a value of its encoding (a flag other than 0 or 1, an unknown status) is refused with
//! [`DecodeError::Invalid`] naming the row's label. The `config` rows are read into a
//! [`Config`], from which the filter is built; the `state` rows are then read into it, and the
//! physical bounds of the whole state are checked (each failure names its group of fields,
//! the same names as the labels).
//!
//! # Adding a field
//!
//! Append a row at the end of the `state` table (an existing encoding, or a new `Codec`
//! impl — a record such as a per-aiding-source status is simplest as one row per member:
//! `"fix source": u64 = |s| s.fix_status.updates;` …), bump [`FORMAT_VERSION`] and say why in
//! its history, add the field's physical bounds to `check_consistent`, and re-record the
//! golden bytes of the `format_…_bytes_are_unchanged` test (and the word map of
//! `tests/filter.rs`'s NaN test, if the new words are integers).

use super::inputs::MAX_LATITUDE;
use super::update::KF_STATUS_VALUES;
use super::Filter;
use crate::config::{Config, QuaternionBlock, PARAMETERS};
use crate::error_model::MatN;
use crate::solution::{AidStatus, AID_STATUS_VALUES};
use crate::state::N;
use nalgebra::{SMatrix, Vector2, Vector3};
use std::fmt;

// ---------------------------------------------------------------------------------------
// State serialisation.

const MAGIC: &[u8; 4] = b"EMLI";
/// The format version: 10 since `init.heading_unknown` and `align.heading_sigma` (two more
/// configuration words, the last two before the state) and the innovations' log-likelihood
/// (the last word); 9 since the aiding sources' status records (`aid.*`, nine words per
/// source); 8 since the drift test of a run of refusals (the first refused
/// innovation's norm, the last word); 7 since the dual-axis log's `noise.log_lateral` (one more
/// configuration word); 6 since the input policy (`kf.bad_inputs` and the last accepted IMU
/// sample, the last seven words); 5 since the aiding history of the recovery and
/// re-acquisition rules (five words, and their three parameters); 4 since the IMU's
/// increments (`imu.input` and the previous step's means, seven words); 3 since the IMU's
/// mounting and the log's lever arm (`imu.mount_*`, `log.lever_arm_*`, six more configuration
/// words); 2 since the position states and fixes (version 1 had 15 states).
pub const FORMAT_VERSION: u32 = 10;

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

// ---------------------------------------------------------------------------------------
// Encodings.

/// The words are not a value of the encoding (the caller names the field).
struct NotAValue;

/// How one saved field is encoded: its size in words, how it is written and read back.
trait Codec {
    /// The field's Rust type.
    type Value;
    /// Its size in 8-byte words.
    const WORDS: usize;
    /// Writes exactly [`Codec::WORDS`] words.
    fn put(v: &Self::Value, w: &mut Writer);
    /// Reads exactly [`Codec::WORDS`] words into `v`.
    fn take(v: &mut Self::Value, r: &mut Reader<'_>) -> Result<(), NotAValue>;
}

/// A floating-point word, bit for bit (NaN included).
impl Codec for f64 {
    type Value = f64;
    const WORDS: usize = 1;
    fn put(v: &f64, w: &mut Writer) {
        w.f(*v);
    }
    fn take(v: &mut f64, r: &mut Reader<'_>) -> Result<(), NotAValue> {
        *v = r.f();
        Ok(())
    }
}

/// A counter.
impl Codec for u64 {
    type Value = u64;
    const WORDS: usize = 1;
    fn put(v: &u64, w: &mut Writer) {
        w.u(*v);
    }
    fn take(v: &mut u64, r: &mut Reader<'_>) -> Result<(), NotAValue> {
        *v = r.u();
        Ok(())
    }
}

/// A fixed-size array of floating-point words, in index order.
impl<const K: usize> Codec for [f64; K] {
    type Value = [f64; K];
    const WORDS: usize = K;
    fn put(v: &[f64; K], w: &mut Writer) {
        for &x in v {
            w.f(x);
        }
    }
    fn take(v: &mut [f64; K], r: &mut Reader<'_>) -> Result<(), NotAValue> {
        for x in v {
            *x = r.f();
        }
        Ok(())
    }
}

/// A fixed-size vector or matrix of floating-point words, in nalgebra's (column-major)
/// storage order.
impl<const R: usize, const C: usize> Codec for SMatrix<f64, R, C> {
    type Value = SMatrix<f64, R, C>;
    const WORDS: usize = R * C;
    fn put(v: &Self::Value, w: &mut Writer) {
        for &x in v.iter() {
            w.f(x);
        }
    }
    fn take(v: &mut Self::Value, r: &mut Reader<'_>) -> Result<(), NotAValue> {
        for x in v.iter_mut() {
            *x = r.f();
        }
        Ok(())
    }
}

/// A boolean: the word 0 or 1.
struct Flag;
impl Codec for Flag {
    type Value = bool;
    const WORDS: usize = 1;
    fn put(v: &bool, w: &mut Writer) {
        w.u(u64::from(*v));
    }
    fn take(v: &mut bool, r: &mut Reader<'_>) -> Result<(), NotAValue> {
        *v = match r.u() {
            0 => false,
            1 => true,
            _ => return Err(NotAValue),
        };
        Ok(())
    }
}

/// The Kalman status (`kf.status`): one of [`KF_STATUS_VALUES`], as `status as u64`.
struct KfStatus;
impl Codec for KfStatus {
    type Value = i32;
    const WORDS: usize = 1;
    fn put(v: &i32, w: &mut Writer) {
        w.u(*v as u64);
    }
    fn take(v: &mut i32, r: &mut Reader<'_>) -> Result<(), NotAValue> {
        let word = r.u();
        *v = *KF_STATUS_VALUES
            .iter()
            .find(|&&s| s as u64 == word)
            .ok_or(NotAValue)?;
        Ok(())
    }
}

/// An aiding source's status record ([`crate::solution::AidStatus`], its `time_since_used`
/// holding the time of the last fused reading): its nine words, the status one of
/// [`AID_STATUS_VALUES`], the innovations, sigmas and time finite, the test ratio ≥ 0.
impl Codec for AidStatus {
    type Value = AidStatus;
    const WORDS: usize = 9;
    fn put(v: &AidStatus, w: &mut Writer) {
        w.u(v.used);
        w.u(v.refused);
        w.u(v.status as u64);
        for x in [
            v.innovation_north,
            v.innovation_east,
            v.innovation_sigma_north,
            v.innovation_sigma_east,
            v.test_ratio,
            v.time_since_used,
        ] {
            w.f(x);
        }
    }
    fn take(v: &mut AidStatus, r: &mut Reader<'_>) -> Result<(), NotAValue> {
        v.used = r.u();
        v.refused = r.u();
        let word = r.u();
        v.status = *AID_STATUS_VALUES
            .iter()
            .find(|&&s| s as u64 == word)
            .ok_or(NotAValue)?;
        v.innovation_north = r.f();
        v.innovation_east = r.f();
        v.innovation_sigma_north = r.f();
        v.innovation_sigma_east = r.f();
        v.test_ratio = r.f();
        v.time_since_used = r.f();
        let finite = [
            v.innovation_north,
            v.innovation_east,
            v.innovation_sigma_north,
            v.innovation_sigma_east,
            v.time_since_used,
        ]
        .iter()
        .all(|x| x.is_finite());
        // (A test ratio may be infinite: an innovation with a singular covariance.)
        if !finite || v.test_ratio.is_nan() || v.test_ratio < 0.0 {
            return Err(NotAValue);
        }
        Ok(())
    }
}

/// The error-model variant: 0 derived, 1 as printed.
impl Codec for QuaternionBlock {
    type Value = QuaternionBlock;
    const WORDS: usize = 1;
    fn put(v: &QuaternionBlock, w: &mut Writer) {
        w.u(match v {
            QuaternionBlock::Derived => 0,
            QuaternionBlock::AsPrinted => 1,
        });
    }
    fn take(v: &mut QuaternionBlock, r: &mut Reader<'_>) -> Result<(), NotAValue> {
        *v = match r.u() {
            0 => QuaternionBlock::Derived,
            1 => QuaternionBlock::AsPrinted,
            _ => return Err(NotAValue),
        };
        Ok(())
    }
}

/// The configuration's numeric parameters, one word each in the order of [`PARAMETERS`], each
/// checked by [`crate::config::ParamSpec::assign`].
struct Parameters;
impl Codec for Parameters {
    type Value = Config;
    const WORDS: usize = PARAMETERS.len();
    fn put(v: &Config, w: &mut Writer) {
        for p in PARAMETERS {
            w.f((p.get)(v));
        }
    }
    fn take(v: &mut Config, r: &mut Reader<'_>) -> Result<(), NotAValue> {
        for p in PARAMETERS {
            p.assign(v, r.f()).map_err(|_| NotAValue)?;
        }
        Ok(())
    }
}

// ---------------------------------------------------------------------------------------
// The field table.

/// One row of the field table, as data (for the size and the tests).
#[derive(Clone, Copy, Debug)]
#[cfg_attr(not(test), allow(dead_code))] // the label and the accessor: read by the tests
struct FieldInfo {
    /// What the field is part of: the name a decoding error gives.
    label: &'static str,
    /// The accessor, as written in the table (`s.nav.v_n`).
    access: &'static str,
    /// Size in words.
    words: usize,
}

/// Reads the field table: `config` rows (accessors on a [`Config`]) then `state` rows
/// (accessors on the [`Filter`]), each `label: Codec = |binding| place;`. Writes
/// [`FIELDS`], `put_config`/`take_config` and `Filter::put_state`/`Filter::take_state`.
macro_rules! saved_fields {
    (
        config { $($cl:literal: $ct:ty = |$c:ident| $ce:expr;)+ }
        state { $($sl:literal: $st:ty = |$s:ident| $se:expr;)+ }
    ) => {
        /// Every saved field, in byte order.
        const FIELDS: &[FieldInfo] = &[
            $(FieldInfo { label: $cl, access: stringify!($ce), words: <$ct as Codec>::WORDS },)+
            $(FieldInfo { label: $sl, access: stringify!($se), words: <$st as Codec>::WORDS },)+
        ];

        fn put_config(cfg: &Config, w: &mut Writer) {
            $({
                let $c = cfg;
                <$ct as Codec>::put(&$ce, w);
            })+
        }

        fn take_config(cfg: &mut Config, r: &mut Reader<'_>) -> Result<(), DecodeError> {
            $({
                let $c = &mut *cfg;
                <$ct as Codec>::take(&mut $ce, r).map_err(|_| DecodeError::Invalid($cl))?;
            })+
            Ok(())
        }

        impl<const REFERENCE: bool> Filter<REFERENCE> {
            fn put_state(&self, w: &mut Writer) {
                $({
                    let $s = self;
                    <$st as Codec>::put(&$se, w);
                })+
            }
        }

        impl Filter {
            fn take_state(&mut self, r: &mut Reader<'_>) -> Result<(), DecodeError> {
                $({
                    let $s = &mut *self;
                    <$st as Codec>::take(&mut $se, r).map_err(|_| DecodeError::Invalid($sl))?;
                })+
                Ok(())
            }
        }
    };
}

saved_fields! {
    config {
        "error-model variant": QuaternionBlock = |c| c.quaternion_block;
        "configuration": Parameters = |c| *c;
    }
    state {
        "position": f64 = |s| s.nav.lat;
        "position": f64 = |s| s.nav.lon;
        "position": f64 = |s| s.nav.h;
        "velocity": Vector3<f64> = |s| s.nav.v_n;
        "attitude quaternion": crate::attitude::Quat = |s| s.nav.q_bn;
        "estimates": Vector2<f64> = |s| s.est.accel_bias;
        "estimates": Vector3<f64> = |s| s.est.gyro_bias;
        "estimates": f64 = |s| s.est.log_scale_factor;
        "estimates": f64 = |s| s.est.log_bias;
        "estimates": Vector2<f64> = |s| s.est.current;
        "covariance": MatN = |s| s.p;
        "schedule": u64 = |s| s.grid_index;
        "schedule": f64 = |s| s.acc_dt;
        "schedule": f64 = |s| s.prop_dt;
        "schedule": Vector3<f64> = |s| s.acc_f;
        "schedule": Vector3<f64> = |s| s.acc_w;
        "schedule": f64 = |s| s.log_smoothed;
        "schedule": f64 = |s| s.log_sum;
        "schedule": f64 = |s| s.log_time;
        "Kalman counters": u64 = |s| s.kf.updates;
        "Kalman counters": u64 = |s| s.kf.rejected;
        "Kalman counters": u64 = |s| s.kf.consecutive_rejections;
        "Kalman counters": u64 = |s| s.kf.repairs;
        "Kalman status": KfStatus = |s| s.kf.status;
        "Kalman counters": f64 = |s| s.kf.innovation_north;
        "Kalman counters": f64 = |s| s.kf.innovation_east;
        "Kalman counters": f64 = |s| s.kf.nis;
        "Kalman counters": u64 = |s| s.kf.fix_updates;
        "Kalman counters": u64 = |s| s.kf.fix_rejected;
        "previous IMU step": Vector3<f64> = |s| s.prev_w;
        "previous IMU step": Vector3<f64> = |s| s.prev_f;
        "previous IMU step": f64 = |s| s.prev_dt;
        "aiding history": f64 = |s| s.aiding.last_aided;
        "aiding history": f64 = |s| s.aiding.streak_start;
        "aiding history": f64 = |s| s.aiding.gap_before_streak;
        "aiding history": Flag = |s| s.aiding.drift_run;
        "aiding history": Flag = |s| s.aiding.log_inconsistent;
        "Kalman counters": u64 = |s| s.kf.bad_inputs;
        "last accepted IMU sample": [f64; 6] = |s| s.last_imu;
        "aiding history": f64 = |s| s.aiding.first_rejected_innovation;
        "log source status": AidStatus = |s| s.aid.log;
        "lateral log source status": AidStatus = |s| s.aid.log_lateral;
        "fix source status": AidStatus = |s| s.aid.fix;
        "innovation log-likelihood": f64 = |s| s.log_likelihood;
    }
}

/// The header: the magic and the format version.
const HEADER: usize = 8;

/// Number of 8-byte words after the header: the sum over [`FIELDS`].
const WORDS: usize = {
    let mut words = 0;
    let mut k = 0;
    while k < FIELDS.len() {
        words += FIELDS[k].words;
        k += 1;
    }
    words
};

/// The byte length of a filter state.
const LENGTH: usize = HEADER + 8 * WORDS;

impl<const REFERENCE: bool> Filter<REFERENCE> {
    /// Serialises the whole filter (configuration and state) into a self-describing byte
    /// string: magic `EMLI`, a format version, then little-endian words.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut w = Writer(Vec::with_capacity(LENGTH));
        w.0.extend_from_slice(MAGIC);
        w.0.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        put_config(&self.cfg, &mut w);
        self.put_state(&mut w);
        debug_assert_eq!(w.0.len(), LENGTH);
        w.0
    }
}

impl Filter {
    /// Rebuilds a filter from [`Filter::to_bytes`]; a truncated, corrupted or foreign byte
    /// string is rejected.
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, DecodeError> {
        if bytes.len() < HEADER || &bytes[..4] != MAGIC {
            return Err(DecodeError::Magic);
        }
        let version = u32::from_le_bytes(bytes[4..HEADER].try_into().expect("4 bytes"));
        if version != FORMAT_VERSION {
            return Err(DecodeError::Version(version));
        }
        if bytes.len() != LENGTH {
            return Err(DecodeError::Length {
                expected: LENGTH,
                got: bytes.len(),
            });
        }
        let mut r = Reader(&bytes[HEADER..]);
        let mut cfg = Config::default();
        take_config(&mut cfg, &mut r)?;
        let mut filter = Filter::new(&cfg).map_err(|_| DecodeError::Invalid("configuration"))?;
        filter.take_state(&mut r)?;
        debug_assert!(r.0.is_empty());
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
        if !self.log_likelihood.is_finite() {
            return Err(DecodeError::Invalid("innovation log-likelihood"));
        }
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
    fn format_10_bytes_are_format_8_the_two_parameters_and_the_sources_status() {
        let f = known_filter();
        let bytes = f.to_bytes();
        // Format 10 is format 9 with the configuration words of init.heading_unknown and
        // align.heading_sigma (the last two parameters) after the others'.
        let new_params = HEADER + 8 * (1 + PARAMETERS.len() - 2);
        assert_eq!(
            PARAMETERS[PARAMETERS.len() - 2].name,
            "init.heading_unknown"
        );
        let words = |k: usize| f64::from_le_bytes(bytes[k..k + 8].try_into().unwrap());
        assert_eq!(
            (words(new_params), words(new_params + 8)),
            (0.0, crate::units::DEG)
        );
        let v9: Vec<u8> = [&bytes[..new_params], &bytes[new_params + 16..]].concat();
        // Format 9 is format 8 (recorded from the format-8 codec) with the sources' status
        // records and (format 10) the log-likelihood appended (all zero in a filter that never
        // stepped).
        let mut v8 = v9[..v9.len() - 28 * 8].to_vec();
        v8[4..8].copy_from_slice(&8u32.to_le_bytes());
        assert_eq!(
            (v8.len(), fnv1a(&v8)),
            (3176, 10_694_945_830_617_177_550),
            "the format-8 part of the byte string changed"
        );
        assert!(v9[v8.len()..].iter().all(|&b| b == 0));
        assert_eq!(Filter::from_bytes(&bytes).unwrap(), f);
    }

    /// The word index (after the header) of the field with the accessor `access`.
    fn word_of(access: &str) -> usize {
        let k = FIELDS
            .iter()
            .position(|f| f.access == access)
            .unwrap_or_else(|| panic!("no field {access}"));
        FIELDS[..k].iter().map(|f| f.words).sum()
    }

    fn words_written<C: Codec>(v: &C::Value) -> usize {
        let mut w = Writer(Vec::new());
        C::put(v, &mut w);
        w.0.len() / 8
    }

    #[test]
    fn every_encoding_writes_its_size() {
        let f = known_filter();
        assert_eq!(words_written::<f64>(&1.0), 1);
        assert_eq!(words_written::<u64>(&1), 1);
        assert_eq!(words_written::<Flag>(&true), 1);
        assert_eq!(words_written::<KfStatus>(&f.kf.status), 1);
        assert_eq!(words_written::<QuaternionBlock>(&f.cfg.quaternion_block), 1);
        assert_eq!(words_written::<Parameters>(&f.cfg), Parameters::WORDS);
        assert_eq!(words_written::<[f64; 6]>(&f.last_imu), 6);
        assert_eq!(words_written::<Vector2<f64>>(&f.est.current), 2);
        assert_eq!(words_written::<Vector3<f64>>(&f.nav.v_n), 3);
        assert_eq!(words_written::<crate::attitude::Quat>(&f.nav.q_bn), 4);
        assert_eq!(words_written::<MatN>(&f.p), N * N);
    }

    #[test]
    fn the_length_is_the_sum_of_the_listed_fields() {
        let listed: usize = FIELDS.iter().map(|f| f.words).sum();
        assert_eq!(listed, WORDS);
        // The count of format 8 spelled out: the variant and the parameters, 19 words of
        // navigation state and estimates, P, then 42 words of schedule, counters, previous
        // IMU step, aiding history and last accepted sample.
        assert_eq!(WORDS, 1 + PARAMETERS.len() + 19 + N * N + 42 + 27 + 1);
        for f in [known_filter(), Filter::new(&Config::default()).unwrap()] {
            assert_eq!(f.to_bytes().len(), HEADER + 8 * listed);
        }
        // Each field is listed once.
        for (k, f) in FIELDS.iter().enumerate() {
            assert!(!f.label.is_empty());
            assert!(
                FIELDS[..k].iter().all(|g| g.access != f.access),
                "{}",
                f.access
            );
        }
    }

    #[test]
    fn states_round_trip() {
        let known = known_filter();
        assert_eq!(Filter::from_bytes(&known.to_bytes()).unwrap(), known);
        // (A new filter's smoothed log is NaN, so it is compared by its bytes.)
        for f in [known, Filter::new(&Config::default()).unwrap()] {
            let bytes = f.to_bytes();
            assert_eq!(Filter::from_bytes(&bytes).unwrap().to_bytes(), bytes);
        }
    }

    #[test]
    fn an_impossible_word_is_refused_with_the_label_of_its_field() {
        let bytes = known_filter().to_bytes();
        let set = |access: &str, word: u64| {
            let mut v = bytes.clone();
            let at = HEADER + 8 * word_of(access);
            v[at..at + 8].copy_from_slice(&word.to_le_bytes());
            Filter::from_bytes(&v)
        };
        let invalid = |what| Err(DecodeError::Invalid(what));
        assert_eq!(set("c.quaternion_block", 2), invalid("error-model variant"));
        assert_eq!(set("*c", f64::NAN.to_bits()), invalid("configuration"));
        assert_eq!(set("s.kf.status", 99), invalid("Kalman status"));
        assert_eq!(set("s.aiding.drift_run", 2), invalid("aiding history"));
        assert_eq!(
            set("s.aiding.log_inconsistent", 2),
            invalid("aiding history")
        );
        // The physical bounds, checked after decoding.
        assert_eq!(set("s.nav.lat", 4f64.to_bits()), invalid("position"));
        assert_eq!(set("s.nav.v_n", 1e4f64.to_bits()), invalid("velocity"));
        assert_eq!(
            set("s.p", (-1f64).to_bits()),
            invalid("covariance diagonal")
        );
        assert_eq!(
            set("s.last_imu", 1e3f64.to_bits()),
            invalid("last accepted IMU sample")
        );
        assert_eq!(
            set("s.aiding.first_rejected_innovation", (-1f64).to_bits()),
            invalid("aiding history")
        );
    }
}
