//! Stepping, the status queries, and the functions this FMU does not support.

use super::call;
use crate::fmi::Refusal;
use crate::fmi2::api::mask;
use crate::fmi2::*;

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

/// The status query `function` for a kind with no answer: `value` checked, `fmi2Discard`.
unsafe fn no_status<T>(
    c: fmi2Component,
    function: &'static str,
    s: fmi2StatusKind,
    value: *mut T,
) -> fmi2Status {
    call(c, function, mask::STATUS, |_| {
        if value.is_null() {
            return Err(Refusal::error("value is NULL"));
        }
        Err(unavailable(s, function))
    })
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
    no_status(c, "fmi2GetStatus", s, value)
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
    no_status(c, "fmi2GetIntegerStatus", s, value)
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
    no_status(c, "fmi2GetStringStatus", s, value)
}

/// The refusal of an optional capability this FMU does not have.
fn not_supported(why: &str) -> Result<(), Refusal> {
    Err(Refusal::error(format!("not supported: {why}")))
}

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
        not_supported(
            "this FMU provides no directional derivatives (providesDirectionalDerivative=false)",
        )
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
        not_supported("inputs are held constant over a step (canInterpolateInputs=false)")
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
        |_| not_supported("this FMU provides no output derivatives (maxOutputDerivativeOrder=0)"),
    )
}
