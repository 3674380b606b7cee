//! The C ABI's `emlog_ins_step` with arbitrary doubles and NULL pointers, and
//! `emlog_ins_load_state` with arbitrary bytes, checking after every call that a refused call
//! left the saved state bytes exactly as before (with a message in `emlog_ins_last_error`)
//! and that an accepted one left every field of `EmLogInsSolution` finite.
//!
//! Shared by the fuzz target `capi_step` and by `capi/tests/properties.rs`.

use crate::input::{allow_nonfinite, step_size, Input};
use emlog_ins::EmLogInsStatus::{self, *};
use emlog_ins::{EmLogIns, EmLogInsSolution};
use emlog_ins_core::analysis::draw_scenario;
use emlog_ins_core::config::Config;
use emlog_ins_core::filter::InputError;
use emlog_ins_core::sim::SensorSim;
use emlog_ins_core::Filter;
use emlog_ins_core::StepInput;
use std::ffi::CStr;
use std::ptr;
use std::sync::OnceLock;

/// Largest step the harness passes to `emlog_ins_step` among those the core accepts (larger
/// ones are folded, see [`step_size`]).
pub const MAX_DT: f64 = 60.0;

/// Bytes of one step record: a flag byte and 8 raw doubles (dt, gyro\[3\], accel\[3\],
/// log_speed).
pub const RECORD: usize = 1 + 8 * 8;

/// The bytes of a filter 40 s into a simulated scenario of the paper (misaligned, with sensor
/// errors), so that steps start from a filter that has run Kalman updates.
pub fn warm_state() -> &'static [u8] {
    static WARM: OnceLock<Vec<u8>> = OnceLock::new();
    WARM.get_or_init(|| {
        let sc = draw_scenario(&Config::default(), 3, 60.0);
        let mut f = Filter::new(&sc.filter_cfg).expect("scenario configuration is valid");
        for s in SensorSim::new(&sc.truth, sc.errors, 50.0, sc.noise_seed).take(2_000) {
            f.step_strict(&s.step_input())
                .expect("simulated samples are valid");
        }
        f.to_bytes()
    })
}

/// What a run did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counts {
    /// Calls made.
    pub calls: usize,
    /// Calls that returned `EMLOG_INS_OK`.
    pub accepted: usize,
    /// Calls refused (any other status).
    pub refused: usize,
}

/// An owned handle (freed on drop).
pub struct Handle(pub *mut EmLogIns);

impl Handle {
    /// A handle with the paper's default configuration.
    pub fn new_default() -> Handle {
        let cfg = emlog_ins::emlog_ins_config_default();
        let mut h = ptr::null_mut();
        // SAFETY: valid pointers.
        let st = unsafe { emlog_ins::emlog_ins_new(&cfg, &mut h) };
        assert_eq!(st, EMLOG_INS_OK);
        assert!(!h.is_null());
        Handle(h)
    }

    /// A handle restored from `bytes` (panics if they are refused).
    pub fn from_state(bytes: &[u8]) -> Handle {
        let h = Handle::new_default();
        // SAFETY: valid handle and buffer.
        let st = unsafe { emlog_ins::emlog_ins_load_state(h.0, bytes.as_ptr(), bytes.len()) };
        assert_eq!(st, EMLOG_INS_OK);
        h
    }

    /// The saved state bytes.
    pub fn state(&self) -> Vec<u8> {
        let mut n = 0usize;
        // SAFETY: valid handle and pointers; the buffer has the size asked for.
        unsafe {
            assert_eq!(
                emlog_ins::emlog_ins_state_size(self.0, &mut n),
                EMLOG_INS_OK
            );
            let mut buf = vec![0u8; n];
            let mut written = 0usize;
            assert_eq!(
                emlog_ins::emlog_ins_save_state(self.0, buf.as_mut_ptr(), n, &mut written),
                EMLOG_INS_OK
            );
            assert_eq!(written, n);
            buf
        }
    }

