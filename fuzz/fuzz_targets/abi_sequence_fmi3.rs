//! libFuzzer target: the fuzzer's bytes choose a sequence of FMI 3.0 calls on BrakeGroan, their
//! arguments and values (the model-generic driver `fmi_test_support::random`, which
//! tests/abi_random_fmi3.rs runs seeded).
#![no_main]

use brakegroan::model::BrakeGroanModel;
use fmi_test_support::random::{self, Fmi3};

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    random::run_bytes::<Fmi3<BrakeGroanModel>>(data);
});
