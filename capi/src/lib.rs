//! # emlog-ins C ABI
//!
//! The navigation filter of the `emlog-ins-core` core crate for C and C++ programs: the library
//! `libemlog_ins` (`.a` and `.so`) and the header `capi/include/emlog_ins.h`, generated from
//! this crate by cbindgen (see `tests/header.rs`).
//!
//! This crate only translates: C structs to and from the core's [`Config`] and `Solution`,
//! core errors to [`EmLogInsStatus`] codes, raw pointers to references (NULL is a status,
//! never a crash), and panics to `EMLOG_INS_ERROR_PANIC` (caught at every export). All
//! filtering logic is in the core crate.
//!
//! Thread safety: there is no global mutable state. A handle (`EmLogIns *`) may be used from
//! one thread at a time (it may move between threads); different handles are independent and
//! may be used concurrently from different threads.

#![deny(missing_docs, unsafe_op_in_unsafe_fn)]
// The documentation is also the C header's (cbindgen), where units are written in brackets
// ("[s]", "[rad]"): they are not links.
#![allow(rustdoc::broken_intra_doc_links)]

use emlog_ins_core::aiding::PositionFix;
use emlog_ins_core::config::Config;
use emlog_ins_core::filter::check_step;
use emlog_ins_core::inputs::{check_value, Input, StepInput};
use emlog_ins_core::Navigator;
use std::cell::RefCell;
use std::ffi::{c_char, c_int, CStr, CString};
use std::mem::size_of;
use std::panic::{catch_unwind, AssertUnwindSafe};

pub mod config;
pub mod solution;
pub mod status;

pub use config::EmLogInsConfig;
pub use solution::EmLogInsSolution;
pub use status::EmLogInsStatus;

use config::CONFIG_SIZE;
use solution::SOLUTION_SIZE;
use status::{panic_text, Failure, UNKNOWN_STATUS};
use EmLogInsStatus::*;

/// Version of this C API (the header and the library's ABI). Incremented on every
/// incompatible change; compare it with `emlog_ins_api_version()` at run time, or use
/// `EMLOG_INS_CHECK_ABI()`. Version 2: the position states (sigmas and fix counters in the
/// solution, `sigma0_position` and `fix_gate` in the configuration) and `emlog_ins_fix`.
/// Version 3: the IMU's mounting (`imu_mount_roll`, `_pitch`, `_yaw`) and the log's lever arm
/// (`log_lever_arm_x`, `_y`, `_z`) appended to the configuration. Version 4: `imu_input` (an
/// `int32_t`: whether the IMU inputs are held samples or means over the step) appended to the
/// configuration.
/// Version 5: `kf_reacquire_gap`, `kf_reacquire_rejections` and `kf_plausibility` appended to
/// the configuration, `kf.status` 6 and 7.
/// Version 6: `input_policy` (an `int32_t`, the FMU's handling of an implausible input; this
/// library is always strict) appended to the configuration, `bad_inputs` appended to the
/// Kalman part of the solution, `kf.status` 8.
/// Version 7: the dual-axis log, `noise_log_lateral` appended to the configuration and
/// `emlog_ins_step_dual` (`emlog_ins_step` is unchanged: a single-axis log).
/// Version 8: the aiding sources' status records (`aid`, `EmLogInsAidSolution`) appended to
/// the solution, `EMLOG_INS_AID_STATUS_*`; `emlog_ins_solution` still fills a version-7
/// solution (the `struct_size` of the older header).
/// Version 9: Boolean parameters (`bool` fields): `init_heading_unknown` and
/// `align_heading_sigma` appended to the configuration; `heading_hypotheses` (`uint64_t`) and
/// `aligned` (`bool`) appended to the Kalman part of the solution (so `aid` moved: a version-8
/// solution is refused, a version-7 one still filled).
pub const EMLOG_INS_API_VERSION: u32 = 9;

