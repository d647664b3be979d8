//! libFuzzer target: the fuzzer's bytes choose a sequence of FMI 2.0 calls on HydraulicBrake
//! (the model-generic driver `fmi_test_support::random`, which
//! models/hydraulic-brake/tests/abi_random.rs runs seeded).
#![no_main]

use fmi_test_support::random::{self, Fmi2};
use hydraulic_brake::model::HydraulicBrakeModel;
use hydraulic_brake::model_description as md;

fmi_test_support::fmi2_exports!(Exports: hydraulic_brake::fmi2,
    guid = md::GUID, inputs = &md::group::INPUTS);

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    random::run_bytes::<Fmi2<Exports, HydraulicBrakeModel>>(data);
});
