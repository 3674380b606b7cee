//! The life cycle through the exported functions: instantiation checks, initialization,
//! stepping, termination, logging, status queries, unsupported functions, NULL arguments.

use emlog_ins_core::Filter;
use emlog_ins_fmi_host::*;
use emlog_ins_fmu::fmi2::*;
use emlog_ins_fmu::*;
use emlog_ins_model_description::{guid, variables, Causality, Start};
use std::ffi::{c_int, CStr, CString};
use std::ptr;

#[test]
fn version_and_platform() {
    unsafe {
        assert_eq!(CStr::from_ptr(fmi2GetVersion()).to_str().unwrap(), "2.0");
        assert_eq!(
            CStr::from_ptr(fmi2GetTypesPlatform()).to_str().unwrap(),
            "default"
        );
    }
}

#[test]
fn full_life_cycle() {
    let (params, samples) = scenario(30.0, 50.0, 3);
    let f = Fmu::with_logging("cycle", true);
    assert_eq!(f.setup(0.0, Some(30.0)), fmi2OK);
    // Parameters may be set when instantiated and in Initialization Mode.
    assert_eq!(f.set_real(&[vr(params[0].0)], &[params[0].1]), fmi2OK);
    assert_eq!(f.enter(), fmi2OK);
    for (n, v) in &params[1..] {
        assert_eq!(f.set_real(&[vr(n)], &[*v]), fmi2OK);
    }
    // Start values are what the table says.
    for v in variables() {
        match (v.causality, v.start) {
            (Causality::Parameter, Some(Start::Real(x)))
                if !params.iter().any(|p| p.0 == v.name) =>
            {
                assert_eq!(f.real(v.name).to_bits(), x.to_bits(), "{}", v.name)
            }
            (Causality::Input, Some(Start::Real(x))) => assert_eq!(f.real(v.name), x),
            (Causality::Input, Some(Start::Boolean(b))) => {
                assert_eq!(f.get_bool(&[v.value_reference]).unwrap(), [b])
            }
            _ => {}
        }
    }
    // Outputs in Initialization Mode: the filter built from the current parameters.
    let cfg = config_of(&params);
    let want = solution_values(&Filter::new(&cfg).unwrap().solution());
    let got = f.outputs();
    assert_eq!(bits(&got.0), bits(&want.0));
    assert_eq!(got.1, want.1);
    assert_eq!(f.exit(), fmi2OK);
    assert_eq!(f.time(), 0.0);
    let mut core = Filter::new(&cfg).unwrap();
    for s in &samples {
        f.feed(s);
        core.step_strict(&s.step_input()).unwrap();
    }
    assert!((f.time() - 30.0).abs() < 1e-9);
    let got = f.outputs();
    let want = solution_values(&core.solution());
    assert_eq!(bits(&got.0), bits(&want.0));
    assert_eq!(got.1, want.1);
    assert!(got.1[0] > 0, "no Kalman update in 30 s: {:?}", got.1);
    let mut terminated = fmi2True;
    assert_eq!(
        unsafe { fmi2GetBooleanStatus(f.c, fmi2Terminated, &mut terminated) },
        fmi2OK
    );
    assert_eq!(terminated, fmi2False);
    assert_eq!(f.terminate(), fmi2OK);
    // Outputs stay readable after termination.
    assert_eq!(bits(&f.outputs().0), bits(&want.0));
    let events: Vec<String> = f
        .log
        .take()
        .into_iter()
        .map(|r| {
            assert_eq!(r.instance, "cycle");
            assert_eq!(r.status, fmi2OK as c_int);
            assert_eq!(r.category, "logEvents");
            r.message
        })
        .collect();
    for n in [
        "fmi2Instantiate",
        "fmi2EnterInitializationMode",
        "fmi2ExitInitializationMode",
        "fmi2Terminate",
    ] {
        assert!(
            events.iter().any(|m| m.starts_with(n)),
            "{n} not logged: {events:?}"
        );
    }
}

#[test]
fn start_time_offsets_the_communication_points() {
    let (params, samples) = scenario(4.0, 50.0, 5);
    let f = Fmu::new("offset");
    assert_eq!(f.setup(100.0, Some(104.0)), fmi2OK);
    assert_eq!(f.enter(), fmi2OK);
    for (n, v) in &params {
        assert_eq!(f.set_real(&[vr(n)], &[*v]), fmi2OK);
    }
    assert_eq!(f.exit(), fmi2OK);
    assert_eq!(f.time(), 100.0);
    let mut core = Filter::new(&config_of(&params)).unwrap();
    for s in &samples {
        f.feed(s);
        core.step_strict(&s.step_input()).unwrap();
    }
    assert_eq!(
        bits(&f.outputs().0),
        bits(&solution_values(&core.solution()).0)
    );
    assert!((f.time() - 104.0).abs() < 1e-9);
}