/// `kf.status`: normal operation, the last scheduled update was applied.
pub const EMLOG_INS_KF_STATUS_NORMAL: i32 = 0;
/// `kf.status`: coasting, the log was invalid at the last scheduled update.
pub const EMLOG_INS_KF_STATUS_COASTING: i32 = 1;
/// `kf.status`: the last update was rejected by the innovation gate `kf_gate`.
pub const EMLOG_INS_KF_STATUS_REJECTED: i32 = 2;
/// `kf.status`: the last update was accepted after `kf_max_rejections` rejections in a row,
/// once the recovery rule had re-inflated the log-bias and current variances by their initial
/// values, with the log bias and current it implies within `kf_plausibility` prior sigmas.
pub const EMLOG_INS_KF_STATUS_INFLATED: i32 = 3;
/// `kf.status`: the covariance was found not positive semi-definite (or not finite) since
/// the last scheduled update and was repaired.
pub const EMLOG_INS_KF_STATUS_REPAIRED: i32 = 4;
/// `kf.status`: the last position fix was refused by its gate `fix_gate` (the next scheduled
/// log update sets the status anew).
pub const EMLOG_INS_KF_STATUS_FIX_REJECTED: i32 = 5;
/// `kf.status`: the last update re-acquired the log after a free-inertial gap of at least
/// `kf_reacquire_gap`: after `kf_reacquire_rejections` rejections in a row it was accepted
/// once the velocity, attitude, position and IMU-bias covariance had been rescaled to the
/// innovation (by at most `kf_plausibility` in sigma).
pub const EMLOG_INS_KF_STATUS_REACQUIRED: i32 = 6;
/// `kf.status`: the log is refused as inconsistent: the recovery rule found no log bias and
/// current within `kf_plausibility` prior sigmas that explain it; it stays refused until an
/// update passes the gate again.
pub const EMLOG_INS_KF_STATUS_LOG_INCONSISTENT: i32 = 7;
/// `kf.status`: an implausible input was substituted in the last step. Not set by this library
/// (`emlog_ins_step()` is strict whatever `input_policy`: it refuses such a step); shared with
/// the FMU, whose default `input.policy` = 0 substitutes.
pub const EMLOG_INS_KF_STATUS_BAD_INPUT: i32 = 8;

/// `aid.*.status`: no reading has reached the filter yet.
pub const EMLOG_INS_AID_STATUS_NONE: i32 = 0;
/// `aid.*.status`: the last reading was fused.
pub const EMLOG_INS_AID_STATUS_FUSED: i32 = 1;
/// `aid.*.status`: the last reading was refused (its gate, or the log's recovery rules).
pub const EMLOG_INS_AID_STATUS_REFUSED: i32 = 2;
/// `aid.*.status`: the source had no valid reading when one was due.
pub const EMLOG_INS_AID_STATUS_NO_READING: i32 = 3;
/// `aid.*.status`: the last reading was implausible and was not used (the FMU's default
/// `input.policy`; this library refuses such a step).
pub const EMLOG_INS_AID_STATUS_BAD_INPUT: i32 = 4;

/// A navigation filter: the strapdown INS with its 17-state Kalman filter (a bank of them
/// over heading hypotheses for a large or unknown initial heading), created by
/// `emlog_ins_new()` and destroyed by `emlog_ins_free()`. Opaque to C.
pub struct EmLogIns {
    filter: Navigator,
    /// The detailed outcome of the last status-returning call on this handle ("" for success).
    last_error: RefCell<CString>,
}

impl EmLogIns {
    /// The navigator behind the handle.
    pub fn filter(&self) -> &Navigator {
        &self.filter
    }

    /// Records the outcome of a call as the last error (no allocation for a success after a
    /// success, so that a running filter does not allocate).
    fn record(&self, outcome: &Result<(), Failure>) {
        let mut last = self.last_error.borrow_mut();
        match outcome {
            Ok(()) if last.is_empty() => {}
            Ok(()) => *last = CString::default(),
            Err(f) => *last = CString::new(f.detail.replace('\0', " ")).unwrap_or_default(),
        }
    }
}

/// Runs `f`, catching a panic as `on_panic`.
fn guard<T>(on_panic: T, f: impl FnOnce() -> T) -> T {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or(on_panic)
}

/// Runs `f`, a panic inside it becoming an `EMLOG_INS_ERROR_PANIC` failure with its message.
fn caught(f: impl FnOnce() -> Result<(), Failure>) -> Result<(), Failure> {
    catch_unwind(AssertUnwindSafe(f))
        .unwrap_or_else(|p| Err(Failure::new(EMLOG_INS_ERROR_PANIC, panic_text(&*p))))
}

/// The status of an outcome.
fn status_of(outcome: &Result<(), Failure>) -> EmLogInsStatus {
    match outcome {
        Ok(()) => EMLOG_INS_OK,
        Err(e) => e.status,
    }
}

/// Runs `f`, turning its failure into a status and catching a panic.
fn run(f: impl FnOnce() -> Result<(), Failure>) -> EmLogInsStatus {
    status_of(&caught(f))
}

/// Records the outcome of a call on `h` as its last error; returns the outcome's status.
fn conclude(h: &EmLogIns, outcome: Result<(), Failure>) -> EmLogInsStatus {
    let _ = catch_unwind(AssertUnwindSafe(|| h.record(&outcome)));
    status_of(&outcome)
}

/// Runs `f` on a handle, recording its outcome in the handle's last error.
///
/// # Safety
/// `ins` is NULL or a live handle not used concurrently.
unsafe fn run_on(
    ins: *const EmLogIns,
    f: impl FnOnce(&EmLogIns) -> Result<(), Failure>,
) -> EmLogInsStatus {
    // SAFETY: the caller passes NULL or a live handle.
    let Some(h) = (unsafe { ins.as_ref() }) else {
        return EMLOG_INS_ERROR_NULL_POINTER;
    };
    let outcome = caught(|| f(h));
    conclude(h, outcome)
}

