//! The FMI 2.0 Co-Simulation state machine: every function in every state. A call in a
//! state where the standard does not allow it returns fmi2Error, logs "not allowed", and
//! changes nothing; allowed calls do not fail for state reasons.

use emlog_ins_fmi_host::*;
use emlog_ins_fmu::fmi2::*;
use emlog_ins_fmu::*;
use std::ptr;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum S {
    Instantiated,
    Initialization,
    StepComplete,
    Terminated,
}

const ALL: [S; 4] = [
    S::Instantiated,
    S::Initialization,
    S::StepComplete,
    S::Terminated,
];

fn in_state(s: S) -> Fmu {
    let f = Fmu::new("sm");
    if s == S::Instantiated {
        return f;
    }
    assert_eq!(f.setup(0.0, Some(100.0)), fmi2OK);
    assert_eq!(f.enter(), fmi2OK);
    if s == S::Initialization {
        return f;
    }
    assert_eq!(f.exit(), fmi2OK);
    assert_eq!(f.do_step(0.0, 0.5), fmi2OK);
    if s == S::StepComplete {
        return f;
    }
    assert_eq!(f.terminate(), fmi2OK);
    f
}

type Call = fn(&Fmu) -> fmi2Status;

fn calls() -> Vec<(&'static str, Call, &'static [S])> {
    use S::*;
    const GET: &[S] = &[Initialization, StepComplete, Terminated];
    const SET: &[S] = &[Instantiated, Initialization, StepComplete];
    const STATUS: &[S] = &[StepComplete, Terminated];
    vec![
        (
            "fmi2SetupExperiment",
            |f| f.setup(0.0, None),
            &[Instantiated],
        ),
        (
            "fmi2EnterInitializationMode",
            |f| f.enter(),
            &[Instantiated],
        ),
        (
            "fmi2ExitInitializationMode",
            |f| f.exit(),
            &[Initialization],
        ),
        ("fmi2DoStep", |f| f.do_step(0.5, 0.5), &[StepComplete]),
        ("fmi2Terminate", |f| f.terminate(), &[StepComplete]),
        ("fmi2Reset", |f| f.reset(), &ALL),
        (
            "fmi2SetDebugLogging",
            |f| unsafe { fmi2SetDebugLogging(f.c, fmi2False, 0, ptr::null()) },
            &ALL,
        ),
        (
            "fmi2GetReal",
            |f| {
                f.get_real(&[vr("nav.heading"), vr("kf.period")])
                    .err()
                    .unwrap_or(fmi2OK)
            },
            GET,
        ),
        (
            "fmi2GetInteger",
            |f| f.get_integer(&[vr("kf.updates")]).err().unwrap_or(fmi2OK),
            GET,
        ),
        (
            "fmi2GetBoolean",
            |f| f.get_bool(&[vr("log.valid")]).err().unwrap_or(fmi2OK),
            GET,
        ),
        (
            "fmi2GetString",
            |f| unsafe { fmi2GetString(f.c, ptr::null(), 0, ptr::null_mut()) },
            GET,
        ),
        (
            "fmi2SetReal",
            |f| f.set_real(&[vr("imu.gyro_x")], &[0.01]),
            SET,
        ),
        (
            "fmi2SetBoolean",
            |f| f.set_bool(&[vr("log.valid")], &[false]),
            SET,
        ),
        (
            "fmi2SetInteger",
            |f| unsafe { fmi2SetInteger(f.c, ptr::null(), 0, ptr::null()) },
            SET,
        ),
        (
            "fmi2SetString",
            |f| unsafe { fmi2SetString(f.c, ptr::null(), 0, ptr::null()) },
            SET,
        ),
        (
            "fmi2GetFMUstate",
            |f| unsafe {
                let mut s: fmi2FMUstate = ptr::null_mut();
                let r = fmi2GetFMUstate(f.c, &mut s);
                if r == fmi2OK {
                    assert_eq!(fmi2FreeFMUstate(f.c, &mut s), fmi2OK);
                }
                r
            },
            &ALL,
        ),
        (
            "fmi2SetFMUstate",
            |f| {
                let b = f.state_bytes();
                f.restore_bytes(&b)
            },
            &ALL,
        ),
        (
            "fmi2GetRealStatus",
            |f| unsafe {
                let mut t = 0.0;
                fmi2GetRealStatus(f.c, fmi2LastSuccessfulTime, &mut t)
            },
            STATUS,
        ),
        (
            "fmi2GetBooleanStatus",
            |f| unsafe {
                let mut b = 0;
                fmi2GetBooleanStatus(f.c, fmi2Terminated, &mut b)
            },
            STATUS,
        ),
        (
            "fmi2GetStatus",
            |f| unsafe {
                let mut s = fmi2OK;
                fmi2GetStatus(f.c, fmi2DoStepStatus, &mut s)
            },
            STATUS,
        ),
    ]
}

#[test]
fn every_function_in_every_state() {
    for (name, call, allowed) in calls() {
        for s in ALL {
            let f = in_state(s);
            f.log.take();
            let before = f.state_bytes();
            let status = call(&f);
            if allowed.contains(&s) {
                assert_ne!(status, fmi2Error, "{name} in {s:?}: {:?}", f.log.all());
            } else {
                assert_eq!(status, fmi2Error, "{name} must be refused in {s:?}");
                let e = f.errors();
                assert_eq!(e.len(), 1, "{name} in {s:?}: {e:?}");
                assert!(
                    e[0].starts_with(name) && e[0].contains("not allowed in state"),
                    "{e:?}"
                );
                assert_eq!(f.state_bytes(), before, "{name} in {s:?} changed the state");
            }
        }
    }
}

#[test]
fn a_refused_transition_leaves_the_instance_usable() {
    let f = in_state(S::StepComplete);
    assert_eq!(f.enter(), fmi2Error);
    assert_eq!(f.exit(), fmi2Error);
    assert_eq!(f.setup(0.0, None), fmi2Error);
    assert_eq!(f.do_step(0.5, 0.5), fmi2OK);
    assert_eq!(f.terminate(), fmi2OK);
    assert_eq!(f.terminate(), fmi2Error);
    assert_eq!(f.do_step(1.0, 0.5), fmi2Error);
    f.errors();
    // Reset from Terminated, and run again.
    assert_eq!(f.reset(), fmi2OK);
    f.initialize(None, &[]);
    assert_eq!(f.do_step(0.0, 0.5), fmi2OK);
    assert!(f.errors().is_empty());
}