fn instantiate(
    name: Option<&str>,
    kind: fmi2Type,
    g: Option<&str>,
    with_logger: bool,
    log: &Log,
) -> fmi2Component {
    let mut cb = callbacks(log);
    if !with_logger {
        cb.logger = None;
    }
    let name = name.map(|n| CString::new(n).unwrap());
    let g = g.map(|n| CString::new(n).unwrap());
    unsafe {
        fmi2Instantiate(
            name.as_ref().map_or(ptr::null(), |n| n.as_ptr()),
            kind,
            g.as_ref().map_or(ptr::null(), |n| n.as_ptr()),
            ptr::null(),
            &cb,
            fmi2False,
            fmi2False,
        )
    }
}

#[test]
fn instantiate_checks_guid_type_name_and_callbacks() {
    let g = guid();
    let cases: [(Option<&str>, fmi2Type, Option<&str>, &str); 5] = [
        (
            Some("a"),
            fmi2CoSimulation,
            Some("{00000000-0000-0000-0000-000000000000}"),
            "does not match",
        ),
        (Some("a"), fmi2CoSimulation, None, "fmuGUID is NULL"),
        (Some("a"), fmi2ModelExchange, Some(g), "Co-Simulation only"),
        (None, fmi2CoSimulation, Some(g), "instanceName is NULL"),
        (Some(""), fmi2CoSimulation, Some(g), "instanceName is empty"),
    ];
    for (name, kind, gg, why) in cases {
        let log = Log::default();
        let c = instantiate(name, kind, gg, true, &log);
        assert!(c.is_null(), "{why}");
        let r = log.take();
        assert_eq!(r.len(), 1, "{r:?}");
        assert_eq!(r[0].status, fmi2Error as c_int);
        assert_eq!(r[0].category, "logStatusError");
        assert!(
            r[0].message.contains(why),
            "{:?} lacks {why:?}",
            r[0].message
        );
        assert!(r[0].message.starts_with("fmi2Instantiate"));
    }
    // The foreign GUID is named in the message, with the expected one.
    let log = Log::default();
    assert!(instantiate(Some("a"), fmi2CoSimulation, Some("{foreign}"), true, &log).is_null());
    let m = &log.take()[0].message;
    assert!(m.contains("{foreign}") && m.contains(g), "{m}");
    // No logger, no callbacks: NULL without crashing.
    let log = Log::default();
    assert!(instantiate(Some("a"), fmi2CoSimulation, Some(g), false, &log).is_null());
    let gc = CString::new(g).unwrap();
    let c = unsafe {
        fmi2Instantiate(
            c"a".as_ptr(),
            fmi2CoSimulation,
            gc.as_ptr(),
            ptr::null(),
            ptr::null(),
            fmi2False,
            fmi2False,
        )
    };
    assert!(c.is_null());
    // A NULL resource location is fine; the strings are copied.
    let log = Log::default();
    let c = instantiate(Some("copied"), fmi2CoSimulation, Some(g), true, &log);
    assert!(!c.is_null());
    unsafe {
        assert_eq!(
            fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0),
            fmi2OK
        );
        assert_eq!(fmi2EnterInitializationMode(c), fmi2OK);
        assert_eq!(fmi2EnterInitializationMode(c), fmi2Error);
        assert_eq!(log.take()[0].instance, "copied");
        fmi2FreeInstance(c);
        fmi2FreeInstance(ptr::null_mut());
    }
}

