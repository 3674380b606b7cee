//! The FMU-state functions of both versions (get, set, free, size, serialize, deserialize)
//! on an instance: the pointer checks and the snapshots, with each version's function names
//! in the messages. The exports of each version are one line around these.

use super::blob::{deserialize, serialize, Snapshot};
use super::call::{slice, slice_mut};
use super::instance::Instance;
use super::{Api, Model, Outcome, Refusal};
use std::ffi::c_void;
use std::ptr;

/// The names a version gives its FMU-state functions (for the messages).
pub(crate) struct Names {
    /// The type name of a saved state (`FMUstate`, `FMUState`).
    pub state: &'static str,
    /// `fmi2GetFMUstate`, `fmi3GetFMUState`.
    pub get: &'static str,
    /// `fmi2SetFMUstate`, `fmi3SetFMUState`.
    pub set: &'static str,
    /// `fmi2DeSerializeFMUstate`, `fmi3DeserializeFMUState`.
    pub deserialize: &'static str,
    /// `fmi2SerializedFMUstateSize`, `fmi3SerializedFMUStateSize`.
    pub size: &'static str,
}

/// Resolves a saved-state pointer to a living snapshot.
unsafe fn snapshot<'a, M>(state: *mut c_void, n: &Names) -> Outcome<&'a mut Snapshot<M>> {
    let p = state as *mut Snapshot<M>;
    if state.is_null() {
        Err(Refusal::error(format!("{} is NULL", n.state)))
    } else if !Snapshot::is_valid(p) {
        Err(Refusal::error(format!(
            "{} is not a state of this FMU (freed, or never returned by {}/{})",
            n.state, n.get, n.deserialize
        )))
    } else {
        Ok(&mut *p)
    }
}

/// The refusal of a NULL pointer to a state.
fn null_state_pointer(n: &Names) -> Refusal {
    Refusal::error(format!("{} (the pointer to the state) is NULL", n.state))
}

/// Saves the complete simulation state into `*out` (a new state when `*out` is NULL, else the
/// given one is overwritten).
///
/// # Safety
/// `out` is NULL or points at NULL or a living state.
pub(crate) unsafe fn get<M: Model, A: Api>(
    inst: &mut Instance<M, A>,
    out: *mut *mut c_void,
    n: &Names,
) -> Outcome {
    if out.is_null() {
        return Err(null_state_pointer(n));
    }
    if (*out).is_null() {
        *out = Box::into_raw(Box::new(Snapshot::new(inst.sim.clone()))) as *mut c_void;
    } else {
        snapshot(*out, n)?.sim = inst.sim.clone();
    }
    inst.event(&format!(
        "{}: state saved (state {}, time {} s)",
        n.get,
        inst.phase(),
        inst.sim.time
    ));
    Ok(())
}

/// Restores a saved state (FMI state, times and the model).
///
/// # Safety
/// `state` is NULL or a living state.
pub(crate) unsafe fn set<M: Model, A: Api>(
    inst: &mut Instance<M, A>,
    state: *mut c_void,
    n: &Names,
) -> Outcome {
    inst.sim = snapshot::<M>(state, n)?.sim.clone();
    inst.event(&format!(
        "{}: state restored (state {}, time {} s)",
        n.set,
        inst.phase(),
        inst.sim.time
    ));
    Ok(())
}

/// Frees `*state` and sets it to NULL (`*state` NULL: nothing to do).
///
/// # Safety
/// `state` is NULL or points at NULL or a living state.
pub(crate) unsafe fn free<M>(state: *mut *mut c_void, n: &Names) -> Outcome {
    if state.is_null() {
        return Err(null_state_pointer(n));
    }
    if (*state).is_null() {
        return Ok(());
    }
    let s = snapshot::<M>(*state, n)? as *mut Snapshot<M>;
    let mut b = Box::from_raw(s);
    b.invalidate();
    drop(b);
    *state = ptr::null_mut();
    Ok(())
}

/// The number of bytes a serialization of `state` has.
///
/// # Safety
/// `state` is NULL or a living state; `size` is NULL or writable.
pub(crate) unsafe fn size<M: Model>(state: *mut c_void, size: *mut usize, n: &Names) -> Outcome {
    if size.is_null() {
        return Err(Refusal::error("size is NULL"));
    }
    let s = snapshot::<M>(state, n)?;
    *size = serialize(&s.sim).len();
    Ok(())
}

/// Writes `state` as bytes into `out`, which must hold at least its size.
///
/// # Safety
/// `state` is NULL or a living state; `out` is NULL or points at `len` writable bytes.
pub(crate) unsafe fn write<M: Model>(
    state: *mut c_void,
    out: *mut u8,
    len: usize,
    n: &Names,
) -> Outcome {
    let s = snapshot::<M>(state, n)?;
    let bytes = serialize(&s.sim);
    if len < bytes.len() {
        return Err(Refusal::error(format!(
            "size = {len} bytes is too small: the state needs {} bytes ({})",
            bytes.len(),
            n.size
        )));
    }
    let out = slice_mut(out, bytes.len(), "serializedState")?;
    out.copy_from_slice(&bytes);
    Ok(())
}

/// Checks a byte string and makes it a saved state in `*out` (new when NULL, else
/// overwritten); a refused string changes nothing.
///
/// # Safety
/// `bytes` is NULL or points at `len` readable bytes; `out` is NULL or points at NULL or a
/// living state.
pub(crate) unsafe fn read<M: Model, A: Api>(
    inst: &mut Instance<M, A>,
    bytes: *const u8,
    len: usize,
    out: *mut *mut c_void,
    n: &Names,
) -> Outcome {
    if out.is_null() {
        return Err(null_state_pointer(n));
    }
    let bytes = slice(bytes, len, "serializedState")?;
    let sim = deserialize::<M>(bytes, A::VERSION).map_err(|why| {
        Refusal::error(format!(
            "the {len}-byte string is refused: {why}; nothing was changed"
        ))
    })?;
    if (*out).is_null() {
        *out = Box::into_raw(Box::new(Snapshot::new(sim))) as *mut c_void;
    } else {
        snapshot(*out, n)?.sim = sim;
    }
    inst.event(&format!("{}: state decoded", n.deserialize));
    Ok(())
}
