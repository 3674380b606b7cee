//! The FMI 3.0 functions a test or fuzz host calls, as a C host declares them (`fmi3Status`
//! as `int`, `fmi3Boolean` as its byte). They resolve to the FMU crate's `#[no_mangle]`
//! exports, linked in with it.

#![allow(missing_docs)]

use emlog_ins_fmu::fmi3::fmi3LogMessageCallback;
use std::ffi::{c_char, c_int, c_void};

/// `fmi3Instance`.
pub type Inst = *mut c_void;
/// `fmi3FMUState`.
pub type State = *mut c_void;
/// `fmi3ValueReference`.
pub type Vr = u32;

extern "C" {
    pub fn fmi3InstantiateCoSimulation(
        name: *const c_char,
        token: *const c_char,
        resources: *const c_char,
        visible: u8,
        logging_on: u8,
        event_mode_used: u8,
        early_return_allowed: u8,
        required: *const Vr,
        n_required: usize,
        env: *mut c_void,
        log: fmi3LogMessageCallback,
        intermediate: Option<unsafe extern "C" fn()>,
    ) -> Inst;
    pub fn fmi3FreeInstance(c: Inst);
    pub fn fmi3SetDebugLogging(c: Inst, on: u8, n: usize, cats: *const *const c_char) -> c_int;
    pub fn fmi3EnterInitializationMode(
        c: Inst,
        tol_defined: u8,
        tol: f64,
        start: f64,
        stop_defined: u8,
        stop: f64,
    ) -> c_int;
    pub fn fmi3ExitInitializationMode(c: Inst) -> c_int;
    pub fn fmi3EnterEventMode(c: Inst) -> c_int;
    pub fn fmi3EnterStepMode(c: Inst) -> c_int;
    pub fn fmi3Terminate(c: Inst) -> c_int;
    pub fn fmi3Reset(c: Inst) -> c_int;
    pub fn fmi3GetFloat64(c: Inst, vr: *const Vr, n: usize, v: *mut f64, nv: usize) -> c_int;
    pub fn fmi3SetFloat64(c: Inst, vr: *const Vr, n: usize, v: *const f64, nv: usize) -> c_int;
    pub fn fmi3GetInt32(c: Inst, vr: *const Vr, n: usize, v: *mut i32, nv: usize) -> c_int;
    pub fn fmi3SetInt32(c: Inst, vr: *const Vr, n: usize, v: *const i32, nv: usize) -> c_int;
    pub fn fmi3GetBoolean(c: Inst, vr: *const Vr, n: usize, v: *mut u8, nv: usize) -> c_int;
    pub fn fmi3SetBoolean(c: Inst, vr: *const Vr, n: usize, v: *const u8, nv: usize) -> c_int;
    pub fn fmi3GetFloat32(c: Inst, vr: *const Vr, n: usize, v: *mut f32, nv: usize) -> c_int;
    pub fn fmi3GetUInt64(c: Inst, vr: *const Vr, n: usize, v: *mut u64, nv: usize) -> c_int;
    pub fn fmi3DoStep(
        c: Inst,
        t: f64,
        h: f64,
        no_prior: u8,
        event: *mut u8,
        terminate: *mut u8,
        early: *mut u8,
        last: *mut f64,
    ) -> c_int;
    pub fn fmi3GetFMUState(c: Inst, s: *mut State) -> c_int;
    pub fn fmi3SetFMUState(c: Inst, s: State) -> c_int;
    pub fn fmi3FreeFMUState(c: Inst, s: *mut State) -> c_int;
    pub fn fmi3SerializedFMUStateSize(c: Inst, s: State, size: *mut usize) -> c_int;
    pub fn fmi3SerializeFMUState(c: Inst, s: State, buf: *mut u8, size: usize) -> c_int;
    pub fn fmi3DeserializeFMUState(c: Inst, buf: *const u8, size: usize, s: *mut State) -> c_int;
}
