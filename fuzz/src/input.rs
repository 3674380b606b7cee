//! Decoding fuzz input: a cursor over the bytes that yields zeros once they run out (so every
//! input is a complete program), and doubles that hit the awkward values often.
//!
//! Shared by the fuzz targets and by the bounded property tests (`capi/tests/properties.rs`,
//! `fmu/tests/properties.rs` include this file by path).

#![allow(dead_code)]

/// Reads values off the front of a byte string; past its end every read gives zeros.
#[derive(Clone, Debug)]
pub struct Input<'a> {
    data: &'a [u8],
    pos: usize,
}

/// Doubles that break naive code: NaN, infinities, signed zeros, subnormals, the extremes.
pub const SPECIAL_DOUBLES: [f64; 16] = [
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    0.0,
    -0.0,
    f64::MIN_POSITIVE,
    5e-324,
    -5e-324,
    f64::MAX,
    f64::MIN,
    f64::EPSILON,
    1e300,
    -1e300,
    1.0,
    -1.0,
    0.02,
];

impl<'a> Input<'a> {
    /// A cursor at the start of `data`.
    pub fn new(data: &'a [u8]) -> Self {
        Input { data, pos: 0 }
    }

    /// Whether every byte has been read.
    pub fn is_empty(&self) -> bool {
        self.pos >= self.data.len()
    }

    /// The bytes not read yet.
    pub fn rest(&self) -> &'a [u8] {
        &self.data[self.pos.min(self.data.len())..]
    }

    /// The next byte (0 past the end).
    pub fn byte(&mut self) -> u8 {
        let b = self.data.get(self.pos).copied().unwrap_or(0);
        self.pos += 1;
        b
    }

    /// The next `N` bytes (zero-padded past the end).
    pub fn array<const N: usize>(&mut self) -> [u8; N] {
        let mut a = [0u8; N];
        for b in a.iter_mut() {
            *b = self.byte();
        }
        a
    }

    /// Up to `n` next bytes (fewer at the end).
    pub fn bytes(&mut self, n: usize) -> &'a [u8] {
        let start = self.pos.min(self.data.len());
        let end = start.saturating_add(n).min(self.data.len());
        self.pos = start + n;
        &self.data[start..end]
    }

    /// A little-endian u32.
    pub fn u32(&mut self) -> u32 {
        u32::from_le_bytes(self.array())
    }

    /// A little-endian i32.
    pub fn i32(&mut self) -> i32 {
        i32::from_le_bytes(self.array())
    }

    /// A double from its raw little-endian bits (any double, NaN payloads included).
    pub fn raw_f64(&mut self) -> f64 {
        f64::from_bits(u64::from_le_bytes(self.array()))
    }

    /// A double that is often awkward: raw bits, a special value, or a plausible physical
    /// value (a 16-bit integer times a power of ten from 1e-4 to 1e3).
    pub fn double(&mut self) -> f64 {
        let tag = self.byte();
        match tag % 4 {
            0 => self.raw_f64(),
            1 => SPECIAL_DOUBLES[usize::from(self.byte()) % SPECIAL_DOUBLES.len()],
            _ => {
                let m = f64::from(i16::from_le_bytes(self.array()));
                let scale = [1e-4, 1e-3, 1e-2, 1e-1, 1.0, 1e1, 1e2, 1e3][usize::from(tag >> 5)];
                m * scale
            }
        }
    }
}

/// Whether the harnesses tolerate non-finite outputs after accepted calls: set the
/// environment variable `EMLOG_INS_FUZZ_ALLOW_NONFINITE=1` to fuzz only the safety
/// properties (no crash, refused calls change nothing, valid statuses and messages) while a
/// known numerical defect of the core would otherwise stop every campaign at its first
/// reproduction. Off by default: the default tests and campaigns check finiteness.
pub fn allow_nonfinite() -> bool {
    static ALLOW: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *ALLOW.get_or_init(|| std::env::var("EMLOG_INS_FUZZ_ALLOW_NONFINITE").is_ok_and(|v| v == "1"))
}

/// Folds a finite positive duration larger than `max` into `[0, max)` (keeping NaN, the
/// infinities, zero and negative values as they are).
pub fn bound_step(dt: f64, max: f64) -> f64 {
    if dt.is_finite() && dt > max {
        dt % max
    } else {
        dt
    }
}

/// The step size a harness passes for the arbitrary `dt`: `dt` itself when the core refuses
/// it as a step size (NaN, infinite, not positive, or beyond the core's per-call limit
/// `filter::MAX_CALL_STEP` where the core has one), else `dt` folded to below `max` by
/// [`bound_step`].
///
/// Why: `Filter::step` does work proportional to `dt / imu.max_step`. Without a per-call
/// limit, a finite `dt` of 1e6 s takes seconds and one of 1e17 s or more never finishes
/// (`remaining - h == remaining`): the harness would hang instead of checking anything. With
/// the limit, huge steps are passed through and their refusal is checked like any other.
/// (The includer depends on `emlog_ins_core`, the core crate.)
pub fn step_size(dt: f64, max: f64) -> f64 {
    use emlog_ins_core::config::Config;
    use emlog_ins_core::filter::{check_inputs, InputError};
    let zero = [0.0; 3];
    match check_inputs(dt, &zero, &zero, 0.0, &Config::default()) {
        Err(InputError::BadStep(_)) => dt,
        _ => bound_step(dt, max),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_past_the_end_give_zeros() {
        let mut i = Input::new(&[1, 2]);
        assert_eq!(i.byte(), 1);
        assert_eq!(i.u32(), 2);
        assert!(i.is_empty());
        assert_eq!(i.raw_f64().to_bits(), 0);
        assert_eq!(i.bytes(3), &[] as &[u8]);
    }

    #[test]
    fn huge_steps_are_folded() {
        assert_eq!(bound_step(0.5, 10.0), 0.5);
        assert!(bound_step(1e300, 10.0) < 10.0);
        assert!(bound_step(f64::NAN, 10.0).is_nan());
        assert_eq!(bound_step(f64::INFINITY, 10.0), f64::INFINITY);
        assert_eq!(bound_step(-1e300, 10.0), -1e300);
    }

    #[test]
    fn refused_steps_are_passed_unchanged() {
        assert_eq!(step_size(0.5, 10.0), 0.5);
        assert_eq!(step_size(-1.0, 10.0), -1.0);
        assert!(step_size(f64::NAN, 10.0).is_nan());
        // Either refused by the core (unchanged) or folded: never a huge accepted step.
        let s = step_size(1e300, 10.0);
        assert!(s == 1e300 || s < 10.0);
    }
}
