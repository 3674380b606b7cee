//! Bad input is refused with fmi2Error and a message naming the variable, and leaves the
//! instance exactly as before (its serialized state is byte-identical), usable on; for the
//! inputs, under `input.policy` = 1 (strict).

use emlog_ins_core::Filter;
use emlog_ins_fmi_host::*;
use emlog_ins_fmu::fmi2::fmi2Status;

/// An instance after initialization and a few steps of the scenario, its core twin, and
/// the remaining samples.
fn running() -> (Fmu, Filter, Vec<emlog_ins_core::sim::Sample>) {
    let (mut params, samples) = scenario(6.0, 50.0, 11);
    // Strict: a bad input is refused (the default, 0, substitutes: tests/input_policy.rs).
    params.push(("input.policy", 1.0));
    let f = Fmu::new("bad");
    f.initialize(Some(6.0), &params);
    let mut core = Filter::new(&config_of(&params)).unwrap();
    for s in &samples[..100] {
        f.feed(s);
        core.step_strict(&s.step_input()).unwrap();
    }
    (f, core, samples[100..].to_vec())
}

/// Runs `bad` on a running instance: it must return fmi2Error, log one error containing all
/// `needles`, leave the serialized state unchanged; and the instance must then continue
/// exactly like the core filter.
fn refused(bad: impl Fn(&Fmu) -> fmi2Status, needles: &[&str]) {
    let (f, mut core, rest) = running();
    let before = f.state_bytes();
    assert_eq!(bad(&f), fmi2Error, "{needles:?}");
    f.assert_error(needles);
    assert_eq!(f.state_bytes(), before, "{needles:?}: state changed");
    for s in &rest {
        f.feed(s);
        core.step_strict(&s.step_input()).unwrap();
    }
    assert_eq!(
        bits(&f.outputs().0),
        bits(&solution_values(&core.solution()).0)
    );
}

#[test]
fn non_finite_inputs() {
    refused(
        |f| f.set_real(&[vr("imu.gyro_y")], &[f64::NAN]),
        &["imu.gyro_y", "NaN", "not finite"],
    );
    refused(
        |f| f.set_real(&[vr("imu.accel_z")], &[f64::INFINITY]),
        &["imu.accel_z", "inf"],
    );
    refused(
        |f| f.set_real(&[vr("log.speed")], &[f64::NEG_INFINITY]),
        &["log.speed", "not finite"],
    );
}

#[test]
fn out_of_range_imu_samples() {
    let max_gyro = config_of(&[]).imu_max_gyro;
    let max_accel = config_of(&[]).imu_max_accel;
    refused(
        |f| f.set_real(&[vr("imu.gyro_z")], &[-1.5 * max_gyro]),
        &["imu.gyro_z", "beyond"],
    );
    refused(
        |f| f.set_real(&[vr("imu.accel_x")], &[2.0 * max_accel]),
        &["imu.accel_x", "beyond"],
    );
}

#[test]
fn a_refused_call_changes_no_value() {
    // One good and one bad value in one call: neither is taken.
    refused(
        |f| f.set_real(&[vr("imu.gyro_x"), vr("imu.gyro_y")], &[0.001, f64::NAN]),
        &["imu.gyro_y"],
    );
    let (f, _, _) = running();
    let held = f.real("imu.gyro_x");
    assert_eq!(
        f.set_real(
            &[vr("imu.gyro_x"), vr("imu.accel_y")],
            &[held + 0.001, f64::NAN]
        ),
        fmi2Error
    );
    assert_eq!(f.real("imu.gyro_x"), held);
}

#[test]
fn bad_step_sizes() {
    refused(|f| f.do_step(f.time(), 0.0), &["fmi2DoStep", "h = 0"]);
    refused(|f| f.do_step(f.time(), -0.02), &["h = -0.02"]);
    refused(|f| f.do_step(f.time(), f64::NAN), &["h = NaN"]);
    refused(|f| f.do_step(f.time(), f64::INFINITY), &["h = inf"]);
}

#[test]
fn wrong_communication_point() {
    refused(
        |f| f.do_step(f.time() + 0.02, 0.02),
        &["currentCommunicationPoint", "not the FMU's time"],
    );
    refused(
        |f| f.do_step(f.time() - 1e-6, 0.02),
        &["currentCommunicationPoint"],
    );
    refused(
        |f| f.do_step(f64::NAN, 0.02),
        &["currentCommunicationPoint = NaN"],
    );
}

