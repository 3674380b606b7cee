//! The Boolean parameter `init.heading_unknown` and the Boolean output `kf.aligned`:
//! `fmi2SetBoolean`/`fmi2GetBoolean` (and FMI 3.0's through the same model) on a parameter
//! follow the parameters' state rules (settable until the end of initialization; fixed
//! afterwards; saved with the FMU state); `kf.aligned` is the core's (the heading 1σ below
//! `align.heading_sigma`), read as a Boolean only, after every step exactly as the core's.

use emlog_ins_core::{Filter, Navigator};
use emlog_ins_fmi_host::*;
use emlog_ins_fmu::fmi2::fmi2Status::{fmi2Error, fmi2OK};

#[test]
fn the_boolean_parameter_is_set_and_read_with_fmi2_booleans_before_initialization_ends() {
    let f = Fmu::new("bool-param");
    let p = vr("init.heading_unknown");
    assert_eq!(f.setup(0.0, None), fmi2OK);
    // Set in Instantiated (FMI 2.0 reads variables from Initialization Mode on).
    assert_eq!(f.set_bool(&[p], &[true]), fmi2OK, "{:?}", f.errors());
    assert_eq!(f.enter(), fmi2OK);
    assert_eq!(f.get_bool(&[p]), Ok(vec![true]));
    assert_eq!(f.set_bool(&[p], &[false]), fmi2OK);
    assert_eq!(f.get_bool(&[p]), Ok(vec![false]), "the default again");
    assert_eq!(f.set_bool(&[p], &[true]), fmi2OK);
    assert_eq!(f.exit(), fmi2OK, "{:?}", f.errors());
    assert_eq!(f.get_bool(&[p]), Ok(vec![true]));
    // Fixed: refused after initialization, the value unchanged.
    assert_eq!(f.set_bool(&[p], &[false]), fmi2Error);
    f.assert_error(&["init.heading_unknown", "fixed"]);
    assert_eq!(f.get_bool(&[p]), Ok(vec![true]));
    // Not a Real or an Integer variable.
    assert!(f.get_real(&[p]).is_err());
    assert!(f.get_integer(&[p]).is_err());
}

#[test]
fn a_refused_boolean_call_changes_nothing() {
    let f = Fmu::new("bool-all-or-nothing");
    assert_eq!(f.setup(0.0, None), fmi2OK);
    // The parameter with an output in the same call: the output cannot be set, so neither is
    // the parameter.
    let (p, o) = (vr("init.heading_unknown"), vr("kf.aligned"));
    assert_eq!(f.set_bool(&[p, o], &[true, true]), fmi2Error);
    f.assert_error(&["kf.aligned", "output"]);
    assert_eq!(f.enter(), fmi2OK);
    assert_eq!(f.get_bool(&[p]), Ok(vec![false]));
}

#[test]
fn kf_aligned_and_the_hypotheses_are_the_cores_after_every_step() {
    let (mut params, samples) = scenario(60.0, 50.0, 5);
    // A threshold the heading sigma crosses in this run (from 5 deg down).
    params.push(("align.heading_sigma", 4.99_f64.to_radians()));
    let f = Fmu::new("bool-aligned");
    f.initialize(None, &params);
    let cfg = config_of(&params);
    let mut core = Filter::new(&cfg).unwrap();
    let (a, h) = (vr("kf.aligned"), vr("kf.heading_hypotheses"));
    assert_eq!(
        f.get_bool(&[a]),
        Ok(vec![false]),
        "not aligned at the start"
    );
    assert_eq!(f.get_integer(&[h]), Ok(vec![1]));
    assert!(f.get_real(&[a]).is_err() && f.get_integer(&[a]).is_err());
    let mut changes = 0;
    let mut last = false;
    for s in &samples {
        f.feed(s);
        core.step_strict(&s.step_input()).unwrap();
        let sol = core.solution();
        let aligned = f.get_bool(&[a]).unwrap()[0];
        assert_eq!(aligned, sol.kf.aligned, "t = {}", sol.time);
        assert_eq!(aligned, sol.sigma.heading < cfg.align_heading_sigma);
        changes += usize::from(aligned != last);
        last = aligned;
        // Every output, as the core's (the Booleans as 0/1 among the integers).
        assert_eq!(f.outputs(), solution_values(&sol));
    }
    assert!(changes >= 1, "kf.aligned never changed");
    assert_eq!(f.get_integer(&[h]), Ok(vec![1]));
}

#[test]
fn an_unknown_heading_runs_the_cores_bank_of_hypotheses() {
    let (mut params, samples) = scenario(60.0, 50.0, 5);
    params.push(("init.heading_unknown", 1.0));
    let f = Fmu::new("bool-unknown");
    f.initialize(None, &params);
    let cfg = config_of(&params);
    assert!(cfg.init_heading_unknown);
    let mut core = Navigator::new(&cfg).unwrap();
    let h = vr("kf.heading_hypotheses");
    assert_eq!(f.get_integer(&[h]), Ok(vec![36]));
    let mut last = 36;
    for s in &samples {
        f.feed(s);
        core.step_strict(&s.step_input()).unwrap();
        let sol = core.solution();
        assert_eq!(f.outputs(), solution_values(&sol), "t = {}", sol.time);
        let n = f.get_integer(&[h]).unwrap()[0];
        assert!(n <= last, "hypotheses are only dropped");
        last = n;
    }
    assert!(last < 36, "far hypotheses dropped within 60 s");
}
