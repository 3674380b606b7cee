//! `modelDescription.xml` and the GUID.

use crate::table::{format_real, unit_definitions, Causality, Initial, Variable};
use crate::{
    variables, DEFAULT_START_TIME, DEFAULT_STEP_SIZE, DEFAULT_STOP_TIME, LOG_CATEGORIES,
    MODEL_IDENTIFIER,
};
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, Event};
use quick_xml::Writer;

/// The `modelDescription.xml` of the FMU: [`variables`] with [`crate::guid`].
pub fn model_description_xml() -> String {
    render(variables(), Some(crate::guid()))
}

/// The `modelDescription.xml` for an arbitrary variable table, with its own GUID
/// ([`guid_for`]). Used by tests to show that every field reaches the XML and the GUID.
pub fn model_description_xml_for(vars: &[Variable]) -> String {
    render(vars, Some(&guid_for(vars)))
}

/// The GUID of a variable table: the 128-bit FNV-1a hash of both its model descriptions,
/// FMI 2.0 written without the `guid` attribute followed by FMI 3.0 written without the
/// `instantiationToken` ([`crate::xml3`]), formatted `{8-4-4-4-12}` in lower-case hex. One
/// fingerprint of everything either FMU declares: the FMI 2.0 `guid` and the FMI 3.0
/// `instantiationToken` are this same string.
pub fn guid_for(vars: &[Variable]) -> String {
    let mut text = render(vars, None);
    text.push_str(&crate::xml3::render(vars, None));
    let h = fnv1a_128(text.as_bytes());
    let x = format!("{h:032x}");
    format!(
        "{{{}-{}-{}-{}-{}}}",
        &x[0..8],
        &x[8..12],
        &x[12..16],
        &x[16..20],
        &x[20..32]
    )
}

/// FNV-1a, 128-bit.
fn fnv1a_128(bytes: &[u8]) -> u128 {
    const OFFSET: u128 = 0x6c62_272e_07bb_0142_62b8_2175_6295_c58d;
    const PRIME: u128 = 0x0000_0000_0100_0000_0000_0000_0000_013b;
    bytes
        .iter()
        .fold(OFFSET, |h, &b| (h ^ u128::from(b)).wrapping_mul(PRIME))
}

pub(crate) fn start(name: &str, attrs: &[(&str, &str)]) -> BytesStart<'static> {
    let mut e = BytesStart::new(name.to_owned());
    for a in attrs {
        e.push_attribute(*a);
    }
    e
}

pub(crate) struct Xml(pub(crate) Writer<Vec<u8>>);

impl Xml {
    pub(crate) fn open(&mut self, name: &str, attrs: &[(&str, &str)]) {
        self.0
            .write_event(Event::Start(start(name, attrs)))
            .expect("writing to a Vec cannot fail");
    }
    pub(crate) fn close(&mut self, name: &str) {
        self.0
            .write_event(Event::End(BytesEnd::new(name.to_owned())))
            .expect("writing to a Vec cannot fail");
    }
    pub(crate) fn empty(&mut self, name: &str, attrs: &[(&str, &str)]) {
        self.0
            .write_event(Event::Empty(start(name, attrs)))
            .expect("writing to a Vec cannot fail");
    }
}

fn render(vars: &[Variable], guid: Option<&str>) -> String {
    let mut x = Xml(Writer::new_with_indent(Vec::new(), b' ', 2));
    x.0.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))
        .expect("writing to a Vec cannot fail");

    let version = env!("CARGO_PKG_VERSION");
    let tool = format!("emlog-ins-model-description {version}");
    let n_event_indicators = "0";
    let mut root: Vec<(&str, &str)> = vec![("fmiVersion", "2.0"), ("modelName", MODEL_IDENTIFIER)];
    if let Some(g) = guid {
        root.push(("guid", g));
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
        ("numberOfEventIndicators", n_event_indicators),
    ]);
    x.open("fmiModelDescription", &root);

    x.empty(
        "CoSimulation",
        &[
            ("modelIdentifier", MODEL_IDENTIFIER),
            ("needsExecutionTool", "false"),
            ("canHandleVariableCommunicationStepSize", "true"),
            ("canInterpolateInputs", "false"),
            ("canBeInstantiatedOnlyOncePerProcess", "false"),
            ("canNotUseMemoryManagementFunctions", "true"),
            ("canGetAndSetFMUstate", "true"),
            ("canSerializeFMUstate", "true"),
            ("providesDirectionalDerivative", "false"),
        ],
    );

    // Units.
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
        x.empty(
            "Category",
            &[("name", c.name), ("description", c.description)],
        );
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
    for (i, v) in vars.iter().enumerate() {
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
        let comment = format!(" index {} ", i + 1);
        x.0.write_event(Event::Comment(quick_xml::events::BytesText::new(&comment)))
            .expect("writing to a Vec cannot fail");
        x.open("ScalarVariable", &attrs);
        let (min, max, st) = (
            v.min.map(format_real),
            v.max.map(format_real),
            v.start.map(|s| s.xml_value()),
        );
        let mut t: Vec<(&str, &str)> = Vec::new();
        if let Some(u) = v.unit {
            t.push(("unit", u));
        }
        if let Some(d) = v.display_unit {
            t.push(("displayUnit", d));
        }
        if let Some(m) = &min {
            t.push(("min", m));
        }
        if let Some(m) = &max {
            t.push(("max", m));
        }
        if let Some(s) = &st {
            t.push(("start", s));
        }
        x.empty(v.var_type.xml_name(), &t);
        x.close("ScalarVariable");
    }
    x.close("ModelVariables");

    // Model structure: 1-based indices into ModelVariables.
    let outputs: Vec<usize> = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(i, _)| i + 1)
        .collect();
    let initial_unknowns: Vec<usize> = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output && v.initial == Some(Initial::Calculated))
        .map(|(i, _)| i + 1)
        .collect();
    // In Initialization Mode the outputs are the solution of the filter built from the
    // parameters (no input has been integrated yet): they depend on every parameter and on
    // no input.
    let parameters = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Parameter && v.initial == Some(Initial::Exact))
        .map(|(i, _)| (i + 1).to_string())
        .collect::<Vec<_>>()
        .join(" ");
    x.open("ModelStructure", &[]);
    x.open("Outputs", &[]);
    for i in &outputs {
        let idx = i.to_string();
        // No direct feedthrough: outputs change only in fmi2DoStep (and initialization).
        x.empty("Unknown", &[("index", &idx), ("dependencies", "")]);
    }
    x.close("Outputs");
    x.open("InitialUnknowns", &[]);
    for i in &initial_unknowns {
        let idx = i.to_string();
        x.empty("Unknown", &[("index", &idx), ("dependencies", &parameters)]);
    }
    x.close("InitialUnknowns");
    x.close("ModelStructure");

    x.close("fmiModelDescription");
    let mut s = String::from_utf8(x.0.into_inner()).expect("quick-xml writes UTF-8");
    s.push('\n');
    s
}
