//! What a new user's first run meets: an unconnected log (`log.valid` starts false, so an
//! IMU-only run makes no log updates and leaves the log states alone), and a communication
//! step much longer than the IMU's period while the IMU inputs change (a warning, once).

use emlog_ins_core::Filter;
use emlog_ins_core::StepInput;
use emlog_ins_fmi_host::*;
use emlog_ins_fmu::fmi2::fmi2Status::{fmi2OK, fmi2Warning};

const WARNING: i32 = 1;

/// Sets only the IMU inputs of a sample (as a host with no log connected).
fn set_imu(f: &Fmu, s: &emlog_ins_core::sim::Sample) {
    let vrs: Vec<_> = emlog_ins_model_description::INPUT_NAMES[..6]
        .iter()
        .map(|n| vr(n))
        .collect();
    let v = [
        s.gyro[0], s.gyro[1], s.gyro[2], s.accel[0], s.accel[1], s.accel[2],
    ];
    assert_eq!(f.set_real(&vrs, &v), fmi2OK);
}

#[test]
fn an_imu_only_run_makes_no_log_updates_and_is_the_core_without_log() {
    let (params, samples) = scenario(30.0, 50.0, 5);
    let f = Fmu::new("imu-only");
    f.initialize(None, &params);
    assert_eq!(f.get_bool(&[vr("log.valid")]).unwrap(), [false]);
    let mut core = Filter::new(&config_of(&params)).unwrap();
    for s in &samples {
        set_imu(&f, s);
        let t = f.time();
        assert_eq!(f.do_step(t, s.dt), fmi2OK);
        // The held log.speed is its start value 0, never used.
        core.step_strict(&StepInput::imu(s.dt, s.gyro, s.accel).with_log(0.0, false))
            .unwrap();
    }
    let (reals, ints) = f.outputs();
    let (core_reals, core_ints) = solution_values(&core.solution());
    assert_eq!(bits(&reals), bits(&core_reals));
    assert_eq!(ints, core_ints);
    let integer = |name: &str| f.get_integer(&[vr(name)]).unwrap()[0];
    assert_eq!(integer("kf.updates"), 0, "log updates without a log");
    assert_eq!(integer("kf.rejected"), 0);
    // The log's states keep their start: nothing was absorbed from a reading of 0 m/s.
    assert_eq!(f.real("est.log_bias"), 0.0);
    assert_eq!(f.real("est.log_scale_factor"), 0.0);
    assert_eq!(f.real("est.current_north"), 0.0);
    f.log.assert_clean("imu only");
}

fn warnings(f: &Fmu) -> Vec<String> {
    f.log
        .all()
        .into_iter()
        .filter(|r| r.status == WARNING)
        .map(|r| r.message)
        .collect()
}

#[test]
fn a_long_step_with_changing_imu_inputs_warns_once_even_with_logging_off() {
    let (params, samples) = scenario(20.0, 50.0, 6);
    let f = Fmu::new("long-steps");
    f.initialize(None, &params);
    // Short steps with changing inputs, and long steps with unchanged inputs: no warning.
    for s in &samples[..50] {
        set_imu(&f, s);
        assert_eq!(f.do_step(f.time(), 0.02), fmi2OK);
    }
    for _ in 0..3 {
        assert_eq!(f.do_step(f.time(), 1.0), fmi2OK, "constant inputs");
    }
    assert!(warnings(&f).is_empty());
    // A long step after the IMU inputs changed: fmi2Warning, logged with logging off.
    set_imu(&f, &samples[60]);
    assert_eq!(f.do_step(f.time(), 1.28), fmi2Warning);
    let w = warnings(&f);
    assert_eq!(w.len(), 1, "{w:?}");
    for needle in ["fmi2DoStep", "1.28 s", "0.1 s", "output_interval", "IMU"] {
        assert!(w[0].contains(needle), "{needle}: {}", w[0]);
    }
    // The step was done; the warning is given once.
    let t = f.time();
    assert!((t - (1.0 + 3.0 + 1.28)).abs() < 1e-9, "{t}");
    for s in &samples[70..80] {
        set_imu(&f, s);
        assert_eq!(f.do_step(f.time(), 1.28), fmi2OK);
    }
    assert_eq!(warnings(&f).len(), 1);
}

/// With `imu.input = 1` the IMU inputs are the IMU's means over each step, which a step of any
/// length takes whole: long steps with changing inputs give no warning, and the FMU is the
/// core with the same parameter, bit for bit (the two-sample terms included).
#[test]
fn long_steps_of_increments_do_not_warn_and_are_the_core() {
    let (mut params, samples) = scenario(20.0, 50.0, 6);
    params.push(("imu.input", 1.0));
    let f = Fmu::new("long-increments");
    f.initialize(None, &params);
    let cfg = config_of(&params);
    assert!(cfg.imu_increments());
    let mut core = Filter::new(&cfg).unwrap();
    for s in &samples[..12] {
        set_imu(&f, s);
        assert_eq!(f.do_step(f.time(), 1.28), fmi2OK);
        core.step_strict(&StepInput::imu(1.28, s.gyro, s.accel).with_log(0.0, false))
            .unwrap();
    }
    assert!(warnings(&f).is_empty());
    let (reals, ints) = f.outputs();
    let (core_reals, core_ints) = solution_values(&core.solution());
    assert_eq!(bits(&reals), bits(&core_reals));
    assert_eq!(ints, core_ints);
    f.log.assert_clean("increments");
}
