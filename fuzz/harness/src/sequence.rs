//! Arbitrary FMI call sequences: the input is a program of opcode bytes, each followed by
//! its arguments (value references, counts, doubles, flags, state slots), run on one
//! instance that is freed at the end.
//!
//! After every call: the status is an `fmi2Status` (0…5); the logger saw no contract
//! violation (non-NULL category, format `"%s"`, no caught panic); a call that did not return
//! `fmi2OK` (or, for `fmi2DoStep`, its long-step `fmi2Warning`: the step was done) left the instance's serialized state exactly as before, and an `fmi2Error` was
//! logged; Real outputs read with `fmi2OK` are finite.
//!
//! Shared by the fuzz target `fmi_call_sequence` and `fmu/tests/properties.rs`.

use crate::input::{allow_nonfinite, or_null, or_null_mut, step_size, Input};
use emlog_ins_fmi_host::{c, header, snapshot_bytes, status, value_references, vr, with_checksum};
use emlog_ins_fmi_host::{callbacks, FmiState, Fmu, Log, DISCARD, ERROR, GUID, OK, WARNING};
use emlog_ins_fmi_host::{log_category_names, real_outputs};
use emlog_ins_model_description::INPUT_NAMES;
use std::collections::HashSet;
use std::ffi::{c_char, c_int, c_uint, CString};
use std::ptr;

/// Largest communication step the harness passes to `fmi2DoStep` among those the core
/// accepts (larger ones are folded, see [`step_size`]).
pub const MAX_H: f64 = 10.0;

/// Number of `fmi2FMUstate` slots the program can use.
pub const SLOTS: usize = 4;

/// Largest `nvr` of the getters and setters.
pub const MAX_NVR: usize = 8;

/// The opcodes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Op {
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    SetReal,
    GetReal,
    SetInteger,
    GetInteger,
    SetBoolean,
    GetBoolean,
    SetString,
    GetString,
    DoStep,
    GetFMUstate,
    SetFMUstate,
    FreeFMUstate,
    Serialize,
    DeSerialize,
    Terminate,
    Reset,
    CancelStep,
    GetStatus,
    SetDebugLogging,
    Unsupported,
    /// A plausible sample (all inputs in range) and a step of 0.02 s from the FMU's time, so
    /// that random programs get the filter running.
    PlausibleStep,
}

const OPS: [Op; 24] = [
    Op::SetupExperiment,
    Op::EnterInitializationMode,
    Op::ExitInitializationMode,
    Op::SetReal,
    Op::GetReal,
    Op::SetInteger,
    Op::GetInteger,
    Op::SetBoolean,
    Op::GetBoolean,
    Op::SetString,
    Op::GetString,
    Op::DoStep,
    Op::GetFMUstate,
    Op::SetFMUstate,
    Op::FreeFMUstate,
    Op::Serialize,
    Op::DeSerialize,
    Op::Terminate,
    Op::Reset,
    Op::CancelStep,
    Op::GetStatus,
    Op::SetDebugLogging,
    Op::Unsupported,
    Op::PlausibleStep,
];

/// What a program did.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Counts {
    /// FMI calls checked.
    pub calls: usize,
    /// Calls that returned `fmi2OK`.
    pub ok: usize,
    /// Successful `fmi2DoStep`s.
    pub steps: usize,
    /// Opcodes run (distinct).
    pub ops: HashSet<&'static str>,
}

struct Machine<'a> {
    input: Input<'a>,
    fmu: Fmu,
    slots: [c::State; SLOTS],
    blobs: Vec<Vec<u8>>,
    vrs: Vec<c_uint>,
    outputs: HashSet<c_uint>,
    finite_expected: bool,
    counts: Counts,
    names: Vec<CString>,
}

/// Runs the program in `data` (see the module docs) and returns what it did.
pub fn run(data: &[u8]) -> Counts {
    let mut input = Input::new(data);
    let flags = input.byte();
    if flags & 0x80 != 0 {
        check_bad_instantiations();
    }
    let fmu = Fmu::with_logging("sequence", flags & 1 != 0);
    let outputs = real_outputs().into_iter().collect();
    let mut m = Machine {
        input,
        blobs: vec![fmu.state_bytes()],
        fmu,
        slots: [ptr::null_mut(); SLOTS],
        vrs: value_references(),
        outputs,
        finite_expected: true,
        counts: Counts::default(),
        names: log_category_names(&["noSuchCategory", ""]),
    };
    while !m.input.is_empty() {
        let op = OPS[usize::from(m.input.byte()) % OPS.len()];
        m.step(op);
    }
    for k in 0..SLOTS {
        let slot: *mut c::State = &mut m.slots[k];
        let s = m.call("fmi2FreeFMUstate", |c| unsafe {
            c::fmi2FreeFMUstate(c, slot)
        });
        assert_eq!(s, OK);
        assert!(m.slots[k].is_null());
    }
    std::mem::take(&mut m.counts)
}

