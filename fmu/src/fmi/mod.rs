//! The generic FMI Co-Simulation layer: everything an FMU does whatever its variables, for
//! FMI 2.0 and FMI 3.0 alike.
//!
//! It owns the call discipline (`call`: NULL and tag checks, allowed-state masks,
//! `catch_unwind`, logging of every refusal, a panic escalated to the Error state), the state
//! machine ([`FmiState`]), the experiment's times (start, stop, tolerance, the communication
//! point checked by the step), logging (categories, `fmi*SetDebugLogging`), saved states and
//! their byte strings ([`blob`]). It knows no variable names: it drives a [`Model`], the way
//! the Reference FMUs' `fmi2Functions.c`/`fmi3Functions.c` and `cosimulation.c` drive a
//! `model.c` through `model.h`.
//!
//! What differs between the versions is behind [`Api`]: the host's callbacks and how the
//! logger is called, the instances' tag, and the allowed-state masks ([`crate::fmi2::api`],
//! [`crate::fmi3::api`]). The `fmi2*` exports (`crate::fmi2::exports`) and the `fmi3*` exports
//! (`crate::fmi3::exports`) convert
//! their C arguments and call the same generic code; instances of both versions hold the
//! same `instance::Sim`, so a saved state has one format.
//!
//! ## The boundary
//!
//! | the generic layer does | and calls the model for |
//! |---|---|
//! | instantiation: name, type, GUID / token ([`Model::GUID`]) and callbacks checked | [`Model::new`] (the start values) |
//! | reset | [`Model::new`] |
//! | get/set: state mask, NULL arrays (FMI 3.0: `nValues`) | `get_*`/`set_*` by value reference, all or nothing, with the [`Phase`] |
//! | exit initialization: Step Complete / Step Mode at the start time | [`Model::exit_initialization`] |
//! | step: `h > 0`, `tc` = the FMU's time, not past the stop time; time advanced | [`Model::do_step`]`(h)` |
//! | get/set FMU state: copies of the instance | `Clone` |
//! | serialize: envelope (magic, version, GUID, FMI state, times, checksum) | [`Model::write_state`], [`Model::read_state`], [`Model::check_state`] |
//!
//! A model's refusal ([`Refusal`]) is logged by the generic layer with the function's name
//! and returned as its status; the model must leave itself unchanged when it refuses.

pub mod blob;
pub(crate) mod call;
pub(crate) mod instance;
pub(crate) mod lifecycle;
pub(crate) mod machine;
mod refusal;
pub(crate) mod saved;

pub use blob::{Reader, Writer};
pub use machine::{FmiState, Phase};
pub use refusal::{Outcome, Refusal, Status};

use emlog_ins_model_description::FmiVersion;
use std::ffi::{c_char, c_int, CStr};

/// A value reference (`ValueReference` and `fmi3ValueReference` are both 32 bits).
pub type ValueReference = u32;
/// A string value as C passes it (`fmi2String`, `fmi3String`).
pub type StringPtr = *const c_char;

/// What is version-specific in the generic layer (implemented by
/// [`crate::fmi2::api::Fmi2`] and [`crate::fmi3::api::Fmi3`]).
pub trait Api: 'static {
    /// The version.
    const VERSION: FmiVersion;
    /// The tag of this version's living instances (so that an instance of one version passed
    /// to the other's functions is refused, not misread).
    const INSTANCE_TAG: u64;
    /// What an instance keeps of the host's callbacks (copied at instantiation).
    type Callbacks: Copy;
    /// Calls the host's logger, if any.
    fn log(cb: &Self::Callbacks, name: &CStr, status: Status, category: &CStr, message: &CStr);
}

/// A Boolean as a version passes it: `fmi2Boolean` is an `int`, `fmi3Boolean` a `bool`
/// (taken as its byte). Any non-zero value is true.
pub trait FmiBool: Copy {
    /// The value of `b`.
    fn from_bool(b: bool) -> Self;
    /// Whether the value is true.
    fn is_true(self) -> bool;
}

