//! Re-acquisition of the log after an outage (and the recovery rule's plausibility bound),
//! and consistency for large initial heading errors. The longer campaigns are the
//! `--ignored` tests of this file (`docs/testing.md`).

use emlog_ins_core::analysis::{
    campaign_trajectories, draw_scenario_with, monte_carlo_run, position_error, McRecord,
    McScenario, McSettings, ScenarioOptions, Trajectory,
};
use emlog_ins_core::config::Config;
use emlog_ins_core::earth::wrap_pi;
use emlog_ins_core::filter::{
    KF_STATUS_COASTING, KF_STATUS_LOG_INCONSISTENT, KF_STATUS_NORMAL, KF_STATUS_REACQUIRED,
};
use emlog_ins_core::sim::Turn;
use emlog_ins_core::units::DEG;
use emlog_ins_core::StepInput;
use emlog_ins_core::{Filter, Solution};

const RATE: f64 = 50.0;

/// The lockout scenario: 10° N, heading 45°, 3 m/s, turns at 150 s and 320 s (90° each), a
/// 180° turn from 510 s inside a 300 s log outage from 500 s, and turns at 1000 s and 1300 s;
/// the filter told σ0 = 2.5° for its heading while the initial heading error is −15°: its
/// heading error is 4.6σ when the outage starts.
fn lockout_scenario(cfg: Config) -> McScenario {
    let turn = |start: f64, rate: f64| Turn {
        start,
        duration: 90.0,
        rate: rate * DEG,
    };
    let options = ScenarioOptions {
        heading_error: Some(-15.0 * DEG),
        log_outages: vec![(500.0, 800.0)],
        turns: Some(vec![
            turn(150.0, 1.0),
            turn(320.0, -1.0),
            turn(510.0, 2.0),
            turn(1000.0, -1.0),
            turn(1300.0, 1.0),
        ]),
        speed: Some(3.0),
        ..Default::default()
    };
    let cfg = Config {
        init_latitude: 10.0 * DEG,
        init_heading: 45.0 * DEG,
        sigma0_heading: 2.5 * DEG,
        ..cfg
    };
    draw_scenario_with(&cfg, 1, 1810.0, &options)
}

/// (heading, v_north, v_east, position north, position east) errors over their sigmas.
fn normalised(sc: &McScenario, sol: &Solution) -> [f64; 5] {
    let tr = sc.truth.state(sol.time);
    let dp = position_error(&sol.nav, &tr);
    [
        wrap_pi(sol.nav.heading - tr.euler[2]) / sol.sigma.heading,
        (sol.nav.v_north - tr.v_n[0]) / sol.sigma.v_north,
        (sol.nav.v_east - tr.v_n[1]) / sol.sigma.v_east,
        dp[0] / sol.sigma.position_north,
        dp[1] / sol.sigma.position_east,
    ]
}

/// Runs the lockout scenario with `cfg`; calls `each` with every second's solution.
fn run_lockout(cfg: Config, mut each: impl FnMut(&McScenario, &Solution)) -> Solution {
    let sc = lockout_scenario(cfg);
    let mut f = Filter::new(&sc.filter_cfg).unwrap();
    for (n, s) in sc.samples(RATE).take((1800.0 * RATE) as usize).enumerate() {
        f.step_strict(&s.step_input()).unwrap();
        if (n + 1) % RATE as usize == 0 {
            each(&sc, &f.solution());
        }
    }
    f.solution()
}

#[test]
fn the_log_is_reacquired_after_an_outage_that_ends_with_a_heading_error_at_4_sigma() {
    let mut at_outage = 0.0;
    let mut reacquired = None;
    let mut worst = [0.0f64; 5];
    let sol = run_lockout(Config::default(), |sc, sol| {
        let z = normalised(sc, sol);
        if sol.time == 500.0 {
            at_outage = z[0];
        }
        if sol.time > 800.0 && reacquired.is_none() && sol.kf.status == KF_STATUS_REACQUIRED {
            reacquired = Some(sol.time);
        }
        if reacquired.is_some() {
            for (w, z) in worst.iter_mut().zip(z) {
                *w = w.max(z.abs());
            }
        }
    });
    assert!(
        at_outage < -4.0,
        "heading error at the outage: {at_outage:.2} sigma"
    );
    let t = reacquired.expect("re-acquired");
    assert!(t <= 860.0, "re-acquired at {t} s");
    for (name, w) in ["heading", "v_north", "v_east", "p_north", "p_east"]
        .iter()
        .zip(worst)
    {
        assert!(
            w <= 3.0,
            "{name}: max |error/sigma| {w:.2} after re-acquisition"
        );
    }
    assert_eq!(sol.kf.status, KF_STATUS_NORMAL);
    println!("heading at the outage {at_outage:.2} sigma, re-acquired at {t} s, max |z| after {worst:.2?}");
}

