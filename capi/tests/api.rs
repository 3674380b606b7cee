//! Every function of the C API, called in-process through the crate's Rust library: NULL
//! pointers, bad configurations and inputs, struct-size checks, state save and restore, and
//! independence of handles across threads.

mod common;

use common::*;
use emlog_ins::status::ALL_STATUSES;
use emlog_ins::EmLogInsStatus::*;
use emlog_ins::*;
use emlog_ins_core::config::{Config, ParamType, PARAMETERS};
use emlog_ins_core::sim::Sample;
use emlog_ins_core::solution::QUANTITIES;
use emlog_ins_core::Filter;
use std::ffi::{c_char, CStr};
use std::mem::size_of;
use std::ptr;

const NULL_CHAR: *const c_char = ptr::null();

fn text(p: *const c_char) -> String {
    assert!(!p.is_null());
    unsafe { CStr::from_ptr(p) }.to_str().unwrap().to_owned()
}

#[test]
fn null_pointers_give_a_status_for_every_pointer_argument() {
    let mut cfg = emlog_ins_config_default();
    let mut v = 0.0;
    let name = c"init.latitude".as_ptr();
    unsafe {
        assert_eq!(
            emlog_ins_config_set(ptr::null_mut(), name, 1.0),
            EMLOG_INS_ERROR_NULL_POINTER
        );
        assert_eq!(
            emlog_ins_config_set(&mut cfg, NULL_CHAR, 1.0),
            EMLOG_INS_ERROR_NULL_POINTER
        );
        assert_eq!(
            emlog_ins_config_get(ptr::null(), name, &mut v),
            EMLOG_INS_ERROR_NULL_POINTER
        );
        assert_eq!(
            emlog_ins_config_get(&cfg, NULL_CHAR, &mut v),
            EMLOG_INS_ERROR_NULL_POINTER
        );
        assert_eq!(
            emlog_ins_config_get(&cfg, name, ptr::null_mut()),
            EMLOG_INS_ERROR_NULL_POINTER
        );
        assert_eq!(
            emlog_ins_config_validate(ptr::null(), ptr::null_mut(), 0),
            EMLOG_INS_ERROR_NULL_POINTER
        );
        let mut msg = [1 as c_char; 64];
        assert_eq!(
            emlog_ins_config_validate(ptr::null(), msg.as_mut_ptr(), msg.len()),
            EMLOG_INS_ERROR_NULL_POINTER
        );
        assert_eq!(text(msg.as_ptr()), "cfg is NULL");

        let mut out = ptr::NonNull::<EmLogIns>::dangling().as_ptr();
        assert_eq!(
            emlog_ins_new(ptr::null(), &mut out),
            EMLOG_INS_ERROR_NULL_POINTER
        );
        assert!(out.is_null(), "*out is set to NULL on failure");
        assert_eq!(
            emlog_ins_new(&cfg, ptr::null_mut()),
            EMLOG_INS_ERROR_NULL_POINTER
        );
        emlog_ins_free(ptr::null_mut());
        assert!(!text(emlog_ins_last_error(ptr::null())).is_empty());
    }

    let ins = new_handle(&Config::default());
    let before = state(ins);
    let g = [0.0; 3];
    let mut sol = EmLogInsSolution::default();
    let mut c = emlog_ins_config_default();
    let mut n = 0usize;
    let mut buf = vec![0u8; before.len()];
    unsafe {
        let null_ins: *mut EmLogIns = ptr::null_mut();
        assert_eq!(
            emlog_ins_step(null_ins, 0.02, g.as_ptr(), g.as_ptr(), 1.0, true),
            EMLOG_INS_ERROR_NULL_POINTER
        );
        assert_eq!(
            emlog_ins_step(ins, 0.02, ptr::null(), g.as_ptr(), 1.0, true),
            EMLOG_INS_ERROR_NULL_POINTER
        );
        assert_eq!(last_error(ins), "gyro is NULL");
        assert_eq!(
            emlog_ins_step(ins, 0.02, g.as_ptr(), ptr::null(), 1.0, true),
            EMLOG_INS_ERROR_NULL_POINTER
        );
        assert_eq!(last_error(ins), "accel is NULL");
        assert_eq!(
            emlog_ins_solution(null_ins, &mut sol),
            EMLOG_INS_ERROR_NULL_POINTER
        );
        assert_eq!(
            emlog_ins_solution(ins, ptr::null_mut()),
            EMLOG_INS_ERROR_NULL_POINTER
        );
        assert_eq!(
            emlog_ins_get_config(null_ins, &mut c),
            EMLOG_INS_ERROR_NULL_POINTER
        );
        assert_eq!(
            emlog_ins_get_config(ins, ptr::null_mut()),
            EMLOG_INS_ERROR_NULL_POINTER
        );
        assert_eq!(
            emlog_ins_state_size(null_ins, &mut n),
            EMLOG_INS_ERROR_NULL_POINTER
        );
        assert_eq!(
            emlog_ins_state_size(ins, ptr::null_mut()),
            EMLOG_INS_ERROR_NULL_POINTER
        );
        assert_eq!(
            emlog_ins_save_state(null_ins, buf.as_mut_ptr(), buf.len(), &mut n),
            EMLOG_INS_ERROR_NULL_POINTER
        );
        assert_eq!(
            emlog_ins_save_state(ins, buf.as_mut_ptr(), buf.len(), ptr::null_mut()),
            EMLOG_INS_ERROR_NULL_POINTER
        );
        assert_eq!(
            emlog_ins_save_state(ins, ptr::null_mut(), buf.len(), &mut n),
            EMLOG_INS_ERROR_NULL_POINTER
        );
        assert_eq!(
            emlog_ins_load_state(null_ins, before.as_ptr(), before.len()),
            EMLOG_INS_ERROR_NULL_POINTER
        );
        assert_eq!(
            emlog_ins_load_state(ins, ptr::null(), before.len()),
            EMLOG_INS_ERROR_NULL_POINTER
        );
    }
    assert_eq!(state(ins), before, "no failed call changed the filter");
    unsafe { emlog_ins_free(ins) };
}

