//! The FMI 2.0 Co-Simulation state machine: the states an instance can be in, and the
//! allowed-state masks of the functions (after the standard's state diagram, as in the
//! Reference FMUs).

use std::fmt;

/// The FMI 2.0 Co-Simulation states an instance can be in (each a bit, for the masks; the
/// bit is also the state's code in serialized FMU states).
///
/// `stepInProgress`, `stepFailed` and `stepCanceled` do not occur: `fmi2DoStep` is
/// synchronous and a refused step changes nothing (the instance stays in `StepComplete`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u32)]
pub enum FmiState {
    /// After `fmi2Instantiate` or `fmi2Reset`.
    Instantiated = 1,
    /// Between `fmi2EnterInitializationMode` and `fmi2ExitInitializationMode`.
    InitializationMode = 2,
    /// Ready for `fmi2DoStep`.
    StepComplete = 4,
    /// After `fmi2Terminate`.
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
}

impl fmt::Display for FmiState {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            FmiState::Instantiated => "Instantiated",
            FmiState::InitializationMode => "Initialization Mode",
            FmiState::StepComplete => "Step Complete",
            FmiState::Terminated => "Terminated",
            FmiState::Error => "Error",
        })
    }
}

/// Allowed-state masks of the functions.
pub(crate) mod mask {
    use super::FmiState::*;
    /// Every state of a living instance.
    pub const ANY: u32 = Instantiated as u32
        | InitializationMode as u32
        | StepComplete as u32
        | Terminated as u32
        | Error as u32;
    /// `fmi2SetupExperiment`, `fmi2EnterInitializationMode`.
    pub const INSTANTIATED: u32 = Instantiated as u32;
    /// `fmi2ExitInitializationMode`.
    pub const INITIALIZATION: u32 = InitializationMode as u32;
    /// `fmi2DoStep`, `fmi2Terminate`.
    pub const STEP_COMPLETE: u32 = StepComplete as u32;
    /// `fmi2Get{Real,Integer,Boolean,String}`, `fmi2GetDirectionalDerivative`.
    pub const GET: u32 =
        InitializationMode as u32 | StepComplete as u32 | Terminated as u32 | Error as u32;
    /// `fmi2Set{Real,Integer,Boolean,String}`, `fmi2SetRealInputDerivatives`.
    pub const SET: u32 = Instantiated as u32 | InitializationMode as u32 | StepComplete as u32;
    /// `fmi2GetRealOutputDerivatives`.
    pub const OUTPUT_DERIVATIVES: u32 = StepComplete as u32 | Terminated as u32 | Error as u32;
    /// `fmi2Get*Status`.
    pub const STATUS: u32 = StepComplete as u32 | Terminated as u32;
}
