//! The filter under faults: log outliers, dropouts, a failed log, NaN bursts, and a day-long
//! run for covariance health.

use emlog_ins_core::analysis::{draw_scenario, McScenario};
use emlog_ins_core::config::Config;
use emlog_ins_core::earth::wrap_pi;
use emlog_ins_core::filter::{
    Filter, KF_STATUS_COASTING, KF_STATUS_INFLATED, KF_STATUS_NORMAL, KF_STATUS_REJECTED,
};
use emlog_ins_core::sim::{Sample, SensorSim};
use emlog_ins_core::Solution;
use emlog_ins_core::StepInput;

const RATE: f64 = 50.0;

fn scenario(seed: u64, seconds: f64) -> (McScenario, Vec<Sample>) {
    let sc = draw_scenario(&Config::default(), seed, seconds + 10.0);
    let samples = SensorSim::new(&sc.truth, sc.errors, RATE, sc.noise_seed)
        .take((seconds * RATE) as usize)
        .collect();
    (sc, samples)
}

/// Index of the sample whose hold interval ends at update `k` (t = 3k s).
fn update_sample(k: usize) -> usize {
    (3.0 * k as f64 * RATE).round() as usize - 1
}

/// Normalised errors (error/σ) of heading, gyro bias and current at the end of a run.
fn normalised_errors(sc: &McScenario, sol: &Solution, t: f64) -> Vec<(&'static str, f64)> {
    let truth = sc.truth.state(t);
    let e = &sc.errors;
    vec![
        (
            "heading",
            wrap_pi(sol.nav.heading - truth.euler[2]) / sol.sigma.heading,
        ),
        (
            "roll",
            wrap_pi(sol.nav.roll - truth.euler[0]) / sol.sigma.roll,
        ),
        (
            "pitch",
            wrap_pi(sol.nav.pitch - truth.euler[1]) / sol.sigma.pitch,
        ),
        (
            "gyro_bias_x",
            (sol.est.gyro_bias_x - e.gyro_bias[0]) / sol.sigma.gyro_bias_x,
        ),
        (
            "gyro_bias_y",
            (sol.est.gyro_bias_y - e.gyro_bias[1]) / sol.sigma.gyro_bias_y,
        ),
        (
            "current_north",
            (sol.est.current_north - truth.current[0]) / sol.sigma.current_north,
        ),
        (
            "current_east",
            (sol.est.current_east - truth.current[1]) / sol.sigma.current_east,
        ),
        (
            "v_north",
            (sol.nav.v_north - truth.v_n[0]) / sol.sigma.v_north,
        ),
        ("v_east", (sol.nav.v_east - truth.v_n[1]) / sol.sigma.v_east),
    ]
}

#[test]
fn ten_sigma_log_outliers_at_two_percent_of_updates_are_all_rejected() {
    let seconds = 1500.0;
    let (sc, mut samples) = scenario(21, seconds);
    let sigma = Config::default().noise_log;
    // Every 50th update (2 %), alternating sign.
    let outliers: Vec<usize> = (1..500).filter(|k| k % 50 == 17).collect();
    for (i, &k) in outliers.iter().enumerate() {
        samples[update_sample(k)].log_speed += if i % 2 == 0 { 10.0 } else { -10.0 } * sigma;
    }
    let mut f = Filter::new(&sc.filter_cfg).unwrap();
    let mut rejected_outliers = 0;
    for (n, s) in samples.iter().enumerate() {
        let before = f.solution().kf.rejected;
        f.step_strict(&s.step_input()).unwrap();
        if outliers.iter().any(|&k| update_sample(k) == n) {
            assert_eq!(
                f.solution().kf.status,
                KF_STATUS_REJECTED,
                "outlier at sample {n}"
            );
            rejected_outliers += (f.solution().kf.rejected - before) as usize;
        }
    }
    let sol = f.solution();
    assert_eq!(rejected_outliers, outliers.len());
    // Almost no good update is lost (the 99.9 % gate rejects ~0.1 % of good ones).
    assert!(
        sol.kf.rejected as usize <= outliers.len() + 3,
        "rejected {}",
        sol.kf.rejected
    );
    assert_eq!(sol.kf.updates + sol.kf.rejected, 500);
    for (name, z) in normalised_errors(&sc, &sol, seconds) {
        assert!(z.abs() < 3.0, "{name}: error = {z:.2} sigma");
    }
}