/// Like [`run_on`] for a call that changes the handle.
///
/// # Safety
/// `ins` is NULL or a live handle not used concurrently.
unsafe fn run_on_mut(
    ins: *mut EmLogIns,
    f: impl FnOnce(&mut EmLogIns) -> Result<(), Failure>,
) -> EmLogInsStatus {
    // SAFETY: the caller passes NULL or a live handle.
    let Some(h) = (unsafe { ins.as_mut() }) else {
        return EMLOG_INS_ERROR_NULL_POINTER;
    };
    let outcome = caught(|| f(&mut *h));
    conclude(h, outcome)
}

/// Reads a NUL-terminated parameter name.
///
/// # Safety
/// `name` is non-NULL and NUL-terminated.
unsafe fn read_name<'a>(name: *const c_char) -> Result<&'a str, Failure> {
    // SAFETY: the caller passes a NUL-terminated string.
    let s = unsafe { CStr::from_ptr(name) };
    s.to_str().map_err(|_| {
        Failure::new(
            EMLOG_INS_ERROR_UNKNOWN_PARAMETER,
            "parameter name is not UTF-8",
        )
    })
}

/// Checks that a caller's struct has this library's size.
fn check_size(what: &str, got: u32, expected: u32) -> Result<(), Failure> {
    if got == expected {
        Ok(())
    } else {
        Err(Failure::new(
            EMLOG_INS_ERROR_VERSION_MISMATCH,
            format!("{what}.struct_size is {got}, this library expects {expected}"),
        ))
    }
}

/// A struct the caller passes with its size in its first field, `uint32_t struct_size`.
trait SizedStruct {
    /// This library's `sizeof`.
    const SIZE: u32;
    /// The sizes of the struct in older versions of the API that this library still fills
    /// (members are only ever appended: an older struct is a prefix of this one).
    const OLDER: &'static [u32];
}

impl SizedStruct for EmLogInsConfig {
    const SIZE: u32 = CONFIG_SIZE;
    const OLDER: &'static [u32] = &[];
}

impl SizedStruct for EmLogInsSolution {
    const SIZE: u32 = SOLUTION_SIZE;
    const OLDER: &'static [u32] = &[solution::SOLUTION_SIZE_V7];
}

const _: () = assert!(
    std::mem::offset_of!(EmLogInsConfig, struct_size) == 0
        && std::mem::offset_of!(EmLogInsSolution, struct_size) == 0
);

/// The caller's config, once `cfg` is not NULL, its `struct_size` this library's and its
/// Boolean fields 0 or 1 ([`config::check_flags`]; checked on the bytes, before the struct is
/// read).
///
/// # Safety
/// `cfg` is NULL or points to an `EmLogInsConfig`.
unsafe fn config_ref<'a>(cfg: *const EmLogInsConfig) -> Result<&'a EmLogInsConfig, Failure> {
    if cfg.is_null() {
        return Err(Failure::null("cfg"));
    }
    // SAFETY: non-NULL and pointing to a config by the contract, whose first field (offset 0,
    // as asserted above) is the `u32` struct_size.
    check_size("cfg", unsafe { cfg.cast::<u32>().read() }, CONFIG_SIZE)?;
    // SAFETY: a config of this library's size.
    unsafe { config::check_flags(cfg) }?;
    // SAFETY: as above, every field now a valid value of its type.
    Ok(unsafe { &*cfg })
}

/// [`config_ref`], mutable.
///
/// # Safety
/// `cfg` is NULL or points to an `EmLogInsConfig`.
unsafe fn config_mut<'a>(cfg: *mut EmLogInsConfig) -> Result<&'a mut EmLogInsConfig, Failure> {
    // SAFETY: by the contract.
    unsafe { config_ref(cfg) }?;
    // SAFETY: checked as above.
    Ok(unsafe { &mut *cfg })
}

/// Writes `value()` into the caller's `*out` once `out` is not NULL and its `struct_size` is
/// this library's size, or an older version's (then only that prefix, the members it has;
/// otherwise `*out` is not written).
///
/// # Safety
/// `out` is NULL or points to a `T`.
unsafe fn write_sized<T: SizedStruct>(
    out: *mut T,
    value: impl FnOnce() -> T,
) -> Result<(), Failure> {
    if out.is_null() {
        return Err(Failure::null("out"));
    }
    // SAFETY: non-NULL and pointing to a `T` by the contract, whose first field (offset 0, as
    // asserted above) is the `u32` struct_size.
    let size = unsafe { out.cast::<u32>().read() };
    if T::OLDER.contains(&size) {
        let v = value();
        // SAFETY: `out` points to at least `size` bytes (an older version's struct) and `v`
        // has more; the first 4 bytes (struct_size) are put back to the caller's value.
        unsafe {
            std::ptr::copy_nonoverlapping(
                (&v as *const T).cast::<u8>(),
                out.cast::<u8>(),
                size as usize,
            );
            out.cast::<u32>().write(size);
        }
        return Ok(());
    }
    check_size("out", size, T::SIZE)?;
    let v = value();
    // SAFETY: as above.
    unsafe { out.write(v) };
    Ok(())
}