#[test]
fn statuses_have_codes_and_static_messages() {
    assert_eq!(EMLOG_INS_OK as i32, 0);
    let mut messages = std::collections::HashSet::new();
    for (i, s) in ALL_STATUSES.iter().enumerate() {
        assert_eq!(*s as i32, i as i32, "codes are consecutive");
        assert_eq!(EmLogInsStatus::from_code(i as i32), Some(*s));
        let m = text(emlog_ins_status_message(*s as i32));
        assert!(!m.is_empty() && m != "unknown status", "{s:?}");
        assert!(messages.insert(m), "{s:?} has a distinct message");
        // Static: the same pointer every time.
        assert_eq!(
            emlog_ins_status_message(*s as i32),
            emlog_ins_status_message(*s as i32)
        );
    }
    for code in [-1, ALL_STATUSES.len() as i32, 1000, i32::MIN, i32::MAX] {
        assert_eq!(text(emlog_ins_status_message(code)), "unknown status");
        assert_eq!(EmLogInsStatus::from_code(code), None);
    }
}

#[test]
fn versions_and_abi_check() {
    assert_eq!(emlog_ins_api_version(), EMLOG_INS_API_VERSION);
    assert_eq!(text(emlog_ins_version_string()), env!("CARGO_PKG_VERSION"));
    let (c, s) = (size_of::<EmLogInsConfig>(), size_of::<EmLogInsSolution>());
    assert_eq!(
        emlog_ins_check_abi(EMLOG_INS_API_VERSION, c, s),
        EMLOG_INS_OK
    );
    for (v, c2, s2) in [
        (EMLOG_INS_API_VERSION + 1, c, s),
        (0, c, s),
        (EMLOG_INS_API_VERSION, c - 8, s),
        (EMLOG_INS_API_VERSION, c, s + 8),
    ] {
        assert_eq!(
            emlog_ins_check_abi(v, c2, s2),
            EMLOG_INS_ERROR_VERSION_MISMATCH
        );
    }
}

