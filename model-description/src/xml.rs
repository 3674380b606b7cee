//! `modelDescription.xml` and the GUID.

use crate::table::Variable;
use crate::writer::{Structure, VariableText, Xml};
use crate::{variables, MODEL_IDENTIFIER};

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
/// `instantiationToken` (the crate's `xml3` module), formatted `{8-4-4-4-12}` in lower-case hex. One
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

fn render(vars: &[Variable], guid: Option<&str>) -> String {
    let mut x = Xml::new();
    let n_event_indicators = "0";
    x.open_root(
        "2.0",
        guid.map(|g| ("guid", g)),
        &[("numberOfEventIndicators", n_event_indicators)],
    );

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
    x.unit_definitions(vars);
    x.log_categories(str::to_owned);
    x.default_experiment();

    x.open("ModelVariables", &[]);
    for (i, v) in vars.iter().enumerate() {
        let text = VariableText::new(v);
        x.comment(&format!(" index {} ", i + 1));
        x.open("ScalarVariable", &text.variable());
        x.empty(v.var_type.xml_name(), &text.typed());
        x.close("ScalarVariable");
    }
    x.close("ModelVariables");

    // Model structure: 1-based indices into ModelVariables.
    let s = Structure::of(vars, |i, _| (i + 1).to_string());
    x.open("ModelStructure", &[]);
    x.open("Outputs", &[]);
    for idx in &s.outputs {
        // No direct feedthrough: outputs change only in fmi2DoStep (and initialization).
        x.empty("Unknown", &[("index", idx), ("dependencies", "")]);
    }
    x.close("Outputs");
    x.open("InitialUnknowns", &[]);
    for idx in &s.initial_unknowns {
        x.empty(
            "Unknown",
            &[("index", idx), ("dependencies", &s.dependencies)],
        );
    }
    x.close("InitialUnknowns");
    x.close("ModelStructure");

    x.close("fmiModelDescription");
    x.finish()
}
