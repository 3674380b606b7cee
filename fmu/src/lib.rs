//! # EmLogIns — the emlog-ins navigation filter as an FMI 2.0 Co-Simulation FMU
//!
//! This crate is the FMU's binary (`libemlog_ins_fmu.so`, packaged as
//! `binaries/linux64/EmLogIns.so`): the 34 functions of FMI 2.0 Co-Simulation around the
//! core's [`emlog_ins_core::Filter`]. The variables, their value references and the GUID come from
//! the one table of [`emlog_ins_model_description`], which also writes `modelDescription.xml`.
//!
//! ## Layers
//!
//! - [`fmi2`]: the C types of the standard headers.
//! - `instance`: the generic layer (`call`: NULL checks, allowed-state masks, `catch_unwind`,
//!   logging of every refusal) and the model (`Sim`: parameters, held inputs, filter, time).
//! - `state`: saved states and their self-checking byte strings (layout in `src/state.rs`;
//!   summarised below).
//! - `exports`: the `#[no_mangle]` functions, re-exported here.
//!
//! ## Behaviour
//!
//! - A refused call (wrong state, NULL array, unknown value reference, non-finite or
//!   out-of-range input, parameter set after initialization, bad step, bad state string)
//!   returns `fmi2Error`, logs why (category `logStatusError`, always), and changes nothing:
//!   the instance stays in its state and can be used on. Only a caught panic (an internal
//!   error) moves an instance to the Error state.
//! - Instances share no mutable state; each may be used from its own thread.
//! - Messages go to the host's logger only, with format `"%s"`.
//!
//! ## Serialized state (format version 1, little-endian)
//!
//! magic `EMLIFMU\0` · u32 format version · u32 GUID length + GUID · u32 FMI state ·
//! f64 time · f64 start time · u8 + f64 stop time · u8 + f64 tolerance · 7 × f64 held inputs ·
//! u8 `log.valid` · u32 parameter count + f64 per parameter (`PARAMETERS` order) · u8 filter
//! present [+ u64 length + the core's `Filter::to_bytes()`] · u64 FNV-1a checksum of all
//! preceding bytes. Decoding checks every part and refuses the string otherwise.

#![allow(non_snake_case)]

pub mod fmi2;
mod instance;
mod state;

mod exports;

pub use exports::*;
