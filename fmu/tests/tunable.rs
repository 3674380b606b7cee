//! The tunable parameters (`noise.*`, `kf.gate`) may be changed between steps: the change
//! takes effect at the next update (the next grid point for the process noise), exactly as
//! the core filter's `retune`; the fixed parameters stay refused after initialization, and
//! a refused value changes nothing. The Integer parameter `kf.max_rejections` is read and
//! written with `fmi2GetInteger`/`fmi2SetInteger`.

use emlog_ins_core::sim::Sample;
use emlog_ins_core::Filter;
use emlog_ins_fmi_host::*;
use emlog_ins_fmu::fmi2::fmi2Status::{fmi2Error, fmi2OK};

/// Samples 0..100 (to t = 2 s, the update at 2 s done), on a fresh instance and its core twin.
fn started(name: &str) -> (Fmu, Filter, Vec<Sample>) {
    let (params, samples) = scenario(8.0, 50.0, 77);
    let f = Fmu::new(name);
    f.initialize(None, &params);
    let mut core = Filter::new(&config_of(&params)).unwrap();
    for s in &samples[..100] {
        f.feed(s);
        core.step_strict(&s.step_input()).unwrap();
    }
    (f, core, samples)
}

/// All outputs (reals, integers).
type Outputs = (Vec<f64>, Vec<i32>);

/// The outputs after each of `samples`, from the FMU and from the core.
fn run(f: &Fmu, core: &mut Filter, samples: &[Sample]) -> Vec<(Outputs, Outputs)> {
    samples
        .iter()
        .map(|s| {
            f.feed(s);
            core.step_strict(&s.step_input()).unwrap();
            (f.outputs(), solution_values(&core.solution()))
        })
        .collect()
}

#[test]
fn a_tuned_parameter_takes_effect_at_the_next_update_as_in_the_core() {
    for (name, factor) in [
        ("noise.log", 10.0),
        ("noise.gyro", 30.0),
        ("noise.accel", 30.0),
        ("kf.gate", 1e-3),
    ] {
        let (f, mut core, samples) = started(&format!("tune-{name}"));
        let (g, mut untuned, _) = started(&format!("plain-{name}"));
        let old = f.real(name);
        // kf.gate down to its smallest value (the update is then rejected), the noise up.
        let new = if name == "kf.gate" { 0.1 } else { old * factor };
        assert_eq!(
            f.set_real(&[vr(name)], &[new]),
            fmi2OK,
            "{name}: {:?}",
            f.errors()
        );
        assert_eq!(f.real(name), new);
        let mut cfg = *core.config();
        cfg.set(name, new).unwrap();
        core.retune(&cfg).unwrap();
        // Samples 100..150 end at t = 3 s, the next grid point and update.
        let tuned = run(&f, &mut core, &samples[100..200]);
        let plain = run(&g, &mut untuned, &samples[100..200]);
        for (k, ((fmu, twin), (plain_fmu, _))) in tuned.iter().zip(&plain).enumerate() {
            // The FMU is the retuned core, bit for bit.
            assert_eq!(bits(&fmu.0), bits(&twin.0), "{name}: step {k}");
            assert_eq!(fmu.1, twin.1, "{name}: step {k}");
            // Nothing changes before the next update (sample 149 ends at 3 s).
            if k < 49 {
                assert_eq!(
                    bits(&fmu.0),
                    bits(&plain_fmu.0),
                    "{name}: step {k} changed early"
                );
            }
        }
        assert_ne!(
            bits(&tuned[49].0 .0),
            bits(&plain[49].0 .0),
            "{name}: no effect at the next update"
        );
    }
}

#[test]
fn a_gate_tuned_down_rejects_the_next_update() {
    let (f, _, samples) = started("gate");
    let rejected = |f: &Fmu| f.get_integer(&[vr("kf.rejected")]).unwrap()[0];
    assert_eq!(rejected(&f), 0);
    assert_eq!(f.set_real(&[vr("kf.gate")], &[0.1]), fmi2OK);
    for s in &samples[100..149] {
        f.feed(s);
    }
    assert_eq!(rejected(&f), 0, "before the next update");
    f.feed(&samples[149]);
    assert_eq!(rejected(&f), 1, "the update at 3 s");
}

#[test]
fn fixed_and_out_of_range_values_are_refused_between_steps_and_change_nothing() {
    let (f, _, _) = started("refused");
    let before = f.state_bytes();
    assert_eq!(f.set_real(&[vr("kf.period")], &[2.0]), fmi2Error);
    f.assert_error(&["kf.period", "fixed"]);
    assert_eq!(f.set_real(&[vr("noise.log")], &[0.0]), fmi2Error);
    f.assert_error(&["noise.log", "outside"]);
    assert_eq!(
        f.set_real(&[vr("noise.gyro"), vr("kf.gate")], &[1e-4, f64::NAN]),
        fmi2Error
    );
    f.assert_error(&["kf.gate", "not finite"]);
    assert_eq!(f.set_integer(&[vr("kf.max_rejections")], &[5]), fmi2Error);
    f.assert_error(&["kf.max_rejections", "fixed"]);
    assert_eq!(
        f.state_bytes(),
        before,
        "a refused call changed the instance"
    );
}

#[test]
fn the_integer_parameter_is_an_integer_variable() {
    let f = Fmu::new("integer");
    let r = vr("kf.max_rejections");
    assert_eq!(f.setup(0.0, None), fmi2OK);
    assert_eq!(f.enter(), fmi2OK);
    assert_eq!(f.get_integer(&[r]).unwrap(), [20]);
    assert!(
        f.get_real(&[r]).is_err(),
        "kf.max_rejections read as a Real"
    );
    f.assert_error(&["kf.max_rejections", "Integer"]);
    assert_eq!(f.set_integer(&[r], &[7]), fmi2OK);
    assert_eq!(f.get_integer(&[r]).unwrap(), [7]);
    assert_eq!(
        f.set_integer(&[r], &[0]),
        fmi2OK,
        "the range is checked at exit"
    );
    assert_eq!(f.exit(), fmi2Error);
    f.assert_error(&["kf.max_rejections", "outside"]);
    assert_eq!(f.set_integer(&[r], &[3]), fmi2OK);
    assert_eq!(f.exit(), fmi2OK);
    assert_eq!(f.get_integer(&[r]).unwrap(), [3]);
}