#[test]
fn logging_categories_and_errors() {
    // Logging off: only errors reach the logger.
    let f = Fmu::with_logging("quiet", false);
    f.initialize(None, &[]);
    assert!(f.log.take().is_empty());
    assert_eq!(f.do_step(0.0, -1.0), fmi2Error);
    f.assert_error(&["fmi2DoStep", "h = -1"]);
    // Enable one category.
    let cats = [c"logEvents".as_ptr()];
    assert_eq!(
        unsafe { fmi2SetDebugLogging(f.c, fmi2True, 1, cats.as_ptr()) },
        fmi2OK
    );
    assert_eq!(f.terminate(), fmi2OK);
    let r = f.log.take();
    assert_eq!(r.len(), 1);
    assert_eq!(r[0].category, "logEvents");
    // Discard messages are in their own category, off here.
    let mut b = 0;
    assert_eq!(
        unsafe { fmi2GetBooleanStatus(f.c, fmi2DoStepStatus, &mut b) },
        fmi2Discard
    );
    assert!(f.log.take().is_empty());
    // nCategories = 0: all.
    assert_eq!(
        unsafe { fmi2SetDebugLogging(f.c, fmi2True, 0, ptr::null()) },
        fmi2OK
    );
    assert_eq!(
        unsafe { fmi2GetBooleanStatus(f.c, fmi2DoStepStatus, &mut b) },
        fmi2Discard
    );
    let r = f.log.take();
    assert_eq!(r.len(), 1);
    assert_eq!(
        (r[0].status, r[0].category.as_str()),
        (fmi2Discard as c_int, "logStatusDiscard")
    );
    assert!(r[0].message.contains("fmi2DoStepStatus"));
    // logAll off: all off (errors still logged).
    let cats = [c"logAll".as_ptr()];
    assert_eq!(
        unsafe { fmi2SetDebugLogging(f.c, fmi2False, 1, cats.as_ptr()) },
        fmi2OK
    );
    assert_eq!(
        unsafe { fmi2GetBooleanStatus(f.c, fmi2DoStepStatus, &mut b) },
        fmi2Discard
    );
    assert!(f.log.take().is_empty());
    // Unknown category and NULL entries are refused.
    let cats = [c"logNoSuch".as_ptr()];
    assert_eq!(
        unsafe { fmi2SetDebugLogging(f.c, fmi2True, 1, cats.as_ptr()) },
        fmi2Error
    );
    f.assert_error(&["logNoSuch", "logStatusError"]);
    let cats = [ptr::null()];
    assert_eq!(
        unsafe { fmi2SetDebugLogging(f.c, fmi2True, 1, cats.as_ptr()) },
        fmi2Error
    );
    f.assert_error(&["categories[0] is NULL"]);
    assert_eq!(
        unsafe { fmi2SetDebugLogging(f.c, fmi2True, 2, ptr::null()) },
        fmi2Error
    );
    f.assert_error(&["categories[] is NULL"]);
}

#[test]
fn messages_with_percent_signs_are_data() {
    // An instance name and a category list with printf directives reach the logger verbatim
    // (the format is always "%s", checked by the recording logger).
    let f = Fmu::with_logging("%s%n%d", false);
    let cats = [c"%s%s%s".as_ptr()];
    assert_eq!(
        unsafe { fmi2SetDebugLogging(f.c, fmi2True, 1, cats.as_ptr()) },
        fmi2Error
    );
    let r = f.log.take();
    assert_eq!(r[0].instance, "%s%n%d");
    assert!(r[0].message.contains("\"%s%s%s\""), "{}", r[0].message);
}

#[test]
fn status_queries() {
    let f = Fmu::new("status");
    f.initialize(Some(10.0), &[]);
    unsafe {
        let mut t = -1.0;
        assert_eq!(
            fmi2GetRealStatus(f.c, fmi2LastSuccessfulTime, &mut t),
            fmi2OK
        );
        assert_eq!(t, 0.0);
        assert_eq!(f.do_step(0.0, 0.5), fmi2OK);
        assert_eq!(
            fmi2GetRealStatus(f.c, fmi2LastSuccessfulTime, &mut t),
            fmi2OK
        );
        assert_eq!(t, 0.5);
        let mut s = fmi2OK;
        for k in [
            fmi2DoStepStatus,
            fmi2PendingStatus,
            fmi2LastSuccessfulTime,
            fmi2Terminated,
            99,
        ] {
            assert_eq!(fmi2GetStatus(f.c, k, &mut s), fmi2Discard);
            let mut i = 0;
            assert_eq!(fmi2GetIntegerStatus(f.c, k, &mut i), fmi2Discard);
            let mut st = ptr::null();
            assert_eq!(fmi2GetStringStatus(f.c, k, &mut st), fmi2Discard);
            assert!(st.is_null());
        }
        assert_eq!(fmi2GetRealStatus(f.c, fmi2Terminated, &mut t), fmi2Discard);
        let mut b = fmi2True;
        assert_eq!(
            fmi2GetBooleanStatus(f.c, fmi2LastSuccessfulTime, &mut b),
            fmi2Discard
        );
        assert_eq!(
            fmi2GetRealStatus(f.c, fmi2LastSuccessfulTime, ptr::null_mut()),
            fmi2Error
        );
        f.assert_error(&["value is NULL"]);
    }
}

