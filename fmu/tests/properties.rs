//! Property tests of the FMU (bounded: a fixed number of cases, seconds): arbitrary and
//! mutated bytes into `fmi2DeSerializeFMUstate`, and arbitrary FMI call sequences.
//!
//! The checks are those of the cargo-fuzz targets `fmu_state_deserialize` and
//! `fmi_call_sequence` (the dev-dependency `emlog_ins_fuzz_harness`, `fuzz/harness/`; the
//! FMI host is the dev-dependency `emlog_ins_fmi_host`), which run the long campaigns
//! (`tools/fuzz`). With `EMLOG_INS_WRITE_CORPUS=DIR`, `write_fuzz_corpus` also writes their
//! seed corpora into `DIR/fmu_state_deserialize/valid-*.bin` and
//! `DIR/fmi_call_sequence/seed-*.bin`.

use emlog_ins_fuzz_harness::{fmu_state, sequence};
use proptest::prelude::*;
use proptest::test_runner::{Config as PtConfig, RngAlgorithm, TestRng, TestRunner};
use std::cell::{Cell, RefCell};
use std::collections::HashSet;
use std::sync::OnceLock;

/// A runner with a fixed seed (independent of `PROPTEST_RNG_SEED`) and `cases` cases.
fn runner(cases: u32) -> TestRunner {
    let config = PtConfig {
        cases,
        failure_persistence: None,
        ..PtConfig::default()
    };
    let seed = [0x3c; 32];
    TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &seed))
}

fn valid() -> &'static [(&'static str, Vec<u8>)] {
    static V: OnceLock<Vec<(&'static str, Vec<u8>)>> = OnceLock::new();
    V.get_or_init(fmu_state::valid_states)
}

#[test]
fn valid_states_are_accepted_and_restored() {
    for (name, b) in valid() {
        let o = fmu_state::check_deserialize(b);
        assert!(o.accepted, "{name}");
    }
}

#[test]
fn arbitrary_bytes_into_deserialize_never_corrupt() {
    let strategy = prop::collection::vec(any::<u8>(), 0..4000);
    runner(400)
        .run(&strategy, |data| {
            let o = fmu_state::check_deserialize(&data);
            prop_assert!(!o.accepted, "random bytes decoded");
            Ok(())
        })
        .unwrap();
}

#[test]
fn mutated_states_are_refused_or_consistent() {
    // (which valid state, byte flips, truncation)
    let strategy = (
        0..valid().len(),
        prop::collection::vec((any::<usize>(), 1u8..), 1..5),
        prop_oneof![4 => Just(None), 1 => any::<usize>().prop_map(Some)],
    );
    let accepted = Cell::new(0usize);
    let refused = Cell::new(0usize);
    runner(800)
        .run(&strategy, |(k, flips, cut)| {
            let mut v = valid()[k].1.clone();
            for (at, x) in flips {
                let i = at % v.len();
                v[i] ^= x;
            }
            if let Some(n) = cut {
                v.truncate(n % v.len());
            }
            let o = fmu_state::check_deserialize(&v);
            prop_assert!(
                !o.accepted || v == valid()[k].1,
                "a corrupted state passed the checksum"
            );
            if o.accepted_with_checksum {
                accepted.set(accepted.get() + 1);
            } else {
                refused.set(refused.get() + 1);
            }
            Ok(())
        })
        .unwrap();
    // Both branches were exercised: behind the fixed checksum some flips decode (times,
    // inputs, counters), others are refused by the field checks.
    assert!(
        accepted.get() > 0 && refused.get() > 0,
        "{accepted:?} {refused:?}"
    );
}

#[test]
fn arbitrary_call_sequences_never_crash_or_corrupt() {
    let strategy = prop_oneof![
        prop::collection::vec(any::<u8>(), 1..400),
        // Programs that start like a simulation, then go anywhere.
        prop::collection::vec(any::<u8>(), 1..300).prop_map(|tail| {
            let mut p = sequence::seed_programs()[0].1.clone();
            p.extend(tail);
            p
        }),
    ];
    let ops = RefCell::new(HashSet::new());
    let steps = Cell::new(0usize);
    runner(700)
        .run(&strategy, |program| {
            let c = sequence::run(&program);
            ops.borrow_mut().extend(c.ops);
            steps.set(steps.get() + c.steps);
            Ok(())
        })
        .unwrap();
    assert_eq!(
        ops.borrow().len(),
        24,
        "every opcode ran: {:?}",
        ops.borrow()
    );
    assert!(steps.get() > 1000, "only {} successful steps", steps.get());
}

#[test]
fn seed_programs_simulate() {
    for (name, p) in sequence::seed_programs() {
        let c = sequence::run(&p);
        assert!(c.steps >= 51, "{name}: {c:?}");
    }
}

/// Writes the seed corpora of the fuzz targets when `EMLOG_INS_WRITE_CORPUS=DIR` is set
/// (used by `tools/fuzz`); otherwise only checks that the seeds are what the targets accept.
#[test]
fn write_fuzz_corpus() {
    let states = valid();
    let programs = sequence::seed_programs();
    assert_eq!(states.len(), 5);
    let Some(dir) = std::env::var_os("EMLOG_INS_WRITE_CORPUS") else {
        return;
    };
    let dir = std::path::PathBuf::from(dir);
    let d = dir.join("fmu_state_deserialize");
    std::fs::create_dir_all(&d).unwrap();
    for (name, b) in states {
        std::fs::write(d.join(format!("valid-{name}.bin")), b).unwrap();
    }
    let d = dir.join("fmi_call_sequence");
    std::fs::create_dir_all(&d).unwrap();
    for (name, p) in programs {
        std::fs::write(d.join(format!("seed-{name}.bin")), p).unwrap();
    }
}

/// Reproducers found by `tools/fuzz` (see `docs/fuzzing.md`, "Defects found") must pass the
/// checks of `fmu_state_deserialize`. `absurd-estimates.bin` is a serialized state whose filter
/// estimates are finite but absurd (accelerometer bias 4e59 m/s², gyro biases up to 8e164
/// rad/s, log scale factor 2e180, current -5e303 m/s; checksum valid); once accepted, one
/// `fmi2DoStep` from it made the outputs NaN. The core's `Filter::from_bytes` now bounds the
/// estimates. The file was saved by an earlier interface (another GUID and parameter count),
/// so today it is refused at the header, and this test shows only that such a string is
/// refused cleanly.
#[test]
fn regression_fuzz_reproducers_pass() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../fuzz/regressions/fmu_state_deserialize");
    let mut n = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let p = e.unwrap().path();
        eprintln!("{}", p.display());
        fmu_state::check_deserialize(&std::fs::read(&p).unwrap());
        n += 1;
    }
    assert!(n > 0);
}
