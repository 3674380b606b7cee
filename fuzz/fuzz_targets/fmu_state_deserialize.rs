//! `fmi2DeSerializeFMUstate` with arbitrary bytes on an instance that has run a few steps;
//! accepted states are restored with `fmi2SetFMUstate`, read and stepped; refused ones must
//! leave the instance's serialized state (and the target `fmi2FMUstate`) unchanged. See
//! `emlog_ins_fuzz_harness::fmu_state`. The corpus is seeded with valid states by `tools/fuzz`.

#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    emlog_ins_fuzz_harness::fmu_state::check_deserialize(data);
});
