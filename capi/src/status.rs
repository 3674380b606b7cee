//! `EmLogInsStatus`: the result of every fallible function, and its messages.

use emlog_ins_core::config::ConfigError;
use emlog_ins_core::filter::{DecodeError, InputError};
use std::ffi::{c_char, c_int, CStr};

/// The result of a function of this library. `EMLOG_INS_OK` (0) is success; every other value
/// is an error, described by `emlog_ins_status_message()` (and, for a call on a handle, in
/// more detail by `emlog_ins_last_error()`). A failed call changes nothing.
#[repr(C)]
#[allow(non_camel_case_types)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum EmLogInsStatus {
    /// Success.
    EMLOG_INS_OK = 0,
    /// A required pointer argument is NULL.
    EMLOG_INS_ERROR_NULL_POINTER = 1,
    /// The configuration is invalid: a parameter is not finite or outside its range
    /// (`emlog_ins_config_validate()` writes a message naming the field).
    EMLOG_INS_ERROR_INVALID_CONFIG = 2,
    /// No parameter has the given name.
    EMLOG_INS_ERROR_UNKNOWN_PARAMETER = 3,
    /// An input (gyro, accel or log_speed) is NaN or infinite; the filter is unchanged.
    EMLOG_INS_ERROR_NOT_FINITE = 4,
    /// A gyro or accelerometer component or the log speed is beyond `imu_max_gyro`,
    /// `imu_max_accel` or `log_max_speed`; the filter is unchanged.
    EMLOG_INS_ERROR_OUT_OF_RANGE = 5,
    /// The step size dt is not in (0, 3600] s (not finite, not positive, or longer than the
    /// one-hour limit of a single call); the filter is unchanged.
    EMLOG_INS_ERROR_BAD_STEP = 6,
    /// A `struct_size` field, or the API version or struct sizes given to
    /// `emlog_ins_check_abi()`, do not match this library (a mismatched header or an
    /// uninitialised struct).
    EMLOG_INS_ERROR_VERSION_MISMATCH = 7,
    /// The output buffer is too small; the size needed has been stored.
    EMLOG_INS_ERROR_BUFFER_TOO_SMALL = 8,
    /// The bytes are not a filter state of this library (truncated, corrupt or of another
    /// format version); the handle is unchanged.
    EMLOG_INS_ERROR_BAD_STATE = 9,
    /// An internal error (a Rust panic) was caught; the handle is unchanged.
    EMLOG_INS_ERROR_PANIC = 10,
    /// The step would take the solution out of its valid domain (a non-finite value, or a
    /// latitude beyond 89.5 deg in magnitude); it was refused and the filter is unchanged.
    EMLOG_INS_ERROR_DIVERGED = 11,
}

use EmLogInsStatus::*;

/// Every status, in code order.
pub const ALL_STATUSES: [EmLogInsStatus; 12] = [
    EMLOG_INS_OK,
    EMLOG_INS_ERROR_NULL_POINTER,
    EMLOG_INS_ERROR_INVALID_CONFIG,
    EMLOG_INS_ERROR_UNKNOWN_PARAMETER,
    EMLOG_INS_ERROR_NOT_FINITE,
    EMLOG_INS_ERROR_OUT_OF_RANGE,
    EMLOG_INS_ERROR_BAD_STEP,
    EMLOG_INS_ERROR_VERSION_MISMATCH,
    EMLOG_INS_ERROR_BUFFER_TOO_SMALL,
    EMLOG_INS_ERROR_BAD_STATE,
    EMLOG_INS_ERROR_PANIC,
    EMLOG_INS_ERROR_DIVERGED,
];

/// The message of an unknown status code.
pub(crate) const UNKNOWN_STATUS: &CStr = c"unknown status";

impl EmLogInsStatus {
    /// The status of a code, if it is one.
    pub fn from_code(code: c_int) -> Option<Self> {
        ALL_STATUSES.iter().copied().find(|s| *s as c_int == code)
    }

