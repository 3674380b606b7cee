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

use crate::table::{format_real, unit_definitions, Causality, Initial, VarType, Variable};
use crate::xml::Xml;
use crate::{
    DEFAULT_START_TIME, DEFAULT_STEP_SIZE, DEFAULT_STOP_TIME, INDEPENDENT_NAME, INDEPENDENT_VR,
    LOG_CATEGORIES, MODEL_IDENTIFIER,
};
use quick_xml::events::{BytesDecl, Event};
use quick_xml::Writer;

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
    let mut x = Xml(Writer::new_with_indent(Vec::new(), b' ', 2));
    x.0.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))
        .expect("writing to a Vec cannot fail");

    let version = env!("CARGO_PKG_VERSION");
    let tool = format!("emlog-ins-model-description {version}");
    let mut root: Vec<(&str, &str)> = vec![("fmiVersion", "3.0"), ("modelName", MODEL_IDENTIFIER)];
    if let Some(t) = token {
        root.push(("instantiationToken", t));
    }
    root.extend([
        (
            "description",
            "Strapdown INS aided by an electromagnetic speed log, with the 15-state in-motion alignment Kalman filter of Yu & Jeon",
        ),
        ("version", version),
        ("license", "MIT OR Apache-2.0"),
        ("generationTool", tool.as_str()),
        ("variableNamingConvention", "structured"),
    ]);
    x.open("fmiModelDescription", &root);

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

    x.open("UnitDefinitions", &[]);
    for u in unit_definitions(vars) {
        match (u.base, u.display_units.is_empty()) {
            (None, true) => x.empty("Unit", &[("name", u.name)]),
            _ => {
                x.open("Unit", &[("name", u.name)]);
                if let Some(b) = u.base {
                    let (m, s, rad) = (b.m.to_string(), b.s.to_string(), b.rad.to_string());
                    let mut attrs = Vec::new();
                    if b.m != 0 {
                        attrs.push(("m", m.as_str()));
                    }
                    if b.s != 0 {
                        attrs.push(("s", s.as_str()));
                    }
                    if b.rad != 0 {
                        attrs.push(("rad", rad.as_str()));
                    }
                    x.empty("BaseUnit", &attrs);
                }
                for d in u.display_units {
                    let f = format_real(d.factor);
                    x.empty("DisplayUnit", &[("name", d.name), ("factor", &f)]);
                }
                x.close("Unit");
            }
        }
    }
    x.close("UnitDefinitions");

    x.open("LogCategories", &[]);
    for c in LOG_CATEGORIES {
        let d = fmi3_text(c.description);
        x.empty("Category", &[("name", c.name), ("description", &d)]);
    }
    x.close("LogCategories");

    let (t0, t1, dt) = (
        format_real(DEFAULT_START_TIME),
        format_real(DEFAULT_STOP_TIME),
        format_real(DEFAULT_STEP_SIZE),
    );
    x.empty(
        "DefaultExperiment",
        &[("startTime", &t0), ("stopTime", &t1), ("stepSize", &dt)],
    );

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
        let vr = v.value_reference.to_string();
        let mut attrs = vec![
            ("name", v.name),
            ("valueReference", vr.as_str()),
            ("description", v.description),
            ("causality", v.causality.xml_name()),
            ("variability", v.variability.xml_name()),
        ];
        if let Some(init) = v.initial {
            attrs.push(("initial", init.xml_name()));
        }
        let (min, max, st) = (
            v.min.map(format_real),
            v.max.map(format_real),
            v.start.map(|s| s.xml_value()),
        );
        if let Some(u) = v.unit {
            attrs.push(("unit", u));
        }
        if let Some(d) = v.display_unit {
            attrs.push(("displayUnit", d));
        }
        if let Some(m) = &min {
            attrs.push(("min", m));
        }
        if let Some(m) = &max {
            attrs.push(("max", m));
        }
        if let Some(s) = &st {
            attrs.push(("start", s));
        }
        x.empty(fmi3_type_name(v.var_type), &attrs);
    }
    x.close("ModelVariables");

    // In Initialization Mode the outputs are the solution of the filter built from the
    // parameters: they depend on every parameter and on no input. In Step Mode outputs change
    // only in fmi3DoStep: no direct feedthrough.
    let parameters = vars
        .iter()
        .filter(|v| v.causality == Causality::Parameter && v.initial == Some(Initial::Exact))
        .map(|v| v.value_reference.to_string())
        .collect::<Vec<_>>()
        .join(" ");
    x.open("ModelStructure", &[]);
    for v in vars.iter().filter(|v| v.causality == Causality::Output) {
        let vr = v.value_reference.to_string();
        x.empty("Output", &[("valueReference", &vr), ("dependencies", "")]);
    }
    for v in vars
        .iter()
        .filter(|v| v.causality == Causality::Output && v.initial == Some(Initial::Calculated))
    {
        let vr = v.value_reference.to_string();
        x.empty(
            "InitialUnknown",
            &[("valueReference", &vr), ("dependencies", &parameters)],
        );
    }
    x.close("ModelStructure");

    x.close("fmiModelDescription");
    let mut s = String::from_utf8(x.0.into_inner()).expect("quick-xml writes UTF-8");
    s.push('\n');
    s
}
