//! Stepping.

use super::call;
use crate::fmi::Refusal;
use crate::fmi3::api::mask;
use crate::fmi3::*;

/// `fmi3DoStep`: integrates from `currentCommunicationPoint` (which must be the FMU's time)
/// by `communicationStepSize` (> 0; not past a defined stop time) with the held inputs, in
/// sub-steps of at most `imu.max_step`, with the Kalman updates that fall in the step; then
/// `*eventHandlingNeeded`, `*terminateSimulation` and `*earlyReturn` are false and
/// `*lastSuccessfulTime` is the new time. The four pointers must not be NULL. A refused step
/// changes nothing and writes none of them.
///
/// # Safety
/// `instance` is NULL or a living instance; the pointers are NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi3DoStep(
    instance: fmi3Instance,
    currentCommunicationPoint: fmi3Float64,
    communicationStepSize: fmi3Float64,
    noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
    eventHandlingNeeded: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
    earlyReturn: *mut fmi3Boolean,
    lastSuccessfulTime: *mut fmi3Float64,
) -> fmi3Status {
    let _ = noSetFMUStatePriorToCurrentPoint; // Changes nothing: states are always savable.
    call(instance, "fmi3DoStep", mask::STEP_MODE, |inst| {
        for (p, name) in [
            (eventHandlingNeeded.is_null(), "eventHandlingNeeded"),
            (terminateSimulation.is_null(), "terminateSimulation"),
            (earlyReturn.is_null(), "earlyReturn"),
            (lastSuccessfulTime.is_null(), "lastSuccessfulTime"),
        ] {
            if p {
                return Err(Refusal::error(format!(
                    "{name} is NULL; the step was not done"
                )));
            }
        }
        inst.sim
            .do_step(currentCommunicationPoint, communicationStepSize)?;
        *eventHandlingNeeded = fmi3False;
        *terminateSimulation = fmi3False;
        *earlyReturn = fmi3False;
        *lastSuccessfulTime = inst.sim.time;
        Ok(())
    })
}

/// `fmi3EnterStepMode`: refused in every state. It leaves Event Mode, which this FMU does not
/// have: `fmi3ExitInitializationMode` enters Step Mode directly.
///
/// # Safety
/// `instance` is NULL or a living instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterStepMode(instance: fmi3Instance) -> fmi3Status {
    call(instance, "fmi3EnterStepMode", mask::ANY, |inst| {
        Err(Refusal::error(format!(
            "not supported: there is no Event Mode to leave (hasEventMode=\"false\"; fmi3ExitInitializationMode enters Step Mode directly); state {} is unchanged",
            inst.phase()
        )))
    })
}
