//! Position fixes through the FMU's inputs `fix.latitude`, `fix.longitude`, `fix.sigma` and
//! `fix.valid`: a held fix is applied once, at the end of the first step in which it is valid
//! with values different from the last fix applied, bit-identically to the core's
//! `Filter::fix` after the same `Filter::step`; a changed fix is applied again, an invalid
//! one never; a fix refused by the gate is counted, not an error, and leaves the navigation
//! solution unchanged; the last fix applied is part of the FMU state; bad fix values are
//! refused when set.

use emlog_ins_core::aiding::PositionFix;
use emlog_ins_core::earth;
use emlog_ins_core::sim::Sample;
use emlog_ins_core::solution::{QuantityKind, OUTPUTS};
use emlog_ins_core::Filter;
use emlog_ins_fmi_host::*;
use emlog_ins_model_description as md;

/// A fix `north`, `east` metres from the filter's position, with σ `sigma`.
fn fix_near(f: &Filter, north: f64, east: f64, sigma: f64) -> PositionFix {
    let n = f.nav();
    let rm = earth::meridian_radius(n.lat) + n.h;
    let rt_cos = (earth::transverse_radius(n.lat) + n.h) * n.lat.cos();
    PositionFix {
        latitude: n.lat + north / rm,
        longitude: n.lon + east / rt_cos,
        sigma,
    }
}

/// The value of the Integer output `name` in an output tuple.
fn integer(out: &(Vec<f64>, Vec<i32>), name: &str) -> i32 {
    let k = OUTPUTS
        .iter()
        .filter(|o| o.kind == QuantityKind::Integer)
        .position(|o| o.name == name)
        .unwrap();
    out.1[k]
}

/// The value of the Real output `name` in an output tuple.
fn real(out: &(Vec<f64>, Vec<i32>), name: &str) -> f64 {
    let k = OUTPUTS
        .iter()
        .filter(|o| matches!(o.kind, QuantityKind::Real(_)))
        .position(|o| o.name == name)
        .unwrap();
    out.0[k]
}

fn assert_same(a: &(Vec<f64>, Vec<i32>), b: &(Vec<f64>, Vec<i32>), what: &str) {
    assert_eq!(bits(&a.0), bits(&b.0), "{what}");
    assert_eq!(a.1, b.1, "{what}");
}

/// What the host does before step `k`: the fix it holds then, and whether it is valid.
type Plan = dyn Fn(usize, &Filter) -> Option<(PositionFix, bool)>;

/// Runs the FMU and its core twin through `samples`; before step `k` the host sets the fix
/// `plan` gives (if any), and the core is given `Filter::fix` of that fix after its step
/// exactly where `expect_applied(k)` says. Asserts every output bit-identical after every step
/// and returns the FMU's last outputs.
fn run_against_core(
    params: &[(&str, f64)],
    samples: &[Sample],
    plan: &Plan,
    expect_applied: &dyn Fn(usize) -> bool,
) -> (Vec<f64>, Vec<i32>) {
    let f = Fmu::new("fix");
    f.initialize(None, params);
    let mut core = Filter::new(&config_of(params)).unwrap();
    let mut held: Option<PositionFix> = None;
    let mut last = f.outputs();
    for (k, s) in samples.iter().enumerate() {
        if let Some((fix, valid)) = plan(k, &core) {
            f.set_fix(&fix, valid);
            held = Some(fix);
        }
        f.feed(s);
        core.step_strict(&s.step_input()).unwrap();
        if expect_applied(k) {
            core.fix(held.as_ref().unwrap()).unwrap();
        }
        last = f.outputs();
        assert_same(
            &last,
            &solution_values(&core.solution()),
            &format!("step {k}"),
        );
    }
    last
}

#[test]
fn a_held_fix_is_applied_once_and_a_changed_one_again_as_the_core_applies_them() {
    let (params, samples) = scenario(60.0, 50.0, 71);
    // A USBL-like fix set before step 500 and held for 1000 steps; a second one before step
    // 1500 (held to the end); and a new fix every 50 steps (1 Hz) from step 2200 on.
    let plan = |k: usize, core: &Filter| match k {
        500 => Some((fix_near(core, 4.0, -3.0, 5.0), true)),
        1500 => Some((fix_near(core, -2.0, 6.0, 3.0), true)),
        k if k >= 2200 && k % 50 == 0 => Some((fix_near(core, 1.0, 1.0, 2.0), true)),
        _ => None,
    };
    let applied = |k: usize| k == 500 || k == 1500 || (k >= 2200 && k % 50 == 0);
    let last = run_against_core(&params, &samples, &plan, &applied);
    let n = 2 + (2200..samples.len()).step_by(50).count() as i32;
    assert_eq!(integer(&last, "kf.fix_updates"), n);
    assert_eq!(integer(&last, "kf.fix_rejected"), 0);
    assert!(real(&last, "sigma.position_horizontal") < 10.0);
}

