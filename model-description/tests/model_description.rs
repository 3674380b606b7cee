//! The model description read back with quick-xml and checked against the table, the core's
//! tables and the FMI rules; the GUID's stability and sensitivity.

use emlog_ins_core::config::{ParamType, PARAMETERS};
use emlog_ins_core::solution::{QuantityKind, OUTPUTS};
use emlog_ins_model_description::*;
use emlog_ins_model_description::{FIX_INPUT_NAMES, FIX_VALID_NAME, INPUTS, INPUT_NAMES};
use quick_xml::events::Event;
use quick_xml::Reader;
use std::collections::{BTreeMap, HashSet};

/// One XML element: name, attributes, and the path of its ancestors.
#[derive(Debug, Clone)]
struct Elem {
    path: Vec<String>,
    name: String,
    attrs: BTreeMap<String, String>,
}

fn parse(xml: &str) -> Vec<Elem> {
    let mut r = Reader::from_str(xml);
    let mut stack: Vec<String> = Vec::new();
    let mut out = Vec::new();
    loop {
        let ev = r.read_event().expect("well-formed XML");
        let (e, empty) = match &ev {
            Event::Start(e) => (e, false),
            Event::Empty(e) => (e, true),
            Event::End(_) => {
                stack.pop();
                continue;
            }
            Event::Eof => break,
            _ => continue,
        };
        let name = String::from_utf8(e.name().as_ref().to_vec()).unwrap();
        let attrs = e
            .attributes()
            .map(|a| {
                let a = a.expect("valid attribute");
                (
                    String::from_utf8(a.key.as_ref().to_vec()).unwrap(),
                    a.unescape_value().expect("valid escape").into_owned(),
                )
            })
            .collect();
        out.push(Elem {
            path: stack.clone(),
            name: name.clone(),
            attrs,
        });
        if !empty {
            stack.push(name);
        }
    }
    assert!(stack.is_empty(), "unclosed elements {stack:?}");
    out
}

fn elems<'a>(all: &'a [Elem], name: &str, parent: &str) -> Vec<&'a Elem> {
    all.iter()
        .filter(|e| e.name == name && e.path.last().map(String::as_str) == Some(parent))
        .collect()
}

/// The ScalarVariables and their type elements, in document order.
fn scalar_variables(all: &[Elem]) -> Vec<(&Elem, &Elem)> {
    let mut out = Vec::new();
    for (i, e) in all.iter().enumerate() {
        if e.name == "ScalarVariable" {
            let t = &all[i + 1];
            assert_eq!(t.path.last().unwrap(), "ScalarVariable");
            out.push((e, t));
        }
    }
    out
}

#[test]
fn xml_parses_back_and_lists_every_variable_with_its_attributes() {
    let xml = model_description_xml();
    assert!(xml.starts_with("<?xml version=\"1.0\" encoding=\"UTF-8\"?>"));
    let all = parse(&xml);
    let svs = scalar_variables(&all);
    let vars = variables();
    assert_eq!(svs.len(), vars.len());
    for ((sv, t), v) in svs.iter().zip(vars) {
        let a = &sv.attrs;
        assert_eq!(a["name"], v.name);
        assert_eq!(a["valueReference"], v.value_reference.to_string());
        assert_eq!(a["description"], v.description);
        assert_eq!(a["causality"], v.causality.xml_name());
        assert_eq!(a["variability"], v.variability.xml_name());
        assert_eq!(
            a.get("initial").map(String::as_str),
            v.initial.map(|i| i.xml_name())
        );
        assert_eq!(t.name, v.var_type.xml_name(), "{}", v.name);
        let ta = &t.attrs;
        assert_eq!(ta.get("unit").map(String::as_str), v.unit, "{}", v.name);
        assert_eq!(
            ta.get("displayUnit").map(String::as_str),
            v.display_unit,
            "{}",
            v.name
        );
        // Start values read back to the same bits.
        match v.start {
            None => assert!(!ta.contains_key("start"), "{}", v.name),
            Some(Start::Real(x)) => {
                let y: f64 = ta["start"].parse().unwrap();
                assert_eq!(y.to_bits(), x.to_bits(), "{}", v.name);
            }
            Some(Start::Boolean(b)) => assert_eq!(ta["start"], b.to_string()),
            Some(Start::Integer(i)) => assert_eq!(ta["start"], i.to_string()),
        }
        for (key, val) in [("min", v.min), ("max", v.max)] {
            match val {
                None => assert!(!ta.contains_key(key)),
                Some(x) => assert_eq!(ta[key].parse::<f64>().unwrap().to_bits(), x.to_bits()),
            }
        }
        assert!(!v.description.is_empty() && !v.description.contains('\n'));
    }
}