/// Copies `text` NUL-terminated (truncated if needed) into `buf` of `len` bytes.
///
/// # Safety
/// `buf` is NULL or valid for `len` bytes.
unsafe fn copy_message(text: &str, buf: *mut c_char, len: usize) {
    if buf.is_null() || len == 0 {
        return;
    }
    let n = text.len().min(len - 1);
    // SAFETY: `buf` is valid for `len > n` bytes.
    unsafe {
        std::ptr::copy_nonoverlapping(text.as_ptr().cast::<c_char>(), buf, n);
        *buf.add(n) = 0;
    }
}

// ---------------------------------------------------------------------------------------
// Versions.

/// The API version of the library, `EMLOG_INS_API_VERSION` of the header it was built with.
#[no_mangle]
pub extern "C" fn emlog_ins_api_version() -> u32 {
    EMLOG_INS_API_VERSION
}

/// The library's version, e.g. "0.1.0" (static string).
#[no_mangle]
pub extern "C" fn emlog_ins_version_string() -> *const c_char {
    const VERSION: &CStr =
        match CStr::from_bytes_with_nul(concat!(env!("CARGO_PKG_VERSION"), "\0").as_bytes()) {
            Ok(s) => s,
            Err(_) => c"unknown",
        };
    VERSION.as_ptr()
}

/// Checks at run time that the caller's header matches the library: returns `EMLOG_INS_OK`
/// when `api_version` is the library's API version and `config_size` and `solution_size` are
/// its struct sizes, `EMLOG_INS_ERROR_VERSION_MISMATCH` otherwise. Call it as
/// `EMLOG_INS_CHECK_ABI()`, which passes the header's values.
#[no_mangle]
pub extern "C" fn emlog_ins_check_abi(
    api_version: u32,
    config_size: usize,
    solution_size: usize,
) -> EmLogInsStatus {
    if api_version == EMLOG_INS_API_VERSION
        && config_size == size_of::<EmLogInsConfig>()
        && solution_size == size_of::<EmLogInsSolution>()
    {
        EMLOG_INS_OK
    } else {
        EMLOG_INS_ERROR_VERSION_MISMATCH
    }
}

/// The static, NUL-terminated message of a status code; "unknown status" for a value that is
/// not an `EmLogInsStatus` (the parameter is an int so that any value is safe).
#[no_mangle]
pub extern "C" fn emlog_ins_status_message(status: c_int) -> *const c_char {
    guard(UNKNOWN_STATUS.as_ptr(), || {
        EmLogInsStatus::from_code(status)
            .map(EmLogInsStatus::message_ptr)
            .unwrap_or(UNKNOWN_STATUS.as_ptr())
    })
}

// ---------------------------------------------------------------------------------------
// Configuration.

/// The paper's default configuration, with `struct_size = sizeof(EmLogInsConfig)`.
#[no_mangle]
pub extern "C" fn emlog_ins_config_default() -> EmLogInsConfig {
    // SAFETY: all-zero bytes are a valid `EmLogInsConfig` (an integer and doubles); its
    // `struct_size` 0 makes every function refuse it.
    let refused: EmLogInsConfig = unsafe { std::mem::zeroed() };
    guard(refused, || EmLogInsConfig::from_core(&Config::default()))
}

/// Sets one parameter of `cfg` by name: the dotted parameter name (`"init.latitude"`, as in
/// the FMU) or the field name (`"init_latitude"`); `value` in SI units. No range check here:
/// `emlog_ins_new()` and `emlog_ins_config_validate()` check. Returns
/// `EMLOG_INS_ERROR_UNKNOWN_PARAMETER` for an unknown name (`cfg` unchanged).
///
/// # Safety
/// `cfg` is NULL or points to an `EmLogInsConfig`; `name` is NULL or a NUL-terminated string.
#[no_mangle]
pub unsafe extern "C" fn emlog_ins_config_set(
    cfg: *mut EmLogInsConfig,
    name: *const c_char,
    value: f64,
) -> EmLogInsStatus {
    run(|| {
        if cfg.is_null() {
            return Err(Failure::null("cfg"));
        }
        if name.is_null() {
            return Err(Failure::null("name"));
        }
        // SAFETY: a valid config by the contract, its Boolean fields 0 or 1 (checked).
        let cfg = unsafe { config_mut(cfg) }?;
        // SAFETY: non-NULL and NUL-terminated, by the contract.
        let name = unsafe { read_name(name) }?;
        cfg.set(name, value)?;
        Ok(())
    })
}

