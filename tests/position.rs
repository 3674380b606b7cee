//! The position states and position fixes: consistency by Monte Carlo with the log only and
//! with fixes, the gate, the input checks, and fixes inside a grid interval (the longer
//! campaigns: `emlog-ins-tools montecarlo --fix ...`).

use emlog_ins_core::aiding::PositionFix;
use emlog_ins_core::analysis::{
    draw_scenario, mc_components, monte_carlo, rms_normalized_at, McRecord, McSettings,
    ScenarioOptions,
};
use emlog_ins_core::config::Config;
use emlog_ins_core::filter::codec::FORMAT_VERSION;
use emlog_ins_core::filter::{FixOutcome, InputError, KF_STATUS_FIX_REJECTED};
use emlog_ins_core::sim::{FixSchedule, SensorSim};
use emlog_ins_core::Filter;

fn component(name: &str) -> usize {
    mc_components()
        .iter()
        .position(|c| *c == name)
        .unwrap_or_else(|| panic!("no component {name}"))
}

fn campaign(runs: usize, duration: f64, fixes: Vec<FixSchedule>) -> Vec<Vec<McRecord>> {
    let settings = McSettings {
        runs,
        seed: 5,
        duration,
        record_every: 10.0,
        options: ScenarioOptions {
            fixes,
            ..Default::default()
        },
    };
    monte_carlo(&Config::default(), &settings).unwrap()
}

/// The log-only campaign, shared by the tests that need it.
fn log_only() -> &'static [Vec<McRecord>] {
    static RUNS: std::sync::OnceLock<Vec<Vec<McRecord>>> = std::sync::OnceLock::new();
    RUNS.get_or_init(|| campaign(40, 1800.0, vec![]))
}

