//! The 34 functions of an FMI 2.0 Co-Simulation FMU.
//!
//! Each is a thin shell: argument conversion, then `call` (validity, allowed states,
//! `catch_unwind`, logging) around a method of the instance or its `Sim`.

#![allow(non_snake_case, non_upper_case_globals)]

use crate::fmi2::*;
use crate::instance::{
    call, log_to, mask, slice, slice_mut, FmiState, Instance, Outcome, Refusal, Sim,
};
use crate::state::{deserialize, serialize, Snapshot};
use emlog_ins_model_description::{guid, LOG_STATUS_ERROR};
use std::ffi::{c_char, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::ptr;

/// Reads an optional C string (NULL → `None`; invalid UTF-8 is replaced).
unsafe fn opt_str(s: fmi2String) -> Option<String> {
    if s.is_null() {
        None
    } else {
        Some(CStr::from_ptr(s).to_string_lossy().into_owned())
    }
}

fn ok_event(inst: &Instance, message: &str) {
    inst.log(fmi2Status::fmi2OK, message);
}

// ---------------------------------------------------------------------------------------
// Inquiry and logging.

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

// ---------------------------------------------------------------------------------------
// Creation and destruction.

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
            log_to(
                &callbacks,
                &cname,
                fmi2Status::fmi2Error,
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
        let expected = guid();
        match opt_str(fmuGUID) {
            None => return refuse(format!("fmuGUID is NULL (expected {expected})")),
            Some(g) if g != expected => {
                return refuse(format!(
                    "fmuGUID {g:?} does not match this FMU's GUID {expected} (modelDescription.xml and binary differ)"
                ))
            }
            Some(_) => {}
        }
        let inst = Box::new(Instance::new(cname, callbacks, loggingOn != fmi2False));
        ok_event(&inst, "fmi2Instantiate: instance created (Co-Simulation)");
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
    let inst = c as *mut Instance;
    if !Instance::is_valid(inst) {
        return;
    }
    let _ = catch_unwind(AssertUnwindSafe(|| {
        let mut b = Box::from_raw(inst);
        ok_event(&b, "fmi2FreeInstance: instance freed");
        b.invalidate();
        drop(b);
    }));
}

// ---------------------------------------------------------------------------------------
// Initialization, termination, reset.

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
            ok_event(inst, "fmi2EnterInitializationMode: in Initialization Mode");
            Ok(())
        },
    )
}

/// `fmi2ExitInitializationMode`: checks the parameters and the held inputs and builds the
/// filter; on an invalid value, logs it and stays in Initialization Mode.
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
            inst.sim.exit_initialization()?;
            ok_event(
                inst,
                &format!(
                    "fmi2ExitInitializationMode: filter built, time {} s",
                    inst.sim.time
                ),
            );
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
        ok_event(
            inst,
            &format!("fmi2Terminate: terminated at {} s", inst.sim.time),
        );
        Ok(())
    })
}

/// `fmi2Reset`: back to the freshly instantiated state (default parameters and inputs, no
/// filter, no experiment set up); the logging settings are kept.
///
/// # Safety
/// `c` is NULL or a living instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    call(c, "fmi2Reset", mask::ANY, |inst| {
        inst.sim = Sim::new();
        ok_event(inst, "fmi2Reset: back to the instantiated state");
        Ok(())
    })
}

// ---------------------------------------------------------------------------------------
// Getters and setters.

/// `fmi2GetReal`: inputs, parameters and Real outputs (outputs in Initialization Mode are
/// those of the filter built from the current parameters).
///
/// # Safety
/// `c` is NULL or a living instance; `vr` and `value` point at `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    call(c, "fmi2GetReal", mask::GET, |inst| {
        let vrs = slice(vr, nvr, "vr[]")?;
        let out = slice_mut(value, nvr, "value[]")?;
        inst.sim.get_real_into(vrs, out)?;
        Ok(())
    })
}

/// `fmi2GetInteger`: the Integer outputs (`kf.updates`, `kf.rejected`, `kf.status`).
///
/// # Safety
/// `c` is NULL or a living instance; `vr` and `value` point at `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    call(c, "fmi2GetInteger", mask::GET, |inst| {
        let vrs = slice(vr, nvr, "vr[]")?;
        let out = slice_mut(value, nvr, "value[]")?;
        inst.sim.get_integer_into(vrs, out)?;
        Ok(())
    })
}

/// `fmi2GetBoolean`: `log.valid`.
///
/// # Safety
/// `c` is NULL or a living instance; `vr` and `value` point at `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    call(c, "fmi2GetBoolean", mask::GET, |inst| {
        let vrs = slice(vr, nvr, "vr[]")?;
        let out = slice_mut(value, nvr, "value[]")?;
        out.copy_from_slice(&inst.sim.get_boolean(vrs)?);
        Ok(())
    })
}

