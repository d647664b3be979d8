//! libFuzzer target: the fuzzer's bytes choose a sequence of FMI 3.0 calls on HydraulicBrake
//! (the model-generic driver `fmi_test_support::random`, which
//! models/hydraulic-brake/tests/abi_random.rs runs seeded).
#![no_main]

use fmi_test_support::random::{self, Fmi3};
use hydraulic_brake::model::HydraulicBrakeModel;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    random::run_bytes::<Fmi3<HydraulicBrakeModel>>(data);
});