#[test]
fn without_reacquisition_the_same_run_is_locked_out_and_says_so() {
    // Re-acquisition off: never after a gap, and not after a growing run of refusals either.
    let cfg = Config {
        kf_reacquire_gap: 1e6,
        kf_reacquire_rejections: 1_000_000,
        ..Config::default()
    };
    let mut coasting = 0;
    let sol = run_lockout(cfg, |_, sol| {
        coasting += (sol.kf.status == KF_STATUS_COASTING) as u32
    });
    assert!(coasting >= 290);
    assert!(
        sol.kf.consecutive_rejections > 300,
        "{}",
        sol.kf.consecutive_rejections
    );
    // Refused as inconsistent with any plausible log bias and current.
    assert_eq!(sol.kf.status, KF_STATUS_LOG_INCONSISTENT);
    let sc = lockout_scenario(cfg);
    let dp = position_error(&sol.nav, &sc.truth.state(sol.time)).norm();
    assert!(dp > 10e3, "position error {dp} m");
    println!(
        "without re-acquisition: {} refusals in a row, status {}, position error {:.1} km at 1800 s",
        sol.kf.consecutive_rejections,
        sol.kf.status,
        dp / 1e3
    );
}

/// The outage campaigns' trajectory: the paper's two turns, a third at 700–780 s (+1°/s) and
/// a fourth 60 s after the outage ends (−1°/s, 80 s).
fn outage_options(start: f64, length: f64) -> ScenarioOptions {
    let turn = |start: f64, rate: f64| Turn {
        start,
        duration: 80.0,
        rate: rate * DEG,
    };
    ScenarioOptions {
        log_outages: vec![(start, start + length)],
        turns: Some(vec![
            turn(180.0, 1.0),
            turn(380.0, -1.0),
            turn(700.0, 1.0),
            turn((start + length + 60.0).max(800.0), -1.0),
        ]),
        ..Default::default()
    }
}

/// One outage campaign: `runs` runs of the outage of `length` s from `start` s (720 s: in the
/// turn at 700–780 s; 900 s: on a straight leg), to 600 s after its end. Returns the runs,
/// the consistency from 60 s after the outage on, and the longest run of refusals.
fn outage_campaign(
    start: f64,
    length: f64,
    runs: usize,
) -> (
    Vec<Vec<McRecord>>,
    emlog_ins_core::analysis::Consistency,
    u64,
) {
    let settings = McSettings {
        runs,
        seed: 1200 + length as u64 + start as u64,
        duration: start + length + 600.0,
        record_every: 1.0,
        options: outage_options(start, length),
    };
    let all: Vec<Vec<McRecord>> = (0..runs)
        .map(|i| monte_carlo_run(&Config::default(), &settings, i).unwrap())
        .collect();
    let end = start + length;
    let c = emlog_ins_core::analysis::consistency(&all, end + 60.0, &[end + 60.0, end + 600.0]);
    let longest = all
        .iter()
        .flat_map(|r| r.iter().map(|m| m.consecutive_rejections))
        .max()
        .unwrap();
    (all, c, longest)
}

/// One campaign's line of the docs' table and its failures (rms(error/σ) of a group outside
/// [0.7, 1.4], more than `kf.max_rejections` + 5 refusals in a row).
fn outage_campaign_line(start: f64, length: f64, runs: usize) -> (String, Vec<String>) {
    let (_, c, longest) = outage_campaign(start, length, runs);
    let cfg = Config::default();
    let leg = if start == 720.0 {
        "in a turn"
    } else {
        "straight leg"
    };
    let mut line = format!("| {length:.0} s | {start:.0} s, {leg} | {runs} | {longest} |");
    let mut failures = vec![];
    for (group, rms) in &c.rms_normalized {
        line += &format!(" {rms:.2} |");
        if !(0.7..=1.4).contains(rms) {
            failures.push(format!(
                "outage {length} s from {start} s: rms(error/sigma) of {group} = {rms:.3}"
            ));
        }
    }
    if longest as f64 > f64::from(cfg.kf_max_rejections) + 5.0 {
        failures.push(format!(
            "outage {length} s from {start} s: {longest} refusals in a row"
        ));
    }
    (line, failures)
}

