//! The IMU's installation: its mounting (inputs in the IMU's case axes).

use emlog_ins_core::analysis::draw_scenario;
use emlog_ins_core::config::Config;
use emlog_ins_core::sim::SensorSim;
use emlog_ins_core::units::DEG;
use emlog_ins_core::Filter;
use emlog_ins_core::StepInput;

mod support;
use support::OutputDifference;

/// The paper's scenario simulated in the axes of an IMU mounted at roll 1°, pitch −2°, yaw 90°
/// relative to the body, run by a filter told that mounting, gives the solution of the
/// unrotated scenario run without one: every output within 1e-12 relative (largest difference
/// over the run divided by the output's largest magnitude, as in `tests/optimised.rs`): the
/// rotation into the case axes and back rounds the samples by an ulp, no more.
#[test]
fn a_mounted_imu_gives_the_solution_of_the_unrotated_scenario() {
    let sc = draw_scenario(&Config::default(), 8, 1510.0);
    let mut mounted_cfg = sc.filter_cfg;
    mounted_cfg.imu_mount_roll = 1.0 * DEG;
    mounted_cfg.imu_mount_pitch = -2.0 * DEG;
    mounted_cfg.imu_mount_yaw = 90.0 * DEG;
    let c_cb = mounted_cfg.imu_mounting().unwrap();
    assert!(sc.filter_cfg.imu_mounting().is_none());
    let mut body = Filter::new(&sc.filter_cfg).unwrap();
    let mut case = Filter::new(&mounted_cfg).unwrap();
    let mut d = OutputDifference::new();
    for (n, s) in SensorSim::new(&sc.truth, sc.errors, 50.0, sc.noise_seed)
        .take(75_000)
        .enumerate()
    {
        let c = s.in_case_axes(&c_cb);
        // The case axes really are others: gravity (body z) leans by the mounting's tilt of
        // about √5° (within the turns' centripetal acceleration and the biases).
        let tilt = (c.accel[0].hypot(c.accel[1]) / c.accel[2].abs()).atan();
        assert!(
            (tilt - 5f64.sqrt() * DEG).abs() < 0.6 * DEG,
            "{}",
            tilt / DEG
        );
        body.step_strict(&s.step_input()).unwrap();
        case.step_strict(&StepInput::imu(c.dt, c.gyro, c.accel).with_log(c.log_speed, c.log_valid))
            .unwrap();
        if n % 10 == 9 {
            d.observe(&body.solution(), &case.solution());
        }
    }
    for (name, rel, _) in d.per_output() {
        assert!(rel <= 1e-12, "{name}: relative difference {rel:e}");
    }
    let worst = d.worst();
    eprintln!(
        "mounted (1°, −2°, 90°) against unrotated: largest relative difference {:.2e} ({}), bound 1e-12",
        worst.0, worst.1
    );
    assert_eq!(body.solution().kf.updates, case.solution().kf.updates);
    assert_eq!(body.solution().kf.updates, 500);
}

// ---------------------------------------------------------------------------------------
// Increments (`imu.input = 1`): coning and sculling compensation.

use emlog_ins_core::attitude::{quat_mul, Quat};
use emlog_ins_core::sim::oscillation::{OscillatingTruth, Oscillation};
use nalgebra::Vector3;
use std::f64::consts::PI;

/// The yardsticks' sample rate \[Hz\] and duration \[s\].
const RATE: f64 = 100.0;
const DURATION: f64 = 600.0;

/// Runs the filter without aiding on the exact mean rates of `truth` at [`RATE`] for
/// [`DURATION`] with `imu.input` = `input`; returns the attitude error (the rotation vector of
/// `Q_true⁻¹ ⊗ Q`, body axes \[rad\]) and the velocity error (computed − true, NED [m/s]) at
/// the end.
fn run_oscillation(truth: &OscillatingTruth, input: i32) -> (Vector3<f64>, Vector3<f64>) {
    run_oscillation_steps(truth, input, &[1.0 / RATE])
}

