//! Inquiry, logging, creation and destruction, initialization, termination and reset.

use super::{call, M};
use crate::fmi::call::{opt_str, slice};
use crate::fmi::instance::{log_to, Instance, Sim};
use crate::fmi::machine::FmiState;
use crate::fmi::v3::{mask, Fmi3};
use crate::fmi::{Model, Refusal, Status};
use crate::fmi3::*;
use emlog_ins_model_description::{self as md, LOG_STATUS_ERROR};
use std::ffi::{c_char, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::ptr;

/// `fmi3GetVersion`: `"3.0"`.
///
/// # Safety
/// None (no arguments); `unsafe` only as an FMI export.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetVersion() -> *const c_char {
    fmi3Version.as_ptr()
}

/// `fmi3SetDebugLogging`: enables (`loggingOn`) or disables the listed log categories, or
/// all of them when `nCategories` is 0 (`logAll` stands for all). Errors are logged always.
///
/// # Safety
/// `instance` is NULL or a living instance; `categories` points at `nCategories` strings.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetDebugLogging(
    instance: fmi3Instance,
    loggingOn: fmi3Boolean,
    nCategories: usize,
    categories: *const fmi3String,
) -> fmi3Status {
    call(instance, "fmi3SetDebugLogging", mask::ANY, |inst| {
        let cats = slice(categories, nCategories, "categories[]")?;
        let mut names = Vec::with_capacity(cats.len());
        for (i, &s) in cats.iter().enumerate() {
            names.push(
                opt_str(s).ok_or_else(|| Refusal::error(format!("categories[{i}] is NULL")))?,
            );
        }
        inst.set_debug_logging(loggingOn != fmi3False, &names)
    })
}

/// Logs why an instantiation function returns NULL (when there is a logger).
fn refuse(callbacks: &fmi3Callbacks, name: &CString, function: &str, why: &str) -> fmi3Instance {
    log_to::<Fmi3>(
        callbacks,
        name,
        Status::Error,
        LOG_STATUS_ERROR,
        &format!("{function}: {why}; no instance was created"),
    );
    ptr::null_mut()
}

/// The instance name as a C string (NUL bytes removed; NULL as empty).
unsafe fn name_of(instanceName: fmi3String) -> (Option<String>, CString) {
    let name = opt_str(instanceName);
    let c = CString::new(name.clone().unwrap_or_default().replace('\0', ""))
        .expect("NUL bytes removed");
    (name, c)
}

/// `fmi3InstantiateCoSimulation`: checks the instance name, the instantiation token and the
/// arguments this FMU cannot honour (`eventModeUsed` without an Event Mode; a NULL or unknown
/// `requiredIntermediateVariables[]`), copies the logger and its environment, and returns a
/// new instance in state Instantiated — or NULL, after logging why (when there is a logger:
/// FMI 3.0 allows none, and then nothing is ever logged). `earlyReturnAllowed` changes
/// nothing (the FMU never returns early); `intermediateUpdate` is never called
/// (`providesIntermediateUpdate="false"`); the resource path is not used.
///
/// # Safety
/// The string arguments are NULL or NUL-terminated; `requiredIntermediateVariables` points at
/// `nRequiredIntermediateVariables` value references.
#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    eventModeUsed: fmi3Boolean,
    earlyReturnAllowed: fmi3Boolean,
    requiredIntermediateVariables: *const fmi3ValueReference,
    nRequiredIntermediateVariables: usize,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    intermediateUpdate: fmi3IntermediateUpdateCallback,
) -> fmi3Instance {
    let _ = (
        resourcePath,
        visible,
        earlyReturnAllowed,
        intermediateUpdate,
    );
    catch_unwind(AssertUnwindSafe(|| {
        let callbacks = fmi3Callbacks {
            instance_environment: instanceEnvironment,
            log_message: logMessage,
        };
        let (name, cname) = name_of(instanceName);
        let f = "fmi3InstantiateCoSimulation";
        match name.as_deref() {
            None => return refuse(&callbacks, &cname, f, "instanceName is NULL"),
            Some("") => return refuse(&callbacks, &cname, f, "instanceName is empty"),
            Some(_) => {}
        }
        let expected = M::GUID;
        match opt_str(instantiationToken) {
            None => {
                return refuse(
                    &callbacks,
                    &cname,
                    f,
                    &format!("instantiationToken is NULL (expected {expected})"),
                )
            }
            Some(t) if t != expected => {
                return refuse(
                    &callbacks,
                    &cname,
                    f,
                    &format!("instantiationToken {t:?} does not match this FMU's token {expected} (modelDescription.xml and binary differ)"),
                )
            }
            Some(_) => {}
        }
        if eventModeUsed != fmi3False {
            return refuse(
                &callbacks,
                &cname,
                f,
                "eventModeUsed is true, but this FMU has no Event Mode (hasEventMode=\"false\": its Kalman updates happen inside fmi3DoStep)",
            );
        }
        let required = match slice(
            requiredIntermediateVariables,
            nRequiredIntermediateVariables,
            "requiredIntermediateVariables[]",
        ) {
            Ok(r) => r,
            Err(r) => return refuse(&callbacks, &cname, f, &r.message),
        };
        for &vr in required {
            let known = vr == md::INDEPENDENT_VR
                || md::variables().iter().any(|v| v.value_reference == vr);
            if !known {
                return refuse(
                    &callbacks,
                    &cname,
                    f,
                    &format!("requiredIntermediateVariables[] has the unknown value reference {vr}"),
                );
            }
        }
        let inst = Box::new(Instance::<M, Fmi3>::new(
            cname,
            callbacks,
            loggingOn != fmi3False,
        ));
        inst.event("fmi3InstantiateCoSimulation: instance created (Co-Simulation)");
        Box::into_raw(inst) as fmi3Instance
    }))
    .unwrap_or(ptr::null_mut())
}

