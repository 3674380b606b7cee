//! Behaviour of the running filter: schedule, step-size independence, bad input, state
//! serialisation, covariance properties.

use emlog_ins_core::analysis::{draw_scenario, paper_truth};
use emlog_ins_core::config::{Config, ConfigError};
use emlog_ins_core::filter::{
    DecodeError, Filter, InputError, KF_STATUS_COASTING, KF_STATUS_NORMAL,
};
use emlog_ins_core::sim::{SensorErrors, SensorSim};
use emlog_ins_core::state::Q0;
use emlog_ins_core::StepInput;

const GRAVITY_UP: [f64; 3] = [0.0, 0.0, -9.8];

fn scenario_samples(seconds: f64) -> (Config, Vec<emlog_ins_core::sim::Sample>) {
    let sc = draw_scenario(&Config::default(), 11, seconds + 10.0);
    let samples = SensorSim::new(&sc.truth, sc.errors, 50.0, sc.noise_seed)
        .take((seconds * 50.0) as usize)
        .collect();
    (sc.filter_cfg, samples)
}

fn run(cfg: &Config, samples: &[emlog_ins_core::sim::Sample]) -> Filter {
    let mut f = Filter::new(cfg).unwrap();
    for s in samples {
        f.step_strict(&s.step_input()).unwrap();
    }
    f
}

#[test]
fn configuration_errors_name_the_field() {
    let cfg = Config {
        sigma0_heading: -1.0,
        ..Config::default()
    };
    match Filter::new(&cfg) {
        Err(ConfigError::OutOfRange { name, .. }) => assert_eq!(name, "sigma0.heading"),
        other => panic!("{other:?}"),
    }
    let cfg = Config {
        kf_period: f64::INFINITY,
        ..Config::default()
    };
    assert_eq!(
        Filter::new(&cfg).unwrap_err(),
        ConfigError::NotFinite { name: "kf.period" }
    );
    assert!(Filter::new(&cfg)
        .unwrap_err()
        .to_string()
        .contains("kf.period"));
}

#[test]
fn updates_run_every_kf_period_while_the_log_is_valid() {
    let (cfg, samples) = scenario_samples(30.0);
    let f = run(&cfg, &samples);
    assert_eq!(f.solution().kf.updates, 10);
    assert_eq!(f.solution().kf.status, KF_STATUS_NORMAL);
    assert!((f.time() - 30.0).abs() < 1e-9);
    let invalid: Vec<_> = samples
        .iter()
        .map(|s| emlog_ins_core::sim::Sample {
            log_valid: false,
            ..*s
        })
        .collect();
    let g = run(&cfg, &invalid);
    assert_eq!(g.solution().kf.updates, 0);
    assert_eq!(g.solution().kf.status, KF_STATUS_COASTING);
    // Coasting: the sigmas grow.
    assert!(g.solution().sigma.v_north > f.solution().sigma.v_north);
}

#[test]
fn coarser_steps_with_the_same_held_inputs_are_the_same_filter() {
    // Hold each 0.02 s sample for five sub-steps, once as one 0.1 s step and once as five
    // 0.02 s steps: the same filter up to round-off in the sub-step lengths.
    let (cfg, samples) = scenario_samples(60.0);
    let mut coarse = Filter::new(&cfg).unwrap();
    let mut fine = Filter::new(&cfg).unwrap();
    for s in samples.iter().step_by(5) {
        coarse
            .step_strict(&StepInput::imu(0.1, s.gyro, s.accel).with_log(s.log_speed, true))
            .unwrap();
        for _ in 0..5 {
            fine.step_strict(&StepInput::imu(0.02, s.gyro, s.accel).with_log(s.log_speed, true))
                .unwrap();
        }
    }
    let (a, b) = (coarse.solution(), fine.solution());
    assert_eq!(a.kf.updates, b.kf.updates);
    let close = |x: f64, y: f64| (x - y).abs() <= 1e-9 * x.abs().max(y.abs()) + 1e-15;
    for spec in emlog_ins_core::solution::OUTPUTS {
        let (x, y) = ((spec.get)(&a), (spec.get)(&b));
        assert!(close(x, y), "{}: {x} vs {y}", spec.name);
    }
}

