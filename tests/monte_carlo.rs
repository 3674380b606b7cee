//! A short Monte Carlo of the full nonlinear filter on simulated sensors (the long one is
//! `emlog-ins-tools montecarlo --runs 50`): the filter's sigmas must describe its errors.

use emlog_ins_core::analysis::{consistency, monte_carlo, monte_carlo_run, McSettings};
use emlog_ins_core::config::Config;

#[test]
fn short_monte_carlo_is_consistent_after_600_s() {
    let settings = McSettings {
        runs: 16,
        seed: 2024,
        duration: 900.0,
        record_every: 10.0,
        options: Default::default(),
    };
    let runs = monte_carlo(&Config::default(), &settings).unwrap();
    assert_eq!(runs.len(), 16);
    let c = consistency(&runs, 600.0, &[600.0, 900.0]);
    for (group, rms) in &c.rms_normalized {
        assert!(
            (0.7..=1.4).contains(rms),
            "rms(error/sigma) of {group} = {rms}"
        );
    }
    for g in c
        .nees
        .iter()
        .filter(|g| g.group == "attitude" || g.group == "gyro_bias")
    {
        assert!(
            g.within_band(),
            "mean NEES of {} {:?} outside {:?}",
            g.group,
            g.mean,
            g.band
        );
    }
}

#[test]
fn a_run_depends_only_on_the_seed_and_its_index() {
    let settings = McSettings {
        runs: 3,
        seed: 99,
        duration: 60.0,
        record_every: 10.0,
        options: Default::default(),
    };
    let cfg = Config::default();
    let campaign = monte_carlo(&cfg, &settings).unwrap();
    // The runs computed alone and in reverse order are the campaign's, bit for bit.
    for i in (0..settings.runs).rev() {
        let run = monte_carlo_run(&cfg, &settings, i).unwrap();
        let bits = |r: &[emlog_ins_core::analysis::McRecord]| -> Vec<u64> {
            r.iter()
                .flat_map(|m| {
                    [m.t]
                        .into_iter()
                        .chain(m.error)
                        .chain(m.sigma)
                        .chain(m.nees)
                })
                .map(f64::to_bits)
                .collect()
        };
        assert_eq!(bits(&run), bits(&campaign[i]), "run {i}");
    }
    assert_ne!(campaign[0], campaign[1]);
}

#[test]
fn chi_square_band_matches_tables() {
    // χ²(48) 2.5 % and 97.5 % points: 30.755 and 69.023.
    let lo = emlog_ins_core::analysis::chi2_quantile(48.0, -1.959_964);
    let hi = emlog_ins_core::analysis::chi2_quantile(48.0, 1.959_964);
    assert!(
        (lo - 30.755).abs() < 0.1 && (hi - 69.023).abs() < 0.1,
        "{lo} {hi}"
    );
}
