//! `fmi2Get*` and `fmi2Set*`: the arrays checked here, the values by the model.

use super::call;
use crate::fmi::call::{slice, slice_mut};
use crate::fmi::Model;
use crate::fmi2::api::mask;
use crate::fmi2::*;

/// `fmi2GetReal`: Real inputs (IMU, log, position fix, lateral log speed), parameters and
/// outputs (outputs in Initialization Mode are those of the filter built from the current
/// parameters).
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
        inst.sim.model.get_real(inst.phase(), vrs, out)
    })
}

/// `fmi2GetInteger`: the Integer parameters (`imu.input`, `input.policy`, `kf.max_rejections`,
/// `kf.reacquire_rejections`) and outputs (`kf.status` and the `kf.*` counters).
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
        inst.sim.model.get_integer(inst.phase(), vrs, out)
    })
}

/// `fmi2GetBoolean`: the Boolean inputs `log.valid`, `fix.valid`, `log.lateral_valid`, the
/// Boolean parameters (`init.heading_unknown`) and outputs (`kf.aligned`).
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
        inst.sim.model.get_boolean(inst.phase(), vrs, out)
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
    call(c, "fmi2GetString", mask::GET, |inst| {
        let vrs = slice(vr, nvr, "vr[]")?;
        let out = slice_mut(value, nvr, "value[]")?;
        inst.sim.model.get_string(inst.phase(), vrs, out)
    })
}

/// `fmi2SetReal`: inputs (finite, within `imu.max_gyro`/`imu.max_accel`) at any time before
/// termination; parameters (finite) before `fmi2ExitInitializationMode`, the tunable ones also
/// between steps. All or nothing: a refused call changes no value.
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
        inst.sim.model.set_real(inst.phase(), vrs, values)
    })
}

/// `fmi2SetInteger`: the Integer parameters, as the Real ones (outputs cannot be set).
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
        let values = slice(value, nvr, "value[]")?;
        inst.sim.model.set_integer(inst.phase(), vrs, values)
    })
}

/// `fmi2SetBoolean`: the Boolean inputs `log.valid`, `fix.valid`, `log.lateral_valid`, and
/// the Boolean parameters (`init.heading_unknown`) as the Real ones (outputs cannot be set).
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
        inst.sim.model.set_boolean(inst.phase(), vrs, values)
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
    call(c, "fmi2SetString", mask::SET, |inst| {
        let vrs = slice(vr, nvr, "vr[]")?;
        let values = slice(value, nvr, "value[]")?;
        inst.sim.model.set_string(inst.phase(), vrs, values)
    })
}
