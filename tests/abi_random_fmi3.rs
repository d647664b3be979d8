//! The model-generic random-call driver (`fmi_test_support::random`) on BrakeGroan's FMI 3.0
//! Co-Simulation C ABI: up to three instances with their FMU states, every Co-Simulation
//! function the layer exports (and the Model Exchange, Scheduled Execution, clock and
//! dependency functions it refuses), with the checks listed in that module. The FMI 2.0 ABI
//! has its own driver with BrakeGroan-specific checks (`abi_random.rs`). Long runs:
//! `BRAKEGROAN_ABI_RANDOM_SECONDS=600 cargo test --release --test abi_random_fmi3 -- --nocapture`.

use brakegroan::model::BrakeGroanModel;
use fmi_test_support::random::{self, Fmi3};

#[path = "common/pieces.rs"]
mod pieces;

type BrakeGroan3 = Fmi3<BrakeGroanModel>;

/// The settable Reals are the 3 inputs, then the 15 parameters the solver's work depends on.
fn too_long(settable: &[f64], h: f64, repeat: usize) -> bool {
    pieces::too_long(&settable[3..18], h, repeat)
}

#[test]
fn seeded_random_call_sequences() {
    let stats = random::seeded_with::<BrakeGroan3>("brakegroan fmi3", 25, 600, Some(too_long));
    assert!(stats.steps_ok > 0 && stats.deserialized_ok > 0 && stats.sets_refused > 0);
    // BrakeGroan refuses a step whose end is not finite: every OK step can be read.
    assert_eq!(stats.nonfinite_after_step, 0);
}

#[test]
fn equal_seeds_give_equal_traces() {
    random::assert_equal_traces::<BrakeGroan3>(Some(too_long));
}

#[test]
fn fuzzer_bytes_drive_the_same_checks() {
    random::run_fuzzer_patterns::<BrakeGroan3>();
}
