//! What is FMI 2.0-specific in the generic layer: the callbacks and how the logger is called,
//! the status conversion, and the allowed-state masks of the `fmi2*` functions.

use crate::fmi::{Api, Status};
use crate::fmi2::{fmi2CallbackFunctions, fmi2Status};
use emlog_ins_model_description::FmiVersion;
use std::ffi::{c_int, CStr};

/// FMI 2.0 Co-Simulation.
#[derive(Debug)]
pub enum Fmi2 {}

impl Api for Fmi2 {
    const VERSION: FmiVersion = FmiVersion::V2;
    const INSTANCE_TAG: u64 = 0x454d_4c49_4e53_5431; // "EMLINST1"
    type Callbacks = fmi2CallbackFunctions;

    /// Calls the host's logger with format `"%s"` and the message as its argument.
    fn log(cb: &fmi2CallbackFunctions, name: &CStr, status: Status, category: &CStr, msg: &CStr) {
        let Some(logger) = cb.logger else {
            return;
        };
        // SAFETY: the logger is the host's function of the FMI signature; every pointer passed
        // is a valid NUL-terminated string for the duration of the call, and the format "%s"
        // consumes exactly the one string argument given.
        unsafe {
            logger(
                cb.componentEnvironment,
                name.as_ptr(),
                status as c_int,
                category.as_ptr(),
                c"%s".as_ptr(),
                msg.as_ptr(),
            );
        }
    }
}

/// The `fmi2Status` of a status.
pub fn status(s: Status) -> fmi2Status {
    match s {
        Status::Ok => fmi2Status::fmi2OK,
        Status::Warning => fmi2Status::fmi2Warning,
        Status::Discard => fmi2Status::fmi2Discard,
        Status::Error => fmi2Status::fmi2Error,
        Status::Fatal => fmi2Status::fmi2Fatal,
    }
}

/// Allowed-state masks of the `fmi2*` functions (after the standard's state diagram, as in
/// the Reference FMUs).
pub(crate) mod mask {
    use crate::fmi::machine::{bits, FmiState::*};
    /// Every state of a living instance.
    pub const ANY: u32 = crate::fmi::machine::ANY;
    /// `fmi2SetupExperiment`, `fmi2EnterInitializationMode`.
    pub const INSTANTIATED: u32 = bits(&[Instantiated]);
    /// `fmi2ExitInitializationMode`.
    pub const INITIALIZATION: u32 = bits(&[InitializationMode]);
    /// `fmi2DoStep`, `fmi2Terminate`.
    pub const STEP_COMPLETE: u32 = bits(&[StepComplete]);
    /// `fmi2Get{Real,Integer,Boolean,String}`, `fmi2GetDirectionalDerivative`.
    pub const GET: u32 = bits(&[InitializationMode, StepComplete, Terminated, Error]);
    /// `fmi2Set{Real,Integer,Boolean,String}`, `fmi2SetRealInputDerivatives`.
    pub const SET: u32 = bits(&[Instantiated, InitializationMode, StepComplete]);
    /// `fmi2GetRealOutputDerivatives`.
    pub const OUTPUT_DERIVATIVES: u32 = bits(&[StepComplete, Terminated, Error]);
    /// `fmi2Get*Status`.
    pub const STATUS: u32 = bits(&[StepComplete, Terminated]);
}
