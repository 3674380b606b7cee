//! The FMU is the core filter: fmi2DoStep with held inputs gives bit-identically what
//! `Filter::step` gives, at h = 0.02 s and at h = 0.1 s; the two step sizes are the same
//! filter on a coarser input sampling; instances are independent (interleaved, threads).

use emlog_ins_core::sim::Sample;
use emlog_ins_core::Filter;
use emlog_ins_fmi_host::*;

fn core_run(params: &[(&str, f64)], samples: &[Sample]) -> Vec<(Vec<f64>, Vec<i32>)> {
    let mut core = Filter::new(&config_of(params)).unwrap();
    samples
        .iter()
        .map(|s| {
            core.step_strict(&s.step_input()).unwrap();
            solution_values(&core.solution())
        })
        .collect()
}

fn fmu_run(f: &Fmu, params: &[(&str, f64)], samples: &[Sample]) -> Vec<(Vec<f64>, Vec<i32>)> {
    f.initialize(None, params);
    samples
        .iter()
        .map(|s| {
            f.feed(s);
            f.outputs()
        })
        .collect()
}

fn assert_same(a: &[(Vec<f64>, Vec<i32>)], b: &[(Vec<f64>, Vec<i32>)]) {
    assert_eq!(a.len(), b.len());
    for (k, (x, y)) in a.iter().zip(b).enumerate() {
        assert_eq!(bits(&x.0), bits(&y.0), "step {k}");
        assert_eq!(x.1, y.1, "step {k}");
    }
}

#[test]
fn do_step_equals_the_core_filter_at_50_hz() {
    let (params, mut samples) = scenario(120.0, 50.0, 31);
    // A log outage in the middle: coasting through the FMU's log.valid.
    for s in &mut samples[2000..2600] {
        s.log_valid = false;
    }
    let f = Fmu::new("h002");
    let got = fmu_run(&f, &params, &samples);
    assert_same(&got, &core_run(&params, &samples));
    let last = &got.last().unwrap().1;
    assert!(last[0] > 50, "updates {last:?}");
}

#[test]
fn do_step_with_a_dual_axis_log_equals_the_core_filter() {
    let (params, mut samples) = scenario(120.0, 50.0, 37);
    // A lateral reading valid for most of the run, invalid for a while in the middle.
    for (k, s) in samples.iter_mut().enumerate() {
        s.log_speed_lateral = 0.2 * (0.01 * k as f64).sin();
        s.log_lateral_valid = !(2000..3000).contains(&k);
    }
    let f = Fmu::new("dual");
    f.initialize(None, &params);
    assert!(
        !f.get_bool(&[vr("log.lateral_valid")]).unwrap()[0],
        "start false"
    );
    let got: Vec<_> = samples
        .iter()
        .map(|s| {
            f.set_lateral(s);
            f.feed(s);
            f.outputs()
        })
        .collect();
    let mut core = Filter::new(&config_of(&params)).unwrap();
    let want: Vec<_> = samples
        .iter()
        .map(|s| {
            let x = s
                .step_input()
                .with_lateral(s.log_speed_lateral, s.log_lateral_valid);
            core.step(&x).unwrap();
            solution_values(&core.solution())
        })
        .collect();
    assert_same(&got, &want);
    // And the lateral reading changed the filter.
    assert_ne!(
        bits(&got.last().unwrap().0),
        bits(&core_run(&params, &samples).last().unwrap().0)
    );
    // Under input.policy = 1 (strict) a non-finite lateral reading is refused, naming it; the
    // held value is unchanged.
    let strict = Fmu::new("dual-strict");
    strict.initialize(None, &[&params[..], &[("input.policy", 1.0)]].concat());
    assert_eq!(
        strict.set_real(&[vr("log.speed_lateral")], &[f64::NAN]),
        fmi2Error
    );
    strict.assert_error(&["log.speed_lateral"]);
    assert_eq!(strict.real("log.speed_lateral"), 0.0);
    // Under the default (substitute) it is taken, and the step treats it as no reading: a
    // warning, one more kf.bad_inputs, and the core's step with the lateral reading invalid.
    let bad_inputs = |f: &Fmu| f.get_integer(&[vr("kf.bad_inputs")]).unwrap()[0];
    let before = bad_inputs(&f);
    let mut next = Filter::from_bytes(&core.to_bytes()).unwrap();
    let s = samples.last().unwrap();
    assert_eq!(f.set_real(&[vr("log.speed_lateral")], &[f64::NAN]), fmi2OK);
    assert_eq!(f.do_step(f.time(), s.dt), fmi2Warning);
    assert_eq!(bad_inputs(&f), before + 1);
    next.step(&s.step_input()).unwrap();
    assert_eq!(
        bits(&f.outputs().0)[..3],
        bits(&solution_values(&next.solution()).0)[..3]
    );
    let finite = [s.log_speed_lateral];
    assert_eq!(f.set_real(&[vr("log.speed_lateral")], &finite), fmi2OK);
    // The held lateral input is part of the FMU state.
    let g = Fmu::new("dual-restored");
    g.initialize(None, &params);
    assert_eq!(g.restore_bytes(&f.state_bytes()), fmi2OK);
    assert_eq!(g.real("log.speed_lateral"), f.real("log.speed_lateral"));
    assert!(g.get_bool(&[vr("log.lateral_valid")]).unwrap()[0]);
}

#[test]
fn do_step_equals_the_core_filter_at_10_hz() {
    let (params, samples) = scenario(120.0, 10.0, 41);
    assert!((samples[0].dt - 0.1).abs() < 1e-15);
    let f = Fmu::new("h01");
    assert_same(
        &fmu_run(&f, &params, &samples),
        &core_run(&params, &samples),
    );
}