/// The median over the runs of component `k`'s sigma at the record nearest `t`.
fn median_sigma(runs: &[Vec<McRecord>], k: usize, t: f64) -> f64 {
    let mut v: Vec<f64> = runs
        .iter()
        .map(|run| {
            run.iter()
                .min_by(|a, b| (a.t - t).abs().total_cmp(&(b.t - t).abs()))
                .unwrap()
                .sigma[k]
        })
        .collect();
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn surfacing() -> FixSchedule {
    FixSchedule {
        start: 900.0,
        end: 960.0,
        period: 1.0,
        sigma: 5.0,
    }
}

#[test]
fn with_the_log_only_the_position_sigma_grows_and_is_consistent() {
    let runs = log_only();
    for name in ["position_north", "position_east", "position_horizontal"] {
        for t in [600.0, 1200.0, 1800.0] {
            let rms = rms_normalized_at(runs, component(name), t);
            assert!(
                (0.7..=1.4).contains(&rms),
                "{name} at {t} s: rms(e/σ) = {rms}"
            );
        }
    }
    // The σ grows with the unknown current (and heading) integrated over time.
    let k = component("position_horizontal");
    let (s600, s1800) = (median_sigma(runs, k, 600.0), median_sigma(runs, k, 1800.0));
    assert!(s600 > 50.0 && s1800 > 2.5 * s600, "{s600} {s1800}");
}

#[test]
fn a_surfacing_brings_the_position_sigma_to_the_fix_sigma_and_the_current_down() {
    let with = campaign(40, 1800.0, vec![surfacing()]);
    let without = log_only();
    let k = component("position_north");
    assert!(median_sigma(without, k, 950.0) > 100.0);
    assert!(median_sigma(&with, k, 960.0) < 5.0);
    for name in ["position_north", "position_east"] {
        for t in [960.0, 1200.0, 1800.0] {
            let rms = rms_normalized_at(&with, component(name), t);
            assert!(
                (0.7..=1.4).contains(&rms),
                "{name} at {t} s: rms(e/σ) = {rms}"
            );
        }
    }
    // The fixes separate the current from the INS's velocity errors.
    for name in ["current_north", "current_east"] {
        let k = component(name);
        let (a, b) = (
            median_sigma(&with, k, 1000.0),
            median_sigma(without, k, 1000.0),
        );
        assert!(a < 0.5 * b, "{name}: {a} with the surfacing, {b} without");
        let rms = rms_normalized_at(&with, k, 1000.0);
        assert!((0.7..=1.4).contains(&rms), "{name}: rms(e/σ) = {rms}");
    }
}

#[test]
fn gnss_fixes_from_the_start_hold_the_position_to_the_fix_sigma() {
    let gnss = FixSchedule {
        start: 1.0,
        end: 120.0,
        period: 1.0,
        sigma: 5.0,
    };
    let runs = campaign(40, 200.0, vec![gnss]);
    let k = component("position_horizontal");
    assert!(median_sigma(&runs, k, 120.0) < 5.0);
    for name in ["position_north", "position_east"] {
        let rms = rms_normalized_at(&runs, component(name), 120.0);
        assert!((0.7..=1.4).contains(&rms), "{name}: rms(e/σ) = {rms}");
    }
}

/// A filter 300 s into the paper's scenario, and the truth's position then.
fn running_filter() -> (Filter, f64, f64) {
    let sc = draw_scenario(&Config::default(), 9, 400.0);
    let mut f = Filter::new(&sc.filter_cfg).unwrap();
    // 300 s and 0.5 of a grid interval: fixes inside the interval.
    for s in SensorSim::new(&sc.truth, sc.errors, 50.0, sc.noise_seed).take(15_025) {
        f.step_strict(&s.step_input()).unwrap();
    }
    let truth = sc.truth.state(f.time());
    (f, truth.lat, truth.lon)
}

#[test]
fn a_fix_two_kilometres_off_is_refused_and_changes_nothing_but_the_counters() {
    let (mut f, lat, lon) = running_filter();
    let before = f.solution();
    let off = PositionFix {
        latitude: lat + 2000.0 / 6.36e6,
        longitude: lon,
        sigma: 5.0,
    };
    let outcome = f.fix(&off).unwrap();
    assert!(
        matches!(outcome, FixOutcome::Rejected { nis } if nis > 1000.0),
        "{outcome:?}"
    );
    let after = f.solution();
    assert_eq!(after.nav, before.nav);
    assert_eq!(after.est, before.est);
    assert_eq!(after.sigma, before.sigma);
    assert_eq!(after.kf.fix_rejected, 1);
    assert_eq!(after.kf.fix_updates, 0);
    assert_eq!(after.kf.status, KF_STATUS_FIX_REJECTED);
    // A good fix is applied: the position σ drops to about the fix's.
    let good = PositionFix {
        latitude: lat,
        longitude: lon,
        sigma: 5.0,
    };
    assert!(matches!(f.fix(&good).unwrap(), FixOutcome::Applied { .. }));
    let s = f.solution();
    assert_eq!(s.kf.fix_updates, 1);
    assert!(
        s.sigma.position_north < 5.0 && s.sigma.position_east < 5.0,
        "{:?}",
        s.sigma
    );
    let h = s.sigma.position_north.hypot(s.sigma.position_east);
    assert!((s.sigma.position_horizontal - h).abs() < 1e-12 * h);
}

#[test]
fn bad_fix_values_are_refused_and_change_nothing() {
    let (mut f, lat, lon) = running_filter();
    let before = f.to_bytes();
    let cases = [
        (f64::NAN, lon, 5.0, "fix.latitude"),
        (lat, f64::INFINITY, 5.0, "fix.longitude"),
        (1.6, lon, 5.0, "fix.latitude"),
        (lat, 3.2, 5.0, "fix.longitude"),
        (lat, lon, 0.0, "fix.sigma"),
        (lat, lon, -1.0, "fix.sigma"),
        (lat, lon, 1e9, "fix.sigma"),
        (lat, lon, f64::NAN, "fix.sigma"),
    ];
    for (latitude, longitude, sigma, what) in cases {
        let e = f
            .fix(&PositionFix {
                latitude,
                longitude,
                sigma,
            })
            .unwrap_err();
        let name = match e {
            InputError::NotFinite { name, .. }
            | InputError::OutOfRange { name, .. }
            | InputError::NotPositive { name, .. } => name,
            other => panic!("{other:?}"),
        };
        assert_eq!(name, what, "{e}");
        assert_eq!(f.to_bytes(), before, "{e}");
    }
}

#[test]
fn a_fix_inside_a_grid_interval_survives_a_state_round_trip() {
    let (mut f, lat, lon) = running_filter();
    let fix = PositionFix {
        latitude: lat,
        longitude: lon,
        sigma: 3.0,
    };
    f.fix(&fix).unwrap();
    let mut g = Filter::from_bytes(&f.to_bytes()).unwrap();
    let sc = draw_scenario(&Config::default(), 9, 400.0);
    let samples: Vec<_> = SensorSim::new(&sc.truth, sc.errors, 50.0, sc.noise_seed)
        .skip(15_025)
        .take(500)
        .collect();
    for s in &samples {
        f.step_strict(&s.step_input()).unwrap();
        g.step_strict(&s.step_input()).unwrap();
    }
    assert_eq!(f.to_bytes(), g.to_bytes());
}

#[test]
fn a_state_of_the_previous_format_is_refused_with_a_clear_message() {
    let (f, _, _) = running_filter();
    let mut bytes = f.to_bytes();
    bytes[4..8].copy_from_slice(&(FORMAT_VERSION - 1).to_le_bytes());
    let e = Filter::from_bytes(&bytes).unwrap_err().to_string();
    assert!(
        e.contains(&format!("version {}", FORMAT_VERSION - 1))
            && e.contains(&format!("reads version {FORMAT_VERSION}")),
        "{e}"
    );
}
