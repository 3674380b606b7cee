//! A short Monte Carlo of the full nonlinear filter on simulated sensors (the long one is
//! `emlog-ins-tools montecarlo --runs 50`): the filter's sigmas must describe its errors.

use emlog_ins_core::analysis::{consistency, monte_carlo, McSettings};
use emlog_ins_core::config::Config;

#[test]
fn short_monte_carlo_is_consistent_after_600_s() {
    let settings = McSettings {
        runs: 16,
        seed: 2024,
        duration: 900.0,
        record_every: 10.0,
        threads: 2,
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
fn chi_square_band_matches_tables() {
    // χ²(48) 2.5 % and 97.5 % points: 30.755 and 69.023.
    let lo = emlog_ins_core::analysis::chi2_quantile(48.0, -1.959_964);
    let hi = emlog_ins_core::analysis::chi2_quantile(48.0, 1.959_964);
    assert!(
        (lo - 30.755).abs() < 0.1 && (hi - 69.023).abs() < 0.1,
        "{lo} {hi}"
    );
}