#[test]
fn default_config_is_the_core_default_and_parameters_are_set_by_name() {
    let cfg = emlog_ins_config_default();
    assert_eq!(cfg.struct_size as usize, size_of::<EmLogInsConfig>());
    assert_eq!(cfg.to_core(), Config::default());
    for (i, p) in PARAMETERS.iter().enumerate() {
        let dotted = std::ffi::CString::new(p.name).unwrap();
        let field = std::ffi::CString::new(p.name.replace('.', "_")).unwrap();
        let mut c = emlog_ins_config_default();
        let mut v = f64::NAN;
        assert_eq!(
            unsafe { emlog_ins_config_get(&c, dotted.as_ptr(), &mut v) },
            EMLOG_INS_OK
        );
        assert_eq!(v, p.default_value(), "{}", p.name);
        let mut x = p.min + (p.max - p.min) * (i as f64 + 1.0) / 64.0;
        if p.ty == ParamType::Integer {
            // An Integer parameter refuses a fraction, naming itself.
            assert_eq!(
                unsafe { emlog_ins_config_set(&mut c, dotted.as_ptr(), x.round() + 0.5) },
                EMLOG_INS_ERROR_INVALID_CONFIG,
                "{}",
                p.name
            );
            x = x.round();
        }
        if p.ty == ParamType::Boolean {
            // A Boolean parameter refuses anything but 0 and 1, naming itself.
            for bad in [0.5, 2.0, -1.0] {
                assert_eq!(
                    unsafe { emlog_ins_config_set(&mut c, dotted.as_ptr(), bad) },
                    EMLOG_INS_ERROR_INVALID_CONFIG,
                    "{}",
                    p.name
                );
            }
            x = 1.0 - p.default_value();
        }
        assert_eq!(
            unsafe { emlog_ins_config_set(&mut c, dotted.as_ptr(), x) },
            EMLOG_INS_OK
        );
        assert_eq!((p.get)(&c.to_core()), x, "{}", p.name);
        assert_eq!(
            unsafe { emlog_ins_config_set(&mut c, field.as_ptr(), x + 0.0) },
            EMLOG_INS_OK
        );
        assert_eq!(
            unsafe { emlog_ins_config_get(&c, field.as_ptr(), &mut v) },
            EMLOG_INS_OK
        );
        assert_eq!(v, x);
        let mut expected = Config::default();
        (p.set)(&mut expected, x);
        assert_eq!(c.to_core(), expected, "only {} changed", p.name);
    }
    let mut c = emlog_ins_config_default();
    for bad in [
        c"no.such",
        c"init",
        c"",
        c"INIT.LATITUDE",
        c"init.latitude ",
    ] {
        assert_eq!(
            unsafe { emlog_ins_config_set(&mut c, bad.as_ptr(), 1.0) },
            EMLOG_INS_ERROR_UNKNOWN_PARAMETER
        );
        let mut v = 0.0;
        assert_eq!(
            unsafe { emlog_ins_config_get(&c, bad.as_ptr(), &mut v) },
            EMLOG_INS_ERROR_UNKNOWN_PARAMETER
        );
    }
    let invalid_utf8 = [0xffu8 as c_char, 0];
    assert_eq!(
        unsafe { emlog_ins_config_set(&mut c, invalid_utf8.as_ptr(), 1.0) },
        EMLOG_INS_ERROR_UNKNOWN_PARAMETER
    );
    assert_eq!(c, emlog_ins_config_default(), "failed sets changed nothing");
}

#[test]
fn bad_configs_are_refused_with_a_message_naming_the_parameter() {
    for p in PARAMETERS {
        let below = if p.min == f64::MIN {
            f64::NAN
        } else {
            p.min - p.min.abs().max(1.0)
        };
        for bad in [
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            below,
            p.max + p.max.abs().max(1.0),
        ] {
            let mut c = emlog_ins_config_default();
            let name = std::ffi::CString::new(p.name).unwrap();
            if p.ty == ParamType::Boolean || (p.ty == ParamType::Integer && !bad.is_finite()) {
                // An Integer field cannot hold it, a Boolean field holds 0 or 1 only: refused
                // by the setter, nothing changed.
                assert_eq!(
                    unsafe { emlog_ins_config_set(&mut c, name.as_ptr(), bad) },
                    EMLOG_INS_ERROR_INVALID_CONFIG
                );
                assert_eq!(c, emlog_ins_config_default());
                continue;
            }
            assert_eq!(
                unsafe { emlog_ins_config_set(&mut c, name.as_ptr(), bad) },
                EMLOG_INS_OK
            );
            let mut out = ptr::NonNull::<EmLogIns>::dangling().as_ptr();
            assert_eq!(
                unsafe { emlog_ins_new(&c, &mut out) },
                EMLOG_INS_ERROR_INVALID_CONFIG,
                "{} = {bad}",
                p.name
            );
            assert!(out.is_null());
            let mut msg = [0 as c_char; 256];
            assert_eq!(
                unsafe { emlog_ins_config_validate(&c, msg.as_mut_ptr(), msg.len()) },
                EMLOG_INS_ERROR_INVALID_CONFIG
            );
            let m = text(msg.as_ptr());
            // The field in its C spelling, the parameter's dotted name, and its valid range.
            let field = format!("EmLogInsConfig.{} ", p.name.replace('.', "_"));
            assert!(m.starts_with(&field), "{m}");
            assert!(m.contains(&format!("(the parameter {}: ", p.name)), "{m}");
            assert!(m.contains(&format!("[{}, {}]", p.min, p.max)), "{m}");
            // A short buffer gets a truncated, NUL-terminated message.
            let mut short = [1 as c_char; 8];
            assert_eq!(
                unsafe { emlog_ins_config_validate(&c, short.as_mut_ptr(), short.len()) },
                EMLOG_INS_ERROR_INVALID_CONFIG
            );
            assert_eq!(text(short.as_ptr()), m[..7]);
        }
    }
    // The status's own message points to the function that names the field.
    assert!(text(emlog_ins_status_message(
        EMLOG_INS_ERROR_INVALID_CONFIG as i32
    ))
    .contains("emlog_ins_config_validate()"));
    let mut c = emlog_ins_config_default();
    c.init_latitude = 2.0;
    let mut msg = [0 as c_char; 256];
    assert_eq!(
        unsafe { emlog_ins_config_validate(&c, msg.as_mut_ptr(), msg.len()) },
        EMLOG_INS_ERROR_INVALID_CONFIG
    );
    assert_eq!(
        text(msg.as_ptr()),
        format!(
            "EmLogInsConfig.init_latitude = 2 rad is outside [{min}, {max}] rad \
             (the parameter init.latitude: initial geodetic latitude)",
            min = -85f64.to_radians(),
            max = 85f64.to_radians()
        )
    );
    let c = emlog_ins_config_default();
    let mut msg = [1 as c_char; 16];
    assert_eq!(
        unsafe { emlog_ins_config_validate(&c, msg.as_mut_ptr(), msg.len()) },
        EMLOG_INS_OK
    );
    assert_eq!(text(msg.as_ptr()), "");
    assert_eq!(
        unsafe { emlog_ins_config_validate(&c, ptr::null_mut(), 0) },
        EMLOG_INS_OK
    );
}

