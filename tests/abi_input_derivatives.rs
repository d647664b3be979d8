//! How long an input derivative holds, through BrakeGroan's FMI 2.0 C ABI (the rule and its
//! source: docs/robustness.md, "Input derivatives"): until the
//! input or its derivative is set again; a new value of the input starts with no derivative.

mod common;

use common::*;

fn set_slope(fmu: &Fmu, slope: f64) {
    let (order, value) = ([1], [slope]);
    let vr = md::vr::BRAKE_NORMAL_FORCE;
    fmu.ok(unsafe {
        fmi::fmi2SetRealInputDerivatives(fmu.c, &vr, 1, order.as_ptr(), value.as_ptr())
    });
}

fn force(fmu: &Fmu) -> f64 {
    fmu.get(&[md::vr::BRAKE_NORMAL_FORCE])[0]
}

#[test]
fn a_derivative_holds_until_the_input_is_set_again() {
    let start = 3000.0;
    let fmu = Fmu::running([start, 76.8, 0.0]);
    set_slope(&fmu, -1000.0);
    fmu.ok(fmu.step(0.0, 1e-3));
    assert!(
        (force(&fmu) - (start - 1.0)).abs() < 1e-9,
        "{}",
        force(&fmu)
    );
    fmu.ok(fmu.step(1e-3, 1e-3));
    assert!(
        (force(&fmu) - (start - 2.0)).abs() < 1e-9,
        "{}",
        force(&fmu)
    );
    fmu.ok(fmu.set(&[md::vr::BRAKE_NORMAL_FORCE], &[2500.0]));
    fmu.ok(fmu.step(2e-3, 1e-3));
    fmu.ok(fmu.step(3e-3, 1e-3));
    assert_eq!(force(&fmu), 2500.0);
}

/// An FMU state holds the derivatives with the values (FMI 2.0 section 2.1.8: the state is
/// everything the FMU needs to go on). A derivative that comes back with a state holds and
/// ends like one that was set: with the next value of its input.
#[test]
fn a_derivative_restored_with_a_state_ends_with_the_next_value() {
    let start = 3000.0;
    let fmu = Fmu::running([start, 76.8, 0.0]);
    set_slope(&fmu, -1000.0);
    let mut state = std::ptr::null_mut();
    fmu.ok(unsafe { fmi::fmi2GetFMUstate(fmu.c, &mut state) });
    // The derivative ended by a new value, then brought back by the state.
    fmu.ok(fmu.set(&[md::vr::BRAKE_NORMAL_FORCE], &[start]));
    fmu.ok(unsafe { fmi::fmi2SetFMUstate(fmu.c, state) });
    fmu.ok(fmu.step(0.0, 1e-3));
    assert!(
        (force(&fmu) - (start - 1.0)).abs() < 1e-9,
        "{}",
        force(&fmu)
    );
    // A new value ends it again: the force stays at that value.
    fmu.ok(fmu.set(&[md::vr::BRAKE_NORMAL_FORCE], &[2500.0]));
    fmu.ok(fmu.step(1e-3, 1e-3));
    assert_eq!(force(&fmu), 2500.0);
    fmu.ok(unsafe { fmi::fmi2FreeFMUstate(fmu.c, &mut state) });
}
