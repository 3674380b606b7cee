//! What the FMI 2.0 ([`crate::xml`]) and FMI 3.0 ([`crate::xml3`]) `modelDescription.xml`
//! writers share: the XML writer and the parts of the document that both versions write
//! alike (the root's common attributes, the units, the log categories, the default
//! experiment, a variable's attributes and the model structure's dependencies). What differs
//! between the versions stays in their modules.

use crate::table::{format_real, unit_definitions, Causality, Initial, Variable};
use crate::{
    DEFAULT_START_TIME, DEFAULT_STEP_SIZE, DEFAULT_STOP_TIME, LOG_CATEGORIES, MODEL_IDENTIFIER,
};
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, BytesText, Event};
use quick_xml::Writer;

/// The FMU's description, the root's `description` attribute.
const DESCRIPTION: &str = "Strapdown INS aided by an electromagnetic speed log, with the in-motion alignment Kalman filter of Yu & Jeon extended to 17 states (the horizontal position errors)";

fn start(name: &str, attrs: &[(&str, &str)]) -> BytesStart<'static> {
    let mut e = BytesStart::new(name.to_owned());
    for a in attrs {
        e.push_attribute(*a);
    }
    e
}

/// An indented XML document being written.
pub(crate) struct Xml(Writer<Vec<u8>>);

impl Xml {
    /// A new document: the XML declaration written.
    pub(crate) fn new() -> Self {
        let mut x = Xml(Writer::new_with_indent(Vec::new(), b' ', 2));
        x.write(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)));
        x
    }
    fn write(&mut self, e: Event<'_>) {
        self.0.write_event(e).expect("writing to a Vec cannot fail");
    }
    pub(crate) fn open(&mut self, name: &str, attrs: &[(&str, &str)]) {
        self.write(Event::Start(start(name, attrs)));
    }
    pub(crate) fn close(&mut self, name: &str) {
        self.write(Event::End(BytesEnd::new(name.to_owned())));
    }
    pub(crate) fn empty(&mut self, name: &str, attrs: &[(&str, &str)]) {
        self.write(Event::Empty(start(name, attrs)));
    }
    pub(crate) fn comment(&mut self, text: &str) {
        self.write(Event::Comment(BytesText::new(text)));
    }
    /// The document, ending in a newline.
    pub(crate) fn finish(self) -> String {
        let mut s = String::from_utf8(self.0.into_inner()).expect("quick-xml writes UTF-8");
        s.push('\n');
        s
    }

    /// Opens `<fmiModelDescription>` of `fmi_version`: the token (`guid` or
    /// `instantiationToken`) when there is one, the attributes both versions have, then
    /// `extra`.
    pub(crate) fn open_root(
        &mut self,
        fmi_version: &str,
        token: Option<(&str, &str)>,
        extra: &[(&str, &str)],
    ) {
        let version = env!("CARGO_PKG_VERSION");
        let tool = format!("emlog-ins-model-description {version}");
        let mut root: Vec<(&str, &str)> =
            vec![("fmiVersion", fmi_version), ("modelName", MODEL_IDENTIFIER)];
        root.extend(token);
        root.extend([
            ("description", DESCRIPTION),
            ("version", version),
            ("license", "MIT OR Apache-2.0"),
            ("generationTool", tool.as_str()),
            ("variableNamingConvention", "structured"),
        ]);
        root.extend_from_slice(extra);
        self.open("fmiModelDescription", &root);
    }

    /// `<UnitDefinitions>`: every unit of `vars` with its base unit and display units.
    pub(crate) fn unit_definitions(&mut self, vars: &[Variable]) {
        self.open("UnitDefinitions", &[]);
        for u in unit_definitions(vars) {
            match (u.base, u.display_units.is_empty()) {
                (None, true) => self.empty("Unit", &[("name", u.name)]),
                _ => {
                    self.open("Unit", &[("name", u.name)]);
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
                        self.empty("BaseUnit", &attrs);
                    }
                    for d in u.display_units {
                        let f = format_real(d.factor);
                        self.empty("DisplayUnit", &[("name", d.name), ("factor", &f)]);
                    }
                    self.close("Unit");
                }
            }
        }
        self.close("UnitDefinitions");
    }

    /// `<LogCategories>`, each description as `text` writes it for the version.
    pub(crate) fn log_categories(&mut self, text: impl Fn(&str) -> String) {
        self.open("LogCategories", &[]);
        for c in LOG_CATEGORIES {
            let d = text(c.description);
            self.empty("Category", &[("name", c.name), ("description", &d)]);
        }
        self.close("LogCategories");
    }

    /// `<DefaultExperiment>`.
    pub(crate) fn default_experiment(&mut self) {
        let (t0, t1, dt) = (
            format_real(DEFAULT_START_TIME),
            format_real(DEFAULT_STOP_TIME),
            format_real(DEFAULT_STEP_SIZE),
        );
        self.empty(
            "DefaultExperiment",
            &[("startTime", &t0), ("stopTime", &t1), ("stepSize", &dt)],
        );
    }
}