#[test]
fn struct_size_mismatches_are_refused() {
    let ins = new_handle(&Config::default());
    for wrong in [0u32, 8, size_of::<EmLogInsConfig>() as u32 + 8, u32::MAX] {
        let mut c = emlog_ins_config_default();
        c.struct_size = wrong;
        let mut out = ptr::null_mut();
        assert_eq!(
            unsafe { emlog_ins_new(&c, &mut out) },
            EMLOG_INS_ERROR_VERSION_MISMATCH
        );
        assert!(out.is_null());
        assert_eq!(
            unsafe { emlog_ins_config_set(&mut c, c"kf.period".as_ptr(), 1.0) },
            EMLOG_INS_ERROR_VERSION_MISMATCH
        );
        assert_eq!(c.kf_period, Config::default().kf_period);
        let mut v = 0.0;
        assert_eq!(
            unsafe { emlog_ins_config_get(&c, c"kf.period".as_ptr(), &mut v) },
            EMLOG_INS_ERROR_VERSION_MISMATCH
        );
        assert_eq!(
            unsafe { emlog_ins_config_validate(&c, ptr::null_mut(), 0) },
            EMLOG_INS_ERROR_VERSION_MISMATCH
        );
        let mut got = c;
        assert_eq!(
            unsafe { emlog_ins_get_config(ins, &mut got) },
            EMLOG_INS_ERROR_VERSION_MISMATCH
        );
        assert_eq!(got, c, "not written");
        assert!(last_error(ins).contains("struct_size"));

        let mut s = EmLogInsSolution {
            struct_size: wrong,
            time: -1.0,
            ..Default::default()
        };
        assert_eq!(
            unsafe { emlog_ins_solution(ins, &mut s) },
            EMLOG_INS_ERROR_VERSION_MISMATCH
        );
        assert_eq!(s.time, -1.0, "not written");
    }
    // The zeroed struct a C caller might forget to initialise.
    let zeroed: EmLogInsConfig = unsafe { std::mem::zeroed() };
    let mut out = ptr::null_mut();
    assert_eq!(
        unsafe { emlog_ins_new(&zeroed, &mut out) },
        EMLOG_INS_ERROR_VERSION_MISMATCH
    );
    let mut c = EmLogInsConfig {
        struct_size: size_of::<EmLogInsConfig>() as u32,
        ..emlog_ins_config_default()
    };
    assert_eq!(unsafe { emlog_ins_get_config(ins, &mut c) }, EMLOG_INS_OK);
    assert_eq!(c, emlog_ins_config_default());
    unsafe { emlog_ins_free(ins) };
}

