//! Saved FMU states: get, set, free, serialize and deserialize (the generic
//! [`crate::fmi::saved`] with the FMI 3.0 names; the byte strings are those of the FMI 2.0
//! FMU).

use super::{call, M};
use crate::fmi::saved::{self, Names};
use crate::fmi3::api::mask;
use crate::fmi3::*;

/// The FMI 3.0 names of the FMU-state functions.
const NAMES: Names = Names {
    state: "FMUState",
    get: "fmi3GetFMUState",
    set: "fmi3SetFMUState",
    deserialize: "fmi3DeserializeFMUState",
    size: "fmi3SerializedFMUStateSize",
};

/// `fmi3GetFMUState`: saves the complete simulation state into `*FMUState` (a new state when
/// `*FMUState` is NULL, else the given one is overwritten).
///
/// # Safety
/// `instance` is NULL or a living instance; `FMUState` is NULL or points at NULL or a living
/// state.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetFMUState(
    instance: fmi3Instance,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    call(instance, "fmi3GetFMUState", mask::ANY, |inst| {
        saved::get(inst, FMUState, &NAMES)
    })
}

/// `fmi3SetFMUState`: restores a saved state (FMI state, times and the model).
///
/// # Safety
/// `instance` is NULL or a living instance; `FMUState` is NULL or a living state.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetFMUState(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
) -> fmi3Status {
    call(instance, "fmi3SetFMUState", mask::ANY, |inst| {
        saved::set(inst, FMUState, &NAMES)
    })
}

/// `fmi3FreeFMUState`: frees `*FMUState` and sets it to NULL (`*FMUState` NULL: nothing to do).
///
/// # Safety
/// `instance` is NULL or a living instance; `FMUState` is NULL or points at NULL or a living
/// state.
#[no_mangle]
pub unsafe extern "C" fn fmi3FreeFMUState(
    instance: fmi3Instance,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    call(instance, "fmi3FreeFMUState", mask::ANY, |_| {
        saved::free::<M>(FMUState, &NAMES)
    })
}

/// `fmi3SerializedFMUStateSize`: the number of bytes `fmi3SerializeFMUState` writes.
///
/// # Safety
/// `instance` is NULL or a living instance; `FMUState` a living state; `size` is NULL or
/// writable.
#[no_mangle]
pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    call(instance, "fmi3SerializedFMUStateSize", mask::ANY, |_| {
        saved::size::<M>(FMUState, size, &NAMES)
    })
}

/// `fmi3SerializeFMUState`: writes a saved state as bytes (magic, format version, token,
/// instance fields, the model, checksum; see [`crate::fmi::blob`]) into `serializedState`,
/// which must hold at least `fmi3SerializedFMUStateSize` bytes.
///
/// # Safety
/// `instance` is NULL or a living instance; `FMUState` a living state; `serializedState`
/// points at `size` writable bytes.
#[no_mangle]
pub unsafe extern "C" fn fmi3SerializeFMUState(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    serializedState: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    call(instance, "fmi3SerializeFMUState", mask::ANY, |_| {
        saved::write::<M>(FMUState, serializedState, size, &NAMES)
    })
}

/// `fmi3DeserializeFMUState`: checks a byte string (length, magic, version, token, checksum,
/// every field) and makes it a saved state in `*FMUState` (new when NULL, else overwritten);
/// a truncated, corrupted or foreign string is refused and nothing changes. The instance
/// itself is not touched (use `fmi3SetFMUState`). A string of the FMI 2.0 FMU of the same
/// interface is accepted: the format and the GUID are the same.
///
/// # Safety
/// `instance` is NULL or a living instance; `serializedState` points at `size` readable
/// bytes; `FMUState` is NULL or points at NULL or a living state.
#[no_mangle]
pub unsafe extern "C" fn fmi3DeserializeFMUState(
    instance: fmi3Instance,
    serializedState: *const fmi3Byte,
    size: usize,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    call(instance, "fmi3DeserializeFMUState", mask::ANY, |inst| {
        saved::read(inst, serializedState, size, FMUState, &NAMES)
    })
}