#[test]
fn step_past_the_stop_time() {
    refused(|f| f.do_step(f.time(), 100.0), &["past the stop time 6 s"]);
    // Up to the stop time (within rounding) is fine.
    let (f, _, _) = running();
    let t = f.time();
    assert_eq!(f.do_step(t, 6.0 - t), fmi2OK);
    assert_eq!(f.do_step(6.0, 1e-3), fmi2Error);
    f.assert_error(&["past the stop time"]);
}

#[test]
fn unknown_value_references() {
    refused(
        |f| f.set_real(&[123_456], &[1.0]),
        &["unknown value reference 123456"],
    );
    refused(
        |f| f.get_real(&[vr("nav.heading"), 77_777]).unwrap_err(),
        &["77777"],
    );
    refused(|f| f.get_integer(&[424_242]).unwrap_err(), &["424242"]);
    refused(|f| f.set_bool(&[9_999], &[true]), &["9999"]);
    // A reference of another type.
    refused(
        |f| f.get_real(&[vr("log.valid")]).unwrap_err(),
        &["log.valid", "Boolean", "not a Real"],
    );
    refused(
        |f| f.get_integer(&[vr("nav.heading")]).unwrap_err(),
        &["nav.heading", "not a Integer"],
    );
}

#[test]
fn parameter_after_initialization() {
    refused(
        |f| f.set_real(&[vr("kf.period")], &[2.0]),
        &["kf.period", "fixed", "after initialization"],
    );
    refused(
        |f| f.set_real(&[vr("imu.gyro_x"), vr("init.heading")], &[0.0, 0.1]),
        &["init.heading"],
    );
}

#[test]
fn outputs_cannot_be_set() {
    refused(
        |f| f.set_real(&[vr("nav.heading")], &[0.0]),
        &["nav.heading", "output", "cannot be set"],
    );
}

#[test]
fn invalid_parameters_are_reported_at_exit_and_can_be_corrected() {
    let f = Fmu::new("params");
    assert_eq!(f.setup(0.0, None), fmi2OK);
    assert_eq!(f.enter(), fmi2OK);
    // A non-finite parameter value is refused at once.
    assert_eq!(f.set_real(&[vr("noise.log")], &[f64::NAN]), fmi2Error);
    f.assert_error(&["noise.log", "not finite"]);
    // An out-of-range value is refused when the filter is built.
    assert_eq!(f.set_real(&[vr("noise.log")], &[0.0]), fmi2OK);
    // Outputs cannot be computed from it.
    assert_eq!(f.get_real(&[vr("nav.heading")]), Err(fmi2Error));
    f.assert_error(&["noise.log"]);
    let before = f.state_bytes();
    assert_eq!(f.exit(), fmi2Error);
    f.assert_error(&[
        "fmi2ExitInitializationMode",
        "noise.log",
        "outside",
        "stays in Initialization Mode",
    ]);
    assert_eq!(f.state_bytes(), before);
    assert_eq!(f.set_real(&[vr("noise.log")], &[0.3]), fmi2OK);
    assert_eq!(f.exit(), fmi2OK);
    assert_eq!(f.do_step(0.0, 0.1), fmi2OK);
}

#[test]
fn held_inputs_are_checked_against_the_final_limits() {
    let f = Fmu::new("limits");
    assert_eq!(f.enter(), fmi2OK);
    assert_eq!(f.set_parameter("input.policy", 1.0), fmi2OK);
    assert_eq!(f.set_real(&[vr("imu.gyro_x")], &[0.5]), fmi2OK);
    // Lowering the limit below the held input: refused when the filter is built.
    assert_eq!(f.set_real(&[vr("imu.max_gyro")], &[0.1]), fmi2OK);
    assert_eq!(f.exit(), fmi2Error);
    f.assert_error(&["imu.gyro_x", "beyond"]);
    // A larger sample with a raised limit is accepted.
    assert_eq!(f.set_real(&[vr("imu.max_gyro")], &[20.0]), fmi2OK);
    assert_eq!(f.set_real(&[vr("imu.gyro_x")], &[15.0]), fmi2OK);
    assert_eq!(f.exit(), fmi2OK);
    assert_eq!(f.do_step(0.0, 0.02), fmi2OK);
    assert_eq!(f.set_real(&[vr("imu.gyro_x")], &[25.0]), fmi2Error);
    f.assert_error(&["imu.gyro_x", "25", "20"]);
}

#[test]
fn setup_experiment_checks_its_arguments() {
    let f = Fmu::new("setup");
    assert_eq!(f.setup(f64::NAN, None), fmi2Error);
    f.assert_error(&["startTime"]);
    assert_eq!(f.setup(10.0, Some(5.0)), fmi2Error);
    f.assert_error(&["stopTime = 5"]);
    assert_eq!(f.setup(10.0, Some(15.0)), fmi2OK);
}