/// Reads one parameter of `cfg` by name (as for `emlog_ins_config_set()`) into `*value`.
///
/// # Safety
/// `cfg` is NULL or points to an `EmLogInsConfig`; `name` is NULL or a NUL-terminated string;
/// `value` is NULL or points to a double.
#[no_mangle]
pub unsafe extern "C" fn emlog_ins_config_get(
    cfg: *const EmLogInsConfig,
    name: *const c_char,
    value: *mut f64,
) -> EmLogInsStatus {
    run(|| {
        if cfg.is_null() {
            return Err(Failure::null("cfg"));
        }
        if name.is_null() {
            return Err(Failure::null("name"));
        }
        if value.is_null() {
            return Err(Failure::null("value"));
        }
        // SAFETY: a valid config by the contract, its Boolean fields 0 or 1 (checked).
        let cfg = unsafe { config_ref(cfg) }?;
        // SAFETY: non-NULL and NUL-terminated, by the contract.
        let name = unsafe { read_name(name) }?;
        let v = cfg.get(name)?;
        // SAFETY: non-NULL, points to a double by the contract.
        unsafe { value.write(v) };
        Ok(())
    })
}

/// Validates `cfg` as `emlog_ins_new()` does, without building a filter. On failure, when
/// `message` is not NULL and `message_len > 0`, writes a NUL-terminated description naming
/// the bad parameter (truncated to `message_len - 1` characters); on success writes "".
///
/// # Safety
/// `cfg` is NULL or points to an `EmLogInsConfig`; `message` is NULL or valid for
/// `message_len` bytes.
#[no_mangle]
pub unsafe extern "C" fn emlog_ins_config_validate(
    cfg: *const EmLogInsConfig,
    message: *mut c_char,
    message_len: usize,
) -> EmLogInsStatus {
    let mut detail = String::new();
    let status = run(|| {
        let outcome = (|| -> Result<(), Failure> {
            // SAFETY: NULL or a valid config, by the contract.
            let cfg = unsafe { config_ref(cfg) }?;
            config::validate(cfg)?;
            Ok(())
        })();
        if let Err(e) = &outcome {
            detail.clone_from(&e.detail);
        }
        outcome
    });
    if status == EMLOG_INS_ERROR_PANIC && detail.is_empty() {
        detail = "internal error (panic caught)".to_owned();
    }
    // SAFETY: NULL or valid for `message_len` bytes, by the contract.
    unsafe { copy_message(&detail, message, message_len) };
    status
}

// ---------------------------------------------------------------------------------------
// Filter lifecycle.

/// Creates a filter from `cfg`, which is validated first (a bad parameter gives
/// `EMLOG_INS_ERROR_INVALID_CONFIG`; `emlog_ins_config_validate()` tells which). On success
/// stores the new handle in `*out`; on any failure `*out` is set to NULL (when `out` is not
/// NULL). The filter starts at time 0 with the initial solution of `cfg`.
///
/// # Safety
/// `cfg` is NULL or points to an `EmLogInsConfig`; `out` is NULL or points to an
/// `EmLogIns *`.
#[no_mangle]
pub unsafe extern "C" fn emlog_ins_new(
    cfg: *const EmLogInsConfig,
    out: *mut *mut EmLogIns,
) -> EmLogInsStatus {
    run(|| {
        if out.is_null() {
            return Err(Failure::null("out"));
        }
        // SAFETY: non-NULL, points to a pointer by the contract.
        unsafe { out.write(std::ptr::null_mut()) };
        // SAFETY: NULL or a valid config, by the contract.
        let cfg = unsafe { config_ref(cfg) }?;
        let core = config::validate(cfg)?;
        let filter = Navigator::new(&core)?;
        let handle = Box::new(EmLogIns {
            filter,
            last_error: RefCell::new(CString::default()),
        });
        // SAFETY: as above.
        unsafe { out.write(Box::into_raw(handle)) };
        Ok(())
    })
}

/// Destroys a filter created by `emlog_ins_new()`. NULL is a no-op. The handle must not be
/// used afterwards.
///
/// # Safety
/// `ins` is NULL or a live handle from `emlog_ins_new()`, not used concurrently and not freed
/// before.
#[no_mangle]
pub unsafe extern "C" fn emlog_ins_free(ins: *mut EmLogIns) {
    if ins.is_null() {
        return;
    }
    guard((), || {
        // SAFETY: a live handle from `Box::into_raw`, by the contract.
        drop(unsafe { Box::from_raw(ins) });
    });
}

/// The detailed message of the last status-returning call on `ins` (e.g. "input imu.gyro_x
/// = NaN is not finite"), "" if that call succeeded. The string belongs to the handle and
/// stays valid until the next call on it or its destruction. For NULL returns a static
/// message.
///
/// # Safety
/// `ins` is NULL or a live handle not used concurrently.
#[no_mangle]
pub unsafe extern "C" fn emlog_ins_last_error(ins: *const EmLogIns) -> *const c_char {
    const NULL_HANDLE: &CStr = c"ins is NULL";
    // SAFETY: NULL or a live handle, by the contract.
    let Some(h) = (unsafe { ins.as_ref() }) else {
        return NULL_HANDLE.as_ptr();
    };
    guard(NULL_HANDLE.as_ptr(), || h.last_error.borrow().as_ptr())
}

