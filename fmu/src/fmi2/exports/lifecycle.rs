//! Inquiry, logging, creation and destruction, initialization, termination and reset.

use super::{call, M};
use crate::fmi::call::opt_str;
use crate::fmi::lifecycle;
use crate::fmi2::api::{mask, Fmi2};
use crate::fmi2::*;
use std::ffi::c_char;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::ptr;

/// `fmi2GetTypesPlatform`: `"default"`.
///
/// # Safety
/// None (no arguments); `unsafe` only as an FMI export.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    fmi2TypesPlatform.as_ptr()
}

/// `fmi2GetVersion`: `"2.0"`.
///
/// # Safety
/// None (no arguments); `unsafe` only as an FMI export.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetVersion() -> *const c_char {
    fmi2Version.as_ptr()
}

/// `fmi2SetDebugLogging`: enables (`loggingOn`) or disables the listed log categories, or
/// all of them when `nCategories` is 0 (`logAll` stands for all). Errors are logged always.
///
/// # Safety
/// `c` is NULL or a living instance; `categories` points at `nCategories` strings.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    call(c, "fmi2SetDebugLogging", mask::ANY, |inst| {
        lifecycle::set_debug_logging(inst, loggingOn != fmi2False, categories, nCategories)
    })
}

/// `fmi2Instantiate`: checks the instance name, the FMU type (Co-Simulation only), the GUID
/// and the callbacks (a logger is required), copies them, and returns a new instance — or
/// NULL, after logging why (when there is a logger to log to).
///
/// # Safety
/// The string arguments are NULL or NUL-terminated; `functions` is NULL or points at an
/// `fmi2CallbackFunctions`.
#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instanceName: fmi2String,
    fmuType: fmi2Type,
    fmuGUID: fmi2String,
    fmuResourceLocation: fmi2String,
    functions: *const fmi2CallbackFunctions,
    visible: fmi2Boolean,
    loggingOn: fmi2Boolean,
) -> fmi2Component {
    let _ = (fmuResourceLocation, visible); // No resources needed; nothing to show.
    catch_unwind(AssertUnwindSafe(|| {
        if functions.is_null() {
            return ptr::null_mut();
        }
        let callbacks = *functions;
        if callbacks.logger.is_none() {
            return ptr::null_mut();
        }
        let f = "fmi2Instantiate";
        let (name, cname) = lifecycle::instance_name(instanceName);
        let refuse = |why: String| lifecycle::refuse::<Fmi2>(&callbacks, &cname, f, &why);
        if let Err(why) = lifecycle::check_name(name.as_deref()) {
            return refuse(why);
        }
        if fmuType != fmi2CoSimulation {
            return refuse(format!(
                "fmuType {fmuType} is not supported: this FMU is Co-Simulation only (fmi2CoSimulation = {fmi2CoSimulation})"
            ));
        }
        if let Err(why) = lifecycle::check_token::<M>(opt_str(fmuGUID), "fmuGUID", "GUID") {
            return refuse(why);
        }
        lifecycle::create::<M, Fmi2>(cname, callbacks, loggingOn != fmi2False, f)
    }))
    .unwrap_or(ptr::null_mut())
}

/// `fmi2FreeInstance`: frees the instance (NULL is accepted and ignored).
///
/// # Safety
/// `c` is NULL or a living instance, not used afterwards.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    lifecycle::free::<M, Fmi2>(c, "fmi2FreeInstance");
}

/// `fmi2SetupExperiment`: the start time, and optionally the stop time (a step past it is
/// refused) and the tolerance (unused).
///
/// # Safety
/// `c` is NULL or a living instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    toleranceDefined: fmi2Boolean,
    tolerance: fmi2Real,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status {
    call(c, "fmi2SetupExperiment", mask::INSTANTIATED, |inst| {
        inst.sim.set_experiment(
            (toleranceDefined != fmi2False).then_some(tolerance),
            startTime,
            (stopTimeDefined != fmi2False).then_some(stopTime),
        )
    })
}

/// `fmi2EnterInitializationMode`.
///
/// # Safety
/// `c` is NULL or a living instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    call(
        c,
        "fmi2EnterInitializationMode",
        mask::INSTANTIATED,
        |inst| lifecycle::enter_initialization(inst, "fmi2EnterInitializationMode"),
    )
}

/// `fmi2ExitInitializationMode`: the model checks what was set and gets ready to step (this
/// model: checks the parameters and the held inputs and builds the filter); on an invalid
/// value, logs it and stays in Initialization Mode.
///
/// # Safety
/// `c` is NULL or a living instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    call(
        c,
        "fmi2ExitInitializationMode",
        mask::INITIALIZATION,
        |inst| lifecycle::exit_initialization(inst, "fmi2ExitInitializationMode", ""),
    )
}

/// `fmi2Terminate`.
///
/// # Safety
/// `c` is NULL or a living instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    call(c, "fmi2Terminate", mask::STEP_COMPLETE, |inst| {
        lifecycle::terminate(inst, "fmi2Terminate")
    })
}

/// `fmi2Reset`: back to the freshly instantiated state (the model's start values, no
/// experiment set up); the logging settings are kept.
///
/// # Safety
/// `c` is NULL or a living instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    call(c, "fmi2Reset", mask::ANY, |inst| {
        lifecycle::reset(inst, "fmi2Reset")
    })
}
