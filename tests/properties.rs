//! Property tests (bounded, seconds): arbitrary doubles into `Filter::step` and arbitrary
//! bytes into `Filter::from_bytes` never panic; rejected input leaves the filter unchanged;
//! accepted input keeps every output finite. The long campaigns are cargo-fuzz targets
//! (`tools/fuzz`).

use emlog_ins_core::config::Config;
use emlog_ins_core::solution::OUTPUTS;
use emlog_ins_core::Filter;
use emlog_ins_core::StepInput;
use proptest::prelude::*;
use std::sync::OnceLock;

/// A filter some way into the paper's scenario, and its bytes.
fn warm() -> &'static (Filter, Vec<u8>) {
    static WARM: OnceLock<(Filter, Vec<u8>)> = OnceLock::new();
    WARM.get_or_init(|| {
        let sc = emlog_ins_core::analysis::draw_scenario(&Config::default(), 3, 100.0);
        let mut f = Filter::new(&sc.filter_cfg).unwrap();
        for s in emlog_ins_core::sim::SensorSim::new(&sc.truth, sc.errors, 50.0, sc.noise_seed)
            .take(2_000)
        {
            f.step_strict(&s.step_input()).unwrap();
        }
        let b = f.to_bytes();
        (f, b)
    })
}

/// Doubles that include the awkward ones.
fn any_double() -> impl Strategy<Value = f64> {
    prop_oneof![
        3 => -20.0f64..20.0,
        1 => prop::num::f64::ANY,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(0.0),
        1 => Just(f64::MIN_POSITIVE),
        1 => Just(1e300),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 400,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x454d_4c49),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn step_with_arbitrary_doubles_never_panics_and_never_corrupts(
        dt in prop_oneof![3 => 1e-4f64..0.5, 1 => any_double(), 1 => Just(1e300), 1 => Just(3600.5)],
        g in prop::array::uniform3(any_double()),
        a in prop::array::uniform3(any_double()),
        log in any_double(),
        valid in any::<bool>(),
    ) {
        let (base, bytes) = warm();
        let mut f = base.clone();
        match f.step_strict(&StepInput::imu(dt, g, a).with_log(log, valid)) {
            Err(_) => prop_assert_eq!(&f.to_bytes(), bytes),
            Ok(_) => {
                let sol = f.solution();
                for o in OUTPUTS {
                    prop_assert!((o.get)(&sol).is_finite(), "{} not finite", o.name);
                }
            }
        }
    }

    #[test]
    fn arbitrary_bytes_never_panic_the_decoder(data in prop::collection::vec(any::<u8>(), 0..3000)) {
        let _ = Filter::from_bytes(&data);
    }

    #[test]
    fn mutated_states_decode_only_to_themselves(flips in prop::collection::vec((any::<usize>(), any::<u8>()), 1..6)) {
        let (_, bytes) = warm();
        let mut v = bytes.clone();
        for (at, x) in flips {
            let i = at % v.len();
            v[i] ^= x;
        }
        if let Ok(f) = Filter::from_bytes(&v) {
            // Whatever decodes is a consistent filter that re-encodes to the same bytes and
            // can be stepped.
            prop_assert_eq!(f.to_bytes(), v);
            let mut f = f;
            let _ = f.step_strict(&StepInput::imu(0.02, [0.0; 3], [0.0, 0.0, -9.8]).with_log(4.5, true));
        }
    }
}
