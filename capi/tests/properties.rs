//! Property tests of the C ABI (bounded: a fixed number of cases, seconds): arbitrary
//! doubles and NULL pointers into `emlog_ins_step`, arbitrary and mutated bytes into
//! `emlog_ins_load_state`. A refused call must leave the saved state bytes exactly as before
//! and set a message; an accepted step must leave every solution field finite.
//!
//! The checks are the ones of the cargo-fuzz target `capi_step` (`fuzz/harness/src/capi_step.rs`,
//! a dev-dependency), which runs the long campaigns (`tools/fuzz`).

use capi_step::{check_load_state, check_mutated_state, run_records, warm_state};
use capi_step::{StepRecord, MAX_DT, RECORD};
use emlog_ins_fuzz_harness::{capi_step, input};
use proptest::prelude::*;
use proptest::test_runner::{Config as PtConfig, RngAlgorithm, TestRng, TestRunner};

/// A runner with a fixed seed (independent of `PROPTEST_RNG_SEED`) and `cases` cases.
fn runner(cases: u32) -> TestRunner {
    let config = PtConfig {
        cases,
        failure_persistence: None,
        ..PtConfig::default()
    };
    let seed = [0x5e; 32];
    TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &seed))
}

/// Doubles that include the awkward ones.
fn any_double() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -20.0f64..20.0,
        2 => prop::num::f64::ANY,
        1 => prop::sample::select(input::SPECIAL_DOUBLES.to_vec()),
        1 => -200.0f64..200.0,
    ]
}

/// Step sizes: mostly plausible, sometimes anything (huge ones the core accepts are folded,
/// as in the fuzz target).
fn any_dt() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => 1e-4f64..0.5,
        1 => 0.5f64..MAX_DT,
        2 => any_double().prop_map(|d| input::step_size(d, MAX_DT)),
    ]
}

fn any_record() -> impl Strategy<Value = StepRecord> {
    (
        any_dt(),
        prop::array::uniform3(any_double()),
        prop::array::uniform3(any_double()),
        any_double(),
        any::<bool>(),
        prop::sample::select(vec![0u8, 0, 0, 0, 0, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7]),
    )
        .prop_map(
            |(dt, gyro, accel, log_speed, log_valid, nulls)| StepRecord {
                dt,
                gyro,
                accel,
                log_speed,
                log_valid,
                null_handle: nulls & 1 != 0,
                null_gyro: nulls & 2 != 0,
                null_accel: nulls & 4 != 0,
            },
        )
}

#[test]
fn step_with_arbitrary_doubles_and_nulls_never_corrupts() {
    let strategy = (any::<bool>(), prop::collection::vec(any_record(), 1..12));
    runner(2000)
        .run(&strategy, |(warm, records)| {
            let c = run_records(warm, &records);
            prop_assert_eq!(c.calls, records.len());
            Ok(())
        })
        .unwrap();
}

#[test]
fn step_records_as_the_fuzz_target_decodes_them() {
    // The fuzz target's own decoding (raw f64 bits, flag byte) on random bytes.
    let strategy = prop::collection::vec(any::<u8>(), 1..(1 + 10 * RECORD));
    runner(400)
        .run(&strategy, |data| {
            capi_step::run_steps(&data);
            Ok(())
        })
        .unwrap();
}

#[test]
fn arbitrary_bytes_into_load_state_never_corrupt() {
    let n = warm_state().len();
    let strategy = prop_oneof![
        prop::collection::vec(any::<u8>(), 0..3000),
        prop::collection::vec(any::<u8>(), n..=n),
    ];
    runner(600)
        .run(&strategy, |data| {
            check_load_state(&data);
            Ok(())
        })
        .unwrap();
}

#[test]
fn mutated_states_are_refused_or_consistent() {
    assert!(
        check_load_state(warm_state()),
        "the unmutated state is accepted"
    );
    let strategy = prop::collection::vec((any::<usize>(), any::<u8>()), 1..6);
    let accepted = std::cell::Cell::new(0usize);
    runner(1500)
        .run(&strategy, |flips| {
            if check_mutated_state(warm_state(), &flips) {
                accepted.set(accepted.get() + 1);
            }
            Ok(())
        })
        .unwrap();
    // Some flips (counters, estimates, innovations) decode: both branches were exercised.
    assert!(accepted.get() > 0, "no mutated state was accepted");
}

/// The reproducers of `fuzz/regressions/capi_step` (inputs of the fuzz target).
fn regressions() -> Vec<(String, Vec<u8>)> {
    let dir =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../fuzz/regressions/capi_step");
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| {
            let p = e.unwrap().path();
            (p.display().to_string(), std::fs::read(&p).unwrap())
        })
        .collect();
    v.sort();
    assert!(!v.is_empty());
    v
}

/// Regression test of a defect of the core found by `tools/fuzz` (fixed; see
/// `docs/fuzzing.md`): samples that are each within range (a 9 rad/s pitch rate, below
/// `imu_max_gyro` = 10 rad/s, in free fall) held for hours made the navigation solution NaN
/// while every step returned `EMLOG_INS_OK`. Now a step that would leave the valid domain is
/// refused with the filter unchanged, and every output stays finite.
#[test]
fn regression_sustained_in_range_tumble_keeps_outputs_finite() {
    let r = StepRecord {
        dt: 3600.0,
        gyro: [0.0, 9.0, 0.0],
        accel: [0.0, 0.0, 0.0],
        log_speed: 4.5,
        log_valid: true,
        null_handle: false,
        null_gyro: false,
        null_accel: false,
    };
    run_records(true, &[r; 6]);
}

/// Regression test of the defects of the core found by `tools/fuzz` (fixed; see
/// `docs/fuzzing.md`): replays every reproducer in `fuzz/regressions/capi_step/`, e.g.
/// `tumble-and-absurd-log-speed.bin` (a 9 rad/s pitch rate for 40 s, then a log speed of
/// -2.7e29 m/s, which the recovery rule eventually accepted and which made the navigation
/// solution NaN with status OK; now refused by `log_max_speed`).
#[test]
fn regression_fuzz_reproducers_pass() {
    for (name, data) in regressions() {
        eprintln!("{name}");
        capi_step::run_steps(&data);
    }
}
