//! # emlog-ins-model-description
//!
//! The one table of the EmLogIns FMU's variables, and the three products made from it:
//!
//! - [`model_description_xml`]: the FMI 2.0 `modelDescription.xml` (written with quick-xml),
//! - [`model_description_xml3`]: the FMI 3.0 `modelDescription.xml` of the same table
//!   (`Float64`/`Int32`/`Boolean`, plus the independent variable `time` FMI 3.0 requires),
//! - [`documentation_html`] / [`documentation_html_for`]: `documentation/index.html`, the
//!   interface as a readable table, for either version,
//! - [`guid`]: the GUID, a fingerprint of the whole interface (both descriptions); the FMI
//!   3.0 `instantiationToken` is the same string.
//!
//! The FMU crate dispatches `fmi2Get*`/`fmi2Set*` through the same table ([`lookup`],
//! [`Variable::role`]), so the binary and the XML cannot drift apart.
//!
//! The table is derived from the core's tables: the inputs from
//! [`emlog_ins_core::inputs::INPUTS`], the parameters from
//! [`emlog_ins_core::config::PARAMETERS`] and the outputs from
//! [`emlog_ins_core::solution::OUTPUTS`], each block in the core's order.
//!
//! ## Value references
//!
//! One numbering across all types (no two variables share a value reference, whatever their
//! type), in blocks so that adding a parameter or an output never renumbers another block:
//!
//! | block | value references |
//! |---|---|
//! | inputs (Real or Boolean) | index in [`INPUTS`]: `imu.gyro_x` … `log.speed` 0 … 6, `log.valid` 7, `fix.latitude`, `fix.longitude`, `fix.sigma` 8 … 10, `fix.valid` 11, `log.speed_lateral` 12, `log.lateral_valid` 13 (new inputs are appended) |
//! | parameters (Real, Integer or Boolean) | 1000 + index in [`PARAMETERS`] |
//! | outputs (Real, Integer or Boolean) | 2000 + index in [`OUTPUTS`]: the aiding sources' `aid.*` 2050 … 2076, `kf.heading_hypotheses` 2077, `kf.aligned` 2078 |
//!
//! The order in `<ModelVariables>` is the same: inputs, parameters, outputs.

mod html;
mod table;
mod writer;
mod xml;
mod xml3;

pub use html::{documentation_html, documentation_html_for};
pub use table::{
    display_unit_factor, lookup, roles, unit_definitions, variables, Causality, DisplayUnit,
    Initial, LookupError, Role, Start, UnitDefinition, VarType, Variability, Variable,
    INDEPENDENT_NAME, INDEPENDENT_VR, OUTPUT_VR_BASE, PARAMETER_VR_BASE,
};
pub use xml::{guid_for, model_description_xml, model_description_xml_for};
pub use xml3::{fmi3_type_name, model_description_xml3, model_description_xml3_for};

pub use emlog_ins_core::config::PARAMETERS;
pub use emlog_ins_core::inputs::{Input, INPUTS};
use emlog_ins_core::inputs::{FIX_INPUTS, IMU_INPUTS};

/// The names of the inputs a host sets with every sample: the IMU's and `log.speed`
/// (value references 0 … 6), from the core's table of inputs.
pub const INPUT_NAMES: [&str; 7] = [
    IMU_INPUTS[0].name(),
    IMU_INPUTS[1].name(),
    IMU_INPUTS[2].name(),
    IMU_INPUTS[3].name(),
    IMU_INPUTS[4].name(),
    IMU_INPUTS[5].name(),
    Input::LogSpeed.name(),
];
/// The names of a position fix's Real inputs, latitude, longitude, σ.
pub const FIX_INPUT_NAMES: [&str; 3] = [
    FIX_INPUTS[0].name(),
    FIX_INPUTS[1].name(),
    FIX_INPUTS[2].name(),
];
/// `fix.valid`.
pub const FIX_VALID_NAME: &str = Input::FixValid.name();
/// `log.speed_lateral`.
pub const LATERAL_SPEED_NAME: &str = Input::LogSpeedLateral.name();
/// `log.lateral_valid`.
pub const LATERAL_VALID_NAME: &str = Input::LogLateralValid.name();
pub use emlog_ins_core::solution::OUTPUTS;