/// `fmi2GetString`: there are no String variables (any value reference is refused).
///
/// # Safety
/// `c` is NULL or a living instance; `vr` and `value` point at `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    call(c, "fmi2GetString", mask::GET, |_| {
        let vrs = slice(vr, nvr, "vr[]")?;
        slice_mut(value, nvr, "value[]")?;
        no_string_variables(vrs)
    })
}

fn no_string_variables(vrs: &[fmi2ValueReference]) -> Outcome {
    match vrs.first() {
        Some(vr) => Err(Refusal::error(format!(
            "unknown value reference {vr} (this FMU has no String variables)"
        ))),
        None => Ok(()),
    }
}

/// `fmi2SetReal`: inputs (finite, within `imu.max_gyro`/`imu.max_accel`) at any time before
/// termination; parameters (finite) before `fmi2ExitInitializationMode`. All or nothing: a
/// refused call changes no value.
///
/// # Safety
/// `c` is NULL or a living instance; `vr` and `value` point at `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    call(c, "fmi2SetReal", mask::SET, |inst| {
        let vrs = slice(vr, nvr, "vr[]")?;
        let values = slice(value, nvr, "value[]")?;
        inst.sim.set_real(vrs, values)
    })
}

/// `fmi2SetInteger`: there are no Integer variables that can be set.
///
/// # Safety
/// `c` is NULL or a living instance; `vr` and `value` point at `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    call(c, "fmi2SetInteger", mask::SET, |inst| {
        let vrs = slice(vr, nvr, "vr[]")?;
        slice(value, nvr, "value[]")?;
        inst.sim.set_integer(vrs)
    })
}

/// `fmi2SetBoolean`: `log.valid`.
///
/// # Safety
/// `c` is NULL or a living instance; `vr` and `value` point at `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    call(c, "fmi2SetBoolean", mask::SET, |inst| {
        let vrs = slice(vr, nvr, "vr[]")?;
        let values = slice(value, nvr, "value[]")?;
        inst.sim.set_boolean(vrs, values)
    })
}

/// `fmi2SetString`: there are no String variables (any value reference is refused).
///
/// # Safety
/// `c` is NULL or a living instance; `vr` and `value` point at `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    call(c, "fmi2SetString", mask::SET, |_| {
        let vrs = slice(vr, nvr, "vr[]")?;
        slice(value, nvr, "value[]")?;
        no_string_variables(vrs)
    })
}

// ---------------------------------------------------------------------------------------
// FMU state.

/// Resolves an `fmi2FMUstate` to a living snapshot.
unsafe fn snapshot<'a>(state: fmi2FMUstate) -> Outcome<&'a mut Snapshot> {
    let p = state as *mut Snapshot;
    if state.is_null() {
        Err(Refusal::error("FMUstate is NULL"))
    } else if !Snapshot::is_valid(p) {
        Err(Refusal::error(
            "FMUstate is not a state of this FMU (freed, or never returned by fmi2GetFMUstate/fmi2DeSerializeFMUstate)",
        ))
    } else {
        Ok(&mut *p)
    }
}

/// `fmi2GetFMUstate`: saves the complete simulation state into `*FMUstate` (a new state
/// when `*FMUstate` is NULL, else the given one is overwritten).
///
/// # Safety
/// `c` is NULL or a living instance; `FMUstate` is NULL or points at NULL or a living state.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    call(c, "fmi2GetFMUstate", mask::ANY, |inst| {
        if FMUstate.is_null() {
            return Err(Refusal::error(
                "FMUstate (the pointer to the state) is NULL",
            ));
        }
        if (*FMUstate).is_null() {
            *FMUstate = Box::into_raw(Box::new(Snapshot::new(inst.sim.clone()))) as fmi2FMUstate;
        } else {
            snapshot(*FMUstate)?.sim = inst.sim.clone();
        }
        ok_event(
            inst,
            &format!(
                "fmi2GetFMUstate: state saved (state {}, time {} s)",
                inst.sim.state, inst.sim.time
            ),
        );
        Ok(())
    })
}

/// `fmi2SetFMUstate`: restores a saved state (FMI state, time, parameters, inputs, filter).
///
/// # Safety
/// `c` is NULL or a living instance; `FMUstate` is NULL or a living state.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status {
    call(c, "fmi2SetFMUstate", mask::ANY, |inst| {
        inst.sim = snapshot(FMUstate)?.sim.clone();
        ok_event(
            inst,
            &format!(
                "fmi2SetFMUstate: state restored (state {}, time {} s)",
                inst.sim.state, inst.sim.time
            ),
        );
        Ok(())
    })
}