/// `fmi2Instantiate` with bad arguments returns NULL (and does not crash).
fn check_bad_instantiations() {
    let log = Log::default();
    let cb = callbacks(&log);
    let mut no_logger = cb;
    no_logger.logger = None;
    let guid = CString::new(GUID).expect("no NUL");
    let name = c"bad".as_ptr();
    let res = c"file:///tmp".as_ptr();
    let (good, bad): (*const _, *const _) = (&cb, &no_logger);
    let other = c"{00000000-0000-0000-0000-000000000000}".as_ptr();
    // SAFETY: NULL or valid strings and callbacks.
    unsafe {
        for (n, ty, g, f) in [
            (ptr::null(), 1, guid.as_ptr(), good),
            (c"".as_ptr(), 1, guid.as_ptr(), good),
            (name, 0, guid.as_ptr(), good),
            (name, 7, guid.as_ptr(), good),
            (name, 1, ptr::null(), good),
            (name, 1, other, good),
            (name, 1, guid.as_ptr(), bad),
            (name, 1, guid.as_ptr(), ptr::null()),
        ] {
            let comp = c::fmi2Instantiate(n, ty, g, res, f, 0, 1);
            assert!(comp.is_null(), "a bad fmi2Instantiate returned an instance");
        }
    }
    log.assert_clean("bad fmi2Instantiate");
}

