//! Property tests of the FMI 3.0 exports (bounded): arbitrary FMI 3.0 call sequences, the
//! checks of the cargo-fuzz target `fmi3_call_sequence` (`fuzz/harness/src/sequence3.rs`, a
//! dev-dependency), which runs the long campaign (`tools/fuzz`). With `EMLOG_INS_WRITE_CORPUS=DIR`,
//! `write_fuzz_corpus3` writes its seed into `DIR/fmi3_call_sequence/seed-simulation.bin`.

use emlog_ins_fuzz_harness::sequence3;
use proptest::prelude::*;
use proptest::test_runner::{Config as PtConfig, RngAlgorithm, TestRng, TestRunner};
use std::cell::{Cell, RefCell};
use std::collections::HashSet;

fn runner(cases: u32) -> TestRunner {
    let config = PtConfig {
        cases,
        failure_persistence: None,
        ..PtConfig::default()
    };
    TestRunner::new_with_rng(
        config,
        TestRng::from_seed(RngAlgorithm::ChaCha, &[0x3d; 32]),
    )
}

#[test]
fn seed_program_simulates() {
    let c = sequence3::run(&sequence3::seed_program());
    assert!(c.steps >= 50, "{c:?}");
}

#[test]
fn arbitrary_fmi3_call_sequences_never_crash_or_corrupt() {
    let strategy = prop_oneof![
        prop::collection::vec(any::<u8>(), 1..400),
        prop::collection::vec(any::<u8>(), 1..300).prop_map(|tail| {
            let mut p = sequence3::seed_program();
            p.extend(tail);
            p
        }),
    ];
    let ops = RefCell::new(HashSet::new());
    let steps = Cell::new(0usize);
    runner(500)
        .run(&strategy, |program| {
            let c = sequence3::run(&program);
            ops.borrow_mut().extend(c.ops);
            steps.set(steps.get() + c.steps);
            Ok(())
        })
        .unwrap();
    assert_eq!(ops.borrow().len(), sequence3::N_OPS, "every opcode ran");
    assert!(steps.get() > 1000, "only {} successful steps", steps.get());
}

#[test]
fn write_fuzz_corpus3() {
    let Some(dir) = std::env::var_os("EMLOG_INS_WRITE_CORPUS") else {
        return;
    };
    let d = std::path::PathBuf::from(dir).join("fmi3_call_sequence");
    std::fs::create_dir_all(&d).unwrap();
    std::fs::write(d.join("seed-simulation.bin"), sequence3::seed_program()).unwrap();
}
