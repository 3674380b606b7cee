//! # EmLogIns — the emlog-ins navigation filter as FMI 2.0 and FMI 3.0 Co-Simulation FMUs
//!
//! This crate is the FMUs' one binary (`libemlog_ins_fmu.so`, packaged as
//! `binaries/linux64/EmLogIns.so` in the FMI 2.0 FMU and `binaries/x86_64-linux/EmLogIns.so`
//! in the FMI 3.0 one): the 34 functions of FMI 2.0 Co-Simulation and every `fmi3*` function
//! of FMI 3.0 (those of Model Exchange, Scheduled Execution and Event Mode refused) around the
//! core's [`emlog_ins_core::Filter`]. The variables and their value references come from the
//! one table of [`emlog_ins_model_description`], which also writes `modelDescription.xml`;
//! the [`GUID`] is computed from that table at build time (`build.rs`).
//!
//! ## Layers
//!
//! As in the Reference FMUs (`fmi2Functions.c`, `cosimulation.c` / `model.c`, `config.h`),
//! a generic FMI layer drives a model through a narrow interface:
//!
//! - [`fmi2`], [`fmi3`]: one folder per version, everything version-specific — the C types
//!   of the standard headers, the callbacks, status conversion and allowed-state masks
//!   (`fmi2::api`, `fmi3::api`), and the exports.
//! - [`fmi`]: the generic layer — the call discipline (NULL and tag checks, allowed-state
//!   masks, `catch_unwind`, status escalation), the state machine ([`fmi::FmiState`]),
//!   logging, the experiment's times, saved states and their byte strings ([`fmi::blob`]),
//!   and the trait [`fmi::Model`] it drives (the boundary is tabled in its docs). It knows no
//!   variable names.
//! - `model`: the model — parameters, held inputs and the filter; get/set by value reference
//!   through the model-description table; the step; its part of a serialized state; the
//!   outputs computed lazily by group.
//! - `fmi2::exports`, `fmi3::exports`: the `#[no_mangle]` functions, generic code bound to
//!   the model by `ThisModel` below; re-exported here.
//!
//! ## Behaviour
//!
//! - A refused call (wrong state, NULL array, unknown value reference, non-finite or
//!   out-of-range input, parameter set after initialization, bad step, bad state string)
//!   returns `fmi2Error` (`fmi3Error`), logs why (category `logStatusError`, always), and
//!   changes nothing: the instance stays in its state and can be used on. Only a caught panic (an internal
//!   error) moves an instance to the Error state.
//! - Instances share no mutable state; each may be used from its own thread.
//! - Messages go to the host's logger only, with format `"%s"`.
//! - Outputs are computed when read, per group, at most once per filter state.
//!
//! ## Serialized state (format version 3, little-endian)
//!
//! magic `EMLIFMU\0` · u32 format version · u32 GUID length + GUID · u32 FMI state · times ·
//! the model's part (held inputs, parameters, the core's `Filter::to_bytes()`) · u64 FNV-1a
//! checksum of all preceding bytes; the layout field by field is in [`fmi::blob`]. Decoding
//! checks every part and refuses the string otherwise.

#![allow(non_snake_case)]
// The workspace denies `unsafe_op_in_unsafe_fn`; the exports and the FMI layer's helpers
// (`exports*`, `fmi::{call, lifecycle, saved}`) still rely on the body of an `unsafe fn` being
// an unsafe block (some 160 operations): allowed in this crate until they get their own blocks.
#![allow(unsafe_op_in_unsafe_fn)]

pub mod fmi;
pub mod fmi2;
pub mod fmi3;
mod model;

pub use fmi2::exports::*;
pub use fmi3::exports::*;

/// The GUID of this FMU, `{xxxxxxxx-xxxx-xxxx-xxxx-xxxxxxxxxxxx}`: that of the packaged
/// `modelDescription.xml` ([`emlog_ins_model_description::guid`]), computed at build time.
pub const GUID: &str = include!(concat!(env!("OUT_DIR"), "/guid.rs"));

/// The model the FMI exports drive.
type ThisModel = model::EmLogIns;
