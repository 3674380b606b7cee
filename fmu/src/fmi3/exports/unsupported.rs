//! The functions of the other interface types (Model Exchange, Scheduled Execution), of Event
//! Mode, clocks, Configuration Mode and the optional capabilities this FMU does not have:
//! each checks its instance, logs why it refuses and returns `fmi3Error`, in every state.

use super::call;
use crate::fmi::Refusal;
use crate::fmi3::api::mask;
use crate::fmi3::*;

const EVENT_MODE: &str =
    "this FMU has no Event Mode (hasEventMode=\"false\": its Kalman updates happen inside fmi3DoStep)";
const CLOCKS: &str = "this FMU has no clocks";
const CONFIGURATION: &str = "this FMU has no structural parameters, hence no Configuration Mode";
const MODEL_EXCHANGE: &str = "this FMU is Co-Simulation only (no Model Exchange)";

macro_rules! unsupported {
    ($($(#[$doc:meta])* $name:ident ( $($arg:ident : $t:ty),* ) => $why:expr;)*) => {$(
        $(#[$doc])*
        ///
        /// # Safety
        /// `instance` is NULL or a living instance; the other arguments are not read.
        #[no_mangle]
        pub unsafe extern "C" fn $name(instance: fmi3Instance $(, $arg: $t)*) -> fmi3Status {
            let _ = ($($arg,)*);
            call(instance, stringify!($name), mask::ANY, |_| {
                Err(Refusal::error(format!("not supported: {}", $why)))
            })
        }
    )*};
}

unsupported! {
    /// `fmi3EnterEventMode`: not supported (no Event Mode).
    fmi3EnterEventMode() => EVENT_MODE;
    /// `fmi3EvaluateDiscreteStates`: not supported (no Event Mode).
    fmi3EvaluateDiscreteStates() => EVENT_MODE;
    /// `fmi3UpdateDiscreteStates`: not supported (no Event Mode).
    fmi3UpdateDiscreteStates(
        discreteStatesNeedUpdate: *mut fmi3Boolean,
        terminateSimulation: *mut fmi3Boolean,
        nominalsOfContinuousStatesChanged: *mut fmi3Boolean,
        valuesOfContinuousStatesChanged: *mut fmi3Boolean,
        nextEventTimeDefined: *mut fmi3Boolean,
        nextEventTime: *mut fmi3Float64
    ) => EVENT_MODE;
    /// `fmi3EnterConfigurationMode`: not supported (no structural parameters).
    fmi3EnterConfigurationMode() => CONFIGURATION;
    /// `fmi3ExitConfigurationMode`: not supported (no structural parameters).
    fmi3ExitConfigurationMode() => CONFIGURATION;
    /// `fmi3GetIntervalDecimal`: not supported (no clocks).
    fmi3GetIntervalDecimal(
        valueReferences: *const fmi3ValueReference,
        nValueReferences: usize,
        intervals: *mut fmi3Float64,
        qualifiers: *mut fmi3IntervalQualifier
    ) => CLOCKS;
    /// `fmi3GetIntervalFraction`: not supported (no clocks).
    fmi3GetIntervalFraction(
        valueReferences: *const fmi3ValueReference,
        nValueReferences: usize,
        counters: *mut fmi3UInt64,
        resolutions: *mut fmi3UInt64,
        qualifiers: *mut fmi3IntervalQualifier
    ) => CLOCKS;
    /// `fmi3GetShiftDecimal`: not supported (no clocks).
    fmi3GetShiftDecimal(
        valueReferences: *const fmi3ValueReference,
        nValueReferences: usize,
        shifts: *mut fmi3Float64
    ) => CLOCKS;
    /// `fmi3GetShiftFraction`: not supported (no clocks).
    fmi3GetShiftFraction(
        valueReferences: *const fmi3ValueReference,
        nValueReferences: usize,
        counters: *mut fmi3UInt64,
        resolutions: *mut fmi3UInt64
    ) => CLOCKS;
    /// `fmi3SetIntervalDecimal`: not supported (no clocks).
    fmi3SetIntervalDecimal(
        valueReferences: *const fmi3ValueReference,
        nValueReferences: usize,
        intervals: *const fmi3Float64
    ) => CLOCKS;
    /// `fmi3SetIntervalFraction`: not supported (no clocks).
    fmi3SetIntervalFraction(
        valueReferences: *const fmi3ValueReference,
        nValueReferences: usize,
        counters: *const fmi3UInt64,
        resolutions: *const fmi3UInt64
    ) => CLOCKS;
    /// `fmi3SetShiftDecimal`: not supported (no clocks).
    fmi3SetShiftDecimal(
        valueReferences: *const fmi3ValueReference,
        nValueReferences: usize,
        shifts: *const fmi3Float64
    ) => CLOCKS;
    /// `fmi3SetShiftFraction`: not supported (no clocks).
    fmi3SetShiftFraction(
        valueReferences: *const fmi3ValueReference,
        nValueReferences: usize,
        counters: *const fmi3UInt64,
        resolutions: *const fmi3UInt64
    ) => CLOCKS;
    /// `fmi3GetNumberOfVariableDependencies`: not supported
    /// (`providesPerElementDependencies="false"`).
    fmi3GetNumberOfVariableDependencies(
        valueReference: fmi3ValueReference,
        nDependencies: *mut usize
    ) => "per-element dependencies are not provided (providesPerElementDependencies=\"false\"); modelDescription.xml's ModelStructure lists them";
    /// `fmi3GetVariableDependencies`: not supported (`providesPerElementDependencies="false"`).
    fmi3GetVariableDependencies(
        dependent: fmi3ValueReference,
        elementIndicesOfDependent: *mut usize,
        independents: *mut fmi3ValueReference,
        elementIndicesOfIndependents: *mut usize,
        dependencyKinds: *mut fmi3DependencyKind,
        nDependencies: usize
    ) => "per-element dependencies are not provided (providesPerElementDependencies=\"false\"); modelDescription.xml's ModelStructure lists them";
    /// `fmi3GetDirectionalDerivative`: not supported (`providesDirectionalDerivatives="false"`).
    fmi3GetDirectionalDerivative(
        unknowns: *const fmi3ValueReference,
        nUnknowns: usize,
        knowns: *const fmi3ValueReference,
        nKnowns: usize,
        seed: *const fmi3Float64,
        nSeed: usize,
        sensitivity: *mut fmi3Float64,
        nSensitivity: usize
    ) => "this FMU provides no directional derivatives (providesDirectionalDerivatives=\"false\")";
    /// `fmi3GetAdjointDerivative`: not supported (`providesAdjointDerivatives="false"`).
    fmi3GetAdjointDerivative(
        unknowns: *const fmi3ValueReference,
        nUnknowns: usize,
        knowns: *const fmi3ValueReference,
        nKnowns: usize,
        seed: *const fmi3Float64,
        nSeed: usize,
        sensitivity: *mut fmi3Float64,
        nSensitivity: usize
    ) => "this FMU provides no adjoint derivatives (providesAdjointDerivatives=\"false\")";
    /// `fmi3GetOutputDerivatives`: not supported (`maxOutputDerivativeOrder="0"`).
    fmi3GetOutputDerivatives(
        valueReferences: *const fmi3ValueReference,
        nValueReferences: usize,
        orders: *const fmi3Int32,
        values: *mut fmi3Float64,
        nValues: usize
    ) => "this FMU provides no output derivatives (maxOutputDerivativeOrder=\"0\")";
    /// `fmi3EnterContinuousTimeMode`: not supported (Model Exchange).
    fmi3EnterContinuousTimeMode() => MODEL_EXCHANGE;
    /// `fmi3CompletedIntegratorStep`: not supported (Model Exchange).
    fmi3CompletedIntegratorStep(
        noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
        enterEventMode: *mut fmi3Boolean,
        terminateSimulation: *mut fmi3Boolean
    ) => MODEL_EXCHANGE;
    /// `fmi3SetTime`: not supported (Model Exchange; a Co-Simulation FMU's time advances in
    /// `fmi3DoStep`).
    fmi3SetTime(time: fmi3Float64) => MODEL_EXCHANGE;
    /// `fmi3SetContinuousStates`: not supported (Model Exchange).
    fmi3SetContinuousStates(
        continuousStates: *const fmi3Float64,
        nContinuousStates: usize
    ) => MODEL_EXCHANGE;
    /// `fmi3GetContinuousStateDerivatives`: not supported (Model Exchange).
    fmi3GetContinuousStateDerivatives(
        derivatives: *mut fmi3Float64,
        nContinuousStates: usize
    ) => MODEL_EXCHANGE;
    /// `fmi3GetEventIndicators`: not supported (Model Exchange).
    fmi3GetEventIndicators(eventIndicators: *mut fmi3Float64, nEventIndicators: usize) => MODEL_EXCHANGE;
    /// `fmi3GetContinuousStates`: not supported (Model Exchange).
    fmi3GetContinuousStates(continuousStates: *mut fmi3Float64, nContinuousStates: usize) => MODEL_EXCHANGE;
    /// `fmi3GetNominalsOfContinuousStates`: not supported (Model Exchange).
    fmi3GetNominalsOfContinuousStates(nominals: *mut fmi3Float64, nContinuousStates: usize) => MODEL_EXCHANGE;
    /// `fmi3GetNumberOfEventIndicators`: not supported (Model Exchange).
    fmi3GetNumberOfEventIndicators(nEventIndicators: *mut usize) => MODEL_EXCHANGE;
    /// `fmi3GetNumberOfContinuousStates`: not supported (Model Exchange).
    fmi3GetNumberOfContinuousStates(nContinuousStates: *mut usize) => MODEL_EXCHANGE;
    /// `fmi3ActivateModelPartition`: not supported (Scheduled Execution).
    fmi3ActivateModelPartition(
        clockReference: fmi3ValueReference,
        activationTime: fmi3Float64
    ) => "this FMU is Co-Simulation only (no Scheduled Execution)";
}
