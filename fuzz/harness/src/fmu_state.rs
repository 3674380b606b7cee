//! `fmi2DeSerializeFMUstate` with arbitrary bytes, on an instance that has run a few steps.
//!
//! Refused bytes: status `fmi2Error` with a logged error, the `fmi2FMUstate` pointer (NULL
//! or an existing state) and that state unchanged, and the instance's own serialized state
//! unchanged. Accepted bytes: a state that re-serializes canonically, restores with
//! `fmi2SetFMUstate` (after which the instance serializes as that state), and can be read
//! and stepped without a crash; outputs read with `fmi2OK` are finite.
//!
//! Each input is tried as given and, when refused, once more with its last 8 bytes replaced
//! by the right checksum, so that mutations also reach the field decoders behind it.
//!
//! Shared by the fuzz target `fmu_state_deserialize` and `fmu/tests/properties.rs`.

use crate::input::allow_nonfinite;
use emlog_ins_fmi_host::{c, header, real_outputs, snapshot_bytes, status, with_checksum};
use emlog_ins_fmi_host::{FmiState, Fmu, ERROR, OK};
use std::ffi::c_char;
use std::ptr;

/// What happened to one input.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Outcome {
    /// Accepted as given.
    pub accepted: bool,
    /// Accepted after the checksum was fixed.
    pub accepted_with_checksum: bool,
}

/// The serialized states of instances in every reachable FMI state (Instantiated,
/// Initialization Mode, Step Complete after some steps, Terminated): the seeds of the fuzz
/// corpus.
pub fn valid_states() -> Vec<(&'static str, Vec<u8>)> {
    let mut out = Vec::new();
    let f = Fmu::new("seed");
    out.push(("instantiated", f.state_bytes()));
    // SAFETY: a live instance.
    unsafe {
        assert_eq!(c::fmi2SetupExperiment(f.c, 1, 1e-6, 0.0, 1, 100.0), OK);
        assert_eq!(c::fmi2EnterInitializationMode(f.c), OK);
    }
    out.push(("initialization", f.state_bytes()));
    drop(f);
    let f = Fmu::initialized("seed", false, 200);
    out.push(("step-complete", f.state_bytes()));
    // With a position fix held and given (the model's last-fix fields present): a fix at the
    // INS's initial position, applied at the end of the next step.
    let fix = emlog_ins_core::aiding::PositionFix {
        latitude: f.real("nav.latitude"),
        longitude: f.real("nav.longitude"),
        sigma: 5.0,
    };
    f.set_fix(&fix, true);
    let t = f.time();
    assert_eq!(f.do_step(t, 0.02), emlog_ins_fmi_host::fmi2OK);
    out.push(("step-complete-fix", f.state_bytes()));
    // SAFETY: a live instance.
    unsafe { assert_eq!(c::fmi2Terminate(f.c), OK) };
    out.push(("terminated", f.state_bytes()));
    out
}