use std::sync::OnceLock;

/// An FMI version this crate writes a model description for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum FmiVersion {
    /// FMI 2.0 (`fmi2*`, `guid`, `binaries/linux64`).
    V2,
    /// FMI 3.0 (`fmi3*`, `instantiationToken`, `binaries/x86_64-linux`).
    V3,
}

impl FmiVersion {
    /// `"2.0"` or `"3.0"`.
    pub fn as_str(self) -> &'static str {
        match self {
            FmiVersion::V2 => "2.0",
            FmiVersion::V3 => "3.0",
        }
    }

    /// The name of a variable type in this version (`Real` / `Float64`, …).
    pub fn type_name(self, t: VarType) -> &'static str {
        match self {
            FmiVersion::V2 => t.xml_name(),
            FmiVersion::V3 => fmi3_type_name(t),
        }
    }
}

/// The FMI model identifier (also the model name and the shared library's base name).
pub const MODEL_IDENTIFIER: &str = "EmLogIns";

/// `<DefaultExperiment>`: start time (s).
pub const DEFAULT_START_TIME: f64 = 0.0;
/// `<DefaultExperiment>`: stop time (s), the paper's 1500 s alignment run.
pub const DEFAULT_STOP_TIME: f64 = 1500.0;
/// `<DefaultExperiment>`: communication step size (s) (the IMU at 50 Hz).
pub const DEFAULT_STEP_SIZE: f64 = 0.02;

/// One log category of `<LogCategories>`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LogCategory {
    /// Name passed to `fmi2SetDebugLogging` and to the logger.
    pub name: &'static str,
    /// One-line description.
    pub description: &'static str,
}

/// Index of `logEvents` in [`LOG_CATEGORIES`].
pub const LOG_EVENTS: usize = 0;
/// Index of `logStatusWarning` in [`LOG_CATEGORIES`].
pub const LOG_STATUS_WARNING: usize = 1;
/// Index of `logStatusDiscard` in [`LOG_CATEGORIES`].
pub const LOG_STATUS_DISCARD: usize = 2;
/// Index of `logStatusError` in [`LOG_CATEGORIES`].
pub const LOG_STATUS_ERROR: usize = 3;
/// Index of `logAll` in [`LOG_CATEGORIES`].
pub const LOG_ALL: usize = 4;

/// The log categories, in `<LogCategories>` order (see the `LOG_*` indices).
pub const LOG_CATEGORIES: &[LogCategory] = &[
    LogCategory {
        name: "logEvents",
        description: "life cycle: instantiation, initialization, termination, reset, FMU state save and restore",
    },
    LogCategory {
        name: "logStatusWarning",
        description: "calls that return fmi2Warning: the call was done, with a remark (always logged)",
    },
    LogCategory {
        name: "logStatusDiscard",
        description: "calls that return fmi2Discard (status queries the FMU cannot answer)",
    },
    LogCategory {
        name: "logStatusError",
        description: "calls refused with fmi2Error, naming the function, the variable or argument and why (always logged)",
    },
    LogCategory {
        name: "logAll",
        description: "all categories",
    },
];

/// The GUID of this interface, `{xxxxxxxx-xxxx-xxxx-xxxx-xxxxxxxxxxxx}`: a 128-bit FNV-1a
/// hash of the complete model description (every attribute of every variable, the units,
/// the log categories, the capability flags and the default experiment) written without
/// its `guid` attribute. Computed once per process here (for `modelDescription.xml` and the
/// tools); the FMU does not compute it: its `build.rs` calls this function and compiles the
/// result in as `emlog_ins_fmu::GUID`.
pub fn guid() -> &'static str {
    static GUID: OnceLock<String> = OnceLock::new();
    GUID.get_or_init(|| guid_for(variables()))
}

/// Finds a log category by name.
pub fn find_log_category(name: &str) -> Option<usize> {
    LOG_CATEGORIES.iter().position(|c| c.name == name)
}
