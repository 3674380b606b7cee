//! Arbitrary FMI 3.0 call sequences (the FMI 3.0 variant of [`crate::sequence`]): a program of
//! opcode bytes, each followed by its arguments, run on one FMI 3.0 instance freed at the end.
//!
//! After every call: the status is an `fmi3Status` (0…4); the logger saw no contract
//! violation (declared category, non-empty message, no caught panic); a call that did not
//! return `fmi3OK` left the instance's serialized state exactly as before and logged an
//! `fmi3Error`; Float64 outputs read with `fmi3OK` are finite; `fmi3DoStep`'s results are
//! false and the new time.
//!
//! Shared by the fuzz target `fmi3_call_sequence` and `fmu/tests/properties3.rs`.

use crate::input::{allow_nonfinite, or_null, or_null_mut, step_size, Input};
use emlog_ins_fmi_host::c3::{self, Inst, State, Vr};
use emlog_ins_fmi_host::{log_category_names, real_outputs, value_references, vr};
use emlog_ins_fmi_host::{record3, Log, ERROR, GUID, OK, WARNING};
use emlog_ins_model_description::{INDEPENDENT_VR, INPUT_NAMES};
use std::collections::HashSet;
use std::ffi::{c_char, c_int, c_void, CString};
use std::ptr;

/// Largest communication step passed to `fmi3DoStep` among those the core accepts.
pub const MAX_H: f64 = 10.0;
/// Number of `fmi3FMUState` slots the program can use.
pub const SLOTS: usize = 4;
/// Largest `nValueReferences` of the getters and setters.
pub const MAX_NVR: usize = 8;
/// Number of opcodes.
pub const N_OPS: usize = 20;

/// What a program did.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Counts {
    /// FMI calls checked.
    pub calls: usize,
    /// Calls that returned `fmi3OK`.
    pub ok: usize,
    /// Successful `fmi3DoStep`s.
    pub steps: usize,
    /// Opcodes run (distinct).
    pub ops: HashSet<u8>,
}

struct Machine<'a> {
    input: Input<'a>,
    c: Inst,
    log: Box<Log>,
    slots: [State; SLOTS],
    blobs: Vec<Vec<u8>>,
    vrs: Vec<Vr>,
    outputs: HashSet<Vr>,
    counts: Counts,
    names: Vec<CString>,
}

/// Runs the program in `data` and returns what it did.
pub fn run(data: &[u8]) -> Counts {
    let mut input = Input::new(data);
    let flags = input.byte();
    let log = Box::new(Log::default());
    let token = CString::new(GUID).expect("no NUL");
    // SAFETY: valid strings; the log outlives the instance (freed in Drop before the log).
    let c = unsafe {
        c3::fmi3InstantiateCoSimulation(
            c"sequence3".as_ptr(),
            token.as_ptr(),
            c"/nonexistent/".as_ptr(),
            0,
            flags & 1,
            0,
            0,
            ptr::null(),
            0,
            &*log as *const Log as *mut c_void,
            Some(record3),
            None,
        )
    };
    assert!(
        !c.is_null(),
        "fmi3InstantiateCoSimulation failed: {:?}",
        log.all()
    );
    let mut vrs = value_references();
    vrs.push(INDEPENDENT_VR);
    let mut m = Machine {
        input,
        c,
        log,
        slots: [ptr::null_mut(); SLOTS],
        blobs: Vec::new(),
        vrs,
        outputs: real_outputs().into_iter().collect(),
        counts: Counts::default(),
        names: log_category_names(&["noSuchCategory"]),
    };
    let b = m.state_bytes();
    m.blobs.push(b);
    while !m.input.is_empty() {
        let op = m.input.byte() % N_OPS as u8;
        m.counts.ops.insert(op);
        m.step(op);
    }
    std::mem::take(&mut m.counts)
}