/// `fmi2FreeFMUstate`: frees `*FMUstate` and sets it to NULL (`*FMUstate` NULL: nothing to do).
///
/// # Safety
/// `c` is NULL or a living instance; `FMUstate` is NULL or points at NULL or a living state.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    call(c, "fmi2FreeFMUstate", mask::ANY, |_| {
        if FMUstate.is_null() {
            return Err(Refusal::error(
                "FMUstate (the pointer to the state) is NULL",
            ));
        }
        if (*FMUstate).is_null() {
            return Ok(());
        }
        let s = snapshot(*FMUstate)? as *mut Snapshot;
        let mut b = Box::from_raw(s);
        b.invalidate();
        drop(b);
        *FMUstate = ptr::null_mut();
        Ok(())
    })
}

/// `fmi2SerializedFMUstateSize`: the number of bytes `fmi2SerializeFMUstate` writes.
///
/// # Safety
/// `c` is NULL or a living instance; `FMUstate` a living state; `size` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    call(c, "fmi2SerializedFMUstateSize", mask::ANY, |_| {
        if size.is_null() {
            return Err(Refusal::error("size is NULL"));
        }
        let s = snapshot(FMUstate)?;
        *size = serialize(&s.sim, guid()).len();
        Ok(())
    })
}

/// `fmi2SerializeFMUstate`: writes a saved state as bytes (magic, format version, GUID,
/// instance fields, the filter, checksum; see the crate docs) into `serializedState`, which
/// must hold at least `fmi2SerializedFMUstateSize` bytes.
///
/// # Safety
/// `c` is NULL or a living instance; `FMUstate` a living state; `serializedState` points at
/// `size` writable bytes.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    call(c, "fmi2SerializeFMUstate", mask::ANY, |_| {
        let s = snapshot(FMUstate)?;
        let bytes = serialize(&s.sim, guid());
        if size < bytes.len() {
            return Err(Refusal::error(format!(
                "size = {size} bytes is too small: the state needs {} bytes (fmi2SerializedFMUstateSize)",
                bytes.len()
            )));
        }
        let out = slice_mut(serializedState as *mut u8, bytes.len(), "serializedState")?;
        out.copy_from_slice(&bytes);
        Ok(())
    })
}

/// `fmi2DeSerializeFMUstate`: checks a byte string (length, magic, version, GUID, checksum,
/// every field) and makes it a saved state in `*FMUstate` (new when NULL, else overwritten);
/// a truncated, corrupted or foreign string is refused and nothing changes. The instance
/// itself is not touched (use `fmi2SetFMUstate`).
///
/// # Safety
/// `c` is NULL or a living instance; `serializedState` points at `size` readable bytes;
/// `FMUstate` is NULL or points at NULL or a living state.
#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    call(c, "fmi2DeSerializeFMUstate", mask::ANY, |inst| {
        if FMUstate.is_null() {
            return Err(Refusal::error(
                "FMUstate (the pointer to the state) is NULL",
            ));
        }
        let bytes = slice(serializedState as *const u8, size, "serializedState")?;
        let sim = deserialize(bytes, guid()).map_err(|why| {
            Refusal::error(format!(
                "the {size}-byte string is refused: {why}; nothing was changed"
            ))
        })?;
        if (*FMUstate).is_null() {
            *FMUstate = Box::into_raw(Box::new(Snapshot::new(sim))) as fmi2FMUstate;
        } else {
            snapshot(*FMUstate)?.sim = sim;
        }
        ok_event(inst, "fmi2DeSerializeFMUstate: state decoded");
        Ok(())
    })
}

// ---------------------------------------------------------------------------------------
// Not supported.

/// `fmi2GetDirectionalDerivative`: not supported (`providesDirectionalDerivative="false"`).
///
/// # Safety
/// `c` is NULL or a living instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    vUnknown_ref: *const fmi2ValueReference,
    nUnknown: usize,
    vKnown_ref: *const fmi2ValueReference,
    nKnown: usize,
    dvKnown: *const fmi2Real,
    dvUnknown: *mut fmi2Real,
) -> fmi2Status {
    let _ = (
        vUnknown_ref,
        nUnknown,
        vKnown_ref,
        nKnown,
        dvKnown,
        dvUnknown,
    );
    call(c, "fmi2GetDirectionalDerivative", mask::GET, |_| {
        Err(Refusal::error(
            "not supported: this FMU provides no directional derivatives (providesDirectionalDerivative=false)",
        ))
    })
}

/// `fmi2SetRealInputDerivatives`: not supported (`canInterpolateInputs="false"`).
///
/// # Safety
/// `c` is NULL or a living instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *const fmi2Real,
) -> fmi2Status {
    let _ = (vr, nvr, order, value);
    call(c, "fmi2SetRealInputDerivatives", mask::SET, |_| {
        Err(Refusal::error(
            "not supported: inputs are held constant over a step (canInterpolateInputs=false)",
        ))
    })
}