#[test]
fn bad_samples_are_rejected_and_leave_the_filter_unchanged() {
    let (cfg, samples) = scenario_samples(7.0);
    let mut f = run(&cfg, &samples);
    let before = f.clone();
    let bytes = f.to_bytes();
    let s = samples[0];
    type Case = (f64, [f64; 3], [f64; 3], f64, &'static str);
    let cases: Vec<Case> = vec![
        (0.0, s.gyro, s.accel, s.log_speed, "step"),
        (-0.02, s.gyro, s.accel, s.log_speed, "step"),
        (f64::NAN, s.gyro, s.accel, s.log_speed, "step"),
        (1e300, s.gyro, s.accel, s.log_speed, "step"),
        (3600.5, s.gyro, s.accel, s.log_speed, "step"),
        (
            0.02,
            [f64::NAN, 0.0, 0.0],
            s.accel,
            s.log_speed,
            "imu.gyro_x",
        ),
        (
            0.02,
            [0.0, f64::INFINITY, 0.0],
            s.accel,
            s.log_speed,
            "imu.gyro_y",
        ),
        (
            0.02,
            s.gyro,
            [0.0, 0.0, f64::NEG_INFINITY],
            s.log_speed,
            "imu.accel_z",
        ),
        (0.02, s.gyro, s.accel, f64::NAN, "log.speed"),
        (0.02, [0.0, 0.0, 11.0], s.accel, s.log_speed, "imu.gyro_z"),
        (0.02, s.gyro, [200.0, 0.0, -9.8], s.log_speed, "imu.accel_x"),
        (0.02, s.gyro, s.accel, 60.0, "log.speed"),
        (0.02, s.gyro, s.accel, -1e300, "log.speed"),
    ];
    for (dt, g, a, l, name) in cases {
        let err = f
            .step_strict(&StepInput::imu(dt, g, a).with_log(l, true))
            .unwrap_err();
        assert!(err.to_string().contains(name), "{err} should name {name}");
        assert!(matches!(
            err,
            InputError::BadStep(_) | InputError::NotFinite { .. } | InputError::OutOfRange { .. }
        ));
        assert_eq!(f, before);
        assert_eq!(f.to_bytes(), bytes);
    }
    // And it carries on normally.
    f.step_strict(&StepInput::imu(0.02, s.gyro, s.accel).with_log(s.log_speed, true))
        .unwrap();
}

#[test]
fn state_round_trips_and_continues_bit_identically() {
    let (cfg, samples) = scenario_samples(40.0);
    let (first, rest) = samples.split_at(1234);
    let mut a = run(&cfg, first);
    let bytes = a.to_bytes();
    let mut b = Filter::from_bytes(&bytes).unwrap();
    assert_eq!(a, b);
    for s in rest {
        a.step_strict(&s.step_input()).unwrap();
        b.step_strict(&s.step_input()).unwrap();
    }
    assert_eq!(a.to_bytes(), b.to_bytes());
}

#[test]
fn truncated_corrupted_and_foreign_states_are_rejected() {
    let (cfg, samples) = scenario_samples(5.0);
    let bytes = run(&cfg, &samples).to_bytes();
    assert!(matches!(
        Filter::from_bytes(&bytes[..bytes.len() - 1]),
        Err(DecodeError::Length { .. })
    ));
    assert!(matches!(Filter::from_bytes(&[]), Err(DecodeError::Magic)));
    assert!(matches!(
        Filter::from_bytes(b"not a filter state at all"),
        Err(DecodeError::Magic)
    ));
    let mut v = bytes.clone();
    v[4] = 99;
    assert!(matches!(
        Filter::from_bytes(&v),
        Err(DecodeError::Version(_))
    ));
    // A NaN in any floating-point word of the payload is caught — the integer words are the
    // model variant (first), the grid counter (after P) and the Kalman counters (before the
    // previous IMU step's 7 words, then the aiding history's 5: three times and two flags whose
    // words must be 0 or 1); the smoothed-log slot uses NaN for "no reading
    // yet".
    let words = (bytes.len() - 8) / 8;
    let n = emlog_ins_core::state::N;
    let grid_counter = 1 + emlog_ins_core::config::PARAMETERS.len() + 19 + n * n;
    // The integer words (a NaN's bits are some count) and the smoothed log (NaN: none yet).
    // The last twenty words are the previous IMU step (seven), the aiding history (five),
    // kf.bad_inputs (an integer), the last accepted IMU sample (six) and the first refused
    // innovation of the aiding history (one); then come the three aiding sources' records
    // (nine words each, the first three integers) and the log-likelihood (one).
    let aid = words - 3 * 9 - 1;
    let tail = aid - 7 - 5 - 7 - 1;
    let skip = [
        0,
        grid_counter,
        tail - 13,
        tail - 10,
        tail - 9,
        tail - 8,
        tail - 7,
        tail - 6,
        tail - 2,
        tail - 1,
        tail + 7 + 5,
    ];
    let aid_counts = (0..3).flat_map(|k| (0..3).map(move |j| aid + 9 * k + j));
    let skip: Vec<usize> = skip.into_iter().chain(aid_counts).collect();
    for word in (0..words).filter(|w| !skip.contains(w)) {
        let mut v = bytes.clone();
        let at = 8 + 8 * word;
        v[at..at + 8].copy_from_slice(&f64::NAN.to_le_bytes());
        assert!(
            Filter::from_bytes(&v).is_err(),
            "NaN at word {word} of {words} accepted"
        );
    }
}

#[test]
fn the_quaternion_norm_direction_keeps_zero_variance() {
    let (cfg, samples) = scenario_samples(120.0);
    let f = run(&cfg, &samples);
    let p = f.covariance();
    let q = f.nav().q_bn;
    let pqq = p.fixed_view::<4, 4>(Q0, Q0);
    let along = (q.transpose() * pqq * q)[(0, 0)];
    assert!(
        along.abs() < 1e-15 * pqq.trace(),
        "variance along q: {along}"
    );
    assert_eq!(*p, p.transpose());
}

#[test]
fn heading_is_reported_in_the_half_open_interval() {
    let cfg = Config {
        init_heading: std::f64::consts::PI,
        ..Config::default()
    };
    let mut f = Filter::new(&cfg).unwrap();
    assert!((f.solution().nav.heading - std::f64::consts::PI).abs() < 1e-12);
    f.step_strict(&StepInput::imu(1.0, [0.0, 0.0, 0.0], GRAVITY_UP))
        .unwrap();
    let h = f.solution().nav.heading;
    assert!(h > -std::f64::consts::PI && h <= std::f64::consts::PI);
}

#[test]
fn ideal_sensors_keep_the_filter_on_the_truth() {
    let cfg = Config::default();
    let (truth, fc) = paper_truth(&cfg, 600.0);
    let samples: Vec<_> = SensorSim::new(&truth, SensorErrors::default(), 50.0, 0)
        .take(30_000)
        .collect();
    let f = run(&fc, &samples);
    let t = truth.state(600.0);
    let s = f.solution();
    assert!((s.nav.v_north - t.v_n[0]).abs() < 1e-4 && (s.nav.v_east - t.v_n[1]).abs() < 1e-4);
    assert!((s.nav.heading - t.euler[2]).abs() < 1e-6);
    assert!(s.est.gyro_bias_z.abs() < 1e-9);
}

#[test]
fn an_indefinite_covariance_is_repaired_and_reported() {
    let (cfg, samples) = scenario_samples(12.0);
    let (first, rest) = samples.split_at(400);
    let f = run(&cfg, first);
    let p = *f.covariance();
    // Correlate δV_N and δV_E beyond 1: symmetric, positive diagonal, indefinite.
    let c = 10.0 * (p[(0, 0)] * p[(1, 1)]).sqrt();
    assert!(c > 0.0);
    let mut bytes = f.to_bytes();
    let p0 = 8 + 8 * (1 + emlog_ins_core::config::PARAMETERS.len() + 19);
    for idx in [1, emlog_ins_core::state::N] {
        // Column-major: (1, 0) is entry 1, (0, 1) is entry N.
        bytes[p0 + 8 * idx..p0 + 8 * idx + 8].copy_from_slice(&c.to_le_bytes());
    }
    let mut g = Filter::from_bytes(&bytes).unwrap();
    assert_eq!(g.covariance()[(0, 1)], c);
    let updates = g.solution().kf.updates;
    for s in rest {
        g.step_strict(&s.step_input()).unwrap();
        if g.solution().kf.updates + g.solution().kf.rejected > updates {
            break;
        }
    }
    let sol = g.solution();
    assert_eq!(sol.kf.repairs, 1);
    assert_eq!(sol.kf.status, emlog_ins_core::filter::KF_STATUS_REPAIRED);
    let eig = g.covariance().symmetric_eigen();
    assert!(eig
        .eigenvalues
        .iter()
        .all(|l| *l >= -1e-12 * eig.eigenvalues.amax()));
}

#[test]
fn a_step_that_would_leave_the_valid_domain_is_refused_and_changes_nothing() {
    // Accelerating northwards at 5 m/s² from 85° N, coasting: within minutes the latitude
    // would pass the 89.5° limit of the NED mechanization.
    let cfg = Config {
        init_latitude: 85f64.to_radians(),
        init_v_north: 100.0,
        ..Config::default()
    };
    let mut f = Filter::new(&cfg).unwrap();
    let level = [
        5.0,
        0.0,
        -emlog_ins_core::earth::gravity(cfg.init_latitude, 0.0),
    ];
    let mut refused = None;
    for _ in 0..10 {
        let before = f.to_bytes();
        match f.step_strict(&StepInput::imu(60.0, [0.0; 3], level).with_log(0.0, false)) {
            Ok(_) => assert!(f.nav().lat <= emlog_ins_core::filter::MAX_LATITUDE),
            Err(e) => {
                assert!(matches!(e, InputError::Diverged { .. }), "{e}");
                assert!(e.to_string().contains("valid domain"), "{e}");
                assert_eq!(f.to_bytes(), before, "the refused step changed the filter");
                refused = Some(e);
                break;
            }
        }
    }
    assert!(refused.is_some(), "never reached the latitude limit");
}
