//! The installed log: the lever arm (the log measures the water velocity at its own position)
//! on a scenario of turns at 3°/s with the log 3 m aft, 1.5 m to starboard and 1 m below the
//! IMU; a filter that ignores the lever arm sees a systematic innovation in the turns and is
//! inconsistent, one that knows it is consistent.

use emlog_ins_core::analysis::{
    consistency, draw_scenario_with, mc_components, monte_carlo, run_seed, Consistency, McRecord,
    McSettings, ScenarioOptions,
};
use emlog_ins_core::config::Config;
use emlog_ins_core::sim::{SensorSim, Turn};
use emlog_ins_core::units::DEG;
use emlog_ins_core::Filter;
use nalgebra::Vector3;

const LEVER_ARM: [f64; 3] = [-3.0, 1.5, 1.0];

/// Straight 180 s, then four 60 s turns at ±3°/s (180° each), 120 s apart.
fn turns() -> Vec<Turn> {
    (0..4)
        .map(|k| Turn {
            start: 180.0 + 180.0 * k as f64,
            duration: 60.0,
            rate: if k % 2 == 0 { 3.0 * DEG } else { -3.0 * DEG },
        })
        .collect()
}

fn options() -> ScenarioOptions {
    ScenarioOptions {
        turns: Some(turns()),
        log_lever_arm: Vector3::from(LEVER_ARM),
        ..ScenarioOptions::default()
    }
}

/// A modern E.M. log: 0.03 m/s of white noise per update and axis (the paper's 0.3 m/s
/// would hide the lever arm's 0.08 m/s).
const LOG_NOISE: f64 = 0.03;

fn config(knows_lever_arm: bool) -> Config {
    let mut cfg = Config {
        noise_log: LOG_NOISE,
        ..Config::default()
    };
    if knows_lever_arm {
        cfg.log_lever_arm_x = LEVER_ARM[0];
        cfg.log_lever_arm_y = LEVER_ARM[1];
        cfg.log_lever_arm_z = LEVER_ARM[2];
    }
    cfg
}

/// The turn rate of the scenario at `t` [rad/s].
fn turn_rate(t: f64) -> f64 {
    turns()
        .iter()
        .find(|k| t > k.start && t <= k.start + k.duration)
        .map_or(0.0, |k| k.rate)
}

/// Mean over `runs` scenarios of the log innovation along body x, signed with the turn
/// direction, at the updates inside the turns, and its standard error: `(mean, se)`.
fn turn_innovation(knows_lever_arm: bool, runs: usize, seed: u64, duration: f64) -> (f64, f64) {
    let cfg = config(knows_lever_arm);
    let mut values = vec![];
    for i in 0..runs {
        let sc = draw_scenario_with(&cfg, run_seed(seed, i), duration, &options());
        let mut f = Filter::new(&sc.filter_cfg).unwrap();
        let rate = 1.0 / sc.filter_cfg.imu_max_step;
        let sim = SensorSim::new(&sc.truth, sc.errors, rate, sc.noise_seed)
            .with_log_installation(sc.log_install);
        let mut updates = 0;
        for s in sim.take((duration * rate) as usize) {
            f.step_strict(&s.step_input()).unwrap();
            let sol = f.solution();
            let t = s.t + s.dt;
            if sol.kf.updates > updates {
                updates = sol.kf.updates;
                let w = turn_rate(t);
                // The first two updates of each turn, before the filter has absorbed the
                // lever-arm term into its other states.
                let into_turn = turns()
                    .iter()
                    .map(|k| t - k.start)
                    .find(|d| *d > 0.0 && *d <= 60.0);
                if w != 0.0 && into_turn.is_some_and(|d| d <= 6.0) {
                    let psi = sol.nav.heading;
                    let z_x =
                        psi.cos() * sol.kf.innovation_north + psi.sin() * sol.kf.innovation_east;
                    values.push(z_x * w.signum());
                }
            }
        }
    }
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, (var / n).sqrt())
}

fn campaign(knows_lever_arm: bool, runs: usize, duration: f64) -> Consistency {
    let settings = McSettings {
        runs,
        seed: 314,
        duration,
        record_every: 10.0,
        options: options(),
    };
    let r = monte_carlo(&config(knows_lever_arm), &settings).unwrap();
    consistency(
        &r,
        300.0,
        &[240.0, 300.0, 420.0, 480.0, 600.0, 660.0, 780.0, duration],
    )
}

