//! Saved FMU states: get, set, free, serialize and deserialize.

use super::M;
use crate::fmi::blob::{deserialize, serialize, Snapshot};
use crate::fmi::call::{call, slice, slice_mut};
use crate::fmi::machine::mask;
use crate::fmi::{Outcome, Refusal};
use crate::fmi2::*;
use std::ptr;

/// Resolves an `fmi2FMUstate` to a living snapshot.
unsafe fn snapshot<'a>(state: fmi2FMUstate) -> Outcome<&'a mut Snapshot<M>> {
    let p = state as *mut Snapshot<M>;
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

/// The refusal of a NULL `fmi2FMUstate*`.
fn null_state_pointer() -> Refusal {
    Refusal::error("FMUstate (the pointer to the state) is NULL")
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
    call::<M>(c, "fmi2GetFMUstate", mask::ANY, |inst| {
        if FMUstate.is_null() {
            return Err(null_state_pointer());
        }
        if (*FMUstate).is_null() {
            *FMUstate = Box::into_raw(Box::new(Snapshot::new(inst.sim.clone()))) as fmi2FMUstate;
        } else {
            snapshot(*FMUstate)?.sim = inst.sim.clone();
        }
        inst.event(&format!(
            "fmi2GetFMUstate: state saved (state {}, time {} s)",
            inst.sim.state, inst.sim.time
        ));
        Ok(())
    })
}

/// `fmi2SetFMUstate`: restores a saved state (FMI state, times and the model).
///
/// # Safety
/// `c` is NULL or a living instance; `FMUstate` is NULL or a living state.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status {
    call::<M>(c, "fmi2SetFMUstate", mask::ANY, |inst| {
        inst.sim = snapshot(FMUstate)?.sim.clone();
        inst.event(&format!(
            "fmi2SetFMUstate: state restored (state {}, time {} s)",
            inst.sim.state, inst.sim.time
        ));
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
    call::<M>(c, "fmi2FreeFMUstate", mask::ANY, |_| {
        if FMUstate.is_null() {
            return Err(null_state_pointer());
        }
        if (*FMUstate).is_null() {
            return Ok(());
        }
        let s = snapshot(*FMUstate)? as *mut Snapshot<M>;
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
    call::<M>(c, "fmi2SerializedFMUstateSize", mask::ANY, |_| {
        if size.is_null() {
            return Err(Refusal::error("size is NULL"));
        }
        let s = snapshot(FMUstate)?;
        *size = serialize(&s.sim).len();
        Ok(())
    })
}

/// `fmi2SerializeFMUstate`: writes a saved state as bytes (magic, format version, GUID,
/// instance fields, the model, checksum; see [`crate::fmi::blob`]) into `serializedState`,
/// which must hold at least `fmi2SerializedFMUstateSize` bytes.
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
    call::<M>(c, "fmi2SerializeFMUstate", mask::ANY, |_| {
        let s = snapshot(FMUstate)?;
        let bytes = serialize(&s.sim);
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
    call::<M>(c, "fmi2DeSerializeFMUstate", mask::ANY, |inst| {
        if FMUstate.is_null() {
            return Err(null_state_pointer());
        }
        let bytes = slice(serializedState as *const u8, size, "serializedState")?;
        let sim = deserialize(bytes).map_err(|why| {
            Refusal::error(format!(
                "the {size}-byte string is refused: {why}; nothing was changed"
            ))
        })?;
        if (*FMUstate).is_null() {
            *FMUstate = Box::into_raw(Box::new(Snapshot::new(sim))) as fmi2FMUstate;
        } else {
            snapshot(*FMUstate)?.sim = sim;
        }
        inst.event("fmi2DeSerializeFMUstate: state decoded");
        Ok(())
    })
}