/// The configuration of the filter (after `emlog_ins_load_state()`, the loaded state's).
/// The caller sets `out->struct_size = sizeof(EmLogInsConfig)` first.
///
/// # Safety
/// `ins` is NULL or a live handle not used concurrently; `out` is NULL or points to an
/// `EmLogInsConfig`.
#[no_mangle]
pub unsafe extern "C" fn emlog_ins_get_config(
    ins: *const EmLogIns,
    out: *mut EmLogInsConfig,
) -> EmLogInsStatus {
    // SAFETY: `out` is NULL or points to a config, by the contract.
    let call =
        |h: &EmLogIns| unsafe { write_sized(out, || EmLogInsConfig::from_core(h.filter.config())) };
    // SAFETY: forwarded contract.
    unsafe { run_on(ins, call) }
}

// ---------------------------------------------------------------------------------------
// Running.

/// Advances the filter by `dt` [s] with the IMU sample held over the step and the log reading.
///
/// - `gyro`: array of 3, body angular rate omega_ib^b, body axes x forward, y starboard,
///   z down [rad/s];
/// - `accel`: array of 3, specific force f^b, body axes [m/s^2];
/// - `log_speed`: E.M. log forward speed through water [m/s]; checked only when `log_valid`
///   (NaN, the usual "no reading", is accepted when `log_valid` is false);
/// - `log_valid`: whether `log_speed` is valid; a Kalman update falling in the step uses it
///   only if true (otherwise the filter coasts).
///
/// Strict whatever `input_policy` (which is the FMU's): an implausible sample is refused with
/// its status and changes nothing; the caller decides what to substitute.
///
/// The step is split into sub-steps of at most `imu_max_step`; the Kalman update runs every
/// `kf_period`. A `dt` outside (0, 3600] s (`EMLOG_INS_ERROR_BAD_STEP`), a NaN or infinite
/// input (`EMLOG_INS_ERROR_NOT_FINITE`), a gyro/accel component or log speed beyond
/// `imu_max_gyro`/`imu_max_accel`/`log_max_speed` (`EMLOG_INS_ERROR_OUT_OF_RANGE`), or a step
/// whose result would leave the valid domain (`EMLOG_INS_ERROR_DIVERGED`) is rejected and
/// leaves the filter exactly as before.
///
/// # Safety
/// `ins` is NULL or a live handle not used concurrently; `gyro` and `accel` are NULL or point
/// to 3 doubles each.
#[no_mangle]
pub unsafe extern "C" fn emlog_ins_step(
    ins: *mut EmLogIns,
    dt: f64,
    gyro: *const f64,
    accel: *const f64,
    log_speed: f64,
    log_valid: bool,
) -> EmLogInsStatus {
    // SAFETY: forwarded contract.
    unsafe { step_with(ins, dt, gyro, accel, log_speed, log_valid, None) }
}

/// [`emlog_ins_step`] with a dual-axis log: `log_speed_lateral` is the log's lateral
/// (athwartships, body y to starboard) speed through the water at its sensor [m/s]; while
/// `lateral_valid`, a Kalman update falling in the step (which needs `log_valid`) uses it with
/// the noise `noise_log_lateral` instead of the zero-lateral-speed constraint. The lateral
/// speed is checked like `log_speed` (finite, within `log_max_speed`) whether valid or not.
/// With `lateral_valid` false this is `emlog_ins_step`, bit for bit. Errors as for
/// `emlog_ins_step`; a rejected step leaves the filter exactly as before.
///
/// # Safety
/// As for [`emlog_ins_step`].
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn emlog_ins_step_dual(
    ins: *mut EmLogIns,
    dt: f64,
    gyro: *const f64,
    accel: *const f64,
    log_speed: f64,
    log_valid: bool,
    log_speed_lateral: f64,
    lateral_valid: bool,
) -> EmLogInsStatus {
    let lateral = Some((log_speed_lateral, lateral_valid));
    // SAFETY: forwarded contract.
    unsafe { step_with(ins, dt, gyro, accel, log_speed, log_valid, lateral) }
}