impl Machine<'_> {
    fn state_bytes(&self) -> Vec<u8> {
        let mut st: State = ptr::null_mut();
        // SAFETY: a live instance and the state it returns, freed once.
        unsafe {
            assert_eq!(c3::fmi3GetFMUState(self.c, &mut st), OK);
            let b = self.serialize(st).expect("a live state serializes");
            assert_eq!(c3::fmi3FreeFMUState(self.c, &mut st), OK);
            b
        }
    }

    /// # Safety
    /// `st` is a live state of this instance.
    unsafe fn serialize(&self, st: State) -> Option<Vec<u8>> {
        let mut n = 0usize;
        // SAFETY: a live instance and state (the caller's promise); one `usize`.
        if unsafe { c3::fmi3SerializedFMUStateSize(self.c, st, &mut n) } != OK {
            return None;
        }
        let mut b = vec![0u8; n];
        // SAFETY: as above; `b` holds the `n` bytes the size call asked for.
        let s = unsafe { c3::fmi3SerializeFMUState(self.c, st, b.as_mut_ptr(), n) };
        assert_eq!(s, OK);
        Some(b)
    }

    /// The FMU's time, read through the independent variable (fails before initialization).
    fn time(&self) -> Option<f64> {
        let mut t = f64::NAN;
        // SAFETY: a live instance; one element.
        let s = unsafe { c3::fmi3GetFloat64(self.c, &INDEPENDENT_VR, 1, &mut t, 1) };
        let _ = self.log.take();
        (s == OK).then_some(t)
    }

    /// Calls `f` and checks the outcome (see the module docs).
    fn call(&mut self, name: &'static str, f: impl FnOnce(Inst) -> c_int) -> c_int {
        let before = self.state_bytes();
        let errors = self.log.error_count();
        let s = f(self.c);
        // fmi3DoStep's warning (a step longer than 0.1 s while the held IMU inputs change, given
        // once per instance): the step was done, as with OK.
        let s = if s == WARNING && name == "fmi3DoStep" {
            OK
        } else {
            s
        };
        assert!(
            (0..=4).contains(&s),
            "{name} returned {s}, not an fmi3Status"
        );
        self.log.assert_clean(name);
        self.counts.calls += 1;
        // fmi3Warning (1): done, with a remark (a substituted input, a long step).
        if s == OK || s == 1 {
            self.counts.ok += 1;
        } else {
            assert_eq!(s, ERROR, "{name}: only fmi3OK, fmi3Warning and fmi3Error");
            assert!(
                self.log.error_count() > errors,
                "{name} returned fmi3Error without logging an error"
            );
            assert!(
                self.state_bytes() == before,
                "{name} refused but changed the instance"
            );
        }
        s
    }

    /// The value references, `nValues` (sometimes not `nValueReferences`) and NULL flags.
    fn references(&mut self) -> (Vec<Vr>, usize, bool, bool) {
        let r = self.input.references(&self.vrs, MAX_NVR);
        let n = r.vrs.len();
        let n_values = if r.header & 0x30 == 0x10 { n + 1 } else { n };
        let (null_vr, null_v) = (r.null_vr(), r.null_values());
        (r.vrs, n_values, null_vr, null_v)
    }

    fn step(&mut self, op: u8) {
        match op {
            0 => {
                let (flags, tol, start, stop) = self.input.experiment();
                self.call("fmi3EnterInitializationMode", |c| unsafe {
                    c3::fmi3EnterInitializationMode(
                        c,
                        flags & 1,
                        tol,
                        start,
                        (flags >> 1) & 1,
                        stop,
                    )
                });
            }
            1 => {
                self.call("fmi3ExitInitializationMode", |c| unsafe {
                    c3::fmi3ExitInitializationMode(c)
                });
            }
            2 => {
                let (vrs, nv, null_vr, null_v) = self.references();
                let values: Vec<f64> = (0..nv).map(|_| self.input.double()).collect();
                self.call("fmi3SetFloat64", |c| unsafe {
                    c3::fmi3SetFloat64(
                        c,
                        or_null(&vrs, null_vr),
                        vrs.len(),
                        or_null(&values, null_v),
                        nv,
                    )
                });
            }
            3 => {
                let (vrs, nv, null_vr, null_v) = self.references();
                let mut values = vec![f64::NAN; nv];
                let s = self.call("fmi3GetFloat64", |c| unsafe {
                    c3::fmi3GetFloat64(
                        c,
                        or_null(&vrs, null_vr),
                        vrs.len(),
                        or_null_mut(&mut values, null_v),
                        nv,
                    )
                });
                if s == OK && !allow_nonfinite() {
                    for (r, x) in vrs.iter().zip(&values) {
                        if self.outputs.contains(r) {
                            assert!(x.is_finite(), "output vr {r} = {x} read with fmi3OK");
                        }
                    }
                }
            }
            4 => {
                let (vrs, nv, null_vr, null_v) = self.references();
                let values: Vec<i32> = (0..nv).map(|_| self.input.i32()).collect();
                self.call("fmi3SetInt32", |c| unsafe {
                    c3::fmi3SetInt32(
                        c,
                        or_null(&vrs, null_vr),
                        vrs.len(),
                        or_null(&values, null_v),
                        nv,
                    )
                });
            }
            5 => {
                let (vrs, nv, null_vr, null_v) = self.references();
                let mut values = vec![-1; nv];
                let s = self.call("fmi3GetInt32", |c| unsafe {
                    c3::fmi3GetInt32(
                        c,
                        or_null(&vrs, null_vr),
                        vrs.len(),
                        or_null_mut(&mut values, null_v),
                        nv,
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
            6 => {
                let (vrs, nv, null_vr, null_v) = self.references();
                let values: Vec<u8> = (0..nv).map(|_| self.input.byte()).collect();
                self.call("fmi3SetBoolean", |c| unsafe {
                    c3::fmi3SetBoolean(
                        c,
                        or_null(&vrs, null_vr),
                        vrs.len(),
                        or_null(&values, null_v),
                        nv,
                    )
                });
            }
            7 => {
                let (vrs, nv, null_vr, null_v) = self.references();
                let mut values = vec![7u8; nv];
                let s = self.call("fmi3GetBoolean", |c| unsafe {
                    c3::fmi3GetBoolean(
                        c,
                        or_null(&vrs, null_vr),
                        vrs.len(),
                        or_null_mut(&mut values, null_v),
                        nv,
                    )
                });
                if s == OK {
                    assert!(values.iter().all(|&v| v <= 1), "{values:?}");
                }
            }
            8 => {
                let (vrs, nv, null_vr, null_v) = self.references();
                let mut f = vec![0f32; nv];
                let mut u = vec![0u64; nv];
                let s = if self.input.byte() & 1 == 0 {
                    self.call("fmi3GetFloat32", |c| unsafe {
                        c3::fmi3GetFloat32(
                            c,
                            or_null(&vrs, null_vr),
                            vrs.len(),
                            or_null_mut(&mut f, null_v),
                            nv,
                        )
                    })
                } else {
                    self.call("fmi3GetUInt64", |c| unsafe {
                        c3::fmi3GetUInt64(
                            c,
                            or_null(&vrs, null_vr),
                            vrs.len(),
                            or_null_mut(&mut u, null_v),
                            nv,
                        )
                    })
                };
                assert!(
                    s != OK || vrs.is_empty(),
                    "there are no Float32 or UInt64 variables"
                );
            }
            9 | 10 => {
                let (tc, h) = if op == 10 {
                    self.plausible_inputs();
                    (self.time().unwrap_or(0.0), 0.02)
                } else {
                    let b = self.input.byte();
                    let tc = if b < 0xC0 {
                        self.time().unwrap_or(0.0)
                    } else {
                        self.input.double()
                    };
                    (tc, step_size(self.input.double(), MAX_H))
                };
                let null = op == 9 && self.input.byte() == 0xFF;
                let (mut e, mut t, mut r, mut last) = (7u8, 7u8, 7u8, f64::NAN);
                let ep: *mut u8 = if null { ptr::null_mut() } else { &mut e };
                let s = self.call("fmi3DoStep", |c| unsafe {
                    c3::fmi3DoStep(c, tc, h, 1, ep, &mut t, &mut r, &mut last)
                });
                if s == OK {
                    self.counts.steps += 1;
                    assert_eq!((e, t, r), (0, 0, 0));
                    assert_eq!(Some(last), self.time());
                }
            }
            11 => {
                let k = usize::from(self.input.byte()) % SLOTS;
                let slot: *mut State = &mut self.slots[k];
                let s = self.call("fmi3GetFMUState", |c| unsafe {
                    c3::fmi3GetFMUState(c, slot)
                });
                assert_eq!(s, OK);
            }
            12 => {
                let k = usize::from(self.input.byte()) % SLOTS;
                let st = self.slots[k];
                // SAFETY: NULL or a live state of this instance.
                let expected = if st.is_null() {
                    None
                } else {
                    unsafe { self.serialize(st) }
                };
                let s = self.call("fmi3SetFMUState", |c| unsafe { c3::fmi3SetFMUState(c, st) });
                match expected {
                    None => assert_eq!(s, ERROR, "a NULL FMUState is refused"),
                    Some(b) => {
                        assert_eq!(s, OK);
                        assert!(self.state_bytes() == b, "restored state differs");
                    }
                }
            }
            13 => {
                let k = usize::from(self.input.byte()) % SLOTS;
                let slot: *mut State = &mut self.slots[k];
                let s = self.call("fmi3FreeFMUState", |c| unsafe {
                    c3::fmi3FreeFMUState(c, slot)
                });
                assert_eq!(s, OK);
                assert!(self.slots[k].is_null());
            }
            14 => {
                let k = usize::from(self.input.byte()) % SLOTS;
                let st = self.slots[k];
                // SAFETY: NULL or a live state.
                if let Some(b) = unsafe { self.serialize(st) } {
                    if self.blobs.len() < 8 {
                        self.blobs.push(b);
                    }
                }
            }
            15 => {
                let k = usize::from(self.input.byte()) % SLOTS;
                let how = self.input.byte();
                let mut blob = self.input.blob(how, &self.blobs);
                if how & 0x40 != 0 && !blob.is_empty() {
                    let at = usize::from(u16::from_le_bytes(self.input.array())) % blob.len();
                    blob[at] ^= self.input.byte() | 1;
                }
                let old = self.slots[k];
                let slot: *mut State = &mut self.slots[k];
                let s = self.call("fmi3DeserializeFMUState", |c| unsafe {
                    c3::fmi3DeserializeFMUState(c, blob.as_ptr(), blob.len(), slot)
                });
                if s != OK {
                    assert_eq!(self.slots[k], old, "a refused state changed the pointer");
                }
            }
            16 => {
                self.call("fmi3Terminate", |c| unsafe { c3::fmi3Terminate(c) });
            }
            17 => {
                let s = self.call("fmi3Reset", |c| unsafe { c3::fmi3Reset(c) });
                assert_eq!(s, OK, "fmi3Reset is allowed in every state");
                assert_eq!(self.time(), None, "after a reset the FMU is Instantiated");
            }
            18 => {
                let s = if self.input.byte() & 1 == 0 {
                    self.call("fmi3EnterEventMode", |c| unsafe {
                        c3::fmi3EnterEventMode(c)
                    })
                } else {
                    self.call("fmi3EnterStepMode", |c| unsafe { c3::fmi3EnterStepMode(c) })
                };
                assert_eq!(s, ERROR, "there is no Event Mode");
            }
            _ => {
                let b = self.input.byte();
                let n = usize::from(b >> 1) % 3;
                let cats: Vec<*const c_char> = (0..n)
                    .map(|_| self.input.name_or_null(&self.names))
                    .collect();
                self.call("fmi3SetDebugLogging", |c| unsafe {
                    c3::fmi3SetDebugLogging(c, b & 1, n, cats.as_ptr())
                });
            }
        }
    }

    /// Sets a plausible IMU sample and log reading (the FMU's state may refuse it).
    fn plausible_inputs(&mut self) {
        let vrs: Vec<Vr> = INPUT_NAMES.iter().map(|n| vr(n)).collect();
        let v = self.input.plausible_inputs(vrs.len());
        self.call("fmi3SetFloat64", |c| unsafe {
            c3::fmi3SetFloat64(c, vrs.as_ptr(), vrs.len(), v.as_ptr(), v.len())
        });
    }
}

impl Drop for Machine<'_> {
    fn drop(&mut self) {
        for k in 0..SLOTS {
            // SAFETY: NULL or a live state of the live instance.
            unsafe { c3::fmi3FreeFMUState(self.c, &mut self.slots[k]) };
        }
        // SAFETY: the live instance, freed once; the log is dropped after it.
        unsafe { c3::fmi3FreeInstance(self.c) };
        if !std::thread::panicking() {
            self.log.assert_clean("fmi3FreeInstance");
        }
    }
}

/// A seed program: enter and exit initialization, 50 plausible steps, save, serialize,
/// restore, read, terminate, reset.
pub fn seed_program() -> Vec<u8> {
    let zero = [1u8, 3];
    let mut p = vec![0u8, 0, 0];
    for _ in 0..3 {
        p.extend_from_slice(&zero);
    }
    p.push(1);
    for k in 0..50u8 {
        p.push(10);
        p.extend([k, 0, k.wrapping_mul(3), 0, 0, k, 0]);
    }
    p.extend([
        11, 0, 14, 0, 15, 1, 12, 1, 3, 0x08, 30, 31, 32, 33, 34, 35, 36, 37, 16, 17,
    ]);
    p
}