#[test]
fn the_interface_is_the_issues_and_derived_from_the_core_tables() {
    let vars = variables();
    let names = |c: Causality| -> Vec<&str> {
        vars.iter()
            .filter(|v| v.causality == c)
            .map(|v| v.name)
            .collect()
    };
    let mut inputs: Vec<&str> = INPUT_NAMES.to_vec();
    inputs.push("log.valid");
    inputs.extend(FIX_INPUT_NAMES);
    inputs.push(FIX_VALID_NAME);
    inputs.extend(["log.speed_lateral", "log.lateral_valid"]);
    assert_eq!(names(Causality::Input), inputs);
    assert_eq!(
        (FIX_INPUT_NAMES, FIX_VALID_NAME),
        (["fix.latitude", "fix.longitude", "fix.sigma"], "fix.valid")
    );
    assert_eq!(
        INPUT_NAMES,
        [
            "imu.gyro_x",
            "imu.gyro_y",
            "imu.gyro_z",
            "imu.accel_x",
            "imu.accel_y",
            "imu.accel_z",
            "log.speed"
        ]
    );
    assert_eq!(
        names(Causality::Parameter),
        PARAMETERS.iter().map(|p| p.name).collect::<Vec<_>>()
    );
    assert_eq!(
        names(Causality::Output),
        OUTPUTS.iter().map(|o| o.name).collect::<Vec<_>>()
    );
    // Every output listed in docs/interfaces.md is there.
    for name in [
        "nav.latitude",
        "nav.longitude",
        "nav.height",
        "nav.v_north",
        "nav.v_east",
        "nav.v_down",
        "nav.roll",
        "nav.pitch",
        "nav.heading",
        "nav.q0",
        "nav.q1",
        "nav.q2",
        "nav.q3",
        "est.accel_bias_x",
        "est.accel_bias_y",
        "est.gyro_bias_x",
        "est.gyro_bias_y",
        "est.gyro_bias_z",
        "est.log_scale_factor",
        "est.log_bias",
        "est.current_north",
        "est.current_east",
        "sigma.v_north",
        "sigma.v_east",
        "sigma.roll",
        "sigma.pitch",
        "sigma.heading",
        "sigma.accel_bias_x",
        "sigma.accel_bias_y",
        "sigma.gyro_bias_x",
        "sigma.gyro_bias_y",
        "sigma.gyro_bias_z",
        "sigma.log_scale_factor",
        "sigma.log_bias",
        "sigma.current_north",
        "sigma.current_east",
        "kf.updates",
        "kf.innovation_north",
        "kf.innovation_east",
        "kf.rejected",
        "kf.status",
        "kf.nis",
        "kf.consecutive_rejections",
        "kf.repairs",
        "sigma.position_north",
        "sigma.position_east",
        "sigma.position_horizontal",
        "kf.fix_updates",
        "kf.fix_rejected",
    ] {
        assert!(vars.iter().any(|v| v.name == name), "{name} missing");
    }
    for name in [
        "init.latitude",
        "sigma0.heading",
        "noise.gyro",
        "current.correlation_distance",
        "kf.period",
        "imu.max_step",
    ] {
        assert!(
            vars.iter()
                .any(|v| v.name == name && v.causality == Causality::Parameter),
            "{name}"
        );
    }
    for v in vars {
        let expected = match v.role {
            Role::Input(i) if INPUTS[i].is_boolean() => VarType::Boolean,
            Role::Output(i) if OUTPUTS[i].kind == QuantityKind::Integer => VarType::Integer,
            Role::Output(i) if OUTPUTS[i].kind == QuantityKind::Boolean => VarType::Boolean,
            Role::Parameter(i) if PARAMETERS[i].ty == ParamType::Integer => VarType::Integer,
            Role::Parameter(i) if PARAMETERS[i].ty == ParamType::Boolean => VarType::Boolean,
            _ => VarType::Real,
        };
        assert_eq!(v.var_type, expected, "{}", v.name);
    }
    let booleans: Vec<(&str, u32)> = vars
        .iter()
        .filter(|v| v.var_type == VarType::Boolean && v.causality != Causality::Input)
        .map(|v| (v.name, v.value_reference))
        .collect();
    assert_eq!(
        booleans,
        [
            ("init.heading_unknown", PARAMETER_VR_BASE + 45),
            ("kf.aligned", OUTPUT_VR_BASE + 78)
        ]
    );
    let appended: Vec<(&str, u32)> = vars
        .iter()
        .filter(|v| v.value_reference >= OUTPUT_VR_BASE + 76)
        .map(|v| (v.name, v.value_reference))
        .collect();
    assert_eq!(
        appended,
        [
            ("aid.fix.time_since_used", 2076),
            ("kf.heading_hypotheses", 2077),
            ("kf.aligned", 2078)
        ]
    );
    let integers: Vec<&str> = vars
        .iter()
        .filter(|v| v.var_type == VarType::Integer)
        .map(|v| v.name)
        .collect();
    assert_eq!(
        integers,
        [
            "kf.max_rejections",
            "imu.input",
            "kf.reacquire_rejections",
            "input.policy",
            "kf.updates",
            "kf.rejected",
            "kf.status",
            "kf.consecutive_rejections",
            "kf.repairs",
            "kf.fix_updates",
            "kf.fix_rejected",
            "kf.bad_inputs",
            "aid.log.used",
            "aid.log.refused",
            "aid.log.status",
            "aid.log_lateral.used",
            "aid.log_lateral.refused",
            "aid.log_lateral.status",
            "aid.fix.used",
            "aid.fix.refused",
            "aid.fix.status",
            "kf.heading_hypotheses"
        ]
    );
}