#[test]
fn a_300_s_log_outage_coasts_and_recovers_without_a_jump() {
    let (sc, mut samples) = scenario(22, 1500.0);
    let (t0, t1) = (600.0, 900.0);
    for s in samples.iter_mut().filter(|s| s.t >= t0 && s.t < t1) {
        s.log_valid = false;
    }
    let mut f = Filter::new(&sc.filter_cfg).unwrap();
    let mut sigma_at_start = 0.0;
    let mut sigma_at_end = 0.0;
    let mut largest_first_corrections = 0.0f64;
    for s in &samples {
        let v_before = f.solution().nav.v_north.hypot(f.solution().nav.v_east);
        let updates_before = f.solution().kf.updates;
        f.step_strict(&s.step_input()).unwrap();
        let sol = f.solution();
        let t = s.t + s.dt;
        if (t - t0).abs() < 1e-9 {
            sigma_at_start = sol.sigma.v_east;
        }
        if t > t0 + 3.0 + 1e-9 && t < t1 {
            assert_eq!(sol.kf.status, KF_STATUS_COASTING);
            assert_eq!(sol.kf.updates, updates_before);
        }
        if (t - t1).abs() < 1e-9 {
            sigma_at_end = sol.sigma.v_east;
        }
        if t > t1 && t < t1 + 30.0 && sol.kf.updates > updates_before {
            // On return, the first corrections are what the innovation warrants.
            assert_ne!(
                sol.kf.status, KF_STATUS_REJECTED,
                "update rejected on return at {t}"
            );
            let jump = (sol.nav.v_north.hypot(sol.nav.v_east) - v_before).abs();
            largest_first_corrections = largest_first_corrections.max(jump);
            let innovation = sol.kf.innovation_north.hypot(sol.kf.innovation_east);
            assert!(
                jump <= innovation + 1e-3,
                "jump {jump} > innovation {innovation}"
            );
        }
    }
    assert!(
        sigma_at_end > 1.5 * sigma_at_start,
        "sigmas grow while coasting: {sigma_at_start} -> {sigma_at_end}"
    );
    let sol = f.solution();
    assert!(sol.sigma.v_east < sigma_at_end, "re-converged");
    for (name, z) in normalised_errors(&sc, &sol, 1500.0) {
        assert!(z.abs() < 3.0, "{name}: error = {z:.2} sigma");
    }
}

/// Runs `samples` and classifies the update outcomes in `(t0, t1]`:
/// (rejected, inflated, normal).
fn outcomes(f: &mut Filter, samples: &[Sample], t0: f64, t1: f64) -> (u64, u64, u64) {
    let mut during = (0, 0, 0);
    for s in samples {
        let (u0, r0) = (f.solution().kf.updates, f.solution().kf.rejected);
        f.step_strict(&s.step_input()).unwrap();
        let sol = f.solution();
        let t = s.t + s.dt;
        if t > t0 && t <= t1 && (sol.kf.updates > u0 || sol.kf.rejected > r0) {
            match sol.kf.status {
                KF_STATUS_REJECTED => during.0 += 1,
                KF_STATUS_INFLATED => during.1 += 1,
                KF_STATUS_NORMAL => during.2 += 1,
                other => panic!("status {other} at {t}"),
            }
        }
    }
    during
}

#[test]
fn a_log_that_fails_by_2_m_s_is_caught_by_the_gate() {
    // A 2-minute failure (40 updates) with the recovery count set above it: every failed
    // reading is rejected and the solution is not dragged.
    let (sc, mut samples) = scenario(23, 1200.0);
    let (t0, t1) = (600.0, 720.0);
    for s in samples.iter_mut().filter(|s| s.t >= t0 && s.t < t1) {
        s.log_speed += 2.0;
    }
    let cfg = Config {
        kf_max_rejections: 45,
        ..sc.filter_cfg
    };
    let mut reference = Filter::new(&cfg).unwrap();
    let mut f = Filter::new(&cfg).unwrap();
    let clean: Vec<Sample> = samples
        .iter()
        .map(|s| Sample {
            log_valid: !(s.t >= t0 && s.t < t1),
            ..*s
        })
        .collect();
    let (split, _) = samples.split_at((t1 * RATE) as usize);
    let during = outcomes(&mut f, split, t0, t1);
    assert_eq!(
        during,
        (40, 0, 0),
        "(rejected, inflated, normal) during the failure"
    );
    // The filter coasted through the failure exactly as if the log had been invalid.
    outcomes(&mut reference, &clean[..split.len()], t0, t1);
    assert_eq!(f.nav(), reference.nav());
    assert_eq!(f.estimates(), reference.estimates());
    // And it is back to normal afterwards.
    let after = outcomes(&mut f, &samples[split.len()..], t1, 1200.0);
    assert!(after.2 >= 150 && after.1 == 0, "{after:?}");
    for (name, z) in normalised_errors(&sc, &f.solution(), 1200.0) {
        assert!(z.abs() < 3.0, "{name}: error = {z:.2} sigma");
    }
}

