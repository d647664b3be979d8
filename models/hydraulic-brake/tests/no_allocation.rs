//! No heap allocation per HydraulicBrake step in steady state, counted by a global allocator
//! (as tests/no_allocation.rs does for BrakeGroan): pedal applications and releases through the
//! C ABI, the pedal force set before and every output read after each step, once to warm up and
//! then while this thread's allocations are counted. The pedal passes the response force, the
//! booster's run-out and zero (where each step is cut), ramps and holds. FMI 2.0 through the
//! exports (with input derivatives), FMI 3.0 through the layer's generic functions for the model.

#![allow(clippy::missing_safety_doc)]

use fmi_layer::fmi3 as f3;
use fmi_test_support::alloc::{self, allocations_in};
use fmi_test_support::fmi2::OK;
use fmi_test_support::fmi3::Fmu3;
use hydraulic_brake::fmi2 as fmi;
use hydraulic_brake::model::HydraulicBrakeModel;
use hydraulic_brake::model_description as md;
use md::group::REAL_OUTPUTS as OUTPUTS;
use md::vr;

fmi_test_support::fmi2_exports!(HydraulicBrakeFmu: hydraulic_brake::fmi2,
    guid = md::GUID, inputs = &md::group::INPUTS);

/// One HydraulicBrake instance as the tests' importer holds it.
type Fmu = fmi_test_support::fmi2::Fmu<HydraulicBrakeFmu>;

#[global_allocator]
static GLOBAL: alloc::Counting = alloc::Counting;

/// Communication step (s).
const H: f64 = 1e-3;
/// Steps of one pedal cycle: 0.6 s.
const CYCLE: u32 = 600;

/// The pedal force (N) and its derivative (N/s) at step `k`: within a 0.6 s cycle, 0.1 s
/// released, a 0.2 s ramp to 320 N (past the response force of 20 N and run-out at 270 N),
/// 0.1 s held, a 0.1 s ramp down to 25 N, then a fast release that reaches 0 N within a step.
fn pedal(k: u32) -> (f64, f64) {
    let t = f64::from(k % CYCLE) * H;
    let ramp = |t0: f64, f0: f64, t1: f64, f1: f64| {
        let slope = (f1 - f0) / (t1 - t0);
        (f0 + slope * (t - t0), slope)
    };
    match t {
        t if t < 0.1 - 1e-9 => (0.0, 0.0),
        t if t < 0.3 - 1e-9 => ramp(0.1, 0.0, 0.3, 320.0),
        t if t < 0.4 - 1e-9 => (320.0, 0.0),
        t if t < 0.5 - 1e-9 => ramp(0.4, 320.0, 0.5, 25.0),
        // 25 N falling at 4000 N/s: zero after 6.25 ms, within the 7th step.
        _ => (ramp(0.5, 25.0, 0.55, -175.0).0.max(0.0), -4000.0),
    }
}

/// Runs `step` (pedal set, step taken, outputs read, for step number `k`) over one pedal cycle
/// to warm up, then three more while counting allocations: none, and the pads clamped and were
/// released again.
fn assert_steady_state_allocates_nothing(mut step: impl FnMut(u32, &mut [f64; OUTPUTS.len()])) {
    let mut outputs = [f64::NAN; OUTPUTS.len()];
    for k in 0..CYCLE {
        step(k, &mut outputs);
    }
    let mut largest = 0.0_f64;
    let allocations = allocations_in(|| {
        for k in CYCLE..4 * CYCLE {
            step(k, &mut outputs);
            largest = largest.max(outputs[2]);
        }
    });
    assert!(outputs.iter().all(|v| v.is_finite()), "{outputs:?}");
    // Some kN of pad force at 320 N of pedal, and none once released.
    assert!(largest > 5000.0, "{largest}");
    assert_eq!(outputs[2], 0.0, "released: {outputs:?}");
    assert_eq!(
        allocations,
        0,
        "{allocations} heap allocations in {} steps",
        3 * CYCLE
    );
}

#[test]
fn fmi2_steady_state_steps_do_not_allocate() {
    let fmu = Fmu::running([0.0]);
    assert_steady_state_allocates_nothing(|k, outputs| unsafe {
        let (force, slope) = pedal(k);
        assert_eq!(fmi::fmi2SetReal(fmu.c, &vr::PEDAL_FORCE, 1, &force), OK);
        if slope != 0.0 {
            let order = 1;
            assert_eq!(
                fmi::fmi2SetRealInputDerivatives(fmu.c, &vr::PEDAL_FORCE, 1, &order, &slope),
                OK
            );
        }
        assert_eq!(fmi::fmi2DoStep(fmu.c, f64::from(k) * H, H, 1), OK);
        let status = fmi::fmi2GetReal(fmu.c, OUTPUTS.as_ptr(), OUTPUTS.len(), outputs.as_mut_ptr());
        assert_eq!(status, OK);
    });
}

#[test]
fn fmi3_steady_state_steps_do_not_allocate() {
    type M = HydraulicBrakeModel;
    // FMI 3.0 has no input derivatives: the pedal force is held over each step.
    let fmu = Fmu3::<M>::running(&[0.0], false, None);
    assert_steady_state_allocates_nothing(|k, outputs| unsafe {
        let force = pedal(k).0;
        assert_eq!(
            f3::fmi3SetFloat64::<M>(fmu.c, &vr::PEDAL_FORCE, 1, &force, 1),
            OK
        );
        let (mut event, mut terminate, mut early, mut last) = (0u8, 0u8, 0u8, f64::NAN);
        let t = f64::from(k) * H;
        let status = f3::fmi3DoStep::<M>(
            fmu.c,
            t,
            H,
            1,
            &mut event,
            &mut terminate,
            &mut early,
            &mut last,
        );
        assert_eq!((status, terminate, early), (OK, 0, 0));
        let n = OUTPUTS.len();
        let status = f3::fmi3GetFloat64::<M>(fmu.c, OUTPUTS.as_ptr(), n, outputs.as_mut_ptr(), n);
        assert_eq!(status, OK);
    });
}

#[test]
fn the_counter_sees_an_allocating_call() {
    // A call that allocates for certain: the serialized FMU state is a fresh Vec.
    let fmu = Fmu::running([100.0]);
    let n = allocations_in(|| {
        std::hint::black_box(fmu.serialized());
    });
    assert!(n > 0, "{n}");
}