    /// The solution.
    pub fn solution(&self) -> EmLogInsSolution {
        let mut s = EmLogInsSolution {
            struct_size: std::mem::size_of::<EmLogInsSolution>() as u32,
            ..Default::default()
        };
        // SAFETY: valid handle and struct.
        assert_eq!(
            unsafe { emlog_ins::emlog_ins_solution(self.0, &mut s) },
            EMLOG_INS_OK
        );
        s
    }

    /// The configuration.
    pub fn config(&self) -> Config {
        let mut c = emlog_ins::emlog_ins_config_default();
        // SAFETY: valid handle and struct (struct_size set by the default).
        assert_eq!(
            unsafe { emlog_ins::emlog_ins_get_config(self.0, &mut c) },
            EMLOG_INS_OK
        );
        c.to_core()
    }

    /// `emlog_ins_last_error`.
    pub fn last_error(&self) -> String {
        // SAFETY: valid handle; the string lives until the next call on it.
        let p = unsafe { emlog_ins::emlog_ins_last_error(self.0) };
        assert!(!p.is_null());
        // SAFETY: NUL-terminated by the contract.
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }
}

impl Drop for Handle {
    fn drop(&mut self) {
        // SAFETY: a live handle, freed once.
        unsafe { emlog_ins::emlog_ins_free(self.0) };
    }
}

/// Every double of a solution, by field name.
pub fn solution_doubles(s: &EmLogInsSolution) -> Vec<(&'static str, f64)> {
    let (n, e, g, k) = (&s.nav, &s.est, &s.sigma, &s.kf);
    vec![
        ("time", s.time),
        ("nav.latitude", n.latitude),
        ("nav.longitude", n.longitude),
        ("nav.height", n.height),
        ("nav.v_north", n.v_north),
        ("nav.v_east", n.v_east),
        ("nav.v_down", n.v_down),
        ("nav.roll", n.roll),
        ("nav.pitch", n.pitch),
        ("nav.heading", n.heading),
        ("nav.q0", n.q[0]),
        ("nav.q1", n.q[1]),
        ("nav.q2", n.q[2]),
        ("nav.q3", n.q[3]),
        ("est.accel_bias_x", e.accel_bias_x),
        ("est.accel_bias_y", e.accel_bias_y),
        ("est.gyro_bias_x", e.gyro_bias_x),
        ("est.gyro_bias_y", e.gyro_bias_y),
        ("est.gyro_bias_z", e.gyro_bias_z),
        ("est.log_scale_factor", e.log_scale_factor),
        ("est.log_bias", e.log_bias),
        ("est.current_north", e.current_north),
        ("est.current_east", e.current_east),
        ("sigma.v_north", g.v_north),
        ("sigma.v_east", g.v_east),
        ("sigma.roll", g.roll),
        ("sigma.pitch", g.pitch),
        ("sigma.heading", g.heading),
        ("sigma.accel_bias_x", g.accel_bias_x),
        ("sigma.accel_bias_y", g.accel_bias_y),
        ("sigma.gyro_bias_x", g.gyro_bias_x),
        ("sigma.gyro_bias_y", g.gyro_bias_y),
        ("sigma.gyro_bias_z", g.gyro_bias_z),
        ("sigma.log_scale_factor", g.log_scale_factor),
        ("sigma.log_bias", g.log_bias),
        ("sigma.current_north", g.current_north),
        ("sigma.current_east", g.current_east),
        ("kf.innovation_north", k.innovation_north),
        ("kf.innovation_east", k.innovation_east),
        ("kf.nis", k.nis),
    ]
}

/// Asserts that every double of the solution is finite and the status code valid.
pub fn assert_solution_finite(s: &EmLogInsSolution, context: &str) {
    for (name, v) in solution_doubles(s) {
        assert!(v.is_finite(), "{context}: {name} = {v} is not finite");
    }
    assert!(
        emlog_ins_core::filter::KF_STATUS_VALUES.contains(&s.kf.status),
        "{context}: kf.status {}",
        s.kf.status
    );
}