#[test]
fn bad_inputs_are_refused_and_leave_the_filter_exactly_as_before() {
    let (cfg, samples) = scenario(3, 20.0);
    let ins = new_handle(&cfg);
    for s in &samples[..500] {
        assert_eq!(step(ins, s), EMLOG_INS_OK);
    }
    let good = samples[500];
    let before = state(ins);
    let sol_before = solution(ins);
    let gyro_names = ["imu.gyro_x", "imu.gyro_y", "imu.gyro_z"];
    let accel_names = ["imu.accel_x", "imu.accel_y", "imu.accel_z"];
    let mut cases: Vec<(EmLogInsStatus, Sample, &str)> = vec![];
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        for k in 0..3 {
            let mut s = good;
            s.gyro[k] = bad;
            cases.push((EMLOG_INS_ERROR_NOT_FINITE, s, gyro_names[k]));
            let mut s = good;
            s.accel[k] = bad;
            cases.push((EMLOG_INS_ERROR_NOT_FINITE, s, accel_names[k]));
        }
        let mut s = good;
        s.log_speed = bad;
        // Checked only when valid.
        s.log_valid = true;
        cases.push((EMLOG_INS_ERROR_NOT_FINITE, s, "log.speed"));
        let mut s = good;
        s.dt = bad;
        cases.push((EMLOG_INS_ERROR_BAD_STEP, s, "step"));
    }
    for dt in [0.0, -0.0, -0.02, -f64::MIN_POSITIVE] {
        let mut s = good;
        s.dt = dt;
        cases.push((EMLOG_INS_ERROR_BAD_STEP, s, "step"));
    }
    for k in 0..3 {
        for sign in [1.0, -1.0] {
            let mut s = good;
            s.gyro[k] = sign * cfg.imu_max_gyro * (1.0 + 1e-12);
            cases.push((EMLOG_INS_ERROR_OUT_OF_RANGE, s, gyro_names[k]));
            let mut s = good;
            s.accel[k] = sign * cfg.imu_max_accel * 2.0;
            cases.push((EMLOG_INS_ERROR_OUT_OF_RANGE, s, accel_names[k]));
        }
    }
    for (status, sample, what) in &cases {
        for valid in [true, false] {
            if !valid && *what == "log.speed" {
                // Not checked without a valid reading (a NaN is "no reading").
                continue;
            }
            let s = Sample {
                log_valid: valid,
                ..*sample
            };
            assert_eq!(step(ins, &s), *status, "{what}: {s:?}");
            assert!(last_error(ins).contains(what), "{}", last_error(ins));
            assert_eq!(state(ins), before, "{what}: state unchanged");
        }
    }
    assert_eq!(solution(ins), sol_before);
    // The filter carries on from where it was, and a success clears the message.
    let mut reference = Filter::new(&cfg).unwrap();
    for s in &samples[..=500] {
        reference.step_strict(&s.step_input()).unwrap();
    }
    assert_eq!(step(ins, &good), EMLOG_INS_OK);
    assert_eq!(last_error(ins), "");
    assert_eq!(
        solution(ins),
        EmLogInsSolution::from_core(&reference.solution())
    );
    assert_eq!(state(ins), reference.to_bytes());
    unsafe { emlog_ins_free(ins) };
}

/// A C solution with a distinct value in every 8-byte slot: slot `k` holds the integer
/// `k + 1` (a subnormal double in a double field).
fn distinct_solution() -> EmLogInsSolution {
    let slots: Vec<u64> = (1..=size_of::<EmLogInsSolution>() as u64 / 8).collect();
    // SAFETY: `slots` holds exactly `size_of::<EmLogInsSolution>()` initialised, 8-aligned
    // bytes, and the struct (integers and doubles) is valid for any bytes.
    unsafe { slots.as_ptr().cast::<EmLogInsSolution>().read() }
}

#[test]
fn the_c_solution_carries_every_quantity_of_the_core() {
    let core = distinct_solution().to_core();
    let c = EmLogInsSolution::from_core(&core);
    assert_eq!(c.struct_size as usize, size_of::<EmLogInsSolution>());
    assert_eq!(c.to_core(), core);
    let mut seen = std::collections::HashSet::new();
    for q in QUANTITIES {
        let v = c
            .get(q.name)
            .unwrap_or_else(|| panic!("{} is not in the C solution", q.name));
        assert_eq!(v, (q.get)(&core), "{}", q.name);
        assert!(seen.insert(v.to_bits()), "{} duplicates a value", q.name);
    }
    // Every slot of the struct but struct_size's holds one quantity.
    assert_eq!(seen.len(), size_of::<EmLogInsSolution>() / 8 - 1);
    assert_eq!(c.get("no.such"), None);
}

#[test]
fn a_handle_runs_exactly_like_the_core_filter() {
    let (cfg, samples) = scenario(1, 120.0);
    let ins = new_handle(&cfg);
    let mut reference = Filter::new(&cfg).unwrap();
    for (i, s) in samples.iter().enumerate() {
        assert_eq!(step(ins, s), EMLOG_INS_OK);
        reference.step_strict(&s.step_input()).unwrap();
        if i % 997 == 0 {
            assert_eq!(
                solution(ins),
                EmLogInsSolution::from_core(&reference.solution())
            );
        }
    }
    let sol = solution(ins);
    assert_eq!(sol, EmLogInsSolution::from_core(&reference.solution()));
    assert!(sol.kf.updates >= 39, "{} updates", sol.kf.updates);
    assert!((sol.time - 120.0).abs() < 1e-9);
    unsafe { emlog_ins_free(ins) };
}

