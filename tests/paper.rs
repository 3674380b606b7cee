//! The paper's covariance analysis (section 5), against an independent analysis of the same
//! model and against the paper's table.

use emlog_ins_core::analysis::{
    covariance_analysis, estimation_percent, record_at, sigma_by_key, SigmaRecord,
};
use emlog_ins_core::config::{Config, QuaternionBlock};

fn percent(records: &[SigmaRecord], key: &str, t: f64) -> f64 {
    let s0 = sigma_by_key(&records[0].sigma, key).unwrap();
    estimation_percent(s0, sigma_by_key(&record_at(records, t).sigma, key).unwrap())
}

#[test]
fn covariance_analysis_agrees_with_the_independent_analysis_within_two_points() {
    let records = covariance_analysis(&Config::default(), 1200.0, 1.0).unwrap();
    // An independent analysis of the same model (finite-difference linearisation, the same
    // defaults) — the numbers given in the navigation-core issue.
    let independent = [
        ("gyro_bias_x", 500.0, 90.7),
        ("gyro_bias_y", 500.0, 89.6),
        ("current_north", 500.0, 48.2),
        ("current_east", 500.0, 48.2),
        ("accel_bias_x", 500.0, 71.1),
        ("accel_bias_y", 500.0, 71.1),
        ("gyro_bias_z", 500.0, 0.4),
        ("roll", 500.0, 98.5),
        ("pitch", 500.0, 98.6),
        ("heading", 500.0, 53.4),
        ("gyro_bias_z", 1200.0, 37.9),
        ("heading", 1200.0, 81.3),
    ];
    for (key, t, expected) in independent {
        let ours = percent(&records, key, t);
        assert!(
            (ours - expected).abs() <= 2.0,
            "{key} at {t} s: ours {ours:.2} %, independent {expected} %"
        );
    }
}

#[test]
fn gyro_xy_and_current_agree_with_the_paper() {
    let records = covariance_analysis(&Config::default(), 500.0, 1.0).unwrap();
    for key in ["gyro_bias_x", "gyro_bias_y"] {
        let p = percent(&records, key, 500.0);
        assert!((p - 90.0).abs() <= 2.0, "{key}: {p}");
    }
    for key in ["current_north", "current_east"] {
        let p = percent(&records, key, 500.0);
        assert!((p - 50.0).abs() <= 2.5, "{key}: {p}");
    }
}

#[test]
fn the_printed_eq12_block_moves_the_accelerometer_figure_towards_the_papers() {
    let faithful = covariance_analysis(&Config::default(), 500.0, 1.0).unwrap();
    let printed_cfg = Config {
        quaternion_block: QuaternionBlock::AsPrinted,
        ..Config::default()
    };
    let printed = covariance_analysis(&printed_cfg, 500.0, 1.0).unwrap();
    for key in ["accel_bias_x", "accel_bias_y"] {
        let (f, p) = (
            percent(&faithful, key, 500.0),
            percent(&printed, key, 500.0),
        );
        // Paper: ~33 %. The faithful model gives ~71 %, the printed block ~45-51 %.
        assert!(
            (p - 33.0).abs() < (f - 33.0).abs() - 15.0,
            "{key}: faithful {f}, printed {p}"
        );
    }
}

#[test]
fn sigmas_never_grow_above_their_initial_values_for_constant_states() {
    let records = covariance_analysis(&Config::default(), 1200.0, 1.0).unwrap();
    for key in [
        "gyro_bias_x",
        "gyro_bias_y",
        "gyro_bias_z",
        "accel_bias_x",
        "accel_bias_y",
        "log_scale_factor",
        "log_bias",
    ] {
        let s0 = sigma_by_key(&records[0].sigma, key).unwrap();
        let mut prev = s0;
        for r in &records {
            let s = sigma_by_key(&r.sigma, key).unwrap();
            // Random constants: the covariance can only shrink (updates) — up to round-off.
            assert!(s <= prev * (1.0 + 1e-9), "{key} grew at {} s", r.t);
            prev = s;
        }
    }
}