/// `fmi2GetRealOutputDerivatives`: not supported (`maxOutputDerivativeOrder` = 0).
///
/// # Safety
/// `c` is NULL or a living instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *mut fmi2Real,
) -> fmi2Status {
    let _ = (vr, nvr, order, value);
    call(
        c,
        "fmi2GetRealOutputDerivatives",
        mask::OUTPUT_DERIVATIVES,
        |_| {
            Err(Refusal::error(
            "not supported: this FMU provides no output derivatives (maxOutputDerivativeOrder=0)",
        ))
        },
    )
}

// ---------------------------------------------------------------------------------------
// Stepping.

/// `fmi2DoStep`: integrates from `currentCommunicationPoint` (which must be the FMU's time)
/// by `communicationStepSize` (> 0; not past a defined stop time) with the held inputs, in
/// sub-steps of at most `imu.max_step`, with the Kalman updates that fall in the step. A
/// refused step changes nothing.
///
/// # Safety
/// `c` is NULL or a living instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    let _ = noSetFMUStatePriorToCurrentPoint; // Changes nothing: states are always savable.
    call(c, "fmi2DoStep", mask::STEP_COMPLETE, |inst| {
        inst.sim
            .do_step(currentCommunicationPoint, communicationStepSize)
    })
}

/// `fmi2CancelStep`: not supported (`fmi2DoStep` is synchronous; there is never a step in
/// progress).
///
/// # Safety
/// `c` is NULL or a living instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    call(c, "fmi2CancelStep", mask::ANY, |inst| {
        Err(Refusal::error(format!(
            "not supported: fmi2DoStep is synchronous, there is no step in progress to cancel (state {})",
            inst.sim.state
        )))
    })
}

// ---------------------------------------------------------------------------------------
// Status.

fn kind_name(kind: fmi2StatusKind) -> String {
    match kind {
        fmi2DoStepStatus => "fmi2DoStepStatus".into(),
        fmi2PendingStatus => "fmi2PendingStatus".into(),
        fmi2LastSuccessfulTime => "fmi2LastSuccessfulTime".into(),
        fmi2Terminated => "fmi2Terminated".into(),
        k => format!("status kind {k}"),
    }
}

fn unavailable(kind: fmi2StatusKind, function: &str) -> Refusal {
    Refusal::discard(format!(
        "{} is not available from {function} (fmi2DoStep is synchronous and never returns fmi2Pending)",
        kind_name(kind)
    ))
}

/// `fmi2GetStatus`: no status kind applies (nothing is ever pending): `fmi2Discard`.
///
/// # Safety
/// `c` is NULL or a living instance; `value` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Status,
) -> fmi2Status {
    call(c, "fmi2GetStatus", mask::STATUS, |_| {
        if value.is_null() {
            return Err(Refusal::error("value is NULL"));
        }
        Err(unavailable(s, "fmi2GetStatus"))
    })
}

/// `fmi2GetRealStatus`: `fmi2LastSuccessfulTime` gives the time; other kinds `fmi2Discard`.
///
/// # Safety
/// `c` is NULL or a living instance; `value` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    call(c, "fmi2GetRealStatus", mask::STATUS, |inst| {
        if value.is_null() {
            return Err(Refusal::error("value is NULL"));
        }
        if s != fmi2LastSuccessfulTime {
            return Err(unavailable(s, "fmi2GetRealStatus"));
        }
        *value = inst.sim.time;
        Ok(())
    })
}

/// `fmi2GetIntegerStatus`: FMI 2.0 defines no Integer status: `fmi2Discard`.
///
/// # Safety
/// `c` is NULL or a living instance; `value` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    call(c, "fmi2GetIntegerStatus", mask::STATUS, |_| {
        if value.is_null() {
            return Err(Refusal::error("value is NULL"));
        }
        Err(unavailable(s, "fmi2GetIntegerStatus"))
    })
}

/// `fmi2GetBooleanStatus`: `fmi2Terminated` is false (the FMU never asks to stop); other
/// kinds `fmi2Discard`.
///
/// # Safety
/// `c` is NULL or a living instance; `value` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    call(c, "fmi2GetBooleanStatus", mask::STATUS, |_| {
        if value.is_null() {
            return Err(Refusal::error("value is NULL"));
        }
        if s != fmi2Terminated {
            return Err(unavailable(s, "fmi2GetBooleanStatus"));
        }
        *value = fmi2False;
        Ok(())
    })
}

/// `fmi2GetStringStatus`: nothing is ever pending: `fmi2Discard`.
///
/// # Safety
/// `c` is NULL or a living instance; `value` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    call(c, "fmi2GetStringStatus", mask::STATUS, |_| {
        if value.is_null() {
            return Err(Refusal::error("value is NULL"));
        }
        Err(unavailable(s, "fmi2GetStringStatus"))
    })
}
