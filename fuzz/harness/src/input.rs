//! Decoding fuzz input: a cursor over the bytes that yields zeros once they run out (so every
//! input is a complete program), and doubles that hit the awkward values often.
//!
//! Shared by the fuzz targets and by the bounded property tests (`capi/tests/properties.rs`,
//! `fmu/tests/properties.rs`).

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

    /// The experiment's arguments: a flags byte (bit 0: tolerance defined; bit 1: stop time
    /// defined), then the tolerance, the start time and the stop time.
    pub fn experiment(&mut self) -> (u8, f64, f64, f64) {
        let flags = self.byte();
        (flags, self.double(), self.double(), self.double())
    }

    /// A serialized state to deserialize, chosen by the byte `how`: one of `saved` (bit 7
    /// clear), or 16 × (the next byte) bytes of the input (bit 7 set).
    pub fn blob(&mut self, how: u8, saved: &[Vec<u8>]) -> Vec<u8> {
        if how & 0x80 == 0 {
            saved[usize::from(how) % saved.len()].clone()
        } else {
            let n = usize::from(self.byte()) * 16;
            self.bytes(n).to_vec()
        }
    }

    /// A value reference: mostly one of `declared` (a byte below 0xF0 picks one), sometimes
    /// any (a byte from 0xF0 on, then the `u32`).
    pub fn value_reference(&mut self, declared: &[u32]) -> u32 {
        let b = self.byte();
        if b < 0xF0 {
            declared[usize::from(b) % declared.len()]
        } else {
            self.u32()
        }
    }

    /// The value references of a getter or setter ([`References`]): a header byte (their
    /// number in its low nibble, at most `max`; flags above), then each reference.
    pub fn references(&mut self, declared: &[u32], max: usize) -> References {
        let header = self.byte();
        let n = usize::from(header & 0x0F) % (max + 1);
        let vrs = (0..n).map(|_| self.value_reference(declared)).collect();
        References { vrs, header }
    }

    /// `n` plausible values of the FMU's inputs in `INPUT_NAMES` order (the IMU's angular
    /// rates and specific forces, then the log's speed), a byte each.
    pub fn plausible_inputs(&mut self, n: usize) -> Vec<f64> {
        (0..n)
            .map(|k| {
                let r = f64::from(self.byte() as i8) / 128.0;
                match k {
                    0..=2 => 0.05 * r,
                    5 => -9.8 + r,
                    3 | 4 => r,
                    _ => 2.0 + r,
                }
            })
            .collect()
    }

    /// One of `names` (a byte picks it), or NULL (one past the last).
    pub fn name_or_null(&mut self, names: &[std::ffi::CString]) -> *const std::ffi::c_char {
        let i = usize::from(self.byte()) % (names.len() + 1);
        names.get(i).map_or(std::ptr::null(), |s| s.as_ptr())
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
    use emlog_ins_core::filter::{check_step, InputError};
    let x = emlog_ins_core::StepInput::imu(dt, [0.0; 3], [0.0; 3]).with_log(0.0, true);
    match check_step(&x, &Config::default()) {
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

/// The value references a program passes to a getter or setter, and the header byte that
/// announced them, whose flags ask for a NULL `vr[]` or a NULL `value[]`.
#[derive(Clone, Debug)]
pub struct References {
    /// The value references.
    pub vrs: Vec<u32>,
    /// The header byte.
    pub header: u8,
}

impl References {
    /// Whether `vr[]` is to be NULL.
    pub fn null_vr(&self) -> bool {
        self.header & 0x30 == 0x30
    }

    /// Whether `value[]` is to be NULL.
    pub fn null_values(&self) -> bool {
        self.header & 0xC0 == 0xC0
    }
}

/// `v`'s pointer, or NULL when `null`.
pub fn or_null<T>(v: &[T], null: bool) -> *const T {
    if null {
        std::ptr::null()
    } else {
        v.as_ptr()
    }
}

/// `v`'s pointer, or NULL when `null`.
pub fn or_null_mut<T>(v: &mut [T], null: bool) -> *mut T {
    if null {
        std::ptr::null_mut()
    } else {
        v.as_mut_ptr()
    }
}
