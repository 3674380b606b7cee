//! The heading-hypothesis bank ([`Navigator`]): at the defaults it is the single filter bit for
//! bit; from a large or unknown initial heading it aligns with honest sigmas (Monte Carlo, the
//! long campaigns behind `--ignored`: `cargo test --release -p emlog-ins-core --test heading
//! -- --ignored --nocapture`).

use emlog_ins_core::analysis::{
    campaign_trajectories, mc_components, monte_carlo_run, McSettings, ScenarioOptions, Trajectory,
};
use emlog_ins_core::config::Config;
use emlog_ins_core::units::DEG;
use emlog_ins_core::{Filter, Navigator};

/// The paper's trajectory and two of other latitudes, headings, speeds and turn patterns (the
/// project's campaign trajectories but the fourth, 35° S, which the forced-heading campaigns
/// of `tests/reacquisition.rs` run).
fn trajectories() -> Vec<Trajectory> {
    campaign_trajectories().into_iter().take(3).collect()
}

#[test]
fn at_the_defaults_the_navigator_is_the_filter_bit_for_bit() {
    let settings = McSettings {
        runs: 1,
        seed: 3,
        duration: 300.0,
        record_every: 50.0,
        options: ScenarioOptions::default(),
    };
    let sc = emlog_ins_core::analysis::draw_scenario_with(
        &Config::default(),
        emlog_ins_core::analysis::run_seed(settings.seed, 0),
        settings.duration,
        &settings.options,
    );
    let mut nav = Navigator::new(&sc.filter_cfg).unwrap();
    let mut filter = Filter::new(&sc.filter_cfg).unwrap();
    assert_eq!(nav.hypotheses(), 1);
    for s in sc.samples(50.0).take(15_000) {
        nav.step(&s.step_input()).unwrap();
        filter.step(&s.step_input()).unwrap();
    }
    assert_eq!(nav.solution(), filter.solution());
    assert_eq!(nav.to_bytes(), filter.to_bytes());
    assert_eq!(Navigator::from_bytes(&nav.to_bytes()).unwrap(), nav);
}

/// Heading error and σ \[rad\] of every record of run `i`.
fn heading_records(cfg: &Config, settings: &McSettings, i: usize) -> Vec<(f64, f64, f64, f64)> {
    let comps = mc_components();
    let k = |name: &str| comps.iter().position(|c| *c == name).unwrap();
    let (h, r, p) = (k("heading"), k("roll"), k("pitch"));
    monte_carlo_run(cfg, settings, i)
        .unwrap()
        .iter()
        .map(|rec| {
            (
                rec.error[h],
                rec.sigma[h],
                rec.error[r].abs().max(rec.error[p].abs()),
                rec.t,
            )
        })
        .collect()
}

#[test]
fn an_unknown_heading_is_found_and_its_sigma_covers_the_error() {
    // Two runs of 1200 s on the paper's trajectory from a uniform initial heading.
    let cfg = Config {
        init_heading_unknown: true,
        ..Config::default()
    };
    let settings = McSettings {
        runs: 2,
        seed: 11,
        duration: 1200.0,
        record_every: 60.0,
        options: ScenarioOptions::default(),
    };
    for i in 0..2 {
        let recs = heading_records(&cfg, &settings, i);
        let (e, s, _, _) = *recs.last().unwrap();
        assert!(e.abs() < 3.0 * s, "run {i}: error {e} σ {s}");
        assert!(e.abs() < 3.0 * DEG, "run {i}: error {} deg", e / DEG);
    }
}

#[test]
fn a_bank_with_live_hypotheses_is_saved_and_restored_exactly() {
    let cfg = Config {
        init_heading_unknown: true,
        ..Config::default()
    };
    let sc =
        emlog_ins_core::analysis::draw_scenario_with(&cfg, 5, 100.0, &ScenarioOptions::default());
    let mut nav = Navigator::new(&sc.filter_cfg).unwrap();
    let n0 = nav.hypotheses();
    assert_eq!(n0, 36);
    let samples: Vec<_> = sc.samples(50.0).take(4000).collect();
    for s in &samples[..2000] {
        nav.step(&s.step_input()).unwrap();
    }
    assert!(nav.hypotheses() > 1, "still live at 40 s");
    let bytes = nav.to_bytes();
    let mut back = Navigator::from_bytes(&bytes).unwrap();
    assert_eq!(back, nav);
    for s in &samples[2000..] {
        nav.step(&s.step_input()).unwrap();
        back.step(&s.step_input()).unwrap();
    }
    assert_eq!(back.solution(), nav.solution());
    assert!(nav.solution().kf.heading_hypotheses < n0 as u64);
    // Truncated or corrupted bytes are refused.
    assert!(Navigator::from_bytes(&bytes[..bytes.len() - 1]).is_err());
    let mut bad = bytes.clone();
    bad[4] = 99;
    assert!(Navigator::from_bytes(&bad).is_err());
}

/// What one campaign (a trajectory, an initial heading σ or unknown) found.
#[derive(Debug)]
struct Campaign {
    /// The largest rms over the runs of heading error/σ at a record (every 60 s) from 300 s.
    worst_rms: f64,
    /// The largest |error/σ| of any run at a record from 300 s.
    max_z: f64,
    /// Runs more than 3° off at the end.
    off_at_end: usize,
    /// The largest roll or pitch error from 600 s \[rad\].
    worst_tilt: f64,
    /// The median heading σ at the end \[rad\].
    sigma_end: f64,
    /// The first record time at which 95 % of the runs are within 2°, and within 1°.
    within: (Option<f64>, Option<f64>),
}