impl Machine<'_> {
    /// Calls `f` on the instance and checks the outcome (see the module docs).
    fn call(&mut self, name: &'static str, f: impl FnOnce(c::Comp) -> c_int) -> c_int {
        let before = self.fmu.state_bytes();
        let errors = self.fmu.log.error_count();
        let s = status(name, f(self.fmu.c));
        // fmi2DoStep's warning (a step longer than 0.1 s while the held IMU inputs change, given
        // once per instance): the step was done, as with OK.
        let s = if s == WARNING && name == "fmi2DoStep" {
            OK
        } else {
            s
        };
        self.fmu.log.assert_clean(name);
        self.counts.calls += 1;
        // fmi2Warning (1): done, with a remark (a substituted input, a long step).
        if s == OK || s == 1 {
            self.counts.ok += 1;
        } else {
            if s == ERROR {
                assert!(
                    self.fmu.log.error_count() > errors,
                    "{name} returned fmi2Error without logging an error"
                );
            } else {
                assert_eq!(
                    s, DISCARD,
                    "{name}: only fmi2OK, fmi2Warning, fmi2Discard and fmi2Error"
                );
            }
            assert!(
                self.fmu.state_bytes() == before,
                "{name} refused ({s}) but changed the instance"
            );
        }
        s
    }

    fn slot(&mut self) -> usize {
        usize::from(self.input.byte()) % SLOTS
    }

    /// `nvr` and the value references; `null` when the program asks for a NULL `vr[]`.
    fn references(&mut self) -> (Vec<c_uint>, bool, bool) {
        let r = self.input.references(&self.vrs, MAX_NVR);
        let (null_vr, null_v) = (r.null_vr(), r.null_values());
        (r.vrs, null_vr, null_v)
    }

    /// The FMU's FMI state and time, from its serialized state.
    fn now(&self) -> (FmiState, f64) {
        header(&self.fmu.state_bytes())
    }

    fn check_outputs(&self, vrs: &[c_uint], values: &[f64]) {
        if !self.finite_expected || allow_nonfinite() {
            return;
        }
        for (r, x) in vrs.iter().zip(values) {
            if self.outputs.contains(r) {
                assert!(x.is_finite(), "output vr {r} = {x} read with fmi2OK");
            }
        }
    }

    fn step(&mut self, op: Op) {
        self.counts.ops.insert(op_name(op));
        match op {
            Op::SetupExperiment => {
                let (flags, tol, start, stop) = self.input.experiment();
                self.call("fmi2SetupExperiment", |c| unsafe {
                    c::fmi2SetupExperiment(
                        c,
                        c_int::from(flags & 1),
                        tol,
                        start,
                        c_int::from(flags & 2),
                        stop,
                    )
                });
            }
            Op::EnterInitializationMode => {
                self.call("fmi2EnterInitializationMode", |c| unsafe {
                    c::fmi2EnterInitializationMode(c)
                });
            }
            Op::ExitInitializationMode => {
                self.call("fmi2ExitInitializationMode", |c| unsafe {
                    c::fmi2ExitInitializationMode(c)
                });
            }
            Op::SetReal => {
                let (vrs, null_vr, null_v) = self.references();
                let values: Vec<f64> = vrs.iter().map(|_| self.input.double()).collect();
                self.call("fmi2SetReal", |c| unsafe {
                    c::fmi2SetReal(
                        c,
                        or_null(&vrs, null_vr),
                        vrs.len(),
                        or_null(&values, null_v),
                    )
                });
            }
            Op::GetReal => {
                let (vrs, null_vr, null_v) = self.references();
                let mut values = vec![f64::NAN; vrs.len()];
                let s = self.call("fmi2GetReal", |c| unsafe {
                    c::fmi2GetReal(
                        c,
                        or_null(&vrs, null_vr),
                        vrs.len(),
                        or_null_mut(&mut values, null_v),
                    )
                });
                if s == OK {
                    self.check_outputs(&vrs, &values);
                }
            }
            Op::SetInteger => {
                let (vrs, null_vr, null_v) = self.references();
                let values: Vec<c_int> = vrs.iter().map(|_| self.input.i32()).collect();
                self.call("fmi2SetInteger", |c| unsafe {
                    c::fmi2SetInteger(
                        c,
                        or_null(&vrs, null_vr),
                        vrs.len(),
                        or_null(&values, null_v),
                    )
                });
            }
            Op::GetInteger => {
                let (vrs, null_vr, null_v) = self.references();
                let mut values = vec![-1; vrs.len()];
                let s = self.call("fmi2GetInteger", |c| unsafe {
                    c::fmi2GetInteger(
                        c,
                        or_null(&vrs, null_vr),
                        vrs.len(),
                        or_null_mut(&mut values, null_v),
                    )
                });
                if s == OK {
                    // The Integer outputs are counters and codes (the Integer parameters
                    // hold what was set).
                    let outputs = emlog_ins_fmi_host::integer_outputs();
                    assert!(
                        vrs.iter()
                            .zip(&values)
                            .all(|(r, &v)| v >= 0 || !outputs.contains(r)),
                        "negative counter {values:?}"
                    );
                }
            }
            Op::SetBoolean => {
                let (vrs, null_vr, null_v) = self.references();
                let values: Vec<c_int> = vrs
                    .iter()
                    .map(|_| match self.input.byte() % 4 {
                        0 => 0,
                        1 => 1,
                        _ => self.input.i32(),
                    })
                    .collect();
                self.call("fmi2SetBoolean", |c| unsafe {
                    c::fmi2SetBoolean(
                        c,
                        or_null(&vrs, null_vr),
                        vrs.len(),
                        or_null(&values, null_v),
                    )
                });
            }
            Op::GetBoolean => {
                let (vrs, null_vr, null_v) = self.references();
                let mut values = vec![-1; vrs.len()];
                let s = self.call("fmi2GetBoolean", |c| unsafe {
                    c::fmi2GetBoolean(
                        c,
                        or_null(&vrs, null_vr),
                        vrs.len(),
                        or_null_mut(&mut values, null_v),
                    )
                });
                if s == OK {
                    assert!(values.iter().all(|&v| v == 0 || v == 1), "{values:?}");
                }
            }
            Op::SetString => {
                let (vrs, null_vr, null_v) = self.references();
                let values: Vec<*const c_char> = vrs.iter().map(|_| c"x".as_ptr()).collect();
                let s = self.call("fmi2SetString", |c| unsafe {
                    c::fmi2SetString(
                        c,
                        or_null(&vrs, null_vr),
                        vrs.len(),
                        or_null(&values, null_v),
                    )
                });
                assert!(s != OK || vrs.is_empty(), "there are no String variables");
            }
            Op::GetString => {
                let (vrs, null_vr, null_v) = self.references();
                let mut values: Vec<*const c_char> = vec![ptr::null(); vrs.len()];
                let s = self.call("fmi2GetString", |c| unsafe {
                    c::fmi2GetString(
                        c,
                        or_null(&vrs, null_vr),
                        vrs.len(),
                        or_null_mut(&mut values, null_v),
                    )
                });
                assert!(s != OK || vrs.is_empty(), "there are no String variables");
            }
            Op::DoStep => {
                let b = self.input.byte();
                let tc = if b < 0xC0 {
                    self.now().1
                } else {
                    self.input.double()
                };
                let h = step_size(self.input.double(), MAX_H);
                let no_prior = c_int::from(self.input.byte() & 1);
                let s = self.call("fmi2DoStep", |c| unsafe {
                    c::fmi2DoStep(c, tc, h, no_prior)
                });
                if s == OK {
                    self.counts.steps += 1;
                }
            }
            Op::PlausibleStep => {
                let vrs: Vec<c_uint> = INPUT_NAMES.iter().map(|n| vr(n)).collect();
                let v = self.input.plausible_inputs(vrs.len());
                self.call("fmi2SetReal", |c| unsafe {
                    c::fmi2SetReal(c, vrs.as_ptr(), vrs.len(), v.as_ptr())
                });
                let tc = self.now().1;
                let s = self.call("fmi2DoStep", |c| unsafe { c::fmi2DoStep(c, tc, 0.02, 1) });
                if s == OK {
                    self.counts.steps += 1;
                }
            }
            Op::GetFMUstate => {
                let k = self.slot();
                let null = self.input.byte() == 0xFF;
                let slot: *mut c::State = if null {
                    ptr::null_mut()
                } else {
                    &mut self.slots[k]
                };
                let s = self.call("fmi2GetFMUstate", |c| unsafe {
                    c::fmi2GetFMUstate(c, slot)
                });
                if s == OK {
                    assert!(!self.slots[k].is_null());
                }
            }
            Op::SetFMUstate => {
                let k = self.slot();
                let st = self.slots[k];
                let expected = if st.is_null() {
                    None
                } else {
                    // SAFETY: a live state of this instance.
                    Some(unsafe { snapshot_bytes(self.fmu.c, st) })
                };
                let s = self.call("fmi2SetFMUstate", |c| unsafe { c::fmi2SetFMUstate(c, st) });
                match expected {
                    None => assert_eq!(s, ERROR, "a NULL FMUstate is refused"),
                    Some(b) => {
                        assert_eq!(s, OK, "a live FMUstate is restored");
                        assert!(self.fmu.state_bytes() == b, "restored state differs");
                    }
                }
            }
            Op::FreeFMUstate => {
                let k = self.slot();
                let null = self.input.byte() == 0xFF;
                let slot: *mut c::State = if null {
                    ptr::null_mut()
                } else {
                    &mut self.slots[k]
                };
                let s = self.call("fmi2FreeFMUstate", |c| unsafe {
                    c::fmi2FreeFMUstate(c, slot)
                });
                if s == OK {
                    assert!(self.slots[k].is_null());
                }
            }
            Op::Serialize => {
                let k = self.slot();
                let st = self.slots[k];
                let short = self.input.byte() & 3 == 0;
                let mut n = 0usize;
                let s = self.call("fmi2SerializedFMUstateSize", |c| unsafe {
                    c::fmi2SerializedFMUstateSize(c, st, &mut n)
                });
                if s != OK {
                    assert!(st.is_null());
                    return;
                }
                let len = if short { n - 1 } else { n };
                // One guard byte past the announced length must stay untouched.
                let mut buf = vec![0xA5u8; len + 1];
                let s = self.call("fmi2SerializeFMUstate", |c| unsafe {
                    c::fmi2SerializeFMUstate(c, st, buf.as_mut_ptr().cast::<c_char>(), len)
                });
                assert_eq!(
                    buf[len], 0xA5,
                    "fmi2SerializeFMUstate wrote past its buffer"
                );
                if short {
                    assert_eq!(s, ERROR, "a too small buffer is refused");
                    assert!(buf.iter().all(|&b| b == 0xA5), "a refused call wrote");
                } else {
                    assert_eq!(s, OK);
                    buf.truncate(len);
                    if self.blobs.len() < 8 {
                        self.blobs.push(buf);
                    } else {
                        let i = usize::from(self.input.byte()) % self.blobs.len();
                        self.blobs[i] = buf;
                    }
                }
            }
            Op::DeSerialize => {
                let k = self.slot();
                let how = self.input.byte();
                let mut blob = self.input.blob(how, &self.blobs);
                for _ in 0..(how >> 4) & 3 {
                    if blob.is_empty() {
                        break;
                    }
                    let at = usize::from(u16::from_le_bytes(self.input.array())) % blob.len();
                    blob[at] ^= self.input.byte() | 1;
                }
                if how & 0x40 != 0 {
                    if let Some(b) = with_checksum(&blob) {
                        blob = b;
                    }
                }
                let old = self.slots[k];
                let old_bytes = if old.is_null() {
                    None
                } else {
                    // SAFETY: a live state.
                    Some(unsafe { snapshot_bytes(self.fmu.c, old) })
                };
                let slot: *mut c::State = &mut self.slots[k];
                let s = self.call("fmi2DeSerializeFMUstate", |c| unsafe {
                    c::fmi2DeSerializeFMUstate(c, blob.as_ptr().cast::<c_char>(), blob.len(), slot)
                });
                if s == OK {
                    assert!(!self.slots[k].is_null());
                } else {
                    assert_eq!(self.slots[k], old, "a refused state changed the pointer");
                    if let Some(b) = old_bytes {
                        // SAFETY: still the live state.
                        let now = unsafe { snapshot_bytes(self.fmu.c, old) };
                        assert!(now == b, "a refused state changed the existing one");
                    }
                }
            }
            Op::Terminate => {
                self.call("fmi2Terminate", |c| unsafe { c::fmi2Terminate(c) });
            }
            Op::Reset => {
                let s = self.call("fmi2Reset", |c| unsafe { c::fmi2Reset(c) });
                assert_eq!(s, OK, "fmi2Reset is allowed in every state");
                assert_eq!(self.now(), (FmiState::Instantiated, 0.0));
            }
            Op::CancelStep => {
                self.call("fmi2CancelStep", |c| unsafe { c::fmi2CancelStep(c) });
            }
            Op::GetStatus => {
                let which = self.input.byte();
                let kind = c_int::from(self.input.byte() % 6) - 1;
                let null = which & 0x80 != 0;
                match which % 5 {
                    0 => {
                        let mut v: c_int = -1;
                        let p = if null { ptr::null_mut() } else { &mut v };
                        self.call("fmi2GetStatus", |c| unsafe { c::fmi2GetStatus(c, kind, p) });
                    }
                    1 => {
                        let mut v = f64::NAN;
                        let p = if null { ptr::null_mut() } else { &mut v };
                        let s = self.call("fmi2GetRealStatus", |c| unsafe {
                            c::fmi2GetRealStatus(c, kind, p)
                        });
                        if s == OK {
                            assert_eq!(v.to_bits(), self.now().1.to_bits());
                        }
                    }
                    2 => {
                        let mut v: c_int = -1;
                        let p = if null { ptr::null_mut() } else { &mut v };
                        self.call("fmi2GetIntegerStatus", |c| unsafe {
                            c::fmi2GetIntegerStatus(c, kind, p)
                        });
                    }
                    3 => {
                        let mut v: c_int = -1;
                        let p = if null { ptr::null_mut() } else { &mut v };
                        let s = self.call("fmi2GetBooleanStatus", |c| unsafe {
                            c::fmi2GetBooleanStatus(c, kind, p)
                        });
                        if s == OK {
                            assert!(v == 0 || v == 1);
                        }
                    }
                    _ => {
                        let mut v: *const c_char = ptr::null();
                        let p = if null { ptr::null_mut() } else { &mut v };
                        self.call("fmi2GetStringStatus", |c| unsafe {
                            c::fmi2GetStringStatus(c, kind, p)
                        });
                    }
                }
            }
            Op::SetDebugLogging => {
                let b = self.input.byte();
                let n = usize::from(b >> 1) % 4;
                let mut cats: Vec<*const c_char> = Vec::with_capacity(n);
                for _ in 0..n {
                    cats.push(self.input.name_or_null(&self.names));
                }
                let null = b & 0x80 != 0;
                self.call("fmi2SetDebugLogging", |c| unsafe {
                    c::fmi2SetDebugLogging(c, c_int::from(b & 1), n, or_null(&cats, null))
                });
            }
            Op::Unsupported => {
                let (vrs, null_vr, _) = self.references();
                let order = vec![1; vrs.len()];
                let mut values = vec![0.0; vrs.len()];
                let s = match self.input.byte() % 3 {
                    0 => self.call("fmi2GetDirectionalDerivative", |c| unsafe {
                        c::fmi2GetDirectionalDerivative(
                            c,
                            or_null(&vrs, null_vr),
                            vrs.len(),
                            or_null(&vrs, null_vr),
                            vrs.len(),
                            values.as_ptr(),
                            values.as_mut_ptr(),
                        )
                    }),
                    1 => self.call("fmi2SetRealInputDerivatives", |c| unsafe {
                        c::fmi2SetRealInputDerivatives(
                            c,
                            or_null(&vrs, null_vr),
                            vrs.len(),
                            order.as_ptr(),
                            values.as_ptr(),
                        )
                    }),
                    _ => self.call("fmi2GetRealOutputDerivatives", |c| unsafe {
                        c::fmi2GetRealOutputDerivatives(
                            c,
                            or_null(&vrs, null_vr),
                            vrs.len(),
                            order.as_ptr(),
                            values.as_mut_ptr(),
                        )
                    }),
                };
                assert_eq!(s, ERROR, "unsupported functions are refused");
            }
        }
    }
}

