//! The functions of an FMI 3.0 Co-Simulation FMU (every `fmi3*` function of
//! `fmi3Functions.h`, those of Model Exchange, Scheduled Execution and Event Mode refused),
//! generic over the [`Model`](crate::fmi::Model) bound in `lib.rs` ([`crate::ThisModel`]).
//!
//! Each is a thin shell: argument conversion, then `call` (validity, allowed states of
//! [`crate::fmi3::api::mask`], `catch_unwind`, logging) around the generic layer or the model,
//! the same code as the FMI 2.0 exports drive.

#![allow(non_snake_case, non_upper_case_globals)]

mod fmu_state;
mod lifecycle;
mod step;
mod unsupported;
mod values;

pub use fmu_state::*;
pub use lifecycle::*;
pub use step::*;
pub use unsupported::*;
pub use values::*;

/// The model the exports drive.
type M = crate::ThisModel;

use crate::fmi::instance::Instance;
use crate::fmi::Outcome;
use crate::fmi3::api::{self, Fmi3};
use crate::fmi3::{fmi3Instance, fmi3Status};

/// The generic call discipline ([`crate::fmi::call::call`]) for an FMI 3.0 instance, with the
/// status as an `fmi3Status`.
///
/// # Safety
/// As [`crate::fmi::call::call`].
unsafe fn call(
    c: fmi3Instance,
    function: &'static str,
    allowed: u32,
    body: impl FnOnce(&mut Instance<M, Fmi3>) -> Outcome,
) -> fmi3Status {
    api::status(crate::fmi::call::call::<M, Fmi3>(
        c, function, allowed, body,
    ))
}
