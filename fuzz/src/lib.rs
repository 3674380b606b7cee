//! Harnesses of the emlog-ins fuzz targets (`fuzz_targets/`), shared with the bounded
//! property tests of `capi` and `fmu`, which include these files by path.
//!
//! - [`input`]: decoding the fuzz bytes.
//! - [`capi_step`]: the C ABI's `emlog_ins_step` (and `emlog_ins_load_state`).
//! - [`fmi`]: calling the FMU's exports like a C host (declared here with C types), with a
//!   logger that checks every message.
//! - [`fmu_state`]: `fmi2DeSerializeFMUstate` with arbitrary bytes.
//! - [`sequence`]: arbitrary FMI call sequences.

pub mod capi_step;
pub mod fmi;
pub mod fmu_state;
pub mod input;
pub mod sequence;

/// The crates the shared modules use, under the names they expect.
pub mod deps {
    pub use emlog_ins as capi;
    pub use emlog_ins_core as ins;
    pub use emlog_ins_model_description as md;
    pub use emlog_ins_fmu as fmu;
}