#[test]
fn without_the_lever_arm_the_turns_show_a_systematic_innovation() {
    let (without, se_without) = turn_innovation(false, 6, 7, 600.0);
    let (with, se_with) = turn_innovation(true, 6, 7, 600.0);
    println!(
        "body-x log innovation in the first two updates of each turn, signed with the turn: \
         without the lever arm {without:.4} ± {se_without:.4} m/s, with it {with:.4} ± {se_with:.4} m/s"
    );
    // Expected without: up to −ψ̇ r_y = 0.079 m/s, until the filter absorbs it elsewhere.
    assert!(without > 4.0 * se_without, "{without} ± {se_without}");
    assert!(with.abs() < 2.0 * se_with, "{with} ± {se_with}");
    assert!(without > 2.0 * with.abs());
}

#[test]
fn without_the_lever_arm_the_log_error_states_are_inconsistent() {
    let log_nees = |c: &Consistency| c.nees.iter().find(|g| g.group == "log").unwrap().clone();
    let without = log_nees(&campaign(false, 16, 900.0));
    let with = log_nees(&campaign(true, 16, 900.0));
    println!(
        "mean NEES of the log errors (2 dof, 16 runs), 95 % band {:?}",
        with.band
    );
    for (a, b) in without.mean.iter().zip(&with.mean) {
        println!(
            "  t = {:4} s: without the lever arm {:.2}, with it {:.2}",
            a.0, a.1, b.1
        );
    }
    assert!(
        with.within_band(),
        "{:?} outside {:?}",
        with.mean,
        with.band
    );
    let above = without
        .mean
        .iter()
        .filter(|(_, m)| *m > without.band.1)
        .count();
    assert!(above >= 2, "{:?} vs {:?}", without.mean, without.band);
}

// ---------------------------------------------------------------------------------------
// The dual-axis log.

/// The turns' pivot point, 6 m ahead of the IMU: in the ±3°/s turns the vehicle slides
/// sideways through the water at 6 m × 0.052 rad/s = 0.31 m/s (at the IMU).
const PIVOT_X: f64 = 6.0;

fn dual_settings(use_lateral: bool, runs: usize, duration: f64) -> McSettings {
    McSettings {
        runs,
        seed: 2718,
        duration,
        record_every: 10.0,
        options: ScenarioOptions {
            turns: Some(turns()),
            pivot_x: PIVOT_X,
            lateral_log_noise: Some(Config::default().noise_log_lateral),
            use_lateral_log: use_lateral,
            ..ScenarioOptions::default()
        },
    }
}

/// rms over the runs and the records from `t_from` on of the components `keys` [SI].
fn rms_error(runs: &[Vec<McRecord>], keys: &[&str], t_from: f64) -> f64 {
    let comps = mc_components();
    let idx: Vec<usize> = keys
        .iter()
        .map(|k| comps.iter().position(|c| c == k).unwrap())
        .collect();
    let (mut s, mut n) = (0.0, 0usize);
    for r in runs.iter().flatten().filter(|r| r.t >= t_from - 1e-9) {
        for &k in &idx {
            s += r.error[k].powi(2);
            n += 1;
        }
    }
    (s / n as f64).sqrt()
}

