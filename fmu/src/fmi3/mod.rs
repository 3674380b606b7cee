//! Everything FMI 3.0-specific: the C types (this module), written by hand after the
//! standard's `fmi3PlatformTypes.h` and `fmi3FunctionTypes.h` (v3.0.2); what is FMI
//! 3.0-specific in the generic layer ([`api`]: callbacks, status, allowed-state masks); and
//! the `fmi3*` exports (`exports`, re-exported at the crate root).
//!
//! As for FMI 2.0, what the host passes *in* is taken as plain integers: enumerations
//! (`fmi3DependencyKind`, `fmi3IntervalQualifier`) as `c_int`, and `fmi3Boolean` (C's
//! `bool`, one byte) as `u8`, so that a byte other than 0 or 1 from C is an ordinary number
//! (read as true when not 0), not undefined behaviour. `fmi3Status`, which the FMU only
//! returns, is a `#[repr(C)]` enum.

#![allow(non_camel_case_types, non_upper_case_globals, non_snake_case)]

use std::ffi::{c_char, c_int, c_void};

pub mod api;
pub(crate) mod exports;

/// An FMU instance (`void*`).
pub type fmi3Instance = *mut c_void;
/// The host's environment pointer, passed back to the callbacks (`void*`).
pub type fmi3InstanceEnvironment = *mut c_void;
/// A saved FMU state (`void*`).
pub type fmi3FMUState = *mut c_void;
/// A value reference (`uint32_t`).
pub type fmi3ValueReference = u32;
/// `float`.
pub type fmi3Float32 = f32;
/// `double`.
pub type fmi3Float64 = f64;
/// `int8_t`.
pub type fmi3Int8 = i8;
/// `uint8_t`.
pub type fmi3UInt8 = u8;
/// `int16_t`.
pub type fmi3Int16 = i16;
/// `uint16_t`.
pub type fmi3UInt16 = u16;
/// `int32_t`.
pub type fmi3Int32 = i32;
/// `uint32_t`.
pub type fmi3UInt32 = u32;
/// `int64_t`.
pub type fmi3Int64 = i64;
/// `uint64_t`.
pub type fmi3UInt64 = u64;
/// `bool`, taken as its byte (see the module docs).
pub type fmi3Boolean = u8;
/// `char`.
pub type fmi3Char = c_char;
/// A NUL-terminated UTF-8 string (`const char*`).
pub type fmi3String = *const fmi3Char;
/// A byte (`uint8_t`).
pub type fmi3Byte = u8;
/// A binary value (`const uint8_t*`).
pub type fmi3Binary = *const fmi3Byte;
/// A clock value (`bool`, as its byte).
pub type fmi3Clock = u8;

/// `fmi3True`.
pub const fmi3True: fmi3Boolean = 1;
/// `fmi3False`.
pub const fmi3False: fmi3Boolean = 0;

/// Status returned by every FMI 3.0 function (`fmi3Status`, values 0 … 4).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum fmi3Status {
    /// All well.
    fmi3OK = 0,
    /// Things are not quite right, but the computation can continue.
    fmi3Warning = 1,
    /// The call was not carried out or its result is not usable.
    fmi3Discard = 2,
    /// The call failed; with this FMU the call had no effect (see the crate docs).
    fmi3Error = 3,
    /// The model computations are irreparably corrupted for all instances.
    fmi3Fatal = 4,
}

/// `fmi3DependencyKind` (an `int` from the host's point of view).
pub type fmi3DependencyKind = c_int;
/// `fmi3IntervalQualifier` (an `int`).
pub type fmi3IntervalQualifier = c_int;

/// `fmi3LogMessageCallback`: `void (*)(fmi3InstanceEnvironment, fmi3Status, fmi3String
/// category, fmi3String message)` (not variadic in FMI 3.0). The status is passed as the
/// `int` it is in C.
pub type fmi3LogMessageCallback =
    Option<unsafe extern "C" fn(fmi3InstanceEnvironment, c_int, fmi3String, fmi3String)>;

/// `fmi3IntermediateUpdateCallback` (never called: `providesIntermediateUpdate="false"`).
pub type fmi3IntermediateUpdateCallback = Option<
    unsafe extern "C" fn(
        fmi3InstanceEnvironment,
        fmi3Float64,
        fmi3Boolean,
        fmi3Boolean,
        fmi3Boolean,
        fmi3Boolean,
        *mut fmi3Boolean,
        *mut fmi3Float64,
    ),
>;

/// `fmi3ClockUpdateCallback` (Scheduled Execution; never called).
pub type fmi3ClockUpdateCallback = Option<unsafe extern "C" fn(fmi3InstanceEnvironment)>;
/// `fmi3LockPreemptionCallback` (Scheduled Execution; never called).
pub type fmi3LockPreemptionCallback = Option<unsafe extern "C" fn()>;
/// `fmi3UnlockPreemptionCallback` (Scheduled Execution; never called).
pub type fmi3UnlockPreemptionCallback = Option<unsafe extern "C" fn()>;

/// What an FMI 3.0 instance keeps of its host: the environment pointer and the logger
/// (FMI 3.0 passes them as separate arguments of `fmi3InstantiateCoSimulation`).
#[derive(Clone, Copy, Debug)]
pub struct fmi3Callbacks {
    /// Passed back as the first argument of the logger.
    pub instance_environment: fmi3InstanceEnvironment,
    /// The logger (may be NULL: then nothing is logged).
    pub log_message: fmi3LogMessageCallback,
}

/// `fmi3GetVersion()`'s answer.
pub const fmi3Version: &std::ffi::CStr = c"3.0";