#[test]
fn saved_state_restores_and_continues_bit_identically() {
    let (cfg, samples) = scenario(2, 100.0);
    let (first, second) = samples.split_at(2_345);
    let a = new_handle(&cfg);
    for s in first {
        assert_eq!(step(a, s), EMLOG_INS_OK);
    }
    // Size query with no buffer, then a buffer one byte short.
    let mut needed = 0usize;
    assert_eq!(
        unsafe { emlog_ins_save_state(a, ptr::null_mut(), 0, &mut needed) },
        EMLOG_INS_ERROR_BUFFER_TOO_SMALL
    );
    let saved = state(a);
    assert_eq!(needed, saved.len());
    let mut short = vec![0xa5u8; needed - 1];
    let mut written = 0usize;
    assert_eq!(
        unsafe { emlog_ins_save_state(a, short.as_mut_ptr(), short.len(), &mut written) },
        EMLOG_INS_ERROR_BUFFER_TOO_SMALL
    );
    assert_eq!(written, needed);
    assert!(short.iter().all(|&b| b == 0xa5), "nothing written");
    assert!(last_error(a).contains(&needed.to_string()));
    // A larger buffer is fine; the length written is the state's.
    let mut big = vec![0u8; needed + 100];
    assert_eq!(
        unsafe { emlog_ins_save_state(a, big.as_mut_ptr(), big.len(), &mut written) },
        EMLOG_INS_OK
    );
    assert_eq!(&big[..written], &saved[..]);

    // Restore into a handle built from another configuration.
    let other_cfg = Config {
        kf_period: 1.0,
        ..Config::default()
    };
    let b = new_handle(&other_cfg);
    assert_eq!(
        unsafe { emlog_ins_load_state(b, saved.as_ptr(), saved.len()) },
        EMLOG_INS_OK
    );
    assert_eq!(state(b), saved);
    let mut c = emlog_ins_config_default();
    assert_eq!(unsafe { emlog_ins_get_config(b, &mut c) }, EMLOG_INS_OK);
    assert_eq!(c.to_core(), cfg, "the loaded state's configuration");
    for s in second {
        assert_eq!(step(a, s), EMLOG_INS_OK);
        assert_eq!(step(b, s), EMLOG_INS_OK);
    }
    assert_eq!(solution(a), solution(b));
    assert_eq!(state(a), state(b));
    // And both equal one uninterrupted core run.
    let mut reference = Filter::new(&cfg).unwrap();
    for s in &samples {
        reference.step_strict(&s.step_input()).unwrap();
    }
    assert_eq!(state(a), reference.to_bytes());
    unsafe {
        emlog_ins_free(a);
        emlog_ins_free(b);
    }
}

#[test]
fn truncated_or_corrupt_states_are_refused_and_leave_the_handle_intact() {
    let (cfg, samples) = scenario(4, 30.0);
    let src = new_handle(&cfg);
    for s in &samples {
        assert_eq!(step(src, s), EMLOG_INS_OK);
    }
    let good = state(src);
    let ins = new_handle(&Config::default());
    let before = state(ins);
    let load = |bytes: &[u8]| unsafe { emlog_ins_load_state(ins, bytes.as_ptr(), bytes.len()) };
    // Every truncation, and an extension.
    for n in 0..good.len() {
        assert_eq!(
            load(&good[..n]),
            EMLOG_INS_ERROR_BAD_STATE,
            "truncated to {n}"
        );
    }
    let mut longer = good.clone();
    longer.push(0);
    assert_eq!(load(&longer), EMLOG_INS_ERROR_BAD_STATE);
    // Magic, version, and impossible values.
    let word = |k: usize| 8 + 8 * k;
    let mut corrupt: Vec<(String, Vec<u8>)> = vec![];
    let mut b = good.clone();
    b[0] ^= 0x20;
    corrupt.push(("magic".into(), b));
    let mut b = good.clone();
    b[4] = b[4].wrapping_add(1);
    corrupt.push(("version".into(), b));
    let mut b = good.clone();
    b[word(0)..word(1)].copy_from_slice(&7u64.to_le_bytes());
    corrupt.push(("error-model variant".into(), b));
    for (k, p) in PARAMETERS.iter().enumerate() {
        let mut b = good.clone();
        b[word(1 + k)..word(2 + k)].copy_from_slice(&f64::NAN.to_le_bytes());
        corrupt.push((format!("parameter {}", p.name), b));
    }
    let nav = 1 + PARAMETERS.len();
    for (k, what) in ["latitude", "longitude", "height", "v_n", "v_e", "v_d", "q0"]
        .iter()
        .enumerate()
    {
        let mut b = good.clone();
        b[word(nav + k)..word(nav + k + 1)].copy_from_slice(&f64::INFINITY.to_le_bytes());
        corrupt.push((what.to_string(), b));
    }
    let mut b = good.clone();
    b[word(nav)..word(nav + 1)].copy_from_slice(&2.0f64.to_le_bytes());
    corrupt.push(("latitude beyond the pole".into(), b));
    let mut b = good.clone();
    b[word(nav + 6)..word(nav + 7)].copy_from_slice(&0.5f64.to_le_bytes());
    corrupt.push(("quaternion not unit".into(), b));
    for (what, bytes) in &corrupt {
        assert_eq!(bytes.len(), good.len());
        assert_eq!(load(bytes), EMLOG_INS_ERROR_BAD_STATE, "{what}");
        assert!(!last_error(ins).is_empty());
        assert_eq!(state(ins), before, "{what}: handle intact");
    }
    // Arbitrary garbage of the right length.
    let mut x = 0x9e37_79b9_7f4a_7c15u64;
    let garbage: Vec<u8> = (0..good.len())
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x as u8
        })
        .collect();
    assert_eq!(load(&garbage), EMLOG_INS_ERROR_BAD_STATE);
    assert_eq!(state(ins), before);
    // The handle still works, and the good state still loads.
    assert_eq!(step(ins, &samples[0]), EMLOG_INS_OK);
    assert_eq!(load(&good), EMLOG_INS_OK);
    assert_eq!(state(ins), good);
    unsafe {
        emlog_ins_free(src);
        emlog_ins_free(ins);
    }
}

