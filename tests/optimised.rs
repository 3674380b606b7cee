//! The optimised computations (mechanization without repeated work, blocked covariance
//! propagation) against the straightforward reference ones, on the paper's scenario: every
//! output agrees to 1e-12 relative (largest difference over the run divided by the output's
//! largest magnitude over the run, so that values crossing zero are judged on their scale).

use emlog_ins_core::analysis::draw_scenario;
use emlog_ins_core::config::Config;
use emlog_ins_core::filter::ReferenceFilter;
use emlog_ins_core::sim::SensorSim;
use emlog_ins_core::solution::OUTPUTS;
use emlog_ins_core::Filter;
use emlog_ins_core::StepInput;

mod support;
use support::OutputDifference;

#[test]
fn optimised_path_matches_the_reference_on_the_paper_scenario() {
    let sc = draw_scenario(&Config::default(), 8, 1510.0);
    let mut fast = Filter::new(&sc.filter_cfg).unwrap();
    let mut slow = ReferenceFilter::new_reference(&sc.filter_cfg).unwrap();
    let mut d = OutputDifference::new();
    for (n, s) in SensorSim::new(&sc.truth, sc.errors, 50.0, sc.noise_seed)
        .take(75_000)
        .enumerate()
    {
        fast.step_strict(&s.step_input()).unwrap();
        slow.step_strict(&s.step_input()).unwrap();
        if n % 10 == 9 {
            d.observe(&fast.solution(), &slow.solution());
        }
    }
    for (name, rel, diff) in d.per_output() {
        assert!(
            rel <= 1e-12,
            "{name}: largest difference {diff:e}, relative {rel:e}"
        );
    }
    let worst = d.worst();
    // Shown with --nocapture (the margin to the bound).
    eprintln!(
        "largest relative difference: {:.2e} ({}), bound 1e-12",
        worst.0, worst.1
    );
    // The two paths round differently; identical bits would mean the reference path is not
    // in use (the comparison would then prove nothing).
    assert!(
        worst.0 > 0.0,
        "the optimised and reference paths gave identical outputs"
    );
    assert_eq!(fast.solution().kf.updates, slow.solution().kf.updates);
}

/// The step compiled for AVX2 (chosen at run time where the CPU has it) and the portable one
/// give the same bits: the same IEEE operations in the same order, no fused multiply-adds.
#[test]
fn the_avx2_and_portable_steps_give_the_same_bits() {
    let sc = draw_scenario(&Config::default(), 8, 610.0);
    let mut wide = Filter::new(&sc.filter_cfg).unwrap();
    let mut portable = Filter::new(&sc.filter_cfg).unwrap();
    for s in SensorSim::new(&sc.truth, sc.errors, 50.0, sc.noise_seed).take(30_000) {
        wide.step_strict(&s.step_input()).unwrap();
        portable
            .step_baseline(
                &StepInput::imu(s.dt, s.gyro, s.accel).with_log(s.log_speed, s.log_valid),
            )
            .unwrap();
    }
    assert_eq!(wide.to_bytes(), portable.to_bytes());
    let (a, b) = (wide.solution(), portable.solution());
    for o in OUTPUTS {
        assert_eq!((o.get)(&a).to_bits(), (o.get)(&b).to_bits(), "{}", o.name);
    }
}
