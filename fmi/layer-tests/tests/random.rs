//! The model-generic random-call driver (`fmi_test_support::random`) on the layer's own model,
//! through both C ABIs: the Accumulator declares no optional capability, so every FMU-state
//! call must be refused, and the StatesOnly flavour has FMU states without serialization.
//! Long runs: `BRAKEGROAN_ABI_RANDOM_SECONDS=60 cargo test -p fmi-layer-tests --test random`.

use fmi_layer_tests::model_description as md;
use fmi_layer_tests::{Accumulator, StatesOnly};
use fmi_test_support::random::{self, Fmi2, Fmi3};

fmi_test_support::fmi2_exports!(Exports: fmi_layer_tests::fmi2,
    guid = md::GUID, inputs = &md::group::INPUTS);

type Fmi2Accumulator = Fmi2<Exports, Accumulator>;

#[test]
fn fmi2_random_call_sequences() {
    let stats = random::seeded::<Fmi2Accumulator>("accumulator fmi2", 100, 600);
    assert!(stats.steps_ok > 0 && stats.sets_refused > 0);
    assert_eq!(
        stats.states_ok + stats.deserialized_ok,
        0,
        "no FMU states declared"
    );
}

#[test]
fn fmi3_random_call_sequences() {
    let stats = random::seeded::<Fmi3<Accumulator>>("accumulator fmi3", 100, 600);
    assert!(stats.steps_ok > 0 && stats.sets_refused > 0);
    assert_eq!(
        stats.states_ok + stats.deserialized_ok,
        0,
        "no FMU states declared"
    );
}

#[test]
fn fmi3_random_call_sequences_with_states_but_no_serialization() {
    let stats =
        random::seeded::<Fmi3<Accumulator<StatesOnly>>>("accumulator states-only fmi3", 100, 600);
    assert!(stats.steps_ok > 0 && stats.states_ok > 0);
    assert_eq!(stats.deserialized_ok, 0, "no serialization declared");
}

#[test]
fn equal_seeds_give_equal_traces() {
    random::assert_equal_traces::<Fmi2Accumulator>(None);
    random::assert_equal_traces::<Fmi3<Accumulator>>(None);
}

#[test]
fn fuzzer_bytes_drive_the_same_checks() {
    random::run_fuzzer_patterns::<Fmi2Accumulator>();
    random::run_fuzzer_patterns::<Fmi3<Accumulator>>();
}
