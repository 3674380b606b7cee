//! Arbitrary FMI 2.0 call sequences on one instance (an opcode byte and its arguments per
//! call; `emlog_ins_fuzz_harness::sequence`): no crash, every status an `fmi2Status`, refused calls
//! change nothing, every logged message well-formed.

#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    emlog_ins_fuzz_harness::sequence::run(data);
});