/// `fmi3InstantiateModelExchange`: NULL (this FMU is Co-Simulation only), after logging why.
///
/// # Safety
/// The string arguments are NULL or NUL-terminated.
#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateModelExchange(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
) -> fmi3Instance {
    let _ = (instantiationToken, resourcePath, visible, loggingOn);
    catch_unwind(AssertUnwindSafe(|| {
        let callbacks = fmi3Callbacks {
            instance_environment: instanceEnvironment,
            log_message: logMessage,
        };
        let (_, cname) = name_of(instanceName);
        refuse(
            &callbacks,
            &cname,
            "fmi3InstantiateModelExchange",
            "not supported: this FMU is Co-Simulation only (use fmi3InstantiateCoSimulation)",
        )
    }))
    .unwrap_or(ptr::null_mut())
}

/// `fmi3InstantiateScheduledExecution`: NULL (this FMU is Co-Simulation only), after logging
/// why.
///
/// # Safety
/// The string arguments are NULL or NUL-terminated.
#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    clockUpdate: fmi3ClockUpdateCallback,
    lockPreemption: fmi3LockPreemptionCallback,
    unlockPreemption: fmi3UnlockPreemptionCallback,
) -> fmi3Instance {
    let _ = (instantiationToken, resourcePath, visible, loggingOn);
    let _ = (clockUpdate, lockPreemption, unlockPreemption);
    catch_unwind(AssertUnwindSafe(|| {
        let callbacks = fmi3Callbacks {
            instance_environment: instanceEnvironment,
            log_message: logMessage,
        };
        let (_, cname) = name_of(instanceName);
        refuse(
            &callbacks,
            &cname,
            "fmi3InstantiateScheduledExecution",
            "not supported: this FMU is Co-Simulation only (use fmi3InstantiateCoSimulation)",
        )
    }))
    .unwrap_or(ptr::null_mut())
}

/// `fmi3FreeInstance`: frees the instance (NULL is accepted and ignored).
///
/// # Safety
/// `instance` is NULL or a living instance, not used afterwards.
#[no_mangle]
pub unsafe extern "C" fn fmi3FreeInstance(instance: fmi3Instance) {
    let inst = instance as *mut Instance<M, Fmi3>;
    if !Instance::is_valid(inst) {
        return;
    }
    let _ = catch_unwind(AssertUnwindSafe(|| {
        let mut b = Box::from_raw(inst);
        b.event("fmi3FreeInstance: instance freed");
        b.invalidate();
        drop(b);
    }));
}

/// `fmi3EnterInitializationMode`: the start time, and optionally the stop time (a step past
/// it is refused) and the tolerance (unused), checked as `fmi2SetupExperiment` checks them;
/// then Initialization Mode. A refused call changes nothing.
///
/// # Safety
/// `instance` is NULL or a living instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterInitializationMode(
    instance: fmi3Instance,
    toleranceDefined: fmi3Boolean,
    tolerance: fmi3Float64,
    startTime: fmi3Float64,
    stopTimeDefined: fmi3Boolean,
    stopTime: fmi3Float64,
) -> fmi3Status {
    call(
        instance,
        "fmi3EnterInitializationMode",
        mask::INSTANTIATED,
        |inst| {
            let tol_defined = toleranceDefined != fmi3False;
            let stop_defined = stopTimeDefined != fmi3False;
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
            sim.state = FmiState::InitializationMode;
            inst.event("fmi3EnterInitializationMode: in Initialization Mode");
            Ok(())
        },
    )
}

/// `fmi3ExitInitializationMode`: the model checks what was set and gets ready to step (this
/// model: checks the parameters and the held inputs and builds the filter), then Step Mode
/// (there is no Event Mode); on an invalid value, logs it and stays in Initialization Mode.
///
/// # Safety
/// `instance` is NULL or a living instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3ExitInitializationMode(instance: fmi3Instance) -> fmi3Status {
    call(
        instance,
        "fmi3ExitInitializationMode",
        mask::INITIALIZATION,
        |inst| {
            let done = inst.sim.exit_initialization()?;
            inst.event(&format!(
                "fmi3ExitInitializationMode: {done}, time {} s, in Step Mode",
                inst.sim.time
            ));
            Ok(())
        },
    )
}

/// `fmi3Terminate`.
///
/// # Safety
/// `instance` is NULL or a living instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3Terminate(instance: fmi3Instance) -> fmi3Status {
    call(instance, "fmi3Terminate", mask::STEP_MODE, |inst| {
        inst.sim.state = FmiState::Terminated;
        inst.event(&format!("fmi3Terminate: terminated at {} s", inst.sim.time));
        Ok(())
    })
}

/// `fmi3Reset`: back to the freshly instantiated state (the model's start values, no
/// experiment set up); the logging settings are kept.
///
/// # Safety
/// `instance` is NULL or a living instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3Reset(instance: fmi3Instance) -> fmi3Status {
    call(instance, "fmi3Reset", mask::ANY, |inst| {
        inst.sim = Sim::new();
        inst.event("fmi3Reset: back to the instantiated state");
        Ok(())
    })
}
