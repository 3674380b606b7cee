//! The states an instance can be in, common to FMI 2.0 and FMI 3.0 Co-Simulation as this FMU
//! implements them, and their names in each version. The allowed-state masks of the
//! functions are version-specific: [`crate::fmi2::api::mask`] and [`crate::fmi3::api::mask`].
//!
//! FMI 3.0's Co-Simulation state machine has more states (Event Mode, Configuration Mode,
//! Reconfiguration Mode, Intermediate Update Mode, Step Discarded); this FMU never enters
//! them: it has no event mode (`hasEventMode="false"`), no structural parameters, no
//! intermediate update, and a refused step changes nothing.

use emlog_ins_model_description::FmiVersion;
use std::fmt;

/// The states an instance can be in (each a bit, for the masks; the bit is also the state's
/// code in serialized FMU states, the same in both versions).
///
/// FMI 2.0's `stepInProgress`, `stepFailed` and `stepCanceled` do not occur: `fmi2DoStep`
/// is synchronous and a refused step changes nothing (the instance stays in `StepComplete`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u32)]
pub enum FmiState {
    /// After instantiation or reset.
    Instantiated = 1,
    /// Between entering and exiting Initialization Mode.
    InitializationMode = 2,
    /// Ready for a step: FMI 2.0 "Step Complete", FMI 3.0 "Step Mode".
    StepComplete = 4,
    /// After termination.
    Terminated = 8,
    /// After an internal failure (a caught panic): only getters, state restore, reset and
    /// free are allowed.
    Error = 16,
}

impl FmiState {
    /// Every state.
    pub const ALL: [FmiState; 5] = [
        FmiState::Instantiated,
        FmiState::InitializationMode,
        FmiState::StepComplete,
        FmiState::Terminated,
        FmiState::Error,
    ];

    /// The code used in serialized states (the state's mask bit).
    pub const fn code(self) -> u32 {
        self as u32
    }

    /// The state of a code (inverse of [`FmiState::code`]).
    pub fn from_code(c: u32) -> Option<Self> {
        Self::ALL.into_iter().find(|s| s.code() == c)
    }

    /// The state's name in the standard of `version`.
    pub fn name(self, version: FmiVersion) -> &'static str {
        match (self, version) {
            (FmiState::Instantiated, _) => "Instantiated",
            (FmiState::InitializationMode, _) => "Initialization Mode",
            (FmiState::StepComplete, FmiVersion::V2) => "Step Complete",
            (FmiState::StepComplete, FmiVersion::V3) => "Step Mode",
            (FmiState::Terminated, _) => "Terminated",
            (FmiState::Error, _) => "Error",
        }
    }
}

/// The FMI 2.0 name.
impl fmt::Display for FmiState {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name(FmiVersion::V2))
    }
}

/// An instance's state and the FMI version it is driven by: what the model is told on each
/// call (displayed with the version's name of the state).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Phase {
    /// The state.
    pub state: FmiState,
    /// The FMI version of the instance.
    pub version: FmiVersion,
}

impl fmt::Display for Phase {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.state.name(self.version))
    }
}

/// Bits of a mask.
pub(crate) const fn bits(states: &[FmiState]) -> u32 {
    let mut m = 0;
    let mut i = 0;
    while i < states.len() {
        m |= states[i] as u32;
        i += 1;
    }
    m
}

/// Every state of a living instance.
pub(crate) const ANY: u32 = bits(&FmiState::ALL);
