//! FMU states: get/set/free, serialize/deserialize round trips that continue bit-identically,
//! rejection of truncated, corrupted and foreign byte strings, and reset.

use emlog_ins_core::sim::Sample;
use emlog_ins_fmi_host::*;
use emlog_ins_fmu::fmi2::*;
use emlog_ins_fmu::*;
use emlog_ins_model_description::guid;
use std::ptr;

const SPLIT: usize = 400;

fn setup() -> (Vec<(&'static str, f64)>, Vec<Sample>) {
    scenario(20.0, 50.0, 21)
}

/// The outputs after every sample of an uninterrupted run.
fn uninterrupted(params: &[(&str, f64)], samples: &[Sample]) -> (Vec<f64>, Vec<i32>) {
    let f = Fmu::new("reference");
    f.initialize(None, params);
    for s in samples {
        f.feed(s);
    }
    f.outputs()
}

#[test]
fn get_and_set_state_continue_bit_identically() {
    let (params, samples) = setup();
    let want = uninterrupted(&params, &samples);
    let f = Fmu::new("getset");
    f.initialize(None, &params);
    for s in &samples[..SPLIT] {
        f.feed(s);
    }
    let mut st: fmi2FMUstate = ptr::null_mut();
    assert_eq!(unsafe { fmi2GetFMUstate(f.c, &mut st) }, fmi2OK);
    assert!(!st.is_null());
    // Run on to the end, then go back and run the second half again.
    for s in &samples[SPLIT..] {
        f.feed(s);
    }
    let first = f.outputs();
    assert_eq!(bits(&first.0), bits(&want.0));
    assert_eq!(unsafe { fmi2SetFMUstate(f.c, st) }, fmi2OK);
    assert_eq!(f.time(), samples[SPLIT].t);
    for s in &samples[SPLIT..] {
        f.feed(s);
    }
    assert_eq!(bits(&f.outputs().0), bits(&want.0));
    assert_eq!(f.outputs().1, want.1);
    // Reusing a state: GetFMUstate with a non-NULL state overwrites it.
    let before = st;
    assert_eq!(unsafe { fmi2GetFMUstate(f.c, &mut st) }, fmi2OK);
    assert_eq!(st, before);
    let end = f.state_bytes();
    assert_eq!(unsafe { fmi2SetFMUstate(f.c, st) }, fmi2OK);
    assert_eq!(f.state_bytes(), end);
    assert_eq!(unsafe { fmi2FreeFMUstate(f.c, &mut st) }, fmi2OK);
    assert!(st.is_null());
    assert_eq!(unsafe { fmi2FreeFMUstate(f.c, &mut st) }, fmi2OK);
    // A state can be restored after termination, and the run continued.
    let mid = {
        let g = Fmu::new("mid");
        g.initialize(None, &params);
        for s in &samples[..SPLIT] {
            g.feed(s);
        }
        g.state_bytes()
    };
    assert_eq!(f.terminate(), fmi2OK);
    assert_eq!(f.restore_bytes(&mid), fmi2OK);
    for s in &samples[SPLIT..] {
        f.feed(s);
    }
    assert_eq!(bits(&f.outputs().0), bits(&want.0));
}

#[test]
fn serialized_states_round_trip_across_instances() {
    let (params, samples) = setup();
    let want = uninterrupted(&params, &samples);
    let a = Fmu::new("a");
    a.initialize(None, &params);
    for s in &samples[..SPLIT] {
        a.feed(s);
    }
    let bytes = a.state_bytes();
    assert_eq!(&bytes[..8], b"EMLIFMU\0");
    assert_eq!(u32::from_le_bytes(bytes[8..12].try_into().unwrap()), 4);
    let n = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    assert_eq!(&bytes[16..16 + n], guid().as_bytes());
    // Serializing is deterministic.
    assert_eq!(a.state_bytes(), bytes);
    // A fresh instance in another state takes it over and continues identically.
    let b = Fmu::new("b");
    assert_eq!(b.restore_bytes(&bytes), fmi2OK);
    assert_eq!(b.state_bytes(), bytes);
    for s in &samples[SPLIT..] {
        b.feed(s);
    }
    assert_eq!(bits(&b.outputs().0), bits(&want.0));
    assert_eq!(b.outputs().1, want.1);
    // States of every FMI state round-trip.
    for stage in 0..4 {
        let f = Fmu::new("stage");
        if stage >= 1 {
            assert_eq!(f.setup(1.0, Some(50.0)), fmi2OK);
            assert_eq!(f.enter(), fmi2OK);
            assert_eq!(f.set_real(&[vr("kf.period")], &[2.0]), fmi2OK);
        }
        if stage >= 2 {
            assert_eq!(f.exit(), fmi2OK);
            assert_eq!(f.do_step(1.0, 0.3), fmi2OK);
        }
        if stage >= 3 {
            assert_eq!(f.terminate(), fmi2OK);
        }
        let s = f.state_bytes();
        let g = Fmu::new("other");
        assert_eq!(g.restore_bytes(&s), fmi2OK, "{:?}", g.log.all());
        assert_eq!(g.state_bytes(), s);
    }
}

#[test]
fn deserialize_into_an_existing_state_overwrites_it() {
    let f = Fmu::new("reuse");
    f.initialize(None, &[]);
    let at0 = f.state_bytes();
    assert_eq!(f.do_step(0.0, 1.0), fmi2OK);
    let mut st: fmi2FMUstate = ptr::null_mut();
    unsafe {
        assert_eq!(fmi2GetFMUstate(f.c, &mut st), fmi2OK);
        let keep = st;
        assert_eq!(
            fmi2DeSerializeFMUstate(f.c, at0.as_ptr() as *const fmi2Byte, at0.len(), &mut st),
            fmi2OK
        );
        assert_eq!(st, keep);
        assert_eq!(fmi2SetFMUstate(f.c, st), fmi2OK);
        assert_eq!(fmi2FreeFMUstate(f.c, &mut st), fmi2OK);
    }
    assert_eq!(f.time(), 0.0);
    assert_eq!(f.state_bytes(), at0);
    // A buffer too small is refused; a larger one is fine.
    unsafe {
        let mut st: fmi2FMUstate = ptr::null_mut();
        assert_eq!(fmi2GetFMUstate(f.c, &mut st), fmi2OK);
        let mut buf = vec![0u8; at0.len() + 10];
        assert_eq!(
            fmi2SerializeFMUstate(f.c, st, buf.as_mut_ptr() as *mut fmi2Byte, at0.len() - 1),
            fmi2Error
        );
        f.assert_error(&["too small"]);
        assert_eq!(
            fmi2SerializeFMUstate(f.c, st, buf.as_mut_ptr() as *mut fmi2Byte, buf.len()),
            fmi2OK
        );
        assert_eq!(&buf[..at0.len()], at0.as_slice());
        assert_eq!(fmi2FreeFMUstate(f.c, &mut st), fmi2OK);
    }
}

/// Recomputes the trailing FNV-1a checksum, so that a test can forge a well-formed string.
fn reseal(b: &mut [u8]) {
    let n = b.len() - 8;
    let h = b[..n].iter().fold(0xcbf2_9ce4_8422_2325_u64, |h, &x| {
        (h ^ u64::from(x)).wrapping_mul(0x0000_0100_0000_01b3)
    });
    b[n..].copy_from_slice(&h.to_le_bytes());
}

#[test]
fn bad_byte_strings_are_rejected_and_the_instance_stays_usable() {
    let (params, samples) = setup();
    let want = uninterrupted(&params, &samples);
    let src = Fmu::new("src");
    src.initialize(None, &params);
    for s in &samples[..SPLIT] {
        src.feed(s);
    }
    let good = src.state_bytes();

    let f = Fmu::new("target");
    f.initialize(None, &params);
    for s in &samples[..SPLIT] {
        f.feed(s);
    }
    let before = f.state_bytes();
    let reject = |b: &[u8], why: &str| {
        assert_eq!(f.restore_bytes(b), fmi2Error, "{why}");
        f.assert_error(&["fmi2DeSerializeFMUstate", why]);
        assert_eq!(f.state_bytes(), before);
    };
    // Truncated, at every length (including empty).
    for n in 0..good.len() {
        assert_eq!(f.restore_bytes(&good[..n]), fmi2Error, "length {n}");
        let e = f.errors();
        assert_eq!(e.len(), 1);
    }
    reject(&good[..good.len() / 2], "truncated");
    // Trailing garbage.
    let mut long = good.clone();
    long.extend_from_slice(&[0; 3]);
    reject(&long, "unexpected bytes");
    // Every single flipped bit-pattern of a byte is caught (a stride keeps the test fast).
    for i in (0..good.len()).step_by(7) {
        let mut b = good.clone();
        b[i] ^= 0x5a;
        assert_eq!(f.restore_bytes(&b), fmi2Error, "byte {i}");
        assert_eq!(f.errors().len(), 1);
    }
    // Wrong magic, version, foreign GUID (well-formed otherwise: checksum recomputed).
    let mut b = good.clone();
    b[0] = b'X';
    reject(&b, "bad magic");
    let mut b = good.clone();
    b[8] = 5;
    reject(&b, "format version 5");
    // A state of the FMU before the table of inputs and the heading bank (version 3) is
    // refused, saying so.
    let mut b = good.clone();
    b[8] = 3;
    reseal(&mut b);
    reject(&b, "before the table of inputs and the heading bank");
    // A state of the FMU before the lateral log input (version 2) is refused, saying so.
    let mut b = good.clone();
    b[8] = 2;
    reseal(&mut b);
    reject(&b, "without the lateral log input");
    // A state of the FMU before the position fixes (version 1) is refused, saying so.
    let mut b = good.clone();
    b[8] = 1;
    reseal(&mut b);
    reject(&b, "without position fixes");
    let mut b = good.clone();
    b[17] = if b[17] == b'0' { b'1' } else { b'0' };
    reseal(&mut b);
    reject(&b, "another FMU");
    // A forged but sealed string with an invalid field.
    let n = u32::from_le_bytes(good[12..16].try_into().unwrap()) as usize;
    let state_at = 16 + n;
    let mut b = good.clone();
    b[state_at] = 3;
    reseal(&mut b);
    reject(&b, "FMI state code 3");
    let mut b = good.clone();
    b[state_at + 4..state_at + 12].copy_from_slice(&f64::NAN.to_le_bytes());
    reseal(&mut b);
    reject(&b, "time is not finite");
    // A non-FMU byte string, and the core's own filter bytes alone.
    reject(b"hello world, this is not a state", "bad magic");
    let core = emlog_ins_core::Filter::new(&config_of(&params))
        .unwrap()
        .to_bytes();
    reject(&core, "bad magic");
    // Still usable: continues exactly like the uninterrupted run.
    for s in &samples[SPLIT..] {
        f.feed(s);
    }
    assert_eq!(bits(&f.outputs().0), bits(&want.0));
    // And the good string is accepted.
    assert_eq!(f.restore_bytes(&good), fmi2OK);
}

#[test]
fn reset_returns_to_the_freshly_instantiated_state() {
    let (params, samples) = setup();
    let fresh = Fmu::new("x").state_bytes();
    let f = Fmu::new("x");
    f.initialize(Some(100.0), &params);
    for s in &samples[..50] {
        f.feed(s);
    }
    assert_ne!(f.state_bytes(), fresh);
    assert_eq!(f.reset(), fmi2OK);
    assert_eq!(f.state_bytes(), fresh);
    // After a reset, a run gives what a new instance gives.
    let want = uninterrupted(&params, &samples);
    f.initialize(None, &params);
    for s in &samples {
        f.feed(s);
    }
    assert_eq!(bits(&f.outputs().0), bits(&want.0));
    // Reset from Initialization Mode and from Terminated too.
    assert_eq!(f.terminate(), fmi2OK);
    assert_eq!(f.reset(), fmi2OK);
    assert_eq!(f.state_bytes(), fresh);
    assert_eq!(f.enter(), fmi2OK);
    assert_eq!(f.set_real(&[vr("kf.period")], &[7.0]), fmi2OK);
    assert_eq!(f.reset(), fmi2OK);
    assert_eq!(f.state_bytes(), fresh);
}