#[test]
fn step_size_changes_the_input_sampling_not_the_filter() {
    // The 10 Hz samples, held: stepping them at 0.02 s (five steps per sample) and at 0.1 s
    // is the same filter; they differ only by rounding of the sub-step lengths.
    let (params, samples) = scenario(120.0, 10.0, 51);
    let coarse = Fmu::new("coarse");
    let a = fmu_run(&coarse, &params, &samples);
    let fine = Fmu::new("fine");
    fine.initialize(None, &params);
    let mut b = Vec::new();
    for s in &samples {
        fine.set_sample(s);
        for _ in 0..5 {
            let t = fine.time();
            assert_eq!(fine.do_step(t, s.dt / 5.0), fmi2OK);
        }
        b.push(fine.outputs());
    }
    let (x, y) = (a.last().unwrap(), b.last().unwrap());
    assert_eq!(x.1, y.1, "Kalman counters differ");
    for (k, (p, q)) in x.0.iter().zip(&y.0).enumerate() {
        assert!(
            (p - q).abs() <= 1e-6 * p.abs().max(1e-6),
            "output {k}: {p} vs {q}"
        );
    }
}

#[test]
fn interleaved_instances_are_independent() {
    let (pa, sa) = scenario(40.0, 50.0, 61);
    let (mut pb, sb) = scenario(40.0, 50.0, 62);
    pb.push(("kf.period", 2.0));
    let want_a = core_run(&pa, &sa);
    let want_b = core_run(&pb, &sb);
    let a = Fmu::new("a");
    let b = Fmu::new("b");
    assert_eq!(a.setup(0.0, None), fmi2OK);
    assert_eq!(b.setup(0.0, None), fmi2OK);
    assert_eq!(a.enter(), fmi2OK);
    assert_eq!(b.enter(), fmi2OK);
    for (n, v) in &pa {
        assert_eq!(a.set_real(&[vr(n)], &[*v]), fmi2OK);
    }
    for (n, v) in &pb {
        assert_eq!(b.set_real(&[vr(n)], &[*v]), fmi2OK);
    }
    assert_eq!(b.exit(), fmi2OK);
    assert_eq!(a.exit(), fmi2OK);
    let (mut got_a, mut got_b) = (Vec::new(), Vec::new());
    for (x, y) in sa.iter().zip(&sb) {
        a.set_sample(x);
        b.set_sample(y);
        let (ta, tb) = (a.time(), b.time());
        assert_eq!(b.do_step(tb, y.dt), fmi2OK);
        assert_eq!(a.do_step(ta, x.dt), fmi2OK);
        got_a.push(a.outputs());
        got_b.push(b.outputs());
    }
    assert_same(&got_a, &want_a);
    assert_same(&got_b, &want_b);
}

#[test]
fn instances_in_two_threads_are_independent() {
    let (pa, sa) = scenario(40.0, 50.0, 71);
    let (mut pb, sb) = scenario(40.0, 50.0, 72);
    pb.push(("noise.log", 0.5));
    let want_a = core_run(&pa, &sa);
    let want_b = core_run(&pb, &sb);
    let run = |p: Vec<(&'static str, f64)>, s: Vec<Sample>, name: &'static str| {
        std::thread::spawn(move || {
            let f = Fmu::new(name);
            fmu_run(&f, &p, &s)
        })
    };
    let ha = run(pa, sa, "thread-a");
    let hb = run(pb, sb, "thread-b");
    assert_same(&ha.join().unwrap(), &want_a);
    assert_same(&hb.join().unwrap(), &want_b);
}

/// The output cache (groups computed lazily; estimates, Kalman status and all but the
/// attitude sigmas kept across steps inside a grid interval): whatever subset a host reads,
/// after whatever steps, it reads what the core's solution says at that instant.
#[test]
fn partial_and_irregular_reads_equal_the_core_solution() {
    use emlog_ins_core::solution::{QuantityKind, OUTPUTS};
    let (params, mut samples) = scenario(60.0, 50.0, 17);
    for s in &mut samples[900..1200] {
        s.log_valid = false;
    }
    let f = Fmu::new("partial");
    f.initialize(None, &params);
    let mut core = Filter::new(&config_of(&params)).unwrap();
    let base = emlog_ins_model_description::OUTPUT_VR_BASE;
    let mut checked = 0;
    for (k, s) in samples.iter().enumerate() {
        f.feed(s);
        core.step_strict(&s.step_input()).unwrap();
        // A pattern of subsets that changes from step to step: none, one group, two, all,
        // reals in a scrambled order, and only the attitude sigmas.
        let pick: Vec<usize> = match k % 7 {
            0 => vec![],
            1 => (0..OUTPUTS.len()).collect(),
            2 => vec![24, 25, 26],
            3 => vec![26, 3, 35, 13, 41],
            4 => (22..36).collect(),
            5 if k % 3 == 0 => vec![22, 24],
            6 => vec![0, 8, 36, 38, 42, 43],
            _ => vec![],
        };
        let sol = core.solution();
        for i in pick {
            let vr = [base + i as u32];
            let want = (OUTPUTS[i].get)(&sol);
            let got = match OUTPUTS[i].kind {
                QuantityKind::Integer => f64::from(f.get_integer(&vr).unwrap()[0]),
                QuantityKind::Real(_) => f.get_real(&vr).unwrap()[0],
                QuantityKind::Boolean => f64::from(u8::from(f.get_bool(&vr).unwrap()[0])),
            };
            assert_eq!(
                got.to_bits(),
                want.to_bits(),
                "step {k}, {}",
                OUTPUTS[i].name
            );
            checked += 1;
        }
    }
    assert!(checked > 5000, "{checked}");
}