#[test]
fn causality_variability_initial_and_start_follow_the_fmi_rules() {
    for v in variables() {
        match v.causality {
            Causality::Input => {
                assert!(v.initial.is_none() && v.start.is_some(), "{}", v.name);
                // The fix is discrete: held between its instants, never interpolated.
                let is_fix = v.name.starts_with("fix.");
                let want = if v.var_type == VarType::Real && !is_fix {
                    Variability::Continuous
                } else {
                    Variability::Discrete
                };
                assert_eq!(v.variability, want);
            }
            Causality::Parameter => {
                assert_eq!(v.initial, Some(Initial::Exact));
                let Role::Parameter(i) = v.role else { panic!() };
                // The noise densities and the gate are tunable (sea state changes).
                let tunable = v.name.starts_with("noise.") || v.name == "kf.gate";
                assert_eq!(
                    v.variability,
                    if tunable {
                        Variability::Tunable
                    } else {
                        Variability::Fixed
                    },
                    "{}",
                    v.name
                );
                let x = PARAMETERS[i].default_value();
                match v.var_type {
                    VarType::Integer => {
                        assert_eq!(v.start, Some(Start::Integer(x as i32)));
                        assert!(v.unit.is_none(), "{}", v.name);
                    }
                    VarType::Boolean => {
                        // FMI's Boolean has a start value but no unit, min or max.
                        assert_eq!(v.start, Some(Start::Boolean(x != 0.0)));
                        assert!(v.unit.is_none() && v.min.is_none() && v.max.is_none());
                        continue;
                    }
                    _ => assert_eq!(v.start, Some(Start::Real(x))),
                }
                let (min, max, x) = (
                    v.min.unwrap(),
                    v.max.unwrap(),
                    PARAMETERS[i].default_value(),
                );
                assert!(min <= x && x <= max, "{}", v.name);
            }
            Causality::Output => {
                assert_eq!(v.initial, Some(Initial::Calculated));
                assert!(v.start.is_none());
                // Only Real variables may be continuous.
                let want = if v.var_type == VarType::Real {
                    Variability::Continuous
                } else {
                    Variability::Discrete
                };
                assert_eq!(v.variability, want, "{}", v.name);
            }
        }
    }
    let start = |n: &str| variables().iter().find(|v| v.name == n).unwrap().start;
    assert_eq!(start("imu.gyro_x"), Some(Start::Real(0.0)));
    assert_eq!(start("imu.accel_x"), Some(Start::Real(0.0)));
    assert_eq!(start("imu.accel_z"), Some(Start::Real(-9.80665)));
    assert_eq!(start("log.speed"), Some(Start::Real(0.0)));
    // An unconnected log is no log.
    assert_eq!(start("log.valid"), Some(Start::Boolean(false)));
    assert_eq!(start("fix.latitude"), Some(Start::Real(0.0)));
    assert_eq!(start("fix.longitude"), Some(Start::Real(0.0)));
    assert_eq!(start("fix.sigma"), Some(Start::Real(5.0)));
    assert_eq!(start("fix.valid"), Some(Start::Boolean(false)));
    // The fix's ranges are those the FMU checks (and the start values are inside them).
    let var = |n: &str| variables().iter().find(|v| v.name == n).unwrap();
    let lat = var("fix.latitude");
    assert_eq!(
        (lat.min, lat.max, lat.unit, lat.display_unit),
        (
            Some(-emlog_ins_core::filter::MAX_LATITUDE),
            Some(emlog_ins_core::filter::MAX_LATITUDE),
            Some("rad"),
            Some("deg")
        )
    );
    let sigma = var("fix.sigma");
    assert_eq!(
        (sigma.min, sigma.max, sigma.unit),
        (None, Some(1e5), Some("m"))
    );
}