/// [`run_oscillation`] with the step lengths taken in turn from `pattern` \[s\] (until
/// [`DURATION`]), each sample the exact mean over its own step.
fn run_oscillation_steps(
    truth: &OscillatingTruth,
    input: i32,
    pattern: &[f64],
) -> (Vector3<f64>, Vector3<f64>) {
    let mut cfg = truth.initial_config(&Config::default());
    cfg.imu_input = input;
    let mut filter = Filter::new(&cfg).unwrap();
    let mut t = 0.0;
    for k in 0.. {
        let t1 = t + pattern[k % pattern.len()];
        if t1 > DURATION + 1e-9 {
            break;
        }
        let (d_theta, d_v) = truth.increments(t, t1);
        let dt = t1 - t;
        let (gyro, accel): ([f64; 3], [f64; 3]) = ((d_theta / dt).into(), (d_v / dt).into());
        filter
            .step_strict(&StepInput::imu(dt, gyro, accel).with_log(0.0, false))
            .unwrap();
        t = t1;
    }
    assert!((filter.time() - t).abs() < 1e-9);
    let q_true = truth.attitude(t);
    let q = filter.nav().q_bn;
    let e = quat_mul(
        &Quat::new(q_true[0], -q_true[1], -q_true[2], -q_true[3]),
        &q,
    );
    let e = if e[0] < 0.0 { -e } else { e };
    let att = Vector3::new(e[1], e[2], e[3]) * 2.0;
    (att, filter.nav().v_n - truth.velocity(t))
}

/// The per-step residual of the two-sample terms (and, without them, the whole coning or
/// sculling integral) for a classical coning or sculling motion of frequency Ω sampled at h,
/// per unit of the motion's amplitude product (sin²α for coning, ψ₀XΩ for sculling); `x = Ωh`
/// (docs/sensors.md): exact `(x − sin x)/2`, two-sample `⅓ sin²(x/2) sin x`.
fn per_step_terms(x: f64) -> (f64, f64) {
    let exact = 0.5 * (x - x.sin());
    let two_sample = (x / 2.0).sin().powi(2) * x.sin() / 3.0;
    (exact, exact - two_sample)
}

/// Classical coning, half-angle 0.5°, 2 Hz, exact increments at 100 Hz, ideal sensors, no
/// aiding, 600 s: the attitude drifts about the cone's axis (down) by the coning integral the
/// held-rate input misses, `N sin²α (x − sin x)/2` (x = Ωh, N steps); with `imu.input = 1` by
/// the two-sample residual `N sin²α [(x − sin x)/2 − ⅓ sin²(x/2) sin x] ≈ N sin²α x⁵/60`,
/// smaller by ≈ 5/x² = 317.
#[test]
fn coning_increments_drift_far_less_than_held_rates() {
    let (alpha, freq) = (0.5 * DEG, 2.0);
    let truth = OscillatingTruth {
        lat0: 37.0 * DEG,
        lon0: 127.0 * DEG,
        h: 0.0,
        motion: Oscillation::Coning {
            half_angle: alpha,
            frequency: freq,
        },
    };
    let (held, _) = run_oscillation(&truth, 0);
    let (incr, _) = run_oscillation(&truth, 1);
    let x = 2.0 * PI * freq / RATE;
    let steps = DURATION * RATE;
    let (exact, residual) = per_step_terms(x);
    let predicted_held = steps * alpha.sin().powi(2) * exact;
    let predicted_incr = steps * alpha.sin().powi(2) * residual;
    let ratio = held.norm() / incr.norm();
    eprintln!(
        "coning 0.5° 2 Hz at 100 Hz, 600 s: attitude drift held {:.4e} rad (predicted {:.4e}), \
         increments {:.4e} rad (predicted {:.4e}, bound {:.4e}), ratio {ratio:.1}",
        held.norm(),
        predicted_held,
        incr.norm(),
        predicted_incr,
        1.1 * predicted_incr
    );
    eprintln!("  held {held:?}\n  increments {incr:?}");
    assert!(ratio >= 50.0, "ratio {ratio}");
    assert!((held.norm() / predicted_held - 1.0).abs() < 0.02);
    assert!(incr.norm() <= 1.1 * predicted_incr);
}

