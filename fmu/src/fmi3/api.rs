//! What is FMI 3.0-specific in the generic layer: the callbacks and how the logger is called,
//! the status conversion, and the allowed-state masks of the `fmi3*` functions.
//!
//! The masks follow the FMI 3.0 Co-Simulation state machine (FMI 3.0.2 §4.2, and the
//! Reference FMUs' `fmi3Functions.c`) restricted to the states this FMU can be in: it never
//! enters Event Mode (`hasEventMode="false"`, and instantiation with `eventModeUsed` is
//! refused), Configuration Mode (no structural parameters), Intermediate Update Mode (no
//! intermediate update) or Step Discarded (a refused step changes nothing). Functions that
//! belong to those states, or to Model Exchange and Scheduled Execution, are refused in
//! every state with a message saying why.

use crate::fmi::{Api, Status};
use crate::fmi3::{fmi3Callbacks, fmi3Status};
use emlog_ins_model_description::FmiVersion;
use std::ffi::CStr;

/// FMI 3.0 Co-Simulation.
#[derive(Debug)]
pub enum Fmi3 {}

impl Api for Fmi3 {
    const VERSION: FmiVersion = FmiVersion::V3;
    const INSTANCE_TAG: u64 = 0x454d_4c49_4e53_5433; // "EMLINST3"
    type Callbacks = fmi3Callbacks;

    /// Calls the host's `logMessage` (no format string in FMI 3.0: the message is passed as
    /// it is). The instance name is not an argument of FMI 3.0's callback.
    fn log(cb: &fmi3Callbacks, _name: &CStr, status: Status, category: &CStr, msg: &CStr) {
        let Some(logger) = cb.log_message else {
            return;
        };
        // SAFETY: the logger is the host's function of the FMI 3.0 signature; the strings are
        // valid NUL-terminated strings for the duration of the call.
        unsafe {
            logger(
                cb.instance_environment,
                status as i32,
                category.as_ptr(),
                msg.as_ptr(),
            );
        }
    }
}

/// The `fmi3Status` of a status.
pub fn status(s: Status) -> fmi3Status {
    match s {
        Status::Ok => fmi3Status::fmi3OK,
        Status::Warning => fmi3Status::fmi3Warning,
        Status::Discard => fmi3Status::fmi3Discard,
        Status::Error => fmi3Status::fmi3Error,
        Status::Fatal => fmi3Status::fmi3Fatal,
    }
}

/// Allowed-state masks of the `fmi3*` functions of Co-Simulation.
pub(crate) mod mask {
    use crate::fmi::machine::{bits, FmiState::*};
    /// Every state of a living instance (`fmi3SetDebugLogging`, `fmi3Reset`, the FMU-state
    /// functions; and the unsupported functions, refused with their own reason).
    pub const ANY: u32 = crate::fmi::machine::ANY;
    /// `fmi3EnterInitializationMode`.
    pub const INSTANTIATED: u32 = bits(&[Instantiated]);
    /// `fmi3ExitInitializationMode`.
    pub const INITIALIZATION: u32 = bits(&[InitializationMode]);
    /// `fmi3DoStep`, `fmi3Terminate`.
    pub const STEP_MODE: u32 = bits(&[StepComplete]);
    /// `fmi3Get*`: Initialization Mode, Step Mode, Terminated (and Error, for debugging).
    pub const GET: u32 = bits(&[InitializationMode, StepComplete, Terminated, Error]);
    /// `fmi3Set*`: Instantiated, Initialization Mode, Step Mode (inputs; parameters only
    /// before the end of initialization, checked by the model).
    pub const SET: u32 = bits(&[Instantiated, InitializationMode, StepComplete]);
}