#[test]
fn value_references_are_unique_and_lookup_checks_the_type() {
    let mut seen = HashSet::new();
    for v in variables() {
        assert!(seen.insert(v.value_reference), "{}", v.value_reference);
        assert_eq!(lookup(v.var_type, v.value_reference).unwrap(), v);
    }
    // The published input references are a contract.
    assert_eq!(lookup(VarType::Boolean, 7).unwrap().name, "log.valid");
    assert_eq!(lookup(VarType::Boolean, 11).unwrap().name, "fix.valid");
    for (k, name) in FIX_INPUT_NAMES.iter().enumerate() {
        let v = lookup(VarType::Real, 8 + k as u32).unwrap();
        assert_eq!((v.name, v.role), (*name, Role::Input(8 + k)));
    }
    assert_eq!(lookup(VarType::Real, 12).unwrap().name, "log.speed_lateral");
    assert_eq!(
        lookup(VarType::Boolean, 13).unwrap().name,
        "log.lateral_valid"
    );
    assert_eq!(
        lookup(VarType::Real, PARAMETER_VR_BASE).unwrap().name,
        PARAMETERS[0].name
    );
    assert_eq!(
        lookup(VarType::Real, OUTPUT_VR_BASE).unwrap().name,
        OUTPUTS[0].name
    );
    let e = lookup(VarType::Real, 7).unwrap_err();
    assert!(e.to_string().contains("log.valid"), "{e}");
    let e = lookup(VarType::Integer, 999_999).unwrap_err();
    assert!(e.to_string().contains("999999"), "{e}");
    // The role table agrees with `lookup` everywhere (every type, every reference up to past
    // the last one, and the extremes).
    for t in [VarType::Real, VarType::Integer, VarType::Boolean] {
        for vr in (0..5000).chain([u32::MAX - 1, u32::MAX]) {
            assert_eq!(
                roles(t).get(vr as usize).copied().flatten(),
                lookup(t, vr).ok().map(|v| v.role),
                "{t:?} {vr}"
            );
        }
    }
}