/// The status the C ABI must return for a step with these arguments.
fn expected_status(
    cfg: &Config,
    nulls: (bool, bool, bool),
    dt: f64,
    g: &[f64; 3],
    a: &[f64; 3],
    log: f64,
    log_valid: bool,
) -> EmLogInsStatus {
    if nulls.0 || nulls.1 || nulls.2 {
        return EMLOG_INS_ERROR_NULL_POINTER;
    }
    match emlog_ins_core::filter::check_step(
        &StepInput::imu(dt, *g, *a).with_log(log, log_valid),
        cfg,
    ) {
        Ok(()) => EMLOG_INS_OK,
        Err(InputError::BadStep(_)) => EMLOG_INS_ERROR_BAD_STEP,
        Err(InputError::NotFinite { .. }) => EMLOG_INS_ERROR_NOT_FINITE,
        Err(InputError::OutOfRange { .. } | InputError::NotPositive { .. }) => {
            EMLOG_INS_ERROR_OUT_OF_RANGE
        }
        Err(InputError::Diverged { .. }) => EMLOG_INS_ERROR_DIVERGED,
    }
}

/// One step record.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepRecord {
    /// Step size \[s\] (see [`step_size`]).
    pub dt: f64,
    /// Gyro sample [rad/s].
    pub gyro: [f64; 3],
    /// Accelerometer sample [m/s²].
    pub accel: [f64; 3],
    /// Log speed [m/s].
    pub log_speed: f64,
    /// Log validity.
    pub log_valid: bool,
    /// Pass NULL for the handle.
    pub null_handle: bool,
    /// Pass NULL for `gyro`.
    pub null_gyro: bool,
    /// Pass NULL for `accel`.
    pub null_accel: bool,
}

impl StepRecord {
    /// Decodes a record: a flag byte (bit 0 `log_valid`; when its high nibble is 0xF, bits
    /// 1–3 make the handle, `gyro` and `accel` NULL), then 8 raw doubles.
    pub fn decode(input: &mut Input<'_>) -> StepRecord {
        let flags = input.byte();
        let nulls = flags >> 4 == 0xF;
        let dt = step_size(input.raw_f64(), MAX_DT);
        let gyro = [input.raw_f64(), input.raw_f64(), input.raw_f64()];
        let accel = [input.raw_f64(), input.raw_f64(), input.raw_f64()];
        StepRecord {
            dt,
            gyro,
            accel,
            log_speed: input.raw_f64(),
            log_valid: flags & 1 != 0,
            null_handle: nulls && flags & 2 != 0,
            null_gyro: nulls && flags & 4 != 0,
            null_accel: nulls && flags & 8 != 0,
        }
    }
}

/// Steps `h` with one record and checks the outcome (the solution's finiteness only when
/// `finite_expected`). Returns the status.
pub fn check_step(
    h: &Handle,
    cfg: &Config,
    r: &StepRecord,
    finite_expected: bool,
) -> EmLogInsStatus {
    let before = h.state();
    let time_before = h.solution().time;
    let ins = if r.null_handle { ptr::null_mut() } else { h.0 };
    let g = if r.null_gyro {
        ptr::null()
    } else {
        r.gyro.as_ptr()
    };
    let a = if r.null_accel {
        ptr::null()
    } else {
        r.accel.as_ptr()
    };
    // SAFETY: NULL or a live handle; NULL or 3 doubles each.
    let st = unsafe { emlog_ins::emlog_ins_step(ins, r.dt, g, a, r.log_speed, r.log_valid) };
    // Read before any other call on the handle (which would replace it).
    let msg = h.last_error();
    let expected = expected_status(
        cfg,
        (r.null_handle, r.null_gyro, r.null_accel),
        r.dt,
        &r.gyro,
        &r.accel,
        r.log_speed,
        r.log_valid,
    );
    // Inputs that pass the checks may still be refused when the step would take the solution
    // out of its valid domain (EMLOG_INS_ERROR_DIVERGED): a refusal like the others.
    let diverged = expected == EMLOG_INS_OK && st == EMLOG_INS_ERROR_DIVERGED;
    if !diverged {
        assert_eq!(st, expected, "status of step {r:?}");
    }
    if st == EMLOG_INS_OK {
        assert_eq!(msg, "", "accepted step with a message");
        let s = h.solution();
        if finite_expected && !allow_nonfinite() {
            assert_solution_finite(&s, &format!("after accepted step {r:?}"));
        }
        assert!(
            s.time >= time_before,
            "time went back from {time_before} to {} s",
            s.time
        );
    } else {
        if !r.null_handle {
            assert!(!msg.is_empty(), "refused step {r:?} without a message");
        }
        assert!(
            h.state() == before,
            "refused step {r:?} ({st:?}) changed the state"
        );
    }
    st
}

