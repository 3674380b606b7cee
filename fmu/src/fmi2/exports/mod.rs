//! The 34 functions of an FMI 2.0 Co-Simulation FMU, generic over the [`Model`](crate::fmi::Model) bound in
//! `lib.rs` ([`crate::ThisModel`]).
//!
//! Each is a thin shell: argument conversion, then `call` (validity, allowed states,
//! `catch_unwind`, logging) around the generic layer or the model.

#![allow(non_snake_case, non_upper_case_globals)]

mod fmu_state;
mod lifecycle;
mod step;
mod values;

pub use fmu_state::*;
pub use lifecycle::*;
pub use step::*;
pub use values::*;

/// The model the exports drive.
type M = crate::ThisModel;

use crate::fmi::instance::Instance;
use crate::fmi::Outcome;
use crate::fmi2::api::{self, Fmi2};
use crate::fmi2::{fmi2Component, fmi2Status};

/// The generic call discipline ([`crate::fmi::call::call`]) for an FMI 2.0 instance, with the
/// status as an `fmi2Status`.
///
/// # Safety
/// As [`crate::fmi::call::call`].
unsafe fn call(
    c: fmi2Component,
    function: &'static str,
    allowed: u32,
    body: impl FnOnce(&mut Instance<M, Fmi2>) -> Outcome,
) -> fmi2Status {
    api::status(crate::fmi::call::call::<M, Fmi2>(
        c, function, allowed, body,
    ))
}