#[test]
fn every_unit_is_defined_with_base_and_display_units() {
    let all = parse(&model_description_xml());
    let units = elems(&all, "Unit", "UnitDefinitions");
    let defined: HashSet<&str> = units.iter().map(|u| u.attrs["name"].as_str()).collect();
    for (sv, t) in scalar_variables(&all) {
        if let Some(u) = t.attrs.get("unit") {
            assert!(
                defined.contains(u.as_str()),
                "{} uses undefined {u}",
                sv.attrs["name"]
            );
            if let Some(d) = t.attrs.get("displayUnit") {
                assert!(display_unit_factor(u, d).is_some(), "{d} not under {u}");
            }
        }
    }
    // Base units and display factors as read back from the XML.
    let mut i = 0;
    let mut base = BTreeMap::new();
    let mut display = BTreeMap::new();
    while i < all.len() {
        if all[i].name == "Unit" {
            let name = all[i].attrs["name"].clone();
            let mut j = i + 1;
            while j < all.len() && all[j].path.last().map(String::as_str) == Some("Unit") {
                match all[j].name.as_str() {
                    "BaseUnit" => {
                        base.insert(name.clone(), all[j].attrs.clone());
                    }
                    "DisplayUnit" => {
                        display.insert(
                            (name.clone(), all[j].attrs["name"].clone()),
                            all[j].attrs["factor"].parse::<f64>().unwrap(),
                        );
                    }
                    other => panic!("unexpected {other}"),
                }
                j += 1;
            }
            i = j;
        } else {
            i += 1;
        }
    }
    let b = |u: &str| -> Vec<(String, String)> { base[u].clone().into_iter().collect() };
    let kv = |v: &[(&str, &str)]| -> Vec<(String, String)> {
        v.iter()
            .map(|(a, b)| (a.to_string(), b.to_string()))
            .collect()
    };
    assert_eq!(b("rad"), kv(&[("rad", "1")]));
    assert_eq!(b("m"), kv(&[("m", "1")]));
    assert_eq!(b("m/s"), kv(&[("m", "1"), ("s", "-1")]));
    assert_eq!(b("m/s2"), kv(&[("m", "1"), ("s", "-2")]));
    assert_eq!(b("rad/s"), kv(&[("rad", "1"), ("s", "-1")]));
    assert_eq!(b("s"), kv(&[("s", "1")]));
    assert_eq!(b("1"), kv(&[]));
    assert!(!base.contains_key("m/s2/sqrt(Hz)") && !base.contains_key("rad/s/sqrt(Hz)"));
    assert_eq!(display[&("rad".into(), "deg".into())], 57.29577951308232);
    assert_eq!(
        display[&("rad/s".into(), "deg/h".into())],
        206264.80624709636
    );
    for v in variables() {
        if v.unit == Some("rad") {
            assert_eq!(v.display_unit, Some("deg"), "{}", v.name);
        }
    }
    for name in [
        "est.gyro_bias_x",
        "est.gyro_bias_y",
        "est.gyro_bias_z",
        "sigma.gyro_bias_x",
        "sigma.gyro_bias_y",
        "sigma.gyro_bias_z",
        "sigma0.gyro_bias",
    ] {
        let v = variables().iter().find(|v| v.name == name).unwrap();
        assert_eq!(
            (v.unit, v.display_unit),
            (Some("rad/s"), Some("deg/h")),
            "{name}"
        );
    }
}

#[test]
fn model_structure_indices_point_at_the_outputs() {
    let all = parse(&model_description_xml());
    let vars = variables();
    let index = |e: &Elem| e.attrs["index"].parse::<usize>().unwrap();
    let outputs = elems(&all, "Unknown", "Outputs");
    let want: Vec<usize> = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(i, _)| i + 1)
        .collect();
    assert_eq!(outputs.iter().map(|e| index(e)).collect::<Vec<_>>(), want);
    for e in &outputs {
        assert_eq!(e.attrs["dependencies"], "");
        assert_eq!(vars[index(e) - 1].causality, Causality::Output);
    }
    let initial = elems(&all, "Unknown", "InitialUnknowns");
    assert_eq!(initial.iter().map(|e| index(e)).collect::<Vec<_>>(), want);
    for e in &initial {
        let deps: Vec<usize> = e.attrs["dependencies"]
            .split_whitespace()
            .map(|d| d.parse().unwrap())
            .collect();
        assert_eq!(deps.len(), PARAMETERS.len());
        for d in deps {
            let v = &vars[d - 1];
            assert_eq!(v.causality, Causality::Parameter);
            assert_eq!(v.initial, Some(Initial::Exact));
        }
    }
}

