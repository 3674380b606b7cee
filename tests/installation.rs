//! The installed log: the lever arm (the log measures the water velocity at its own position)
//! on a scenario of turns at 3°/s with the log 3 m aft, 1.5 m to starboard and 1 m below the
//! IMU; a filter that ignores the lever arm sees a systematic innovation in the turns and is
//! inconsistent, one that knows it is consistent.

use emlog_ins_core::analysis::{
    consistency, draw_scenario_with, monte_carlo, run_seed, Consistency, McSettings,
    ScenarioOptions,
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
            f.step(s.dt, &s.gyro, &s.accel, s.log_speed, s.log_valid)
                .unwrap();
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
