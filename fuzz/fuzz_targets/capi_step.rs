//! `emlog_ins_step` of the C ABI with arbitrary doubles (raw f64 bits: NaN, infinities,
//! subnormals, huge values) and, driven by a flag byte, NULL pointers. After every call: a
//! refused call left the saved state bytes unchanged and set a message; an accepted one left
//! every field of the solution finite. Input layout: see
//! `emlog_ins_fuzz_harness::capi_step::run_steps`.

#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    emlog_ins_fuzz_harness::capi_step::run_steps(data);
});