#[test]
fn header_capabilities_default_experiment_and_log_categories() {
    let xml = model_description_xml();
    let all = parse(&xml);
    let root = &all[0];
    assert_eq!(root.name, "fmiModelDescription");
    assert_eq!(root.attrs["fmiVersion"], "2.0");
    assert_eq!(root.attrs["modelName"], "EmLogIns");
    assert_eq!(root.attrs["guid"], guid());
    assert!(!root.attrs.contains_key("generationDateAndTime"));
    let cs = elems(&all, "CoSimulation", "fmiModelDescription");
    assert_eq!(cs.len(), 1);
    for (k, v) in [
        ("modelIdentifier", "EmLogIns"),
        ("canHandleVariableCommunicationStepSize", "true"),
        ("canGetAndSetFMUstate", "true"),
        ("canSerializeFMUstate", "true"),
        ("canBeInstantiatedOnlyOncePerProcess", "false"),
        ("canNotUseMemoryManagementFunctions", "true"),
        ("needsExecutionTool", "false"),
        ("canInterpolateInputs", "false"),
        ("providesDirectionalDerivative", "false"),
    ] {
        assert_eq!(cs[0].attrs[k], v, "{k}");
    }
    let de = elems(&all, "DefaultExperiment", "fmiModelDescription");
    assert_eq!(de[0].attrs["startTime"], "0");
    assert_eq!(de[0].attrs["stopTime"], "1500");
    assert_eq!(de[0].attrs["stepSize"], "0.02");
    let cats: Vec<&str> = elems(&all, "Category", "LogCategories")
        .iter()
        .map(|e| e.attrs["name"].as_str())
        .collect();
    for c in ["logStatusError", "logStatusWarning", "logEvents", "logAll"] {
        assert!(cats.contains(&c), "{c}");
    }
    assert_eq!(cats.len(), LOG_CATEGORIES.len());
    // Element order of the FMI 2.0 schema.
    let top: Vec<&str> = all
        .iter()
        .filter(|e| e.path.len() == 1)
        .map(|e| e.name.as_str())
        .collect();
    assert_eq!(
        top,
        [
            "CoSimulation",
            "UnitDefinitions",
            "LogCategories",
            "DefaultExperiment",
            "ModelVariables",
            "ModelStructure"
        ]
    );
    // Deterministic.
    assert_eq!(xml, model_description_xml());
}

type Mutation = Box<dyn Fn(&mut Variable)>;

fn is_guid(g: &str) -> bool {
    let b = g.as_bytes();
    b.len() == 38
        && b[0] == b'{'
        && b[37] == b'}'
        && g[1..37].char_indices().all(|(i, c)| {
            if [8, 13, 18, 23].contains(&i) {
                c == '-'
            } else {
                c.is_ascii_hexdigit() && !c.is_ascii_uppercase()
            }
        })
}

#[test]
fn guid_is_stable_and_changes_with_any_field_of_any_variable() {
    let base = variables().to_vec();
    let g = guid_for(&base);
    assert!(is_guid(&g), "{g}");
    assert_eq!(g, guid());
    // Computed again from scratch: the same.
    assert_eq!(g, guid_for(&base.clone()));
    let mut seen = HashSet::from([g.clone()]);
    // One variable of each kind; every field changed in turn.
    for idx in [0, 7, INPUT_NAMES.len() + 1, base.len() - 1] {
        let mutations: Vec<Mutation> = vec![
            Box::new(|v| v.name = "x.renamed"),
            Box::new(|v| v.value_reference += 5000),
            Box::new(|v| {
                v.var_type = if v.var_type == VarType::Real {
                    VarType::Integer
                } else {
                    VarType::Real
                }
            }),
            Box::new(|v| {
                v.causality = if v.causality == Causality::Output {
                    Causality::Input
                } else {
                    Causality::Output
                }
            }),
            Box::new(|v| {
                v.variability = if v.variability == Variability::Fixed {
                    Variability::Continuous
                } else {
                    Variability::Fixed
                }
            }),
            Box::new(|v| {
                v.initial = match v.initial {
                    Some(Initial::Exact) => None,
                    _ => Some(Initial::Exact),
                }
            }),
            Box::new(|v| {
                v.start = match v.start {
                    Some(Start::Real(x)) => Some(Start::Real(x + 1e-9)),
                    Some(Start::Boolean(b)) => Some(Start::Boolean(!b)),
                    _ => Some(Start::Real(0.5)),
                }
            }),
            Box::new(|v| v.unit = Some(if v.unit == Some("m") { "s" } else { "m" })),
            Box::new(|v| {
                v.display_unit = if v.display_unit.is_some() {
                    None
                } else {
                    Some("deg")
                }
            }),
            Box::new(|v| v.min = Some(v.min.unwrap_or(0.0) - 1.0)),
            Box::new(|v| v.max = Some(v.max.unwrap_or(0.0) + 1.0)),
            Box::new(|v| v.description = "changed"),
        ];
        for (k, m) in mutations.iter().enumerate() {
            let mut vars = base.clone();
            m(&mut vars[idx]);
            assert_ne!(vars[idx], base[idx]);
            let g2 = guid_for(&vars);
            assert!(is_guid(&g2));
            assert!(
                seen.insert(g2),
                "mutation {k} of variable {idx} did not change the GUID"
            );
        }
    }
    // Reordering changes it too.
    let mut vars = base.clone();
    vars.swap(0, 1);
    assert!(seen.insert(guid_for(&vars)));
    // The XML for a table carries that table's GUID.
    let xml = model_description_xml_for(&vars);
    assert!(xml.contains(&format!("guid=\"{}\"", guid_for(&vars))));
}

