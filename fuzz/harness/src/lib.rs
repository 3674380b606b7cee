//! Harnesses of the emlog-ins fuzz targets (`fuzz/fuzz_targets/`), shared with the bounded
//! property tests of `capi` and `fmu` (`tests/properties*.rs`), which have this crate as a
//! dev-dependency. A member of the main workspace, excluded from the cargo-fuzz one
//! (`fuzz/Cargo.toml`), which depends on it by path.
//!
//! - [`input`]: decoding the fuzz bytes.
//! - [`capi_step`]: the C ABI's `emlog_ins_step` (and `emlog_ins_load_state`).
//! - [`fmu_state`]: `fmi2DeSerializeFMUstate` with arbitrary bytes.
//! - [`sequence`]: arbitrary FMI 2.0 call sequences; [`sequence3`]: arbitrary FMI 3.0 ones.
//!
//! The FMU is called through the in-process FMI host `emlog_ins_fmi_host` (`fmu/fmi-host`):
//! the exports declared as a C host declares them, and a logger that checks every message.

pub mod capi_step;
pub mod fmu_state;
pub mod input;
pub mod sequence;
pub mod sequence3;
