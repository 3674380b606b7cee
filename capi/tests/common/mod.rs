//! Shared by the capi tests: simulated samples from the core's simulator, and small helpers
//! around the C API.
#![allow(dead_code)]

use emlog_ins::*;
use emlog_ins_core::analysis::draw_scenario;
use emlog_ins_core::config::Config;
use emlog_ins_core::sim::{Sample, SensorSim};
use std::ptr;

/// A scenario of the paper drawn with `seed`: the filter configuration and `duration` s of
/// samples at the IMU rate (1 / imu.max_step), as `emlog-ins-tools simulate` writes them.
pub fn scenario(seed: u64, duration: f64) -> (Config, Vec<Sample>) {
    let cfg = Config::default();
    let sc = draw_scenario(&cfg, seed, duration);
    let rate = 1.0 / cfg.imu_max_step;
    let n = (duration * rate).round() as usize;
    let samples = SensorSim::new(&sc.truth, sc.errors, rate, sc.noise_seed)
        .take(n)
        .collect();
    (sc.filter_cfg, samples)
}

/// A new handle from a core configuration (panics on failure).
pub fn new_handle(cfg: &Config) -> *mut EmLogIns {
    let c = EmLogInsConfig::from_core(cfg);
    let mut ins = ptr::null_mut();
    let st = unsafe { emlog_ins_new(&c, &mut ins) };
    assert_eq!(st, EmLogInsStatus::EMLOG_INS_OK);
    assert!(!ins.is_null());
    ins
}

/// One step of a handle with a sample.
pub fn step(ins: *mut EmLogIns, s: &Sample) -> EmLogInsStatus {
    unsafe {
        emlog_ins_step(
            ins,
            s.dt,
            s.gyro.as_ptr(),
            s.accel.as_ptr(),
            s.log_speed,
            s.log_valid,
        )
    }
}

/// The solution of a handle (panics on failure).
pub fn solution(ins: *const EmLogIns) -> EmLogInsSolution {
    let mut s = EmLogInsSolution {
        struct_size: std::mem::size_of::<EmLogInsSolution>() as u32,
        ..Default::default()
    };
    assert_eq!(
        unsafe { emlog_ins_solution(ins, &mut s) },
        EmLogInsStatus::EMLOG_INS_OK
    );
    s
}

/// The saved state of a handle (panics on failure).
pub fn state(ins: *const EmLogIns) -> Vec<u8> {
    let mut n = 0usize;
    assert_eq!(
        unsafe { emlog_ins_state_size(ins, &mut n) },
        EmLogInsStatus::EMLOG_INS_OK
    );
    let mut buf = vec![0u8; n];
    let mut written = 0usize;
    assert_eq!(
        unsafe { emlog_ins_save_state(ins, buf.as_mut_ptr(), buf.len(), &mut written) },
        EmLogInsStatus::EMLOG_INS_OK
    );
    assert_eq!(written, n);
    buf
}

/// The last error message of a handle.
pub fn last_error(ins: *const EmLogIns) -> String {
    let p = unsafe { emlog_ins_last_error(ins) };
    assert!(!p.is_null());
    unsafe { std::ffi::CStr::from_ptr(p) }
        .to_str()
        .unwrap()
        .to_owned()
}