fn campaign(t: &Trajectory, sigma0: Option<f64>, runs: usize, duration: f64) -> Campaign {
    let cfg = match sigma0 {
        Some(s) => Config {
            sigma0_heading: s,
            ..t.cfg
        },
        None => Config {
            init_heading_unknown: true,
            ..t.cfg
        },
    };
    let settings = McSettings {
        runs,
        seed: 2027,
        duration,
        record_every: 60.0,
        options: t.options.clone(),
    };
    let all: Vec<_> = (0..runs)
        .map(|i| heading_records(&cfg, &settings, i))
        .collect();
    let n_rec = all[0].len();
    let mut worst_rms: f64 = 0.0;
    let mut max_z: f64 = 0.0;
    let mut worst_tilt: f64 = 0.0;
    let mut within = (None, None);
    for k in 0..n_rec {
        let t_k = all[0][k].3;
        let z2: f64 = all.iter().map(|r| (r[k].0 / r[k].1).powi(2)).sum::<f64>() / runs as f64;
        if t_k >= 300.0 {
            worst_rms = worst_rms.max(z2.sqrt());
            for r in &all {
                max_z = max_z.max((r[k].0 / r[k].1).abs());
            }
        }
        if t_k >= 600.0 {
            for r in &all {
                worst_tilt = worst_tilt.max(r[k].2);
            }
        }
        let frac =
            |lim: f64| all.iter().filter(|r| r[k].0.abs() < lim).count() as f64 / runs as f64;
        if within.0.is_none() && frac(2.0 * DEG) >= 0.95 {
            within.0 = Some(t_k);
        }
        if within.1.is_none() && frac(1.0 * DEG) >= 0.95 {
            within.1 = Some(t_k);
        }
    }
    let off_at_end = all
        .iter()
        .filter(|r| r[n_rec - 1].0.abs() > 3.0 * DEG)
        .count();
    let mut sig: Vec<f64> = all.iter().map(|r| r[n_rec - 1].1).collect();
    sig.sort_by(f64::total_cmp);
    Campaign {
        worst_rms,
        max_z,
        off_at_end,
        worst_tilt,
        sigma_end: sig[runs / 2],
        within,
    }
}

/// The campaigns: ≥ 100 runs of 1800 s on three trajectories for initial σ of 5°,
/// 30°, 90° and unknown. Prints the table of docs/results.md ("Heading from anywhere").
#[test]
#[ignore]
fn heading_campaigns_of_100_runs() {
    let runs: usize = std::env::var("HEADING_RUNS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(100);
    for t in trajectories() {
        println!("## {}", t.name);
        println!("| initial heading | worst rms(err/σ) from 300 s | max |z| | runs > 3° off at 1800 s | worst roll/pitch error from 600 s ['] | median σ at 1800 s [°] | 95 % within 2° / 1° at [s] |");
        println!("|---|---|---|---|---|---|---|");
        let mut sigma5 = None;
        for (label, s0) in [
            ("σ 5°", Some(5.0 * DEG)),
            ("σ 30°", Some(30.0 * DEG)),
            ("σ 90°", Some(90.0 * DEG)),
            ("unknown", None),
        ] {
            let c = campaign(&t, s0, runs, 1800.0);
            let sigma_ratio = match sigma5 {
                None => {
                    sigma5 = Some(c.sigma_end);
                    1.0
                }
                Some(s5) => c.sigma_end / s5,
            };
            println!(
                "| {label} | {:.2} | {:.1} | {} of {runs} | {:.2} | {:.3} ({sigma_ratio:.2} × the 5° run's) | {} / {} |",
                c.worst_rms,
                c.max_z,
                c.off_at_end,
                c.worst_tilt / DEG * 60.0,
                c.sigma_end / DEG,
                c.within.0.map_or("-".into(), |t| format!("{t:.0}")),
                c.within.1.map_or("-".into(), |t| format!("{t:.0}")),
            );
        }
    }
}

/// The cost of the bank: real-time factor while every hypothesis lives (the first 10 s) and
/// after it collapsed to one filter, against the single filter of the defaults, at 100 Hz on
/// the paper's trajectory (timings: run on a quiet machine).
#[test]
#[ignore]
fn bank_cost() {
    let cfg = Config {
        init_heading_unknown: true,
        imu_max_step: 0.01,
        ..Config::default()
    };
    let sc =
        emlog_ins_core::analysis::draw_scenario_with(&cfg, 9, 1800.0, &ScenarioOptions::default());
    let samples: Vec<_> = sc.samples(100.0).take(180_000).collect();
    let rtf = |nav: &mut Navigator, range: std::ops::Range<usize>| {
        let t0 = std::time::Instant::now();
        for s in &samples[range.clone()] {
            nav.step(&s.step_input()).unwrap();
        }
        (range.len() as f64 / 100.0) / t0.elapsed().as_secs_f64()
    };
    let mut bank = Navigator::new(&sc.filter_cfg).unwrap();
    let n0 = bank.hypotheses();
    let live = rtf(&mut bank, 0..1000);
    let n1 = bank.hypotheses();
    let middle = rtf(&mut bank, 1000..60_000);
    let n2 = bank.hypotheses();
    let after = rtf(&mut bank, 60_000..180_000);
    let n3 = bank.hypotheses();
    let single_cfg = Config {
        init_heading_unknown: false,
        ..sc.filter_cfg
    };
    let mut single = Navigator::new(&single_cfg).unwrap();
    let one = rtf(&mut single, 0..180_000);
    println!("hypotheses {n0} -> {n1} (10 s) -> {n2} (600 s) -> {n3} (1800 s)");
    println!("real-time factor: first 10 s {live:.0} x, 10-600 s {middle:.0} x, 600-1800 s {after:.0} x; single filter {one:.0} x");
}