/// Classical sculling, heading amplitude 0.5° and north acceleration amplitude 1 m/s² in
/// phase at 2 Hz (displacement 6.3 mm), exact increments at 100 Hz, ideal sensors, no aiding,
/// 600 s: the velocity drifts by the sculling integral the held-rate input misses, per step
/// `ψ₀XΩ (x − sin x)/2` along body y (east) — a steady acceleration error a that the Schuler
/// loop turns into `a sin(ω_s T)/ω_s` after T; with `imu.input = 1` by the two-sample residual
/// `ψ₀XΩ [(x − sin x)/2 − ⅓ sin²(x/2) sin x]` per step instead, bounded by `a T`.
#[test]
fn sculling_increments_drift_far_less_than_held_rates() {
    let (psi0, accel, freq) = (0.5 * DEG, 1.0, 2.0);
    let omega = 2.0 * PI * freq;
    let displacement = accel / (omega * omega);
    let truth = OscillatingTruth {
        lat0: 37.0 * DEG,
        lon0: 127.0 * DEG,
        h: 0.0,
        motion: Oscillation::Sculling {
            heading_amplitude: psi0,
            displacement,
            frequency: freq,
        },
    };
    let (att_held, held) = run_oscillation(&truth, 0);
    let (att_incr, incr) = run_oscillation(&truth, 1);
    let x = omega / RATE;
    let (exact, residual) = per_step_terms(x);
    let amplitude = psi0 * displacement * omega;
    let schuler = {
        let lat = truth.lat0;
        let r = (emlog_ins_core::earth::meridian_radius(lat)
            * emlog_ins_core::earth::transverse_radius(lat))
        .sqrt();
        (emlog_ins_core::earth::gravity(lat, 0.0) / r).sqrt()
    };
    let predicted_held = amplitude * exact * RATE * (schuler * DURATION).sin() / schuler;
    let predicted_incr = amplitude * residual * RATE * (schuler * DURATION).sin() / schuler;
    let bound = amplitude * residual * RATE * DURATION;
    let (dv_held, dv_incr) = (held.xy().norm(), incr.xy().norm());
    let ratio = dv_held / dv_incr;
    eprintln!(
        "sculling 0.5° × 1 m/s² 2 Hz at 100 Hz, 600 s: velocity drift held {dv_held:.4e} m/s \
         (predicted {predicted_held:.4e}), increments {dv_incr:.4e} m/s (predicted \
         {predicted_incr:.4e}, bound {bound:.4e}), ratio {ratio:.1}"
    );
    eprintln!("  held {held:?}\n  increments {incr:?}");
    eprintln!("  attitude held {att_held:?}\n  increments {att_incr:?}");
    assert!(ratio >= 50.0, "ratio {ratio}");
    assert!((dv_held / predicted_held - 1.0).abs() < 0.05);
    assert!(dv_incr <= bound);
}

/// The two-sample terms for steps of unequal length (the coefficient
/// `h_k² / (6 h_{k−1} (h_{k−1} + h_k))`): the coning of the first test with steps alternating
/// 6 ms and 11 ms, which also cross the covariance grid points (so that the filter splits
/// steps into sub-steps there): still at least 50 × less drift than held rates, and no more
/// than the equal-step residual at the longer step.
#[test]
fn coning_increments_of_unequal_steps_are_compensated() {
    let (alpha, freq) = (0.5 * DEG, 2.0);
    let truth = OscillatingTruth {
        lat0: 37.0 * DEG,
        lon0: 127.0 * DEG,
        h: 0.0,
        motion: Oscillation::Coning {
            half_angle: alpha,
            frequency: freq,
        },
    };
    let pattern = [0.006, 0.011];
    let (held, _) = run_oscillation_steps(&truth, 0, &pattern);
    let (incr, _) = run_oscillation_steps(&truth, 1, &pattern);
    let ratio = held.norm() / incr.norm();
    let x = 2.0 * PI * freq * 0.011;
    let bound = DURATION / 0.011 * alpha.sin().powi(2) * per_step_terms(x).1;
    eprintln!(
        "coning with steps of 6 and 11 ms, 600 s: attitude drift held {:.4e} rad, increments \
         {:.4e} rad (bound {bound:.4e}), ratio {ratio:.1}",
        held.norm(),
        incr.norm()
    );
    assert!(ratio >= 50.0, "ratio {ratio}");
    assert!(incr.norm() <= bound);
}