/// The step of [`emlog_ins_step`] and [`emlog_ins_step_dual`].
///
/// # Safety
/// As for [`emlog_ins_step`].
unsafe fn step_with(
    ins: *mut EmLogIns,
    dt: f64,
    gyro: *const f64,
    accel: *const f64,
    log_speed: f64,
    log_valid: bool,
    lateral: Option<(f64, bool)>,
) -> EmLogInsStatus {
    let call = |h: &mut EmLogIns| {
        if gyro.is_null() {
            return Err(Failure::null("gyro"));
        }
        if accel.is_null() {
            return Err(Failure::null("accel"));
        }
        // SAFETY: non-NULL, 3 doubles each, by the contract.
        let read3 = |p: *const f64| unsafe {
            [
                p.read_unaligned(),
                p.add(1).read_unaligned(),
                p.add(2).read_unaligned(),
            ]
        };
        let (g, a) = (read3(gyro), read3(accel));
        let mut x = StepInput::imu(dt, g, a).with_log(log_speed, log_valid);
        if let Some((speed, valid)) = lateral {
            // (Checked whether valid or not, as documented: after the other inputs.)
            if !valid {
                check_step(&x, h.filter.config())?;
                check_value(Input::LogSpeedLateral.spec(), speed, h.filter.config())?;
            }
            x = x.with_lateral(speed, valid);
        }
        // In place: the core's step is a transaction (a rejected step, or a panic inside it,
        // leaves the filter as it was), so the handle is unchanged by any failure. Strict
        // whatever `input_policy` says.
        h.filter.step_strict(&x)?;
        Ok(())
    };
    // SAFETY: forwarded contract.
    unsafe { run_on_mut(ins, call) }
}

/// Applies a position fix (surface GNSS, USBL) now: geodetic `latitude` and `longitude`
/// \[rad\] (WGS-84) with a 1-sigma `sigma` \[m\] per horizontal axis. Its time of validity is
/// the filter's current time (the end of the last step). The fix is gated on its normalised
/// innovation squared against `fix_gate`: a fix refused by the gate returns `EMLOG_INS_OK`,
/// changes only `kf.fix_rejected` and `kf.status` (`EMLOG_INS_KF_STATUS_FIX_REJECTED`), and an
/// applied one counts in `kf.fix_updates`.
///
/// A NaN or infinite value (`EMLOG_INS_ERROR_NOT_FINITE`), a latitude beyond 89.5 deg, a
/// longitude beyond pi in magnitude or a sigma outside (0, 1e5] m
/// (`EMLOG_INS_ERROR_OUT_OF_RANGE`), or a correction that would leave the valid domain
/// (`EMLOG_INS_ERROR_DIVERGED`) is rejected and leaves the filter exactly as before.
///
/// # Safety
/// `ins` is NULL or a live handle not used concurrently.
#[no_mangle]
pub unsafe extern "C" fn emlog_ins_fix(
    ins: *mut EmLogIns,
    latitude: f64,
    longitude: f64,
    sigma: f64,
) -> EmLogInsStatus {
    let call = |h: &mut EmLogIns| {
        let fix = PositionFix {
            latitude,
            longitude,
            sigma,
        };
        // In place: the core's fix is a transaction.
        h.filter.fix(&fix)?;
        Ok(())
    };
    // SAFETY: forwarded contract.
    unsafe { run_on_mut(ins, call) }
}

/// Writes the current solution (navigation state, estimates, sigmas, Kalman counters, the
/// aiding sources' status) into `*out`. The caller sets `out->struct_size =
/// sizeof(EmLogInsSolution)` first (a program built against the header of API version 7 or
/// older passes that version's smaller size and gets the members up to `kf`); another value
/// gives `EMLOG_INS_ERROR_VERSION_MISMATCH` and `*out` is not written.
///
/// # Safety
/// `ins` is NULL or a live handle not used concurrently; `out` is NULL or points to an
/// `EmLogInsSolution`.
#[no_mangle]
pub unsafe extern "C" fn emlog_ins_solution(
    ins: *const EmLogIns,
    out: *mut EmLogInsSolution,
) -> EmLogInsStatus {
    // SAFETY: `out` is NULL or points to a solution, by the contract.
    let call = |h: &EmLogIns| unsafe {
        write_sized(out, || EmLogInsSolution::from_core(&h.filter.solution()))
    };
    // SAFETY: forwarded contract.
    unsafe { run_on(ins, call) }
}

// ---------------------------------------------------------------------------------------
// State save and restore.

/// Stores in `*size` the number of bytes `emlog_ins_save_state()` writes for this filter.
///
/// # Safety
/// `ins` is NULL or a live handle not used concurrently; `size` is NULL or points to a
/// size_t.
#[no_mangle]
pub unsafe extern "C" fn emlog_ins_state_size(
    ins: *const EmLogIns,
    size: *mut usize,
) -> EmLogInsStatus {
    let call = |h: &EmLogIns| {
        if size.is_null() {
            return Err(Failure::null("size"));
        }
        let n = h.filter.to_bytes().len();
        // SAFETY: non-NULL, points to a size_t by the contract.
        unsafe { size.write(n) };
        Ok(())
    };
    // SAFETY: forwarded contract.
    unsafe { run_on(ins, call) }
}