/// Runs the campaigns of `cases` (outage length, start), prints the table and checks every
/// line.
fn outage_campaigns(cases: &[(f64, f64)], runs: usize) {
    let groups: Vec<&str> = emlog_ins_core::analysis::mc_groups()
        .iter()
        .map(|(g, _)| g.name())
        .collect();
    println!(
        "| outage | start | runs | most refusals in a row | {} |",
        groups.join(" | ")
    );
    let mut failures = vec![];
    for &(length, start) in cases {
        let (line, f) = outage_campaign_line(start, length, runs);
        println!("{line}");
        failures.extend(f);
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn after_a_300_s_outage_in_a_turn_and_a_600_s_one_on_a_straight_leg_the_filter_is_consistent() {
    outage_campaigns(&[(300.0, 720.0), (600.0, 900.0)], 10);
}

/// The six campaigns of 50 runs: outages of 60, 300 and 600 s, in a turn and on a straight
/// leg (`cargo test --release --test reacquisition -- --ignored --nocapture`).
#[test]
#[ignore]
fn outage_campaigns_of_50_runs() {
    let cases: Vec<(f64, f64)> = [60.0, 300.0, 600.0]
        .into_iter()
        .flat_map(|l| [(l, 720.0), (l, 900.0)])
        .collect();
    outage_campaigns(&cases, 50);
}

/// The paper's scenario in which the log reads 0 m/s, still flagged valid, from 600 s on (a
/// disconnected log): run to 1200 s with `cfg`; returns the scenario, the filter and the
/// statuses of the updates from 600 s on.
fn log_reads_zero_from_600_s(cfg: Config) -> (McScenario, Filter, Vec<i32>) {
    let sc = emlog_ins_core::analysis::draw_scenario(&cfg, 7, 1210.0);
    let mut f = Filter::new(&sc.filter_cfg).unwrap();
    let mut statuses = vec![];
    for (n, s) in sc.samples(RATE).take((1200.0 * RATE) as usize).enumerate() {
        let log = if s.t >= 600.0 { 0.0 } else { s.log_speed };
        f.step_strict(&StepInput::imu(s.dt, s.gyro, s.accel).with_log(log, true))
            .unwrap();
        if s.t >= 600.0 && (n + 1) % (3.0 * RATE) as usize == 0 {
            statuses.push(f.solution().kf.status);
        }
    }
    (sc, f, statuses)
}

#[test]
fn a_log_reading_zero_is_refused_as_inconsistent_not_absorbed() {
    // The log disagrees by 4.6 m/s along track. After kf.max_rejections the recovery rule
    // finds that explaining it would need a current beyond 5 prior sigmas: the log is refused
    // as inconsistent, the rule retried every kf.max_rejections. Only once the coasting INS's
    // own sigma has grown enough for a current within 5 prior sigmas and an INS velocity error
    // within its sigma to explain the reading is it let in, and then bounded by plausibility.
    let (sc, f, statuses) = log_reads_zero_from_600_s(Config::default());
    let sol = f.solution();
    let cfg = &sc.filter_cfg;
    let max = cfg.kf_max_rejections as usize;
    assert!(
        statuses[..max]
            .iter()
            .all(|&s| s == emlog_ins_core::filter::KF_STATUS_REJECTED),
        "{statuses:?}"
    );
    let refused = statuses[max..]
        .iter()
        .take_while(|&&s| s == KF_STATUS_LOG_INCONSISTENT)
        .count();
    assert!(
        refused >= 60,
        "refused as inconsistent for {refused} updates: {statuses:?}"
    );
    let k = cfg.kf_plausibility;
    assert!(sol.est.log_bias.abs() <= k * cfg.sigma0_log_bias);
    for c in [sol.est.current_north, sol.est.current_east] {
        assert!(c.abs() <= k * cfg.sigma0_current, "current {c}");
    }
    let z = normalised(&sc, &sol);
    assert!(z.iter().all(|z| z.abs() < 3.0), "{z:.2?}");
    println!(
        "log reading 0 from 600 s: {max} rejected, then {refused} refused as inconsistent (to {:.0} s); at 1200 s log bias {:.2} and current ({:.2}, {:.2}) prior sigmas, |error/sigma| {:.2?}",
        600.0 + 3.0 * (max + refused) as f64,
        sol.est.log_bias / cfg.sigma0_log_bias,
        sol.est.current_north / cfg.sigma0_current,
        sol.est.current_east / cfg.sigma0_current,
        z
    );
}

/// The heading errors (estimate − truth) and σ of every second to 1200 s of `runs` runs on
/// `trajectory` with the initial heading error forced to `psi` (the other errors drawn; the
/// random streams are those of the unforced runs, so every `psi` sees the same sensor errors
/// and noise).
fn forced_heading_runs(trajectory: &Trajectory, psi: f64, runs: usize) -> Vec<Vec<(f64, f64)>> {
    let settings = McSettings {
        runs,
        seed: 77,
        duration: 1200.0,
        record_every: 1.0,
        options: ScenarioOptions {
            heading_error: Some(psi),
            ..trajectory.options.clone()
        },
    };
    let k = emlog_ins_core::analysis::mc_components()
        .iter()
        .position(|c| *c == "heading")
        .unwrap();
    (0..runs)
        .map(|i| {
            monte_carlo_run(&trajectory.cfg, &settings, i)
                .unwrap()
                .iter()
                .map(|r| (r.error[k], r.sigma[k]))
                .collect()
        })
        .collect()
}

/// What the forced-heading campaigns of one trajectory and initial error found.
struct ForcedHeading {
    /// The largest rms over the runs of heading error/σ at a second from 300 s to 1200 s.
    worst_rms: f64,
    /// The same for the linear filter's error (below), divided by the same σ.
    worst_rms_linear: f64,
    /// The largest excess of the first rms over the second at a second from 300 s.
    worst_excess: f64,
    /// Runs whose |heading error/σ| exceeds 3 at some second from 300 s.
    beyond: usize,
    /// The same for the linear filter's error.
    beyond_linear: usize,
}

/// The linear filter's response on one trajectory, run by run: `e(0)` and `a(t)` of
/// [`forced_heading_campaign`].
struct LinearResponse {
    zero: Vec<Vec<(f64, f64)>>,
    gain: Vec<Vec<f64>>,
}

impl LinearResponse {
    fn of(trajectory: &Trajectory, runs: usize) -> Self {
        let delta = 0.5 * DEG;
        let plus = forced_heading_runs(trajectory, delta, runs);
        let minus = forced_heading_runs(trajectory, -delta, runs);
        let gain = plus
            .iter()
            .zip(&minus)
            .map(|(p, m)| {
                p.iter()
                    .zip(m)
                    .map(|(p, m)| (p.0 - m.0) / (2.0 * delta))
                    .collect()
            })
            .collect();
        LinearResponse {
            zero: forced_heading_runs(trajectory, 0.0, runs),
            gain,
        }
    }
}

/// The forced-heading campaign of `psi` on `trajectory`, against the linear theory: for the
/// linear filter the error is linear in the initial heading error, `e(ψ₀) = e(0) + a(t) ψ₀`
/// with the same sensor errors and noise, and `a(t)` is measured run by run from the same
/// runs forced to ±0.5° (`a = (e(+δ) − e(−δ)) / 2δ`, where the filter is linear). The rms of
/// `e(0) + a ψ₀` over σ is what a consistent linear filter shows for a forced draw: the part of
/// the initial error it has not yet removed is a mean that a σ cannot cover.
#[allow(clippy::needless_range_loop)] // runs × seconds over four parallel tables
fn forced_heading_campaign(
    trajectory: &Trajectory,
    linear: &LinearResponse,
    psi: f64,
    runs: usize,
) -> ForcedHeading {
    let forced = forced_heading_runs(trajectory, psi, runs);
    let (mut worst_rms, mut worst_rms_linear, mut worst_excess) = (0.0f64, 0.0f64, 0.0f64);
    for t in 300..=1200 {
        let (mut sum, mut sum_linear) = (0.0, 0.0);
        for i in 0..runs {
            let (e, sigma) = forced[i][t];
            let e_linear = linear.zero[i][t].0 + linear.gain[i][t] * psi;
            sum += (e / sigma).powi(2);
            sum_linear += (e_linear / sigma).powi(2);
        }
        let rms = (sum / runs as f64).sqrt();
        let rms_linear = (sum_linear / runs as f64).sqrt();
        worst_rms = worst_rms.max(rms);
        worst_rms_linear = worst_rms_linear.max(rms_linear);
        worst_excess = worst_excess.max(rms - rms_linear);
    }
    let beyond = forced
        .iter()
        .filter(|run| run[300..].iter().any(|(e, s)| (e / s).abs() > 3.0))
        .count();
    let beyond_linear = (0..runs)
        .filter(|&i| {
            (300..=1200).any(|t| {
                let e_linear = linear.zero[i][t].0 + linear.gain[i][t] * psi;
                (e_linear / forced[i][t].1).abs() > 3.0
            })
        })
        .count();
    ForcedHeading {
        worst_rms,
        worst_rms_linear,
        worst_excess,
        beyond,
        beyond_linear,
    }
}

/// Checks the forced-heading campaigns on `trajectories`: at every second from 300 s the rms
/// over the runs of heading error/σ is at most 3, and at most 0.5 above what the linear
/// filter shows with the same draws (the filter's σ is as honest as the linear theory's);
/// prints the table of the docs.
fn forced_heading_campaigns(trajectories: &[Trajectory], runs: usize) {
    println!("| trajectory | initial heading error | runs | worst rms(error/σ) | linear filter | worst excess | runs beyond 3σ at some second (linear filter) |");
    for trajectory in trajectories {
        let linear = LinearResponse::of(trajectory, runs);
        for psi_deg in [-15.0, -12.5, -10.0, 10.0, 12.5, 15.0] {
            let r = forced_heading_campaign(trajectory, &linear, psi_deg * DEG, runs);
            println!(
                "| {} | {psi_deg}° | {runs} | {:.2} | {:.2} | {:.2} | {} ({}) |",
                trajectory.name,
                r.worst_rms,
                r.worst_rms_linear,
                r.worst_excess,
                r.beyond,
                r.beyond_linear
            );
            assert!(
                r.worst_rms <= 3.0,
                "{}, {psi_deg}°: rms(heading error/sigma) {:.2}",
                trajectory.name,
                r.worst_rms
            );
            assert!(
                r.worst_excess <= 0.5,
                "{}, {psi_deg}°: rms {:.2} above the linear filter's",
                trajectory.name,
                r.worst_excess
            );
        }
    }
}

#[test]
fn with_the_initial_heading_error_forced_to_10_to_15_degrees_the_heading_sigma_holds() {
    forced_heading_campaigns(&campaign_trajectories()[..1], 6);
}

/// The forced-heading campaigns with 50 runs per initial error on four trajectories
/// (`cargo test --release --test reacquisition -- --ignored --nocapture`).
#[test]
#[ignore]
fn forced_heading_campaigns_of_50_runs() {
    forced_heading_campaigns(&campaign_trajectories(), 50);
}

/// Run 237 of the paper's scenario with seed 2026 (the first 100,000-run campaign's): its
/// update at 12 s is refused (NIS 15.5, a tilt beyond its σ), and the INS, coasting from an
/// error already outside its covariance, then drifts with the refused innovation growing from
/// 1.9 m/s. Classified a wrong log (no free-inertial gap before it), it was refused with NIS
/// 9–12 until the recovery rule let the log in at 192 s, with 33 m/s of velocity error by
/// then. The innovation's growth makes it INS drift: re-acquired at the sixth refusal (30 s),
/// never refused as inconsistent, and from the first turn on (200 s) the velocity error is
/// within 3σ (between, the current has taken part of the drift: the velocity error stays
/// near 0.7 m/s against a σ of 0.25 m/s until the turn separates the two).
#[test]
fn a_run_refused_early_in_the_alignment_is_reacquired_when_its_innovation_grows() {
    let cfg = Config::default();
    let seed = emlog_ins_core::analysis::run_seed(2026, 237);
    let sc = draw_scenario_with(&cfg, seed, 1500.0, &ScenarioOptions::default());
    let mut f = Filter::new(&sc.filter_cfg).unwrap();
    let rate = 1.0 / sc.filter_cfg.imu_max_step;
    let (mut most_refusals, mut reacquired, mut worst) = (0, 0, 0.0f64);
    for s in sc.samples(rate).take((300.0 * rate) as usize) {
        f.step_strict(&s.step_input()).unwrap();
        let sol = f.solution();
        most_refusals = most_refusals.max(sol.kf.consecutive_rejections);
        reacquired += (sol.kf.status == KF_STATUS_REACQUIRED) as u32;
        assert_ne!(
            sol.kf.status,
            KF_STATUS_LOG_INCONSISTENT,
            "at {} s",
            f.time()
        );
        if f.time() >= 200.0 {
            let truth = sc.truth.state(f.time());
            worst = worst.max((sol.nav.v_north - truth.v_n[0]).abs() / sol.sigma.v_north);
        }
    }
    assert!(reacquired > 0);
    assert!(most_refusals <= 10, "{most_refusals} refusals in a row");
    assert!(
        worst <= 3.0,
        "max |v_N error / sigma| {worst:.2} after re-acquisition"
    );
    println!("most refusals in a row {most_refusals}, max |v_N error/sigma| {worst:.2} from 200 s");
}
