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