#[test]
fn a_persistent_offset_is_not_locked_out_forever() {
    // The log's bias jumps by 3 m/s for good: after kf.max_rejections rejections the recovery
    // rule re-inflates the log-bias and current variances, and the filter accepts the log
    // again.
    let (sc, mut samples) = scenario(26, 2400.0);
    for s in samples.iter_mut().filter(|s| s.t >= 600.0) {
        s.log_speed += 3.0;
    }
    let mut f = Filter::new(&sc.filter_cfg).unwrap();
    let first = outcomes(&mut f, &samples[..(900.0 * RATE) as usize], 600.0, 900.0);
    assert!(
        first.0 >= 20 && first.1 >= 1,
        "rejections then inflated updates: {first:?}"
    );
    // Let in because plausible: the log bias and current it implies are within
    // kf.plausibility (5) prior sigmas.
    let cfg = &sc.filter_cfg;
    let implied = f.solution().est;
    assert!(implied.log_bias.abs() <= cfg.kf_plausibility * cfg.sigma0_log_bias);
    for c in [implied.current_north, implied.current_east] {
        assert!(
            c.abs() <= cfg.kf_plausibility * cfg.sigma0_current,
            "current {c}"
        );
    }
    let last = outcomes(&mut f, &samples[(900.0 * RATE) as usize..], 1800.0, 2400.0);
    assert!(last.2 >= 190, "accepting again at the end: {last:?}");
    // The jump went into the log-error and current states, not into the INS velocity.
    let sol = f.solution();
    let truth = sc.truth.state(2400.0);
    let dv = (sol.nav.v_north - truth.v_n[0]).hypot(sol.nav.v_east - truth.v_n[1]);
    assert!(
        dv < 3.0 * sol.sigma.v_north.hypot(sol.sigma.v_east),
        "INS velocity dragged by {dv} m/s"
    );
}

#[test]
fn nan_bursts_in_the_imu_are_rejected_and_the_filter_carries_on() {
    let (sc, samples) = scenario(24, 900.0);
    let mut f = Filter::new(&sc.filter_cfg).unwrap();
    let mut rejected = 0;
    for (n, s) in samples.iter().enumerate() {
        let burst = (n / 500) % 20 == 7 && n % 500 < 25;
        if burst {
            let before = f.to_bytes();
            let mut g = s.gyro;
            g[n % 3] = f64::NAN;
            assert!(f
                .step_strict(&StepInput::imu(s.dt, g, s.accel).with_log(s.log_speed, s.log_valid))
                .is_err());
            let mut a = s.accel;
            a[n % 3] = f64::INFINITY;
            assert!(f
                .step_strict(&StepInput::imu(s.dt, s.gyro, a).with_log(s.log_speed, s.log_valid))
                .is_err());
            assert_eq!(f.to_bytes(), before);
            rejected += 1;
            // The host repeats the step with the previous good sample (hold).
            let p = samples[n - 1];
            f.step_strict(
                &StepInput::imu(s.dt, p.gyro, p.accel).with_log(p.log_speed, p.log_valid),
            )
            .unwrap();
        } else {
            f.step_strict(&s.step_input()).unwrap();
        }
    }
    assert!(rejected > 50);
    for (name, z) in normalised_errors(&sc, &f.solution(), 900.0) {
        assert!(z.abs() < 3.5, "{name}: error = {z:.2} sigma");
    }
}

#[test]
fn a_day_long_run_keeps_the_covariance_healthy() {
    // The paper's trajectory continued straight for 24 h, IMU at 10 Hz.
    let hours = 24.0;
    let seconds = hours * 3600.0;
    let cfg = Config {
        imu_max_step: 0.1,
        ..Config::default()
    };
    let sc = draw_scenario(&cfg, 25, seconds + 10.0);
    let mut f = Filter::new(&sc.filter_cfg).unwrap();
    let mut max_sigma_v: f64 = 0.0;
    for (n, s) in SensorSim::new(&sc.truth, sc.errors, 10.0, sc.noise_seed)
        .take((seconds * 10.0) as usize)
        .enumerate()
    {
        f.step_strict(&s.step_input()).unwrap();
        if n % 3000 == 0 {
            let sol = f.solution();
            for o in emlog_ins_core::solution::OUTPUTS {
                assert!(
                    (o.get)(&sol).is_finite(),
                    "{} not finite at {} s",
                    o.name,
                    s.t
                );
            }
            let p = f.covariance();
            assert_eq!(*p, p.transpose());
            // Positive semi-definite apart from the quaternion norm direction.
            let eig = p.symmetric_eigen();
            let max = eig.eigenvalues.amax();
            assert!(
                eig.eigenvalues.iter().all(|l| *l >= -1e-12 * max),
                "P not PSD at {} s",
                s.t
            );
            max_sigma_v = max_sigma_v.max(sol.sigma.v_north);
        }
    }
    let sol = f.solution();
    assert_eq!(sol.kf.repairs, 0);
    assert!(max_sigma_v < 1.0, "velocity sigma bounded: {max_sigma_v}");
    for (name, z) in normalised_errors(&sc, &sol, seconds) {
        assert!(
            z.abs() < 4.0,
            "{name}: error = {z:.2} sigma after {hours} h"
        );
    }
}
