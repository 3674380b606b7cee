//! Inquiry, logging, creation and destruction, initialization, termination and reset.

use super::call;
use super::M;
use crate::fmi::call::{opt_str, slice};
use crate::fmi::instance::{log_to, Instance, Sim};
use crate::fmi::machine::FmiState;
use crate::fmi::v2::{mask, Fmi2};
use crate::fmi::{Model, Refusal, Status};
use crate::fmi2::*;
use emlog_ins_model_description::LOG_STATUS_ERROR;
use std::ffi::{c_char, CString};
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
        let cats = slice(categories, nCategories, "categories[]")?;
        let mut names = Vec::with_capacity(cats.len());
        for (i, &s) in cats.iter().enumerate() {
            names.push(
                opt_str(s).ok_or_else(|| Refusal::error(format!("categories[{i}] is NULL")))?,
            );
        }
        inst.set_debug_logging(loggingOn != fmi2False, &names)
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
        let name = opt_str(instanceName);
        let cname = CString::new(name.clone().unwrap_or_default().replace('\0', ""))
            .expect("NUL bytes removed");
        let refuse = |why: String| {
            log_to::<Fmi2>(
                &callbacks,
                &cname,
                Status::Error,
                LOG_STATUS_ERROR,
                &format!("fmi2Instantiate: {why}; no instance was created"),
            );
            ptr::null_mut()
        };
        match name.as_deref() {
            None => return refuse("instanceName is NULL".into()),
            Some("") => return refuse("instanceName is empty".into()),
            Some(_) => {}
        }
        if fmuType != fmi2CoSimulation {
            return refuse(format!(
                "fmuType {fmuType} is not supported: this FMU is Co-Simulation only (fmi2CoSimulation = {fmi2CoSimulation})"
            ));
        }
        let expected = M::GUID;
        match opt_str(fmuGUID) {
            None => return refuse(format!("fmuGUID is NULL (expected {expected})")),
            Some(g) if g != expected => {
                return refuse(format!(
                    "fmuGUID {g:?} does not match this FMU's GUID {expected} (modelDescription.xml and binary differ)"
                ))
            }
            Some(_) => {}
        }
        let inst = Box::new(Instance::<M, Fmi2>::new(cname, callbacks, loggingOn != fmi2False));
        inst.event("fmi2Instantiate: instance created (Co-Simulation)");
        Box::into_raw(inst) as fmi2Component
    }))
    .unwrap_or(ptr::null_mut())
}

/// `fmi2FreeInstance`: frees the instance (NULL is accepted and ignored).
///
/// # Safety
/// `c` is NULL or a living instance, not used afterwards.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    let inst = c as *mut Instance<M, Fmi2>;
    if !Instance::is_valid(inst) {
        return;
    }
    let _ = catch_unwind(AssertUnwindSafe(|| {
        let mut b = Box::from_raw(inst);
        b.event("fmi2FreeInstance: instance freed");
        b.invalidate();
        drop(b);
    }));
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
        let tol_defined = toleranceDefined != fmi2False;
        let stop_defined = stopTimeDefined != fmi2False;
        if !startTime.is_finite() {
            return Err(Refusal::error(format!(
                "startTime = {startTime} s is not finite"
            )));
        }
        if stop_defined && !(stopTime.is_finite() && stopTime >= startTime) {
            return Err(Refusal::error(format!(
                "stopTime = {stopTime} s is not finite and at or after startTime = {startTime} s"
            )));
        }
        if tol_defined && !(tolerance.is_finite() && tolerance > 0.0) {
            return Err(Refusal::error(format!(
                "tolerance = {tolerance} is not finite and positive"
            )));
        }
        let sim = &mut inst.sim;
        sim.start_time = startTime;
        sim.time = startTime;
        sim.stop_time = stop_defined.then_some(stopTime);
        sim.tolerance = tol_defined.then_some(tolerance);
        Ok(())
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
        |inst| {
            inst.sim.state = FmiState::InitializationMode;
            inst.sim.time = inst.sim.start_time;
            inst.event("fmi2EnterInitializationMode: in Initialization Mode");
            Ok(())
        },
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
        |inst| {
            let done = inst.sim.exit_initialization()?;
            inst.event(&format!(
                "fmi2ExitInitializationMode: {done}, time {} s",
                inst.sim.time
            ));
            Ok(())
        },
    )
}

/// `fmi2Terminate`.
///
/// # Safety
/// `c` is NULL or a living instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    call(c, "fmi2Terminate", mask::STEP_COMPLETE, |inst| {
        inst.sim.state = FmiState::Terminated;
        inst.event(&format!("fmi2Terminate: terminated at {} s", inst.sim.time));
        Ok(())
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
        inst.sim = Sim::new();
        inst.event("fmi2Reset: back to the instantiated state");
        Ok(())
    })
}