/// Runs the step records of `data` on a handle: the first byte picks the start (even: the
/// default configuration at time 0; odd: [`warm_state`]); then [`RECORD`]-byte records,
/// each decoded by [`StepRecord::decode`], until the data ends.
pub fn run_steps(data: &[u8]) -> Counts {
    let mut input = Input::new(data);
    let h = if input.byte() & 1 == 0 {
        Handle::new_default()
    } else {
        Handle::from_state(warm_state())
    };
    let cfg = h.config();
    let mut counts = Counts::default();
    let finite_expected = true;
    while !input.is_empty() {
        let r = StepRecord::decode(&mut input);
        let st = check_step(&h, &cfg, &r, finite_expected);
        counts.calls += 1;
        if st == EMLOG_INS_OK {
            counts.accepted += 1;
        } else {
            counts.refused += 1;
        }
    }
    counts
}

/// Runs `records` on a handle (warm or fresh) with the checks of [`check_step`].
pub fn run_records(warm: bool, records: &[StepRecord]) -> Counts {
    let h = if warm {
        Handle::from_state(warm_state())
    } else {
        Handle::new_default()
    };
    let cfg = h.config();
    let mut counts = Counts::default();
    let finite_expected = true;
    for r in records {
        let st = check_step(&h, &cfg, r, finite_expected);
        counts.calls += 1;
        if st == EMLOG_INS_OK {
            counts.accepted += 1;
        } else {
            counts.refused += 1;
        }
    }
    counts
}

/// Feeds `bytes` to `emlog_ins_load_state` on a warm handle: refused → status
/// `EMLOG_INS_ERROR_BAD_STATE`, a message, and the handle unchanged; accepted → the handle
/// saves exactly these bytes, has a finite solution and can be stepped with a valid sample.
/// Returns whether the bytes were accepted.
pub fn check_load_state(bytes: &[u8]) -> bool {
    let h = Handle::from_state(warm_state());
    let before = h.state();
    // SAFETY: live handle, buffer of `bytes.len()` bytes.
    let st = unsafe { emlog_ins::emlog_ins_load_state(h.0, bytes.as_ptr(), bytes.len()) };
    let msg = h.last_error();
    if st != EMLOG_INS_OK {
        assert_eq!(st, EMLOG_INS_ERROR_BAD_STATE);
        assert!(!msg.is_empty(), "refused state without a message");
        assert!(h.state() == before, "refused state changed the handle");
        return false;
    }
    assert_eq!(msg, "", "accepted state with a message");
    assert!(h.state() == bytes, "accepted state does not save as itself");
    let s = h.solution();
    assert_solution_finite(&s, "after an accepted state");
    let cfg = h.config();
    let r = StepRecord {
        dt: 0.02,
        gyro: [0.0; 3],
        accel: [0.0, 0.0, -9.8],
        log_speed: 2.0,
        log_valid: true,
        null_handle: false,
        null_gyro: false,
        null_accel: false,
    };
    assert_eq!(check_step(&h, &cfg, &r, true), EMLOG_INS_OK);
    true
}

/// Flips bytes of `base` (positions and xor masks from `flips`) and checks the result with
/// [`check_load_state`].
pub fn check_mutated_state(base: &[u8], flips: &[(usize, u8)]) -> bool {
    let mut v = base.to_vec();
    for &(at, x) in flips {
        let i = at % v.len();
        v[i] ^= x;
    }
    check_load_state(&v)
}