fn op_name(op: Op) -> &'static str {
    match op {
        Op::SetupExperiment => "SetupExperiment",
        Op::EnterInitializationMode => "EnterInitializationMode",
        Op::ExitInitializationMode => "ExitInitializationMode",
        Op::SetReal => "SetReal",
        Op::GetReal => "GetReal",
        Op::SetInteger => "SetInteger",
        Op::GetInteger => "GetInteger",
        Op::SetBoolean => "SetBoolean",
        Op::GetBoolean => "GetBoolean",
        Op::SetString => "SetString",
        Op::GetString => "GetString",
        Op::DoStep => "DoStep",
        Op::GetFMUstate => "GetFMUstate",
        Op::SetFMUstate => "SetFMUstate",
        Op::FreeFMUstate => "FreeFMUstate",
        Op::Serialize => "Serialize",
        Op::DeSerialize => "DeSerialize",
        Op::Terminate => "Terminate",
        Op::Reset => "Reset",
        Op::CancelStep => "CancelStep",
        Op::GetStatus => "GetStatus",
        Op::SetDebugLogging => "SetDebugLogging",
        Op::Unsupported => "Unsupported",
        Op::PlausibleStep => "PlausibleStep",
    }
}

impl Drop for Machine<'_> {
    fn drop(&mut self) {
        // Free the states left in slots when a check failed (normal runs free them in `run`).
        for k in 0..SLOTS {
            if !self.slots[k].is_null() {
                // SAFETY: a live state of this (still live) instance.
                unsafe { c::fmi2FreeFMUstate(self.fmu.c, &mut self.slots[k]) };
            }
        }
    }
}