/// Saves the whole filter (configuration and state) as a self-describing byte string into
/// `buf` of `len` bytes, and stores its length in `*written`. When `len` is too small,
/// returns `EMLOG_INS_ERROR_BUFFER_TOO_SMALL`, writes nothing to `buf` (which may then be
/// NULL) and stores the size needed in `*written`. The bytes are portable
/// (little-endian) and restore with `emlog_ins_load_state()`.
///
/// # Safety
/// `ins` is NULL or a live handle not used concurrently; `buf` is NULL or valid for `len`
/// bytes; `written` is NULL or points to a size_t.
#[no_mangle]
pub unsafe extern "C" fn emlog_ins_save_state(
    ins: *const EmLogIns,
    buf: *mut u8,
    len: usize,
    written: *mut usize,
) -> EmLogInsStatus {
    let call = |h: &EmLogIns| {
        if written.is_null() {
            return Err(Failure::null("written"));
        }
        let bytes = h.filter.to_bytes();
        // SAFETY: non-NULL, points to a size_t by the contract.
        unsafe { written.write(bytes.len()) };
        if len < bytes.len() {
            return Err(Failure::new(
                EMLOG_INS_ERROR_BUFFER_TOO_SMALL,
                format!(
                    "the state needs {} bytes, the buffer has {len}",
                    bytes.len()
                ),
            ));
        }
        if buf.is_null() {
            return Err(Failure::null("buf"));
        }
        // SAFETY: `buf` is valid for `len >= bytes.len()` bytes, by the contract.
        unsafe { std::ptr::copy_nonoverlapping(bytes.as_ptr(), buf, bytes.len()) };
        Ok(())
    };
    // SAFETY: forwarded contract.
    unsafe { run_on(ins, call) }
}

/// Replaces the filter (configuration and state) by one saved with `emlog_ins_save_state()`.
/// A truncated, corrupt or foreign byte string gives `EMLOG_INS_ERROR_BAD_STATE` and leaves
/// the handle unchanged.
///
/// # Safety
/// `ins` is NULL or a live handle not used concurrently; `buf` is NULL or valid for `len`
/// bytes.
#[no_mangle]
pub unsafe extern "C" fn emlog_ins_load_state(
    ins: *mut EmLogIns,
    buf: *const u8,
    len: usize,
) -> EmLogInsStatus {
    let call = |h: &mut EmLogIns| {
        if buf.is_null() {
            return Err(Failure::null("buf"));
        }
        if len > isize::MAX as usize {
            return Err(Failure::new(
                EMLOG_INS_ERROR_BAD_STATE,
                format!("state length {len} is impossible"),
            ));
        }
        // SAFETY: non-NULL and valid for `len <= isize::MAX` bytes, by the contract.
        let bytes = unsafe { std::slice::from_raw_parts(buf, len) };
        h.filter = Navigator::from_bytes(bytes)?;
        Ok(())
    };
    // SAFETY: forwarded contract.
    unsafe { run_on_mut(ins, call) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use emlog_ins_core::filter;

    #[test]
    fn kf_status_constants_match_the_core() {
        assert_eq!(EMLOG_INS_KF_STATUS_NORMAL, filter::KF_STATUS_NORMAL);
        assert_eq!(EMLOG_INS_KF_STATUS_COASTING, filter::KF_STATUS_COASTING);
        assert_eq!(EMLOG_INS_KF_STATUS_REJECTED, filter::KF_STATUS_REJECTED);
        assert_eq!(EMLOG_INS_KF_STATUS_INFLATED, filter::KF_STATUS_INFLATED);
        assert_eq!(EMLOG_INS_KF_STATUS_REPAIRED, filter::KF_STATUS_REPAIRED);
        assert_eq!(
            EMLOG_INS_KF_STATUS_FIX_REJECTED,
            filter::KF_STATUS_FIX_REJECTED
        );
        assert_eq!(EMLOG_INS_KF_STATUS_REACQUIRED, filter::KF_STATUS_REACQUIRED);
        assert_eq!(
            EMLOG_INS_KF_STATUS_LOG_INCONSISTENT,
            filter::KF_STATUS_LOG_INCONSISTENT
        );
        // Every status of the core has its constant.
        assert_eq!(filter::KF_STATUS_VALUES.len(), 9);
        assert_eq!(EMLOG_INS_KF_STATUS_BAD_INPUT, filter::KF_STATUS_BAD_INPUT);
    }

    #[test]
    fn a_panic_inside_a_handle_call_is_a_status_and_a_message() {
        let cfg = emlog_ins_config_default();
        let mut ins = std::ptr::null_mut();
        assert_eq!(unsafe { emlog_ins_new(&cfg, &mut ins) }, EMLOG_INS_OK);
        let before = unsafe { &*ins }.filter.to_bytes();
        let st = unsafe { run_on_mut(ins, |_| panic!("boom")) };
        assert_eq!(st, EMLOG_INS_ERROR_PANIC);
        let msg = unsafe { CStr::from_ptr(emlog_ins_last_error(ins)) };
        assert!(msg.to_str().unwrap().contains("boom"), "{msg:?}");
        assert_eq!(unsafe { &*ins }.filter.to_bytes(), before);
        assert_eq!(run(|| panic!("boom")), EMLOG_INS_ERROR_PANIC);
        unsafe { emlog_ins_free(ins) };
    }
}