#[test]
fn the_dual_axis_log_is_consistent_and_better_in_a_sideslip_scenario() {
    let cfg = Config::default();
    let (runs, duration) = (16, 900.0);
    let single = monte_carlo(&cfg, &dual_settings(false, runs, duration)).unwrap();
    let dual = monte_carlo(&cfg, &dual_settings(true, runs, duration)).unwrap();
    let times = [240.0, 300.0, 420.0, 480.0, 600.0, 660.0, 780.0, duration];
    let (c_single, c_dual) = (
        consistency(&single, 300.0, &times),
        consistency(&dual, 300.0, &times),
    );
    let heading = |r: &[Vec<McRecord>]| rms_error(r, &["heading"], 300.0) / DEG;
    let current = |r: &[Vec<McRecord>]| rms_error(r, &["current_north", "current_east"], 300.0);
    println!(
        "sideslip in the turns (pivot {PIVOT_X} m ahead), {runs} runs, from 300 s: rms heading error \
         single-axis {:.3} deg, dual-axis {:.3} deg; rms current error single-axis {:.4} m/s, \
         dual-axis {:.4} m/s",
        heading(&single),
        heading(&dual),
        current(&single),
        current(&dual)
    );
    for (name, c) in [("single-axis", &c_single), ("dual-axis", &c_dual)] {
        println!("{name}: rms(error/sigma) {:?}", c.rms_normalized);
        for g in &c.nees {
            println!("  mean NEES {} {:?} band {:?}", g.group, g.mean, g.band);
        }
    }
    // The dual-axis log is consistent: every group's rms(error/σ) near 1, and the mean NEES
    // of the groups the lateral row informs inside its band at every checked time.
    for (group, rms) in &c_dual.rms_normalized {
        assert!(
            (0.7..=1.4).contains(rms),
            "dual-axis rms(error/sigma) of {group} = {rms}"
        );
    }
    let nees =
        |c: &Consistency, group: &str| c.nees.iter().find(|g| g.group == group).unwrap().clone();
    for group in ["attitude", "accel_bias", "log", "current"] {
        let g = nees(&c_dual, group);
        assert!(
            g.within_band(),
            "dual-axis {group}: {:?} outside {:?}",
            g.mean,
            g.band
        );
    }
    // The single-axis log, whose zero-lateral-speed constraint the sideslip violates, is not:
    // its accelerometer-bias estimate absorbs the sideslip.
    let g = nees(&c_single, "accel_bias");
    assert!(
        g.mean.iter().filter(|(_, m)| *m > g.band.1).count() >= 4,
        "{:?}",
        g.mean
    );
    // And the dual-axis log estimates the heading better, the current no worse.
    assert!(heading(&dual) < 0.8 * heading(&single));
    assert!(current(&dual) <= current(&single));
}

#[test]
fn a_lateral_reading_that_is_not_valid_changes_nothing_and_a_bad_one_is_refused() {
    use emlog_ins_core::filter::InputError;
    use emlog_ins_core::StepInput;
    let options = ScenarioOptions {
        turns: Some(turns()),
        pivot_x: PIVOT_X,
        lateral_log_noise: Some(0.05),
        ..ScenarioOptions::default()
    };
    let cfg = Config::default();
    let sc = draw_scenario_with(&cfg, 5, 300.0, &options);
    let sim = SensorSim::new(&sc.truth, sc.errors, 50.0, sc.noise_seed)
        .with_log_installation(sc.log_install);
    let (mut a, mut b, mut c) = (
        Filter::new(&sc.filter_cfg).unwrap(),
        Filter::new(&sc.filter_cfg).unwrap(),
        Filter::new(&sc.filter_cfg).unwrap(),
    );
    let mut lateral_in_turn = vec![];
    for s in sim.take(15_000) {
        assert!(s.log_lateral_valid);
        let t = s.t + 0.5 * s.dt;
        if turn_rate(t) != 0.0 && turn_rate(t - 1.0) != 0.0 {
            lateral_in_turn.push(s.log_speed_lateral / turn_rate(t));
        }
        a.step_strict(&s.step_input()).unwrap();
        let ignored = s.step_input().with_lateral(s.log_speed_lateral, false);
        b.step_strict(&ignored).unwrap();
        let used = s.step_input().with_lateral(s.log_speed_lateral, true);
        c.step_strict(&used).unwrap();
    }
    assert_eq!(a.to_bytes(), b.to_bytes());
    assert_ne!(a.to_bytes(), c.to_bytes());
    // The simulated sideslip of the turns: −pivot·ψ̇ at the IMU (the log is at the IMU here),
    // plus the reading's 0.05 m/s of noise.
    let n = lateral_in_turn.len() as f64;
    let mean = lateral_in_turn.iter().sum::<f64>() / n;
    assert!((mean + PIVOT_X).abs() < 0.1, "{mean} over {n} samples");
    // A non-finite or implausible lateral reading is refused (strict).
    let before = c.to_bytes();
    for valid in [true] {
        for speed in [f64::NAN, 60.0] {
            let x = StepInput::imu(0.02, [0.0; 3], [0.0, 0.0, -9.8])
                .with_log(4.5, true)
                .with_lateral(speed, valid);
            let e = c.step_strict(&x).unwrap_err();
            assert!(
                matches!(
                    e,
                    InputError::NotFinite {
                        name: "log.speed_lateral",
                        ..
                    } | InputError::OutOfRange {
                        name: "log.speed_lateral",
                        ..
                    }
                ),
                "{e:?}"
            );
        }
    }
    assert_eq!(c.to_bytes(), before);
}
