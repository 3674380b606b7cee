//! The fault behaviours of the filter, through the C ABI: innovation gating, coasting without
//! log, and the recovery rule's status.

mod common;

use common::{new_handle, scenario, solution, step};
use emlog_ins::*;

/// Index of the sample whose hold interval ends at `t`.
fn ending_at(samples: &[emlog_ins_core::sim::Sample], t: f64) -> usize {
    samples
        .iter()
        .position(|s| (s.t + s.dt - t).abs() < 1e-9)
        .expect("sample")
}

#[test]
fn a_log_outlier_is_rejected_and_reported() {
    let (cfg, mut samples) = scenario(31, 90.0);
    let k = ending_at(&samples, 60.0);
    samples[k].log_speed += 10.0 * cfg.noise_log;
    let ins = new_handle(&cfg);
    for s in &samples[..k] {
        assert_eq!(step(ins, s), EmLogInsStatus::EMLOG_INS_OK);
    }
    let before = solution(ins).kf;
    assert_eq!(step(ins, &samples[k]), EmLogInsStatus::EMLOG_INS_OK);
    let after = solution(ins).kf;
    assert_eq!(after.status, EMLOG_INS_KF_STATUS_REJECTED);
    assert_eq!(after.rejected, before.rejected + 1);
    assert_eq!(after.updates, before.updates);
    assert!(after.nis > cfg.kf_gate);
    for s in &samples[k + 1..] {
        step(ins, s);
    }
    assert_eq!(solution(ins).kf.status, EMLOG_INS_KF_STATUS_NORMAL);
    unsafe { emlog_ins_free(ins) };
}

#[test]
fn without_log_the_filter_coasts() {
    let (cfg, mut samples) = scenario(32, 90.0);
    for s in samples.iter_mut().filter(|s| s.t >= 30.0 && s.t < 60.0) {
        s.log_valid = false;
    }
    let ins = new_handle(&cfg);
    let mut statuses = vec![];
    for s in &samples {
        step(ins, s);
        if (s.t + s.dt - 45.0).abs() < 1e-9 || (s.t + s.dt - 75.0).abs() < 1e-9 {
            statuses.push(solution(ins).kf.status);
        }
    }
    assert_eq!(
        statuses,
        [EMLOG_INS_KF_STATUS_COASTING, EMLOG_INS_KF_STATUS_NORMAL]
    );
    assert_eq!(solution(ins).kf.updates, 30 - 10);
    unsafe { emlog_ins_free(ins) };
}

#[test]
fn the_recovery_rule_is_reported() {
    let (mut cfg, mut samples) = scenario(33, 120.0);
    cfg.kf_max_rejections = 5;
    for s in samples.iter_mut().filter(|s| s.t >= 30.0) {
        s.log_speed += 3.0;
    }
    let ins = new_handle(&cfg);
    let mut seen = vec![];
    let mut last = (0, 0);
    for s in &samples {
        step(ins, s);
        let kf = solution(ins).kf;
        if (kf.updates, kf.rejected) != last {
            seen.push(kf.status);
            last = (kf.updates, kf.rejected);
        }
    }
    let first = seen
        .iter()
        .position(|&s| s == EMLOG_INS_KF_STATUS_REJECTED)
        .expect("rejections");
    assert_eq!(seen[first..first + 5], [EMLOG_INS_KF_STATUS_REJECTED; 5]);
    assert!(
        seen[first..].contains(&EMLOG_INS_KF_STATUS_INFLATED),
        "{seen:?}"
    );
    assert_eq!(*seen.last().unwrap(), EMLOG_INS_KF_STATUS_NORMAL);
    unsafe { emlog_ins_free(ins) };
}
