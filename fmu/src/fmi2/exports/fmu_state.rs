//! Saved FMU states: get, set, free, serialize and deserialize (the generic
//! [`crate::fmi::saved`] with the FMI 2.0 names).

use super::{call, M};
use crate::fmi::saved::{self, Names};
use crate::fmi2::api::mask;
use crate::fmi2::*;

/// The FMI 2.0 names of the FMU-state functions.
const NAMES: Names = Names {
    state: "FMUstate",
    get: "fmi2GetFMUstate",
    set: "fmi2SetFMUstate",
    deserialize: "fmi2DeSerializeFMUstate",
    size: "fmi2SerializedFMUstateSize",
};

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
    call(c, "fmi2GetFMUstate", mask::ANY, |inst| {
        saved::get(inst, FMUstate, &NAMES)
    })
}

/// `fmi2SetFMUstate`: restores a saved state (FMI state, times and the model).
///
/// # Safety
/// `c` is NULL or a living instance; `FMUstate` is NULL or a living state.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status {
    call(c, "fmi2SetFMUstate", mask::ANY, |inst| {
        saved::set(inst, FMUstate, &NAMES)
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
    call(c, "fmi2FreeFMUstate", mask::ANY, |_| {
        saved::free::<M>(FMUstate, &NAMES)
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
    call(c, "fmi2SerializedFMUstateSize", mask::ANY, |_| {
        saved::size::<M>(FMUstate, size, &NAMES)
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
    call(c, "fmi2SerializeFMUstate", mask::ANY, |_| {
        saved::write::<M>(FMUstate, serializedState as *mut u8, size, &NAMES)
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
    call(c, "fmi2DeSerializeFMUstate", mask::ANY, |inst| {
        saved::read(inst, serializedState as *const u8, size, FMUstate, &NAMES)
    })
}
