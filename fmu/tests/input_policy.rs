//! `input.policy` = 0 (substitute, the default): a bad sample does not end the simulation.
//! An implausible or non-finite IMU value is replaced by the last accepted one (before any,
//! by the start value), an implausible log reading while `log.valid` is treated as invalid;
//! the step returns fmi2Warning with a logged message, `kf.bad_inputs` counts it and
//! `kf.status` is 8 — exactly the core's `Filter::step` on the substituted sample. A NaN
//! `log.speed` with `log.valid` false is no reading, not a bad input.

use emlog_ins_core::filter::KF_STATUS_BAD_INPUT;
use emlog_ins_core::inputs::Substituted;
use emlog_ins_core::inputs::IMU_START;
use emlog_ins_core::sim::Sample;
use emlog_ins_core::Filter;
use emlog_ins_fmi_host::*;
use emlog_ins_fmu::fmi2::fmi2Status::{fmi2OK, fmi2Warning};

const WARNING: i32 = 1;

fn warnings(f: &Fmu) -> Vec<String> {
    let w = f.log.take();
    w.into_iter()
        .filter(|r| r.status == WARNING)
        .map(|r| r.message)
        .collect()
}

/// The FMU is the core's `step` (substitute) on the raw sample (`policy`), bit for bit; its
/// Real outputs are those of the core's `step_strict` on the substituted sample (`plain`:
/// only the counter kf.bad_inputs and kf.status tell them apart).
fn same(f: &Fmu, policy: &Filter, plain: &Filter, context: &str) {
    let (reals, ints) = f.outputs();
    let (pr, pi) = solution_values(&policy.solution());
    assert_eq!(bits(&reals), bits(&pr), "{context}");
    assert_eq!(ints, pi, "{context}");
    let (cr, _) = solution_values(&plain.solution());
    assert_eq!(bits(&reals), bits(&cr), "{context}");
}

/// Steps both twins: `policy` with the raw sample `s`, `plain` with `used`; what `policy`
/// substituted.
fn twins(policy: &mut Filter, plain: &mut Filter, s: &Sample, used: &Sample) -> Substituted {
    plain.step_strict(&used.step_input()).unwrap();
    policy.step(&s.step_input()).unwrap().substituted
}

#[test]
fn bad_imu_samples_are_substituted_by_the_last_accepted_and_counted() {
    let (params, samples) = scenario(8.0, 50.0, 21);
    let f = Fmu::new("substitute");
    f.initialize(None, &params);
    let mut core = Filter::new(&config_of(&params)).unwrap();
    let mut policy = core.clone();
    let bad_inputs = |f: &Fmu| f.get_integer(&[vr("kf.bad_inputs")]).unwrap()[0];
    let status = |f: &Fmu| f.get_integer(&[vr("kf.status")]).unwrap()[0];
    // Before any sample was accepted: the start value (IMU_START) stands in.
    let mut first = samples[0];
    first.gyro[1] = f64::NAN;
    f.set_sample(&first);
    assert_eq!(f.do_step(f.time(), first.dt), fmi2Warning);
    let w = warnings(&f);
    assert!(w.len() == 1 && w[0].contains("imu.gyro_y = NaN"), "{w:?}");
    let mut used = first;
    used.gyro[1] = IMU_START[1];
    let gyro_y = Substituted {
        imu: [false, true, false, false, false, false],
        ..Substituted::default()
    };
    assert_eq!(twins(&mut policy, &mut core, &first, &used), gyro_y);
    same(&f, &policy, &core, "first sample");
    assert_eq!((bad_inputs(&f), status(&f)), (1, KF_STATUS_BAD_INPUT));
    let mut last = used;
    for (k, s) in samples[1..300].iter().enumerate() {
        let mut s = *s;
        // A 20 rad/s gyro spike (issue: one such sample ended a simulate_fmu run), an
        // infinite accelerometer value.
        let mut used = s;
        match k {
            100 => {
                s.gyro[2] = 20.0;
                used.gyro[2] = last.gyro[2];
            }
            200 => {
                s.accel[0] = f64::INFINITY;
                used.accel[0] = last.accel[0];
            }
            _ => {}
        }
        f.set_sample(&s);
        let expect = if s == used { fmi2OK } else { fmi2Warning };
        assert_eq!(f.do_step(f.time(), s.dt), expect, "sample {k}");
        twins(&mut policy, &mut core, &s, &used);
        same(&f, &policy, &core, &format!("sample {k}"));
        last = used;
    }
    let w = warnings(&f);
    assert_eq!(w.len(), 2, "{w:?}");
    assert!(
        w[0].contains("imu.gyro_z = 20") && w[0].contains("kf.bad_inputs"),
        "{}",
        w[0]
    );
    assert!(w[1].contains("imu.accel_x = inf"), "{}", w[1]);
    assert_eq!(bad_inputs(&f), 3);
}

#[test]
fn an_implausible_log_reading_is_treated_as_invalid_and_nan_without_log_is_no_reading() {
    let (params, samples) = scenario(8.0, 50.0, 22);
    let f = Fmu::new("log");
    f.initialize(None, &params);
    let mut core = Filter::new(&config_of(&params)).unwrap();
    let mut policy = core.clone();
    for (k, s) in samples.iter().enumerate() {
        let mut s = *s;
        let mut used = s;
        if (50..=60).contains(&k) {
            // 1000 m/s while "valid": no reading.
            s.log_speed = 1000.0;
            s.log_valid = true;
            used.log_valid = false;
        } else if k > 200 {
            // No log: NaN with log.valid false, the usual "no reading" (not counted).
            s.log_speed = f64::NAN;
            s.log_valid = false;
            used = s;
            used.log_speed = 0.0;
        }
        f.set_sample(&s);
        let expect = if (50..=60).contains(&k) {
            fmi2Warning
        } else {
            fmi2OK
        };
        assert_eq!(f.do_step(f.time(), s.dt), expect, "sample {k}");
        twins(&mut policy, &mut core, &s, &used);
        same(&f, &policy, &core, &format!("sample {k}"));
    }
    let w = warnings(&f);
    assert_eq!(w.len(), 11);
    assert!(
        w[0].contains("log.speed = 1000") && w[0].contains("invalid"),
        "{}",
        w[0]
    );
    assert_eq!(f.get_integer(&[vr("kf.bad_inputs")]).unwrap(), [11]);
}