#[test]
fn unsupported_functions_log_and_fail() {
    let f = Fmu::new("unsupported");
    f.initialize(None, &[]);
    let vr = [vr("nav.heading")];
    let order = [1];
    let mut v = [0.0];
    unsafe {
        assert_eq!(
            fmi2GetDirectionalDerivative(
                f.c,
                vr.as_ptr(),
                1,
                vr.as_ptr(),
                1,
                v.as_ptr(),
                v.as_mut_ptr()
            ),
            fmi2Error
        );
        f.assert_error(&["fmi2GetDirectionalDerivative", "not supported"]);
        assert_eq!(
            fmi2SetRealInputDerivatives(f.c, vr.as_ptr(), 1, order.as_ptr(), v.as_ptr()),
            fmi2Error
        );
        f.assert_error(&["fmi2SetRealInputDerivatives", "not supported"]);
        assert_eq!(
            fmi2GetRealOutputDerivatives(f.c, vr.as_ptr(), 1, order.as_ptr(), v.as_mut_ptr()),
            fmi2Error
        );
        f.assert_error(&["fmi2GetRealOutputDerivatives", "not supported"]);
        assert_eq!(fmi2CancelStep(f.c), fmi2Error);
        f.assert_error(&["fmi2CancelStep", "not supported"]);
    }
    // Still usable.
    assert_eq!(f.do_step(0.0, 0.1), fmi2OK);
}

