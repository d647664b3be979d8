//! libFuzzer target: the fuzzer's bytes choose a sequence of FMI 2.0 calls, their arguments and
//! values (see tests/abi_random.rs, the same driver and checks that CI runs seeded).
#![no_main]

#[path = "../../tests/abi_random.rs"]
mod abi_random;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    abi_random::run_bytes(data);
});
