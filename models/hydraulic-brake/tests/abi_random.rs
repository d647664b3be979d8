//! The model-generic random-call driver (`fmi_test_support::random`) on HydraulicBrake's FMI 2.0
//! and FMI 3.0 C ABIs: up to three instances per ABI with their FMU states, every export in
//! random order with mostly sensible and often hostile arguments, and the checks listed in that
//! module after every call. Long runs: `BRAKEGROAN_ABI_RANDOM_SECONDS=600 cargo test --release
//! -p hydraulic-brake --test abi_random -- --nocapture` (the time is per test).

use fmi_test_support::random::{self, Fmi2, Fmi3};
use hydraulic_brake::model::HydraulicBrakeModel;
use hydraulic_brake::model_description as md;

fmi_test_support::fmi2_exports!(Exports: hydraulic_brake::fmi2,
    guid = md::GUID, inputs = &md::group::INPUTS);

type HydraulicBrake2 = Fmi2<Exports, HydraulicBrakeModel>;
type HydraulicBrake3 = Fmi3<HydraulicBrakeModel>;

#[test]
fn fmi2_seeded_random_call_sequences() {
    let stats = random::seeded::<HydraulicBrake2>("hydraulic-brake fmi2", 40, 600);
    assert!(stats.steps_ok > 0 && stats.deserialized_ok > 0 && stats.sets_refused > 0);
    assert_eq!(stats.nonfinite_after_step, 0);
}

#[test]
fn fmi3_seeded_random_call_sequences() {
    let stats = random::seeded::<HydraulicBrake3>("hydraulic-brake fmi3", 40, 600);
    assert!(stats.steps_ok > 0 && stats.deserialized_ok > 0 && stats.sets_refused > 0);
    assert_eq!(stats.nonfinite_after_step, 0);
}

#[test]
fn equal_seeds_give_equal_traces() {
    random::assert_equal_traces::<HydraulicBrake2>(None);
    random::assert_equal_traces::<HydraulicBrake3>(None);
}

#[test]
fn fuzzer_bytes_drive_the_same_checks() {
    random::run_fuzzer_patterns::<HydraulicBrake2>();
    random::run_fuzzer_patterns::<HydraulicBrake3>();
}