#[test]
fn documentation_lists_every_variable_with_units() {
    let h = documentation_html();
    assert!(h.starts_with("<!DOCTYPE html>"));
    assert!(h.contains(guid()));
    for v in variables() {
        assert!(
            h.contains(&format!("<code>{}</code>", v.name)),
            "{}",
            v.name
        );
    }
    for u in ["rad/s/sqrt(Hz)", "m/s2", "deg/h", "deg"] {
        assert!(h.contains(u), "{u}");
    }
    // The default latitude, 37 deg, is shown in its display unit.
    assert!(h.contains("(37 deg)"));
    // Escaped: no raw '&' other than entities.
    for (i, _) in h.match_indices('&') {
        let rest = &h[i..];
        let end = rest.find(';').expect("entity");
        assert!(end < 10, "raw & at {i}");
    }
}

#[test]
fn integer_and_tunable_parameters_and_the_noise_display_units_reach_both_descriptions() {
    for xml in [model_description_xml(), model_description_xml3()] {
        let v2 = xml.contains("fmiVersion=\"2.0\"");
        // kf.max_rejections is an Integer (Int32) with an integer start and range, no unit.
        let line = xml
            .lines()
            .skip_while(|l| !l.contains("name=\"kf.max_rejections\""))
            .take(if v2 { 2 } else { 1 })
            .collect::<String>();
        let ty = if v2 { "<Integer " } else { "<Int32 " };
        assert!(line.contains(ty), "{line}");
        for attr in ["start=\"20\"", "min=\"1\"", "max=\"1000000\""] {
            assert!(line.contains(attr), "{attr}: {line}");
        }
        assert!(!line.contains("unit="), "{line}");
        for name in ["noise.accel", "noise.gyro", "noise.log", "kf.gate"] {
            let tag = xml
                .lines()
                .find(|l| l.contains(&format!("name=\"{name}\"")))
                .unwrap();
            assert!(tag.contains("variability=\"tunable\""), "{tag}");
        }
        let tag = xml
            .lines()
            .find(|l| l.contains("name=\"kf.period\""))
            .unwrap();
        assert!(tag.contains("variability=\"fixed\""), "{tag}");
        assert!(xml.contains("<DisplayUnit name=\"deg/sqrt(h)\""), "{xml}");
        assert!(xml.contains("<DisplayUnit name=\"ug/sqrt(Hz)\""), "{xml}");
    }
    // The data-sheet values of the paper's noise densities: 0.3 deg/h/√Hz is 0.005 deg/√h,
    // 3e-5 g/√Hz is 30 µg/√Hz.
    let shown = |name: &str| {
        let v = variables().iter().find(|v| v.name == name).unwrap();
        let Some(Start::Real(x)) = v.start else {
            panic!()
        };
        x * display_unit_factor(v.unit.unwrap(), v.display_unit.unwrap()).unwrap()
    };
    assert!((shown("noise.gyro") - 0.005).abs() < 1e-15);
    assert!((shown("noise.accel") - 30.0).abs() < 1e-12);
    assert!(
        (display_unit_factor("rad/s/sqrt(Hz)", "deg/h/sqrt(Hz)").unwrap()
            * PARAMETERS
                .iter()
                .find(|p| p.name == "noise.gyro")
                .unwrap()
                .default_value()
            - 0.3)
            .abs()
            < 1e-12
    );
}
