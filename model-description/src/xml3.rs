//! The FMI 3.0 `modelDescription.xml`, from the same variable table as the FMI 2.0 one.
//!
//! What differs from FMI 2.0 is only how the table is written: the types are `Float64`,
//! `Int32` and `Boolean` elements directly in `<ModelVariables>`; FMI 3.0 requires exactly
//! one variable of causality `independent`, the FMU's time ([`INDEPENDENT_NAME`], value
//! reference [`INDEPENDENT_VR`], outside every block of the table); `<ModelStructure>` lists
//! `<Output>` and `<InitialUnknown>` by value reference; the `CoSimulation` element has the
//! FMI 3.0 capability flags. Names, value references, units, display units, descriptions,
//! start values, ranges, causality, variability and `initial` are the table's.
//!
//! `hasEventMode="false"`: the FMU has no events to handle. Its only discrete changes are the
//! Kalman updates at every `kf.period`, which happen inside `fmi3DoStep` on the filter's own
//! grid; the inputs are held over a step and there are no clocks, so an importer has nothing
//! to do in Event Mode. `providesIntermediateUpdate="false"`: a step is one transaction of
//! the core (all of it or, when refused, none of it); exposing the sub-steps through the
//! intermediate-update callback would let a host see and set values in the middle of it, and
//! with inputs held there is nothing it could usefully change there.

use crate::table::{VarType, Variable};
use crate::writer::{Structure, VariableText, Xml};
use crate::{INDEPENDENT_NAME, INDEPENDENT_VR, MODEL_IDENTIFIER};

/// The FMI 3.0 `modelDescription.xml` of the FMU: [`crate::variables`] with the
/// instantiation token [`crate::guid`] (the same string as the FMI 2.0 GUID).
pub fn model_description_xml3() -> String {
    render(crate::variables(), Some(crate::guid()))
}

/// The FMI 3.0 `modelDescription.xml` for an arbitrary variable table, with its own token
/// ([`crate::guid_for`]).
pub fn model_description_xml3_for(vars: &[Variable]) -> String {
    render(vars, Some(&crate::guid_for(vars)))
}

/// The FMI 3.0 element name of a type.
pub fn fmi3_type_name(t: VarType) -> &'static str {
    match t {
        VarType::Real => "Float64",
        VarType::Integer => "Int32",
        VarType::Boolean => "Boolean",
    }
}

/// The log categories' descriptions name FMI 2.0 statuses; FMI 3.0 has the same ones.
fn fmi3_text(s: &str) -> String {
    s.replace("fmi2", "fmi3")
}

pub(crate) fn render(vars: &[Variable], token: Option<&str>) -> String {
    let mut x = Xml::new();
    x.open_root("3.0", token.map(|t| ("instantiationToken", t)), &[]);

    x.empty(
        "CoSimulation",
        &[
            ("modelIdentifier", MODEL_IDENTIFIER),
            ("needsExecutionTool", "false"),
            ("canBeInstantiatedOnlyOncePerProcess", "false"),
            ("canGetAndSetFMUState", "true"),
            ("canSerializeFMUState", "true"),
            ("providesDirectionalDerivatives", "false"),
            ("providesAdjointDerivatives", "false"),
            ("providesPerElementDependencies", "false"),
            ("canHandleVariableCommunicationStepSize", "true"),
            ("maxOutputDerivativeOrder", "0"),
            ("providesIntermediateUpdate", "false"),
            ("mightReturnEarlyFromDoStep", "false"),
            ("canReturnEarlyAfterIntermediateUpdate", "false"),
            ("hasEventMode", "false"),
            ("providesEvaluateDiscreteStates", "false"),
        ],
    );
    x.unit_definitions(vars);
    x.log_categories(fmi3_text);
    x.default_experiment();

    x.open("ModelVariables", &[]);
    let time_vr = INDEPENDENT_VR.to_string();
    x.empty(
        "Float64",
        &[
            ("name", INDEPENDENT_NAME),
            ("valueReference", &time_vr),
            (
                "description",
                "simulation time: the FMU's current communication point (FMI 3.0's independent variable; read only)",
            ),
            ("causality", "independent"),
            ("variability", "continuous"),
            ("unit", "s"),
        ],
    );
    for v in vars {
        let text = VariableText::new(v);
        let mut attrs = text.variable();
        attrs.extend(text.typed());
        x.empty(fmi3_type_name(v.var_type), &attrs);
    }
    x.close("ModelVariables");

    // In Initialization Mode the outputs are the solution of the filter built from the
    // parameters: they depend on every parameter and on no input. In Step Mode outputs change
    // only in fmi3DoStep: no direct feedthrough.
    let s = Structure::of(vars, |_, v| v.value_reference.to_string());
    x.open("ModelStructure", &[]);
    for vr in &s.outputs {
        x.empty("Output", &[("valueReference", vr), ("dependencies", "")]);
    }
    for vr in &s.initial_unknowns {
        x.empty(
            "InitialUnknown",
            &[("valueReference", vr), ("dependencies", &s.dependencies)],
        );
    }
    x.close("ModelStructure");

    x.close("fmiModelDescription");
    x.finish()
}
