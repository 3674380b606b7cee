//! Inquiry, logging, creation and destruction, initialization, termination and reset.

use super::{call, M};
use crate::fmi::call::{opt_str, slice};
use crate::fmi::lifecycle;
use crate::fmi3::api::{mask, Fmi3};
use crate::fmi3::*;
use emlog_ins_model_description as md;
use std::ffi::{c_char, CStr};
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
        lifecycle::set_debug_logging(inst, loggingOn != fmi3False, categories, nCategories)
    })
}

/// Logs why an instantiation function returns NULL (when there is a logger).
fn refuse(callbacks: &fmi3Callbacks, name: &CStr, function: &str, why: &str) -> fmi3Instance {
    lifecycle::refuse::<Fmi3>(callbacks, name, function, why)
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
        let (name, cname) = lifecycle::instance_name(instanceName);
        let f = "fmi3InstantiateCoSimulation";
        if let Err(why) = lifecycle::check_name(name.as_deref()) {
            return refuse(&callbacks, &cname, f, &why);
        }
        let token = opt_str(instantiationToken);
        if let Err(why) = lifecycle::check_token::<M>(token, "instantiationToken", "token") {
            return refuse(&callbacks, &cname, f, &why);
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
        lifecycle::create::<M, Fmi3>(cname, callbacks, loggingOn != fmi3False, f)
    }))
    .unwrap_or(ptr::null_mut())
}

/// NULL from the instantiation function `function` of another interface type, after
/// logging that this FMU is Co-Simulation only.
///
/// # Safety
/// `instanceName` is NULL or NUL-terminated.
unsafe fn not_co_simulation(
    instanceName: fmi3String,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    function: &str,
) -> fmi3Instance {
    catch_unwind(AssertUnwindSafe(|| {
        let callbacks = fmi3Callbacks {
            instance_environment: instanceEnvironment,
            log_message: logMessage,
        };
        let (_, cname) = lifecycle::instance_name(instanceName);
        refuse(
            &callbacks,
            &cname,
            function,
            "not supported: this FMU is Co-Simulation only (use fmi3InstantiateCoSimulation)",
        )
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
    not_co_simulation(
        instanceName,
        instanceEnvironment,
        logMessage,
        "fmi3InstantiateModelExchange",
    )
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
    not_co_simulation(
        instanceName,
        instanceEnvironment,
        logMessage,
        "fmi3InstantiateScheduledExecution",
    )
}

/// `fmi3FreeInstance`: frees the instance (NULL is accepted and ignored).
///
/// # Safety
/// `instance` is NULL or a living instance, not used afterwards.
#[no_mangle]
pub unsafe extern "C" fn fmi3FreeInstance(instance: fmi3Instance) {
    lifecycle::free::<M, Fmi3>(instance, "fmi3FreeInstance");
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
    let f = "fmi3EnterInitializationMode";
    call(instance, f, mask::INSTANTIATED, |inst| {
        inst.sim.set_experiment(
            (toleranceDefined != fmi3False).then_some(tolerance),
            startTime,
            (stopTimeDefined != fmi3False).then_some(stopTime),
        )?;
        lifecycle::enter_initialization(inst, f)
    })
}

/// `fmi3ExitInitializationMode`: the model checks what was set and gets ready to step (this
/// model: checks the parameters and the held inputs and builds the filter), then Step Mode
/// (there is no Event Mode); on an invalid value, logs it and stays in Initialization Mode.
///
/// # Safety
/// `instance` is NULL or a living instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3ExitInitializationMode(instance: fmi3Instance) -> fmi3Status {
    let f = "fmi3ExitInitializationMode";
    call(instance, f, mask::INITIALIZATION, |inst| {
        lifecycle::exit_initialization(inst, f, ", in Step Mode")
    })
}

/// `fmi3Terminate`.
///
/// # Safety
/// `instance` is NULL or a living instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3Terminate(instance: fmi3Instance) -> fmi3Status {
    call(instance, "fmi3Terminate", mask::STEP_MODE, |inst| {
        lifecycle::terminate(inst, "fmi3Terminate")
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
        lifecycle::reset(inst, "fmi3Reset")
    })
}
