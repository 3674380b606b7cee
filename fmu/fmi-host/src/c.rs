//! The FMI 2.0 functions as a C host declares them (`fmi2Status` as `int`). They resolve to
//! the FMU crate's `#[no_mangle]` exports, linked in with it.

#![allow(missing_docs)]

use emlog_ins_fmu::fmi2::fmi2CallbackFunctions;
use std::ffi::{c_char, c_int, c_uint, c_void};

/// `fmi2Component`.
pub type Comp = *mut c_void;
/// `fmi2FMUstate`.
pub type State = *mut c_void;
/// `fmi2ValueReference`.
pub type Vr = c_uint;

extern "C" {
    pub fn fmi2Instantiate(
        name: *const c_char,
        ty: c_int,
        guid: *const c_char,
        resources: *const c_char,
        functions: *const fmi2CallbackFunctions,
        visible: c_int,
        logging_on: c_int,
    ) -> Comp;
    pub fn fmi2FreeInstance(c: Comp);
    pub fn fmi2SetDebugLogging(
        c: Comp,
        on: c_int,
        n: usize,
        categories: *const *const c_char,
    ) -> c_int;
    pub fn fmi2SetupExperiment(
        c: Comp,
        tol_defined: c_int,
        tol: f64,
        start: f64,
        stop_defined: c_int,
        stop: f64,
    ) -> c_int;
    pub fn fmi2EnterInitializationMode(c: Comp) -> c_int;
    pub fn fmi2ExitInitializationMode(c: Comp) -> c_int;
    pub fn fmi2Terminate(c: Comp) -> c_int;
    pub fn fmi2Reset(c: Comp) -> c_int;
    pub fn fmi2GetReal(c: Comp, vr: *const Vr, n: usize, v: *mut f64) -> c_int;
    pub fn fmi2GetInteger(c: Comp, vr: *const Vr, n: usize, v: *mut c_int) -> c_int;
    pub fn fmi2GetBoolean(c: Comp, vr: *const Vr, n: usize, v: *mut c_int) -> c_int;
    pub fn fmi2GetString(c: Comp, vr: *const Vr, n: usize, v: *mut *const c_char) -> c_int;
    pub fn fmi2SetReal(c: Comp, vr: *const Vr, n: usize, v: *const f64) -> c_int;
    pub fn fmi2SetInteger(c: Comp, vr: *const Vr, n: usize, v: *const c_int) -> c_int;
    pub fn fmi2SetBoolean(c: Comp, vr: *const Vr, n: usize, v: *const c_int) -> c_int;
    pub fn fmi2SetString(c: Comp, vr: *const Vr, n: usize, v: *const *const c_char) -> c_int;
    pub fn fmi2GetFMUstate(c: Comp, s: *mut State) -> c_int;
    pub fn fmi2SetFMUstate(c: Comp, s: State) -> c_int;
    pub fn fmi2FreeFMUstate(c: Comp, s: *mut State) -> c_int;
    pub fn fmi2SerializedFMUstateSize(c: Comp, s: State, size: *mut usize) -> c_int;
    pub fn fmi2SerializeFMUstate(c: Comp, s: State, buf: *mut c_char, size: usize) -> c_int;
    pub fn fmi2DeSerializeFMUstate(
        c: Comp,
        buf: *const c_char,
        size: usize,
        s: *mut State,
    ) -> c_int;
    pub fn fmi2GetDirectionalDerivative(
        c: Comp,
        unknown: *const Vr,
        n_unknown: usize,
        known: *const Vr,
        n_known: usize,
        dv_known: *const f64,
        dv_unknown: *mut f64,
    ) -> c_int;
    pub fn fmi2SetRealInputDerivatives(
        c: Comp,
        vr: *const Vr,
        n: usize,
        order: *const c_int,
        v: *const f64,
    ) -> c_int;
    pub fn fmi2GetRealOutputDerivatives(
        c: Comp,
        vr: *const Vr,
        n: usize,
        order: *const c_int,
        v: *mut f64,
    ) -> c_int;
    pub fn fmi2DoStep(c: Comp, t: f64, h: f64, no_prior: c_int) -> c_int;
    pub fn fmi2CancelStep(c: Comp) -> c_int;
    pub fn fmi2GetStatus(c: Comp, kind: c_int, v: *mut c_int) -> c_int;
    pub fn fmi2GetRealStatus(c: Comp, kind: c_int, v: *mut f64) -> c_int;
    pub fn fmi2GetIntegerStatus(c: Comp, kind: c_int, v: *mut c_int) -> c_int;
    pub fn fmi2GetBooleanStatus(c: Comp, kind: c_int, v: *mut c_int) -> c_int;
    pub fn fmi2GetStringStatus(c: Comp, kind: c_int, v: *mut *const c_char) -> c_int;
}