/// A variable's attributes as text: those of the variable itself (name to `initial`) and
/// those of its type (unit to start), which FMI 2.0 writes on two elements and FMI 3.0 on one.
pub(crate) struct VariableText<'a> {
    v: &'a Variable,
    vr: String,
    min: Option<String>,
    max: Option<String>,
    start: Option<String>,
}

impl<'a> VariableText<'a> {
    pub(crate) fn new(v: &'a Variable) -> Self {
        VariableText {
            v,
            vr: v.value_reference.to_string(),
            min: v.min.map(format_real),
            max: v.max.map(format_real),
            start: v.start.map(|s| s.xml_value()),
        }
    }

    /// name, valueReference, description, causality, variability and `initial` if any.
    pub(crate) fn variable(&self) -> Vec<(&str, &str)> {
        let v = self.v;
        let mut attrs = vec![
            ("name", v.name),
            ("valueReference", self.vr.as_str()),
            ("description", v.description),
            ("causality", v.causality.xml_name()),
            ("variability", v.variability.xml_name()),
        ];
        if let Some(init) = v.initial {
            attrs.push(("initial", init.xml_name()));
        }
        attrs
    }

    /// unit, displayUnit, min, max and start, those that are given.
    pub(crate) fn typed(&self) -> Vec<(&str, &str)> {
        let mut t: Vec<(&str, &str)> = Vec::new();
        if let Some(u) = self.v.unit {
            t.push(("unit", u));
        }
        if let Some(d) = self.v.display_unit {
            t.push(("displayUnit", d));
        }
        if let Some(m) = &self.min {
            t.push(("min", m));
        }
        if let Some(m) = &self.max {
            t.push(("max", m));
        }
        if let Some(s) = &self.start {
            t.push(("start", s));
        }
        t
    }
}

/// The model structure of `vars`, each variable named by `key` (its 1-based index in FMI 2.0,
/// its value reference in FMI 3.0, from its 0-based index and itself).
pub(crate) struct Structure {
    /// The outputs: no direct feedthrough (they change only in a step and in
    /// initialization), so none has dependencies.
    pub(crate) outputs: Vec<String>,
    /// The outputs calculated in Initialization Mode.
    pub(crate) initial_unknowns: Vec<String>,
    /// What every initial unknown depends on: in Initialization Mode the outputs are the
    /// solution of the filter built from the parameters (no input has been integrated yet),
    /// so every parameter (those of `initial="exact"`) and no input.
    pub(crate) dependencies: String,
}

impl Structure {
    pub(crate) fn of(vars: &[Variable], key: impl Fn(usize, &Variable) -> String) -> Self {
        let keys = |keep: fn(&Variable) -> bool| -> Vec<String> {
            let named = vars.iter().enumerate().filter(|(_, v)| keep(v));
            named.map(|(i, v)| key(i, v)).collect()
        };
        let outputs = keys(|v| v.causality == Causality::Output);
        let initial_unknowns =
            keys(|v| v.causality == Causality::Output && v.initial == Some(Initial::Calculated));
        let dependencies =
            keys(|v| v.causality == Causality::Parameter && v.initial == Some(Initial::Exact))
                .join(" ");
        Structure {
            outputs,
            initial_unknowns,
            dependencies,
        }
    }
}