#[test]
fn a_fix_held_with_fix_valid_false_is_never_applied() {
    let (params, samples) = scenario(20.0, 50.0, 72);
    // Values set (and changed) but never valid: the core sees no fix at all; then valid from
    // step 800 on with the values already held: applied once, at step 800.
    let plan = |k: usize, core: &Filter| match k {
        100 | 400 => Some((fix_near(core, 3.0, 3.0, 5.0), false)),
        800 => Some((fix_near(core, 3.0, 3.0, 5.0), false)),
        801 => None,
        _ => None,
    };
    let last = run_against_core(&params, &samples[..800], &plan, &|_| false);
    assert_eq!(integer(&last, "kf.fix_updates"), 0);

    // Valid only from some step on, the values unchanged: applied once then.
    let f = Fmu::new("valid-later");
    f.initialize(None, &params);
    let mut core = Filter::new(&config_of(&params)).unwrap();
    let fix = {
        let mut c = core.clone();
        for s in &samples[..600] {
            c.step_strict(&s.step_input()).unwrap();
        }
        fix_near(&c, -5.0, 2.0, 4.0)
    };
    f.set_fix(&fix, false);
    for (k, s) in samples.iter().enumerate() {
        if k == 600 {
            assert_eq!(f.set_bool(&[vr("fix.valid")], &[true]), fmi2OK);
        }
        f.feed(s);
        core.step_strict(&s.step_input()).unwrap();
        if k == 600 {
            core.fix(&fix).unwrap();
        }
        assert_same(
            &f.outputs(),
            &solution_values(&core.solution()),
            &format!("step {k}"),
        );
    }
    assert_eq!(integer(&f.outputs(), "kf.fix_updates"), 1);
}

#[test]
fn a_fix_two_kilometres_off_is_gated_counted_once_and_changes_no_navigation_output() {
    let (params, samples) = scenario(20.0, 50.0, 73);
    let plan =
        |k: usize, core: &Filter| (k == 300).then(|| (fix_near(core, 2000.0, 0.0, 5.0), true));
    let last = run_against_core(&params, &samples, &plan, &|k| k == 300);
    assert_eq!(integer(&last, "kf.fix_rejected"), 1);
    assert_eq!(integer(&last, "kf.fix_updates"), 0);
    assert_eq!(integer(&last, "aid.fix.refused"), 1);
    assert_eq!(integer(&last, "aid.fix.used"), 0);
    // The solution is the one without any fix, but for the fix counter, the fix source's
    // record (and, until the next log update, the status).
    let mut core = Filter::new(&config_of(&params)).unwrap();
    for s in &samples {
        core.step_strict(&s.step_input()).unwrap();
    }
    let plain = solution_values(&core.solution());
    let of_kind = |integer: bool| {
        OUTPUTS
            .iter()
            .filter(move |o| !matches!(o.kind, QuantityKind::Real(_)) == integer)
            .enumerate()
            .filter(|(_, o)| o.name != "kf.fix_rejected" && !o.name.starts_with("aid.fix."))
    };
    for (k, o) in of_kind(false) {
        assert_eq!(last.0[k].to_bits(), plain.0[k].to_bits(), "{}", o.name);
    }
    for (k, o) in of_kind(true) {
        assert_eq!(last.1[k], plain.1[k], "{}", o.name);
    }
    // Right after the gated step, kf.status says so.
    let f = Fmu::new("gated");
    f.initialize(None, &params);
    let mut core = Filter::new(&config_of(&params)).unwrap();
    for s in &samples[..300] {
        f.feed(s);
        core.step_strict(&s.step_input()).unwrap();
    }
    f.set_fix(&fix_near(&core, 0.0, -2000.0, 5.0), true);
    f.feed(&samples[300]);
    f.log.assert_clean("a gated fix is no FMI error");
    let out = f.outputs();
    assert_eq!(integer(&out, "kf.status"), 5);
    assert_eq!(integer(&out, "kf.fix_rejected"), 1);
}