impl FmiBool for c_int {
    fn from_bool(b: bool) -> Self {
        c_int::from(b)
    }
    fn is_true(self) -> bool {
        self != 0
    }
}

impl FmiBool for u8 {
    fn from_bool(b: bool) -> Self {
        u8::from(b)
    }
    fn is_true(self) -> bool {
        self != 0
    }
}

/// A model driven by the generic FMI layer. Every method that refuses must leave the model
/// as it was (the FMU's calls are all or nothing).
pub trait Model: Clone + Sized {
    /// The GUID a host must pass to `fmi2Instantiate` (the one of `modelDescription.xml`), and
    /// the instantiation token of `fmi3InstantiateCoSimulation` (the same string); also
    /// written into, and checked in, serialized states.
    const GUID: &'static str;

    /// A model with its start values (instantiation, reset).
    fn new() -> Self;

    /// Reads Real variables into `out` (`out.len() == vrs.len()`).
    fn get_real(&mut self, at: Phase, vrs: &[ValueReference], out: &mut [f64]) -> Outcome;

    /// Reads Integer variables into `out`.
    fn get_integer(&mut self, at: Phase, vrs: &[ValueReference], out: &mut [i32]) -> Outcome;

    /// Reads Boolean variables into `out`.
    fn get_boolean<B: FmiBool>(
        &mut self,
        at: Phase,
        vrs: &[ValueReference],
        out: &mut [B],
    ) -> Outcome;

    /// Reads String variables into `out`; by default there are none.
    fn get_string(&mut self, at: Phase, vrs: &[ValueReference], out: &mut [StringPtr]) -> Outcome {
        let _ = (at, out);
        no_string_variables(vrs)
    }

    /// Writes Real variables (`values.len() == vrs.len()`).
    fn set_real(&mut self, at: Phase, vrs: &[ValueReference], values: &[f64]) -> Outcome;

    /// Writes Integer variables.
    fn set_integer(&mut self, at: Phase, vrs: &[ValueReference], values: &[i32]) -> Outcome;

    /// Writes Boolean variables.
    fn set_boolean<B: FmiBool>(
        &mut self,
        at: Phase,
        vrs: &[ValueReference],
        values: &[B],
    ) -> Outcome;

    /// Writes String variables; by default there are none.
    fn set_string(&mut self, at: Phase, vrs: &[ValueReference], values: &[StringPtr]) -> Outcome {
        let _ = (at, values);
        no_string_variables(vrs)
    }

    /// Exiting Initialization Mode: checks what was set and gets ready to step; returns what
    /// was done, for the log (`"filter built"`).
    fn exit_initialization(&mut self) -> Outcome<&'static str>;

    /// A step: advances by `h` > 0 s (the generic layer has checked the time).
    fn do_step(&mut self, h: f64) -> Outcome;

    /// The warning the last successful call left, if any, taken (cleared): the generic layer
    /// logs it (category `logStatusWarning`) and returns `fmi2Warning`/`fmi3Warning` for the
    /// call. By default there are none.
    fn take_warning(&mut self) -> Option<String> {
        None
    }

    /// Appends the model's part of a serialized state.
    fn write_state(&self, w: &mut Writer);

    /// Reads the model's part of a serialized state (what [`Model::write_state`] wrote).
    fn read_state(r: &mut Reader<'_>) -> Result<Self, String>;

    /// Whether a decoded model is consistent with the FMI state it was saved in (checked
    /// after the checksum).
    fn check_state(&self, at: Phase) -> Result<(), String>;
}

/// The refusal of every String access of a model without String variables.
fn no_string_variables(vrs: &[ValueReference]) -> Outcome {
    match vrs.first() {
        Some(vr) => Err(Refusal::error(format!(
            "unknown value reference {vr} (this FMU has no String variables)"
        ))),
        None => Ok(()),
    }
}