#[test]
fn handles_in_two_threads_equal_serial_runs() {
    let runs: Vec<(Config, Vec<_>)> = vec![scenario(11, 60.0), scenario(12, 60.0)];
    let serial: Vec<EmLogInsSolution> = runs
        .iter()
        .map(|(cfg, samples)| {
            let ins = new_handle(cfg);
            for s in samples {
                assert_eq!(step(ins, s), EMLOG_INS_OK);
            }
            let sol = solution(ins);
            unsafe { emlog_ins_free(ins) };
            sol
        })
        .collect();
    assert_ne!(serial[0], serial[1]);
    let parallel: Vec<EmLogInsSolution> = std::thread::scope(|scope| {
        let handles: Vec<_> = runs
            .iter()
            .map(|(cfg, samples)| {
                scope.spawn(move || {
                    let ins = new_handle(cfg);
                    for (i, s) in samples.iter().enumerate() {
                        assert_eq!(step(ins, s), EMLOG_INS_OK);
                        if i % 100 == 0 {
                            std::thread::yield_now();
                        }
                    }
                    let sol = solution(ins);
                    unsafe { emlog_ins_free(ins) };
                    sol
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    assert_eq!(parallel, serial);
}

#[test]
fn a_handle_may_move_between_threads() {
    let (cfg, samples) = scenario(5, 10.0);
    let ins = new_handle(&cfg) as usize;
    let (a, b) = samples.split_at(samples.len() / 2);
    std::thread::scope(|s| {
        s.spawn(|| {
            for x in a {
                assert_eq!(step(ins as *mut EmLogIns, x), EMLOG_INS_OK);
            }
        });
    });
    std::thread::scope(|s| {
        s.spawn(|| {
            for x in b {
                assert_eq!(step(ins as *mut EmLogIns, x), EMLOG_INS_OK);
            }
        });
    });
    let mut reference = Filter::new(&cfg).unwrap();
    for s in &samples {
        reference.step_strict(&s.step_input()).unwrap();
    }
    assert_eq!(state(ins as *mut EmLogIns), reference.to_bytes());
    unsafe { emlog_ins_free(ins as *mut EmLogIns) };
}

#[test]
fn position_fixes_are_checked_gated_and_counted() {
    let (cfg, samples) = scenario(4, 20.0);
    let ins = new_handle(&cfg);
    for s in &samples[..525] {
        assert_eq!(step(ins, s), EMLOG_INS_OK);
    }
    let nav = solution(ins).nav;
    let (lat, lon) = (nav.latitude, nav.longitude);
    assert_eq!(
        unsafe { emlog_ins_fix(ptr::null_mut(), lat, lon, 5.0) },
        EMLOG_INS_ERROR_NULL_POINTER
    );
    let before = state(ins);
    for (la, lo, sigma, want, what) in [
        (
            f64::NAN,
            lon,
            5.0,
            EMLOG_INS_ERROR_NOT_FINITE,
            "fix.latitude",
        ),
        (
            lat,
            f64::INFINITY,
            5.0,
            EMLOG_INS_ERROR_NOT_FINITE,
            "fix.longitude",
        ),
        (2.0, lon, 5.0, EMLOG_INS_ERROR_OUT_OF_RANGE, "fix.latitude"),
        (lat, lon, 0.0, EMLOG_INS_ERROR_OUT_OF_RANGE, "fix.sigma"),
        (lat, lon, -3.0, EMLOG_INS_ERROR_OUT_OF_RANGE, "fix.sigma"),
    ] {
        assert_eq!(unsafe { emlog_ins_fix(ins, la, lo, sigma) }, want, "{what}");
        let why = text(unsafe { emlog_ins_last_error(ins) });
        assert!(why.contains(what), "{why}");
        assert_eq!(state(ins), before, "{what}");
    }
    // 2 km off: refused by the gate, only the counters and the status change.
    let sol = solution(ins);
    assert_eq!(
        unsafe { emlog_ins_fix(ins, lat + 2000.0 / 6.36e6, lon, 5.0) },
        EMLOG_INS_OK
    );
    let after = solution(ins);
    assert_eq!(
        (after.nav, after.est, after.sigma),
        (sol.nav, sol.est, sol.sigma)
    );
    assert_eq!((after.kf.fix_updates, after.kf.fix_rejected), (0, 1));
    assert_eq!(after.kf.status, EMLOG_INS_KF_STATUS_FIX_REJECTED);
    // A fix at the INS position is applied.
    assert_eq!(unsafe { emlog_ins_fix(ins, lat, lon, 2.0) }, EMLOG_INS_OK);
    let s = solution(ins);
    assert_eq!(s.kf.fix_updates, 1);
    assert!(s.sigma.position_horizontal < 3.0, "{:?}", s.sigma);
    unsafe { emlog_ins_free(ins) };
}

#[test]
fn a_nan_log_speed_is_no_reading_when_log_valid_is_false() {
    let (cfg, samples) = scenario(4, 20.0);
    let ins = new_handle(&cfg);
    let mut core = Filter::new(&cfg).unwrap();
    for (k, s) in samples[..600].iter().enumerate() {
        let mut s = *s;
        if k >= 300 {
            // No log from 300 on: NaN, the usual "no reading".
            s.log_speed = f64::NAN;
            s.log_valid = false;
        }
        assert_eq!(step(ins, &s), EMLOG_INS_OK, "sample {k}");
        let log = if k >= 300 { 0.0 } else { s.log_speed };
        core.step_strict(
            &emlog_ins_core::StepInput::imu(s.dt, s.gyro, s.accel).with_log(log, s.log_valid),
        )
        .unwrap();
    }
    let (c, f) = (solution(ins), core.solution());
    assert_eq!(
        c.nav.latitude.to_bits(),
        f.nav.latitude.to_bits(),
        "{} {}",
        c.nav.latitude,
        f.nav.latitude
    );
    assert_eq!(c.kf.updates, f.kf.updates);
    assert_eq!(c.kf.bad_inputs, 0);
    // Strict whatever input_policy: a NaN log speed while valid is refused.
    let mut s = samples[600];
    s.log_speed = f64::NAN;
    s.log_valid = true;
    assert_eq!(step(ins, &s), EMLOG_INS_ERROR_NOT_FINITE);
    unsafe { emlog_ins_free(ins) };
}

#[test]
fn a_dual_axis_step_runs_like_the_core_and_its_lateral_reading_is_checked() {
    let (cfg, samples) = scenario(3, 60.0);
    let (dual, single) = (new_handle(&cfg), new_handle(&cfg));
    let mut reference = Filter::new(&cfg).unwrap();
    let step_dual = |ins, s: &Sample, lateral: f64, valid: bool| unsafe {
        emlog_ins_step_dual(
            ins,
            s.dt,
            s.gyro.as_ptr(),
            s.accel.as_ptr(),
            s.log_speed,
            s.log_valid,
            lateral,
            valid,
        )
    };
    for (i, s) in samples.iter().enumerate() {
        let lateral = 0.1 * (0.003 * i as f64).cos();
        assert_eq!(step_dual(dual, s, lateral, true), EMLOG_INS_OK);
        // Not valid: the single-axis step, bit for bit.
        assert_eq!(step_dual(single, s, lateral, false), EMLOG_INS_OK);
        reference
            .step_strict(&s.step_input().with_lateral(lateral, true))
            .unwrap();
    }
    assert_eq!(
        solution(dual),
        EmLogInsSolution::from_core(&reference.solution())
    );
    let mut core_single = Filter::new(&cfg).unwrap();
    for s in &samples {
        core_single.step_strict(&s.step_input()).unwrap();
    }
    assert_eq!(
        solution(single),
        EmLogInsSolution::from_core(&core_single.solution())
    );
    assert_ne!(solution(dual), solution(single));
    // A bad lateral reading, valid or not, is refused and changes nothing.
    let before = solution(dual);
    let s = &samples[0];
    for (v, want) in [
        (f64::NAN, EMLOG_INS_ERROR_NOT_FINITE),
        (1e3, EMLOG_INS_ERROR_OUT_OF_RANGE),
    ] {
        for valid in [true, false] {
            assert_eq!(step_dual(dual, s, v, valid), want);
            assert!(text(unsafe { emlog_ins_last_error(dual) }).contains("log.speed_lateral"));
        }
    }
    assert_eq!(solution(dual), before);
    unsafe {
        emlog_ins_free(dual);
        emlog_ins_free(single);
    }
}