#[test]
fn null_component_and_null_arrays_never_crash() {
    let n = ptr::null_mut();
    let vr = [0u32];
    let mut x = [0.0];
    let mut i = [0];
    let mut st: fmi2FMUstate = ptr::null_mut();
    let mut size = 0usize;
    unsafe {
        assert_eq!(fmi2SetDebugLogging(n, fmi2True, 0, ptr::null()), fmi2Error);
        assert_eq!(fmi2SetupExperiment(n, 0, 0.0, 0.0, 0, 0.0), fmi2Error);
        assert_eq!(fmi2EnterInitializationMode(n), fmi2Error);
        assert_eq!(fmi2ExitInitializationMode(n), fmi2Error);
        assert_eq!(fmi2Terminate(n), fmi2Error);
        assert_eq!(fmi2Reset(n), fmi2Error);
        assert_eq!(fmi2GetReal(n, vr.as_ptr(), 1, x.as_mut_ptr()), fmi2Error);
        assert_eq!(fmi2GetInteger(n, vr.as_ptr(), 1, i.as_mut_ptr()), fmi2Error);
        assert_eq!(fmi2GetBoolean(n, vr.as_ptr(), 1, i.as_mut_ptr()), fmi2Error);
        assert_eq!(fmi2GetString(n, vr.as_ptr(), 1, ptr::null_mut()), fmi2Error);
        assert_eq!(fmi2SetReal(n, vr.as_ptr(), 1, x.as_ptr()), fmi2Error);
        assert_eq!(fmi2SetInteger(n, vr.as_ptr(), 1, i.as_ptr()), fmi2Error);
        assert_eq!(fmi2SetBoolean(n, vr.as_ptr(), 1, i.as_ptr()), fmi2Error);
        assert_eq!(fmi2SetString(n, vr.as_ptr(), 1, ptr::null()), fmi2Error);
        assert_eq!(fmi2GetFMUstate(n, &mut st), fmi2Error);
        assert_eq!(fmi2SetFMUstate(n, st), fmi2Error);
        assert_eq!(fmi2FreeFMUstate(n, &mut st), fmi2Error);
        assert_eq!(fmi2SerializedFMUstateSize(n, st, &mut size), fmi2Error);
        assert_eq!(fmi2SerializeFMUstate(n, st, ptr::null_mut(), 0), fmi2Error);
        assert_eq!(
            fmi2DeSerializeFMUstate(n, ptr::null(), 0, &mut st),
            fmi2Error
        );
        assert_eq!(
            fmi2GetDirectionalDerivative(
                n,
                ptr::null(),
                0,
                ptr::null(),
                0,
                ptr::null(),
                ptr::null_mut()
            ),
            fmi2Error
        );
        assert_eq!(
            fmi2SetRealInputDerivatives(n, ptr::null(), 0, ptr::null(), ptr::null()),
            fmi2Error
        );
        assert_eq!(
            fmi2GetRealOutputDerivatives(n, ptr::null(), 0, ptr::null(), ptr::null_mut()),
            fmi2Error
        );
        assert_eq!(fmi2DoStep(n, 0.0, 0.1, 0), fmi2Error);
        assert_eq!(fmi2CancelStep(n), fmi2Error);
        let mut s = fmi2OK;
        assert_eq!(fmi2GetStatus(n, 0, &mut s), fmi2Error);
        assert_eq!(fmi2GetRealStatus(n, 2, x.as_mut_ptr()), fmi2Error);
        assert_eq!(fmi2GetIntegerStatus(n, 0, i.as_mut_ptr()), fmi2Error);
        assert_eq!(fmi2GetBooleanStatus(n, 3, i.as_mut_ptr()), fmi2Error);
        assert_eq!(fmi2GetStringStatus(n, 1, ptr::null_mut()), fmi2Error);
        fmi2FreeInstance(n);
    }
    // NULL arrays with nvr > 0 on a real instance: refused and logged; nvr = 0 is fine.
    let f = Fmu::new("nulls");
    f.initialize(None, &[]);
    unsafe {
        assert_eq!(fmi2GetReal(f.c, ptr::null(), 1, x.as_mut_ptr()), fmi2Error);
        f.assert_error(&["fmi2GetReal", "vr[] is NULL"]);
        assert_eq!(fmi2GetReal(f.c, vr.as_ptr(), 1, ptr::null_mut()), fmi2Error);
        f.assert_error(&["value[] is NULL"]);
        assert_eq!(fmi2SetReal(f.c, vr.as_ptr(), 1, ptr::null()), fmi2Error);
        f.assert_error(&["fmi2SetReal", "value[] is NULL"]);
        assert_eq!(
            fmi2GetInteger(f.c, ptr::null(), 2, i.as_mut_ptr()),
            fmi2Error
        );
        f.assert_error(&["vr[] is NULL"]);
        assert_eq!(fmi2SetBoolean(f.c, ptr::null(), 1, i.as_ptr()), fmi2Error);
        f.assert_error(&["vr[] is NULL"]);
        assert_eq!(fmi2GetReal(f.c, ptr::null(), 0, ptr::null_mut()), fmi2OK);
        assert_eq!(fmi2SetReal(f.c, ptr::null(), 0, ptr::null()), fmi2OK);
        assert_eq!(fmi2GetString(f.c, ptr::null(), 0, ptr::null_mut()), fmi2OK);
        assert_eq!(fmi2GetFMUstate(f.c, ptr::null_mut()), fmi2Error);
        f.assert_error(&["FMUstate"]);
        assert_eq!(fmi2SetFMUstate(f.c, ptr::null_mut()), fmi2Error);
        f.assert_error(&["FMUstate is NULL"]);
        assert_eq!(fmi2FreeFMUstate(f.c, ptr::null_mut()), fmi2Error);
        f.assert_error(&["FMUstate"]);
        let mut none: fmi2FMUstate = ptr::null_mut();
        assert_eq!(fmi2FreeFMUstate(f.c, &mut none), fmi2OK);
        assert_eq!(
            fmi2SerializedFMUstateSize(f.c, ptr::null_mut(), &mut size),
            fmi2Error
        );
        f.assert_error(&["FMUstate is NULL"]);
        // A pointer that is not a state of this FMU.
        let mut fake = [0u64; 64];
        assert_eq!(
            fmi2SetFMUstate(f.c, fake.as_mut_ptr() as fmi2FMUstate),
            fmi2Error
        );
        f.assert_error(&["not a state of this FMU"]);
    }
    assert_eq!(f.do_step(0.0, 0.1), fmi2OK);
}

#[test]
fn string_and_integer_setters_refuse_every_reference() {
    let f = Fmu::new("strings");
    f.initialize(None, &[]);
    let vr = [vr("kf.updates")];
    let i = [3];
    let s = [c"x".as_ptr()];
    unsafe {
        assert_eq!(fmi2SetInteger(f.c, vr.as_ptr(), 1, i.as_ptr()), fmi2Error);
        f.assert_error(&["kf.updates", "output", "cannot be set"]);
        assert_eq!(fmi2SetString(f.c, vr.as_ptr(), 1, s.as_ptr()), fmi2Error);
        f.assert_error(&[&format!("unknown value reference {}", vr[0])]);
        let mut out = [ptr::null(); 1];
        assert_eq!(
            fmi2GetString(f.c, vr.as_ptr(), 1, out.as_mut_ptr()),
            fmi2Error
        );
        f.assert_error(&["no String variables"]);
    }
    assert_eq!(f.get_integer(&vr).unwrap(), [0]);
}