#[test]
fn the_last_fix_applied_survives_a_saved_state() {
    let (params, samples) = scenario(20.0, 50.0, 74);
    let f = Fmu::new("saved");
    f.initialize(None, &params);
    let mut core = Filter::new(&config_of(&params)).unwrap();
    for s in &samples[..200] {
        f.feed(s);
        core.step_strict(&s.step_input()).unwrap();
    }
    let fix = fix_near(&core, 3.0, -4.0, 5.0);
    let before_fix = f.state_bytes();
    f.set_fix(&fix, true);
    f.feed(&samples[200]);
    assert_eq!(integer(&f.outputs(), "kf.fix_updates"), 1);
    let after_fix = f.state_bytes();
    for s in &samples[201..400] {
        f.feed(s);
    }
    let want = f.outputs();
    assert_eq!(integer(&want, "kf.fix_updates"), 1);

    // Restored after the fix, the same values set again: not applied again.
    assert_eq!(f.restore_bytes(&after_fix), fmi2OK);
    f.set_fix(&fix, true);
    for s in &samples[201..400] {
        f.feed(s);
    }
    assert_same(&f.outputs(), &want, "restored after the fix");

    // Into a new instance, likewise.
    let g = Fmu::new("other");
    assert_eq!(g.restore_bytes(&after_fix), fmi2OK);
    assert_eq!(g.get_bool(&[vr("fix.valid")]).unwrap(), [true]);
    let held: Vec<f64> = md::FIX_INPUT_NAMES.iter().map(|n| g.real(n)).collect();
    assert_eq!(bits(&held), bits(&[fix.latitude, fix.longitude, fix.sigma]));
    g.set_fix(&fix, true);
    for s in &samples[201..400] {
        g.feed(s);
    }
    assert_same(&g.outputs(), &want, "restored in another instance");

    // Restored before the fix (none applied yet): the held fix is applied at the next step.
    assert_eq!(f.restore_bytes(&before_fix), fmi2OK);
    f.set_fix(&fix, true);
    for s in &samples[200..400] {
        f.feed(s);
    }
    assert_same(&f.outputs(), &want, "restored before the fix");
    // fmi2Reset forgets the last fix (the held inputs read in Initialization Mode).
    assert_eq!(f.reset(), fmi2OK);
    assert_eq!(f.setup(0.0, None), fmi2OK);
    assert_eq!(f.enter(), fmi2OK);
    assert_eq!(f.get_bool(&[vr("fix.valid")]).unwrap(), [false]);
    assert_eq!(f.real("fix.sigma"), emlog_ins_core::filter::FIX_SIGMA_START);
}

#[test]
fn bad_fix_values_are_refused_when_set_and_change_nothing() {
    let (params, samples) = scenario(6.0, 50.0, 75);
    let f = Fmu::new("bad-fix");
    f.initialize(None, &params);
    for s in &samples[..50] {
        f.feed(s);
    }
    let good = PositionFix {
        latitude: 0.6,
        longitude: 2.2,
        sigma: 7.0,
    };
    f.set_fix(&good, false);
    let before = f.state_bytes();
    let cases: [(&str, f64, &[&str]); 9] = [
        ("fix.latitude", f64::NAN, &["fix.latitude", "not finite"]),
        ("fix.latitude", 1.6, &["fix.latitude", "plausible range"]),
        ("fix.latitude", -1.6, &["fix.latitude", "plausible range"]),
        (
            "fix.longitude",
            f64::INFINITY,
            &["fix.longitude", "not finite"],
        ),
        ("fix.longitude", 3.2, &["fix.longitude", "plausible range"]),
        ("fix.sigma", 0.0, &["fix.sigma", "must be positive"]),
        ("fix.sigma", -1.0, &["fix.sigma", "must be positive"]),
        ("fix.sigma", 2e5, &["fix.sigma", "plausible range"]),
        ("fix.sigma", f64::NEG_INFINITY, &["fix.sigma", "not finite"]),
    ];
    for (name, value, needles) in cases {
        assert_eq!(
            f.set_real(&[vr(name)], &[value]),
            fmi2Error,
            "{name} = {value}"
        );
        f.assert_error(needles);
        assert_eq!(f.state_bytes(), before, "{name} = {value}");
    }
    // With a good value in the same call: all or nothing.
    assert_eq!(
        f.set_real(&[vr("fix.sigma"), vr("fix.latitude")], &[3.0, f64::NAN]),
        fmi2Error
    );
    f.assert_error(&["fix.latitude"]);
    assert_eq!(f.state_bytes(), before);
    // The limits themselves are accepted.
    assert_eq!(
        f.set_real(
            &[vr("fix.latitude"), vr("fix.longitude"), vr("fix.sigma")],
            &[
                -emlog_ins_core::filter::MAX_LATITUDE,
                std::f64::consts::PI,
                1e5
            ]
        ),
        fmi2OK
    );
    // Also in Instantiated and Initialization Mode.
    let g = Fmu::new("bad-fix-early");
    assert_eq!(g.set_real(&[vr("fix.sigma")], &[0.0]), fmi2Error);
    g.assert_error(&["fix.sigma"]);
    assert_eq!(g.setup(0.0, None), fmi2OK);
    assert_eq!(g.enter(), fmi2OK);
    assert_eq!(g.set_real(&[vr("fix.longitude")], &[-4.0]), fmi2Error);
    g.assert_error(&["fix.longitude"]);
    assert_eq!(g.real("fix.sigma"), 5.0);
    assert_eq!(g.real("fix.longitude"), 0.0);
}

#[test]
fn the_fix_inputs_come_after_the_existing_inputs() {
    let inputs: Vec<(&str, u32)> = md::variables()
        .iter()
        .filter(|v| v.causality == md::Causality::Input)
        .map(|v| (v.name, v.value_reference))
        .collect();
    assert_eq!(
        inputs[8..12],
        [
            ("fix.latitude", 8),
            ("fix.longitude", 9),
            ("fix.sigma", 10),
            ("fix.valid", 11)
        ]
    );
    // Then the dual-axis log's, after the fix's.
    assert_eq!(
        inputs[12..],
        [("log.speed_lateral", 12), ("log.lateral_valid", 13)]
    );
    assert_eq!(inputs[7], ("log.valid", 7));
}
