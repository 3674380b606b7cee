//! Everything FMI 2.0-specific: the C types (this module), written by hand after the
//! standard's `fmi2TypesPlatform.h` and `fmi2FunctionTypes.h` (v2.0.5); what is FMI
//! 2.0-specific in the generic layer ([`api`]: callbacks, status, allowed-state masks); and
//! the `fmi2*` exports (`exports`, re-exported at the crate root).
//!
//! Enumerations that the host passes *in* (`fmi2Type`, `fmi2StatusKind`) are plain `c_int`s
//! with constants, so that an out-of-range value from C is an ordinary number, not undefined
//! behaviour. `fmi2Status`, which the FMU only returns, is a `#[repr(C)]` enum.

#![allow(non_camel_case_types, non_upper_case_globals, non_snake_case)]

use std::ffi::{c_char, c_int, c_uint, c_void};

pub mod api;
pub(crate) mod exports;

/// An FMU instance (`void*`).
pub type fmi2Component = *mut c_void;
/// The host's environment pointer, passed back to the callbacks (`void*`).
pub type fmi2ComponentEnvironment = *mut c_void;
/// A saved FMU state (`void*`).
pub type fmi2FMUstate = *mut c_void;
/// A value reference (`unsigned int`).
pub type fmi2ValueReference = c_uint;
/// A real value (`double`).
pub type fmi2Real = f64;
/// An integer value (`int`).
pub type fmi2Integer = c_int;
/// A Boolean value (`int`: [`fmi2True`] or [`fmi2False`]).
pub type fmi2Boolean = c_int;
/// A character (`char`).
pub type fmi2Char = c_char;
/// A NUL-terminated UTF-8 string (`const char*`).
pub type fmi2String = *const fmi2Char;
/// A byte of a serialized state (`char`).
pub type fmi2Byte = c_char;

/// `fmi2True`.
pub const fmi2True: fmi2Boolean = 1;
/// `fmi2False`.
pub const fmi2False: fmi2Boolean = 0;

/// Status returned by every FMI function (`fmi2Status`, values 0 … 5).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum fmi2Status {
    /// All well.
    fmi2OK = 0,
    /// Things are not quite right, but the computation can continue.
    fmi2Warning = 1,
    /// The call was not carried out or its result is not usable (e.g. a status the FMU
    /// cannot report).
    fmi2Discard = 2,
    /// The call failed; with this FMU the call had no effect (see the crate docs).
    fmi2Error = 3,
    /// The model computations are irreparably corrupted for all instances.
    fmi2Fatal = 4,
    /// Asynchronous step still running (never returned by this FMU).
    fmi2Pending = 5,
}

/// `fmi2Type` (`fmi2ModelExchange` = 0, `fmi2CoSimulation` = 1).
pub type fmi2Type = c_int;
/// `fmi2ModelExchange`.
pub const fmi2ModelExchange: fmi2Type = 0;
/// `fmi2CoSimulation`.
pub const fmi2CoSimulation: fmi2Type = 1;

/// `fmi2StatusKind` of the `fmi2Get*Status` functions.
pub type fmi2StatusKind = c_int;
/// `fmi2DoStepStatus`.
pub const fmi2DoStepStatus: fmi2StatusKind = 0;
/// `fmi2PendingStatus`.
pub const fmi2PendingStatus: fmi2StatusKind = 1;
/// `fmi2LastSuccessfulTime`.
pub const fmi2LastSuccessfulTime: fmi2StatusKind = 2;
/// `fmi2Terminated`.
pub const fmi2Terminated: fmi2StatusKind = 3;

/// `fmi2CallbackLogger`: `void (*)(fmi2ComponentEnvironment, fmi2String instanceName,
/// fmi2Status, fmi2String category, fmi2String message, ...)` — a printf-style format
/// and its arguments. The status is passed as the `int` it is in C.
pub type fmi2CallbackLogger = Option<
    unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, c_int, fmi2String, fmi2String, ...),
>;
/// `fmi2CallbackAllocateMemory`: `void* (*)(size_t nobj, size_t size)`.
pub type fmi2CallbackAllocateMemory = Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>;
/// `fmi2CallbackFreeMemory`: `void (*)(void* obj)`.
pub type fmi2CallbackFreeMemory = Option<unsafe extern "C" fn(*mut c_void)>;
/// `fmi2StepFinished`: `void (*)(fmi2ComponentEnvironment, fmi2Status)`.
pub type fmi2StepFinished = Option<unsafe extern "C" fn(fmi2ComponentEnvironment, c_int)>;

/// `fmi2CallbackFunctions`, copied by value at instantiation.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct fmi2CallbackFunctions {
    /// The logger (required).
    pub logger: fmi2CallbackLogger,
    /// Memory allocation (not used: `canNotUseMemoryManagementFunctions`).
    pub allocateMemory: fmi2CallbackAllocateMemory,
    /// Memory release (not used).
    pub freeMemory: fmi2CallbackFreeMemory,
    /// Asynchronous step completion (not used: `fmi2DoStep` is synchronous).
    pub stepFinished: fmi2StepFinished,
    /// Passed back as the first argument of the logger.
    pub componentEnvironment: fmi2ComponentEnvironment,
}

/// `fmi2GetTypesPlatform()`'s answer.
pub const fmi2TypesPlatform: &std::ffi::CStr = c"default";
/// `fmi2GetVersion()`'s answer.
pub const fmi2Version: &std::ffi::CStr = c"2.0";
