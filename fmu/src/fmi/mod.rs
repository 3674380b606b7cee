//! The generic FMI 2.0 Co-Simulation layer: everything an FMU does whatever its variables.
//!
//! It owns the call discipline ([`call`]: NULL and tag checks, allowed-state masks,
//! `catch_unwind`, logging of every refusal, a panic escalated to the Error state), the state
//! machine ([`FmiState`]), the experiment's times (start, stop, tolerance, the communication
//! point checked by `fmi2DoStep`), logging (categories, `fmi2SetDebugLogging`), saved states
//! and their byte strings ([`blob`]) and the 34 `fmi2*` exports (`crate::exports`). It knows
//! no variable names: it drives a [`Model`], the way the Reference FMUs' `fmi2Functions.c`
//! and `cosimulation.c` drive a `model.c` through `model.h`.
//!
//! ## The boundary
//!
//! | the generic layer does | and calls the model for |
//! |---|---|
//! | `fmi2Instantiate`: name, type, GUID ([`Model::GUID`]) and callbacks checked | [`Model::new`] (the start values) |
//! | `fmi2Reset` | [`Model::new`] |
//! | `fmi2Get*`/`fmi2Set*`: state mask, NULL arrays | `get_*`/`set_*` by value reference, all or nothing, with the FMI state |
//! | `fmi2ExitInitializationMode`: Step Complete at the start time | [`Model::exit_initialization`] |
//! | `fmi2DoStep`: `h > 0`, `tc` = the FMU's time, not past the stop time; time advanced | [`Model::do_step`]`(h)` |
//! | `fmi2GetFMUstate`/`fmi2SetFMUstate`: copies of the instance | `Clone` |
//! | `fmi2SerializeFMUstate`: envelope (magic, version, GUID, FMI state, times, checksum) | [`Model::write_state`], [`Model::read_state`], [`Model::check_state`] |
//!
//! A model's refusal ([`Refusal`]) is logged by the generic layer with the function's name
//! and returned as its status; the model must leave itself unchanged when it refuses.

pub mod blob;
pub(crate) mod call;
pub(crate) mod instance;
pub(crate) mod machine;
mod refusal;

pub use blob::{Reader, Writer};
pub use machine::FmiState;
pub use refusal::{Outcome, Refusal};

use crate::fmi2::{fmi2Boolean, fmi2Integer, fmi2String, fmi2ValueReference};

/// A model driven by the generic FMI layer. Every method that refuses must leave the model
/// as it was (the FMU's calls are all or nothing).
pub trait Model: Clone + Sized {
    /// The GUID a host must pass to `fmi2Instantiate` (the one of `modelDescription.xml`);
    /// also written into, and checked in, serialized states.
    const GUID: &'static str;

    /// A model with its start values (`fmi2Instantiate`, `fmi2Reset`).
    fn new() -> Self;

    /// Reads Real variables into `out` (`out.len() == vrs.len()`).
    fn get_real(&mut self, state: FmiState, vrs: &[fmi2ValueReference], out: &mut [f64])
        -> Outcome;

    /// Reads Integer variables into `out`.
    fn get_integer(
        &mut self,
        state: FmiState,
        vrs: &[fmi2ValueReference],
        out: &mut [fmi2Integer],
    ) -> Outcome;

    /// Reads Boolean variables into `out`.
    fn get_boolean(
        &mut self,
        state: FmiState,
        vrs: &[fmi2ValueReference],
        out: &mut [fmi2Boolean],
    ) -> Outcome;

    /// Reads String variables into `out`; by default there are none.
    fn get_string(
        &mut self,
        state: FmiState,
        vrs: &[fmi2ValueReference],
        out: &mut [fmi2String],
    ) -> Outcome {
        let _ = (state, out);
        no_string_variables(vrs)
    }

    /// Writes Real variables (`values.len() == vrs.len()`).
    fn set_real(&mut self, state: FmiState, vrs: &[fmi2ValueReference], values: &[f64]) -> Outcome;

    /// Writes Integer variables.
    fn set_integer(
        &mut self,
        state: FmiState,
        vrs: &[fmi2ValueReference],
        values: &[fmi2Integer],
    ) -> Outcome;

    /// Writes Boolean variables.
    fn set_boolean(
        &mut self,
        state: FmiState,
        vrs: &[fmi2ValueReference],
        values: &[fmi2Boolean],
    ) -> Outcome;

    /// Writes String variables; by default there are none.
    fn set_string(
        &mut self,
        state: FmiState,
        vrs: &[fmi2ValueReference],
        values: &[fmi2String],
    ) -> Outcome {
        let _ = (state, values);
        no_string_variables(vrs)
    }

    /// `fmi2ExitInitializationMode`: checks what was set and gets ready to step; returns what
    /// was done, for the log (`"filter built"`).
    fn exit_initialization(&mut self) -> Outcome<&'static str>;

    /// `fmi2DoStep`: advances by `h` > 0 s (the generic layer has checked the time).
    fn do_step(&mut self, h: f64) -> Outcome;

    /// Appends the model's part of a serialized state.
    fn write_state(&self, w: &mut Writer);

    /// Reads the model's part of a serialized state (what [`Model::write_state`] wrote).
    fn read_state(r: &mut Reader<'_>) -> Result<Self, String>;

    /// Whether a decoded model is consistent with the FMI state it was saved in (checked
    /// after the checksum).
    fn check_state(&self, state: FmiState) -> Result<(), String>;
}

/// The refusal of every String access of a model without String variables.
fn no_string_variables(vrs: &[fmi2ValueReference]) -> Outcome {
    match vrs.first() {
        Some(vr) => Err(Refusal::error(format!(
            "unknown value reference {vr} (this FMU has no String variables)"
        ))),
        None => Ok(()),
    }
}