/// On the paper's scenario (single-axis turns: consecutive rates are parallel but at the
/// turns' ends) the increments' compensation changes nothing that matters: every output of a
/// filter with `imu.input = 1` is within 1e-6 relative (to the output's largest magnitude
/// over the run) of the default filter's on the same samples.
#[test]
fn increments_leave_the_paper_scenario_unchanged() {
    let sc = draw_scenario(&Config::default(), 8, 1510.0);
    let mut incr_cfg = sc.filter_cfg;
    incr_cfg.imu_input = 1;
    let mut held = Filter::new(&sc.filter_cfg).unwrap();
    let mut incr = Filter::new(&incr_cfg).unwrap();
    let mut d = OutputDifference::new();
    for (n, s) in SensorSim::new(&sc.truth, sc.errors, 50.0, sc.noise_seed)
        .take(75_000)
        .enumerate()
    {
        held.step_strict(&s.step_input()).unwrap();
        incr.step_strict(&s.step_input()).unwrap();
        if n % 10 == 9 {
            d.observe(&held.solution(), &incr.solution());
        }
    }
    for (name, rel, _) in d.per_output() {
        assert!(rel <= 1e-6, "{name}: relative difference {rel:e}");
    }
    let worst = d.worst();
    eprintln!(
        "paper scenario, imu.input = 1 against 0: largest relative difference {:.2e} ({}), bound 1e-6",
        worst.0, worst.1
    );
    // The terms are in use (not all zero).
    assert!(worst.0 > 0.0);
    assert_eq!(held.solution().kf.updates, incr.solution().kf.updates);
}

/// With `imu.input = 1` the previous step's means are part of the filter's state: a filter
/// restored from its bytes mid-run continues bit for bit like the original, and a refused
/// sample leaves them (and everything else) as they were.
#[test]
fn the_previous_increment_is_saved_and_restored() {
    let truth = OscillatingTruth {
        lat0: 37.0 * DEG,
        lon0: 127.0 * DEG,
        h: 0.0,
        motion: Oscillation::Coning {
            half_angle: 0.5 * DEG,
            frequency: 2.0,
        },
    };
    let mut cfg = truth.initial_config(&Config::default());
    cfg.imu_input = 1;
    let mut a = Filter::new(&cfg).unwrap();
    let samples: Vec<_> = truth.samples(RATE).take(400).collect();
    for s in &samples[..150] {
        a.step_strict(&StepInput::imu(s.dt, s.gyro, s.accel).with_log(0.0, false))
            .unwrap();
    }
    let before = a.to_bytes();
    assert!(a
        .step_strict(&StepInput::imu(0.01, [f64::NAN, 0.0, 0.0], [0.0; 3]))
        .is_err());
    assert_eq!(a.to_bytes(), before);
    let mut b = Filter::from_bytes(&before).unwrap();
    assert_eq!(a.to_bytes(), b.to_bytes());
    for s in &samples[150..] {
        a.step_strict(&StepInput::imu(s.dt, s.gyro, s.accel).with_log(0.0, false))
            .unwrap();
        b.step_strict(&StepInput::imu(s.dt, s.gyro, s.accel).with_log(0.0, false))
            .unwrap();
    }
    assert_eq!(a.to_bytes(), b.to_bytes());
    // The previous step's length is the state's word before the aiding history's five, the
    // input policy's seven, the drift test's one, the aiding sources' records (3 × 9) and the
    // log-likelihood (one):
    // restored without it (as before a first step), the next step has no coning term and the
    // attitude differs.
    let mut no_previous = before.clone();
    let end = no_previous.len() - (5 + 7 + 1 + 3 * 9 + 1) * 8;
    no_previous[end - 8..end].copy_from_slice(&0f64.to_le_bytes());
    let mut c = Filter::from_bytes(&no_previous).unwrap();
    let mut d = Filter::from_bytes(&before).unwrap();
    let s = &samples[150];
    c.step_strict(&StepInput::imu(s.dt, s.gyro, s.accel).with_log(0.0, false))
        .unwrap();
    d.step_strict(&StepInput::imu(s.dt, s.gyro, s.accel).with_log(0.0, false))
        .unwrap();
    assert_ne!(c.nav().q_bn, d.nav().q_bn);
}