/// Tries `blob` into a NULL `fmi2FMUstate` (`into_existing` false) or into an existing one,
/// checking everything in the module docs. Returns whether it was accepted.
fn try_blob(f: &Fmu, blob: &[u8], into_existing: bool) -> bool {
    let before = f.state_bytes();
    let mut existing: c::State = ptr::null_mut();
    if into_existing {
        // SAFETY: a live instance.
        assert_eq!(unsafe { c::fmi2GetFMUstate(f.c, &mut existing) }, OK);
    }
    let original = existing;
    let errors = f.log.error_count();
    let mut st = existing;
    // SAFETY: a live instance; `blob` has `blob.len()` bytes; `st` NULL or a live state.
    let s = status("fmi2DeSerializeFMUstate", unsafe {
        c::fmi2DeSerializeFMUstate(f.c, blob.as_ptr().cast::<c_char>(), blob.len(), &mut st)
    });
    f.log.assert_clean("fmi2DeSerializeFMUstate");
    assert!(
        f.state_bytes() == before,
        "fmi2DeSerializeFMUstate changed the instance"
    );
    let accepted = s == OK;
    if !accepted {
        assert_eq!(s, ERROR, "a refused state is fmi2Error");
        assert!(
            f.log.error_count() > errors,
            "refused without a logged error"
        );
        assert_eq!(st, original, "a refused state changed the FMUstate pointer");
        if into_existing {
            // SAFETY: `st` is the live state saved above.
            let b = unsafe { snapshot_bytes(f.c, st) };
            assert!(b == before, "a refused state changed the existing FMUstate");
        }
    } else {
        assert!(!st.is_null());
        // SAFETY: `st` is a live state.
        let b1 = unsafe { snapshot_bytes(f.c, st) };
        let mut again: c::State = ptr::null_mut();
        // SAFETY: a live instance; `b1` has `b1.len()` bytes.
        let s2 = unsafe {
            c::fmi2DeSerializeFMUstate(f.c, b1.as_ptr().cast::<c_char>(), b1.len(), &mut again)
        };
        assert_eq!(s2, OK, "a re-serialized state is refused");
        // SAFETY: `again` is a live state.
        assert!(
            unsafe { snapshot_bytes(f.c, again) } == b1,
            "re-serialization is not canonical"
        );
        // SAFETY: `again` is a live state, freed once.
        assert_eq!(unsafe { c::fmi2FreeFMUstate(f.c, &mut again) }, OK);
        // SAFETY: `st` is a live state.
        let s3 = status("fmi2SetFMUstate", unsafe { c::fmi2SetFMUstate(f.c, st) });
        assert_eq!(s3, OK, "a decoded state cannot be restored");
        assert!(
            f.state_bytes() == b1,
            "the restored instance is not the state"
        );
        exercise(f);
    }
    if !st.is_null() {
        // SAFETY: a live state, freed once.
        assert_eq!(unsafe { c::fmi2FreeFMUstate(f.c, &mut st) }, OK);
    }
    f.log.assert_clean("after the state checks");
    accepted
}

/// Reads the outputs of a restored instance and steps it: nothing may crash, a refused call
/// changes nothing, outputs read with `fmi2OK` are finite.
fn exercise(f: &Fmu) {
    let vrs = real_outputs();
    let mut v = vec![f64::NAN; vrs.len()];
    // SAFETY: a live instance; arrays of `vrs.len()` elements.
    let s = status("fmi2GetReal", unsafe {
        c::fmi2GetReal(f.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr())
    });
    if s == OK {
        for (r, x) in vrs.iter().zip(&v) {
            assert!(x.is_finite(), "output vr {r} = {x} of a restored state");
        }
    }
    let before = f.state_bytes();
    let (code, time) = header(&before);
    // SAFETY: a live instance.
    let s = status("fmi2DoStep", unsafe { c::fmi2DoStep(f.c, time, 0.02, 0) });
    if s == OK {
        assert_eq!(code, FmiState::StepComplete);
        assert_eq!(header(&f.state_bytes()).1, time + 0.02);
        // SAFETY: as above.
        let s = unsafe { c::fmi2GetReal(f.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr()) };
        assert_eq!(s, OK);
        if !allow_nonfinite() {
            for (r, x) in vrs.iter().zip(&v) {
                assert!(
                    x.is_finite(),
                    "output vr {r} = {x} after a step of a restored state"
                );
            }
        }
    } else {
        assert!(
            f.state_bytes() == before,
            "a refused step changed the instance"
        );
    }
}

/// Checks `data` as a serialized state (see the module docs) on an instance 5 steps in.
pub fn check_deserialize(data: &[u8]) -> Outcome {
    let f = Fmu::initialized("fuzz", data.first().is_some_and(|b| b & 1 == 1), 5);
    let mut out = Outcome {
        accepted: try_blob(&f, data, false),
        ..Outcome::default()
    };
    if !out.accepted {
        if let Some(fixed) = with_checksum(data) {
            out.accepted_with_checksum = try_blob(&f, &fixed, true);
        }
    }
    out
}
