//! # emlog-ins-fmi-host
//!
//! An in-process FMI 2.0 and FMI 3.0 host for the EmLogIns FMU, shared by the FMU's tests (`fmu/tests`)
//! and the cargo-fuzz targets (`fuzz/`): it links the FMU crate and calls its exports
//! through C declarations, as a C importer would.
//!
//! - [`c`]: the FMI 2.0 functions as a C host declares them, with `fmi2Status` as a plain
//!   `int` (a value outside 0…5 would be seen, not assumed away by the Rust enum); [`status`]
//!   checks one, [`typed`] turns it into an [`fmi2Status`].
//! - [`Log`] and [`callbacks`]: a logger that records every message and every breach of the
//!   logging contract (NULL category, undeclared category, format other than `"%s"`, empty
//!   message, a caught panic), without ever panicking across the C boundary.
//! - [`Fmu`]: an instance with its log, freed on drop, with typed calls (`set_real`,
//!   `do_step`, `state_bytes`, …) and [`Fmu::initialized`] for a running instance.
//! - Serialized states: [`header`] and [`with_checksum`], on the FMU's own codec
//!   ([`emlog_ins_fmu::fmi::blob`]).
//! - Scenarios: [`scenario`], [`config_of`], [`solution_values`], [`bits`].
//! - FMI 3.0: [`c3`], the `fmi3*` functions as a C host declares them, and [`record3`], the
//!   FMI 3.0 logger on the same [`Log`].

#![allow(non_snake_case, clippy::missing_safety_doc)]

pub mod c;
pub mod c3;
mod fmu;
mod log;
mod scenario;

pub use fmu::{
    boolean_outputs, header, integer_outputs, log_category_names, real_outputs, snapshot_bytes,
    value_references, vr, with_checksum, Fmu,
};
pub use log::{callbacks, record3, Log, Record};
pub use scenario::{bits, config_of, scenario, solution_values};

pub use emlog_ins_fmu::fmi::FmiState;
pub use emlog_ins_fmu::fmi2::fmi2Status::{self, *};
pub use emlog_ins_fmu::GUID;

use std::ffi::c_int;

/// `fmi2OK`.
pub const OK: c_int = 0;
/// `fmi2Warning`.
pub const WARNING: c_int = 1;
/// `fmi2Discard`.
pub const DISCARD: c_int = 2;
/// `fmi2Error`.
pub const ERROR: c_int = 3;

/// Checks that a returned status is an `fmi2Status` (0…5) and returns it.
pub fn status(function: &str, s: c_int) -> c_int {
    assert!(
        (0..=5).contains(&s),
        "{function} returned {s}, not an fmi2Status"
    );
    s
}

/// A returned status as an [`fmi2Status`] (asserting that it is one).
pub fn typed(function: &str, s: c_int) -> fmi2Status {
    match status(function, s) {
        0 => fmi2OK,
        1 => fmi2Warning,
        2 => fmi2Discard,
        3 => fmi2Error,
        4 => fmi2Fatal,
        _ => fmi2Pending,
    }
}