    /// The static, NUL-terminated message of this status.
    pub fn message(self) -> &'static CStr {
        match self {
            EMLOG_INS_OK => c"success",
            EMLOG_INS_ERROR_NULL_POINTER => c"a required pointer argument is NULL",
            EMLOG_INS_ERROR_INVALID_CONFIG => {
                c"invalid configuration: a parameter is not finite or outside its range (emlog_ins_config_validate() names it)"
            }
            EMLOG_INS_ERROR_UNKNOWN_PARAMETER => c"no parameter has this name",
            EMLOG_INS_ERROR_NOT_FINITE => {
                c"an input is NaN or infinite; the filter is unchanged"
            }
            EMLOG_INS_ERROR_OUT_OF_RANGE => {
                c"an input is beyond imu.max_gyro, imu.max_accel or log.max_speed; the filter is unchanged"
            }
            EMLOG_INS_ERROR_BAD_STEP => {
                c"the step size dt is not in (0, 3600] s; the filter is unchanged"
            }
            EMLOG_INS_ERROR_VERSION_MISMATCH => {
                c"struct_size or API version does not match this library (mismatched header or uninitialised struct)"
            }
            EMLOG_INS_ERROR_BUFFER_TOO_SMALL => {
                c"the buffer is too small; the size needed has been stored"
            }
            EMLOG_INS_ERROR_BAD_STATE => {
                c"not a filter state of this library (truncated, corrupt or another format version); the handle is unchanged"
            }
            EMLOG_INS_ERROR_PANIC => c"internal error (a panic was caught); the handle is unchanged",
            EMLOG_INS_ERROR_DIVERGED => {
                c"the step would take the solution out of its valid domain (non-finite, or latitude beyond 89.5 deg); the filter is unchanged"
            }
        }
    }

    /// [`EmLogInsStatus::message`] as a C pointer.
    pub(crate) fn message_ptr(self) -> *const c_char {
        self.message().as_ptr()
    }
}

/// A failed call: its status and a detailed message (the core's error text).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Failure {
    /// The status returned.
    pub status: EmLogInsStatus,
    /// What exactly was wrong.
    pub detail: String,
}

impl Failure {
    /// A failure with a status and a detail.
    pub fn new(status: EmLogInsStatus, detail: impl Into<String>) -> Self {
        Failure {
            status,
            detail: detail.into(),
        }
    }

    /// A NULL pointer argument `what`.
    pub fn null(what: &str) -> Self {
        Failure::new(EMLOG_INS_ERROR_NULL_POINTER, format!("{what} is NULL"))
    }
}

impl From<ConfigError> for Failure {
    fn from(e: ConfigError) -> Self {
        let status = match e {
            ConfigError::UnknownParameter(_) => EMLOG_INS_ERROR_UNKNOWN_PARAMETER,
            ConfigError::NotFinite { .. }
            | ConfigError::OutOfRange { .. }
            | ConfigError::NotInteger { .. }
            | ConfigError::NotBoolean { .. }
            | ConfigError::NotTunable { .. } => EMLOG_INS_ERROR_INVALID_CONFIG,
        };
        Failure::new(status, crate::config::c_message(&e))
    }
}

impl From<InputError> for Failure {
    fn from(e: InputError) -> Self {
        let status = match e {
            InputError::BadStep(_) => EMLOG_INS_ERROR_BAD_STEP,
            InputError::NotFinite { .. } => EMLOG_INS_ERROR_NOT_FINITE,
            InputError::OutOfRange { .. } | InputError::NotPositive { .. } => {
                EMLOG_INS_ERROR_OUT_OF_RANGE
            }
            InputError::Diverged { .. } => EMLOG_INS_ERROR_DIVERGED,
        };
        Failure::new(status, e.to_string())
    }
}

impl From<DecodeError> for Failure {
    fn from(e: DecodeError) -> Self {
        Failure::new(EMLOG_INS_ERROR_BAD_STATE, e.to_string())
    }
}

/// The text of a caught panic's payload.
pub(crate) fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    let what = payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown payload".to_owned());
    format!("internal error (panic caught): {what}")
}