/// The opcode byte of `op`.
pub fn code(op: Op) -> u8 {
    OPS.iter()
        .position(|&o| o == op)
        .expect("every op is in OPS") as u8
}

/// Seed programs for the fuzz corpus: a normal simulation (setup, initialization, steps,
/// state save, serialize, restore, terminate, reset), with and without logging.
pub fn seed_programs() -> Vec<(&'static str, Vec<u8>)> {
    // A double given as special value 3 (0.0) or 15 (0.02) of `SPECIAL_DOUBLES`.
    let zero = [1u8, 3];
    let step = [1u8, 15];
    let mut p = vec![0u8, code(Op::SetupExperiment), 0];
    for _ in 0..3 {
        p.extend_from_slice(&zero);
    }
    p.extend([
        code(Op::EnterInitializationMode),
        code(Op::ExitInitializationMode),
    ]);
    for k in 0..50u8 {
        p.push(code(Op::PlausibleStep));
        p.extend([k, 0, k.wrapping_mul(3), 0, 0, k, 0]);
    }
    p.extend([code(Op::GetFMUstate), 0, 0]);
    p.extend([code(Op::Serialize), 0, 1]);
    p.extend([code(Op::DoStep), 0]);
    p.extend_from_slice(&step);
    p.push(1);
    p.extend([code(Op::GetReal), 0x08, 30, 31, 32, 33, 34, 35, 36, 37]);
    p.extend([code(Op::DeSerialize), 1, 1]);
    p.extend([code(Op::SetFMUstate), 1]);
    p.extend([code(Op::GetStatus), 1, 3]);
    p.extend([code(Op::Terminate), code(Op::Reset)]);
    let mut logged = p.clone();
    logged[0] = 1;
    vec![("simulation", p), ("simulation-logged", logged)]
}
