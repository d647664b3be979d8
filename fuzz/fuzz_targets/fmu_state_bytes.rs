//! libFuzzer target: FMU-state bytes into fmi2DeSerializeFMUstate, then fmi2SetFMUstate and
//! stepping from what was accepted (see `run_state_bytes` in tests/abi_random.rs).
#![no_main]

#[path = "../../tests/abi_random.rs"]
mod abi_random;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    abi_random::run_state_bytes(data);
});
