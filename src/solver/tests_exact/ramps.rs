//! Loads that ramp over a communication step (first-order input derivatives): ramped torques
//! while sticking and slipping, a breakaway during a torque ramp, and a brake force ramped
//! through zero inside a step (the pads lifting and coming back: a kink of the friction law).

use super::reference::{Exact, Linear, assert_close, integrator_at};
use crate::physics::{
    BREAKAWAY_TOLERANCE, Contact, Direction, Loads, Parameters, State, static_equilibrium,
};
use crate::solver::{Integrator, LoadRamp, Switch, SwitchKind};

const AT: Parameters = Parameters::AUTOMATIC;
const H: f64 = 0.01;

fn ramped(integrator: &mut Integrator, ramp: &LoadRamp) -> Vec<Switch> {
    let mut switches = Vec::new();
    integrator.step(ramp, H, &mut |s| switches.push(s)).unwrap();
    switches
}

fn slipping_at(state: State, loads: &Loads) -> Integrator {
    integrator_at(state, Contact::Slipping(Direction::Forward), loads)
}

const RAMPED_DRIVE: Linear = Linear {
    start: 76.8,
    slope: 900.0,
};
const RAMPED_SLOPE: Linear = Linear {
    start: 0.0,
    slope: -400.0,
};

/// The loads at the step start and their rates: 76.8 N.m rising by 900 N.m/s, the slope torque
/// falling by 400 N.m/s.
fn torque_ramp(normal_force: f64, force_rate: f64) -> LoadRamp {
    LoadRamp {
        start: Loads {
            normal_force,
            drive_torque: 76.8,
            slope_torque: 0.0,
        },
        slope: Loads {
            normal_force: force_rate,
            drive_torque: 900.0,
            slope_torque: -400.0,
        },
    }
}

#[test]
fn ramped_torques_while_sticking_follow_the_exact_solution() {
    let ramp = torque_ramp(5000.0, 0.0);
    let x0 = static_equilibrium(&AT, 76.8, 0.0);
    let mut integrator = Integrator::at_equilibrium(&AT, &ramp.start);
    let exact = Exact::sticking(&AT, &x0, RAMPED_DRIVE, RAMPED_SLOPE);
    let torque = exact.sticking_torque(&AT);
    assert!(exact.below(&torque, AT.rb * AT.mu_s * 5000.0, 0.0, H, 200));
    assert!(ramped(&mut integrator, &ramp).is_empty());
    assert_eq!(integrator.contact(), Contact::Sticking);
    // The ramp moved the state: 9 N.m more drive torque by the end.
    let held = Exact::sticking(&AT, &x0, Linear::constant(76.8), Linear::default());
    assert!((held.state(H)[0] - exact.state(H)[0]).abs() > 1e-5);
    assert_close(integrator.state(), &exact.state(H), 1e-11);
}

#[test]
fn a_stick_breaks_where_the_ramped_torques_lift_the_shear_torque_over_the_limit() {
    let limit = 76.83;
    let ramp = torque_ramp(limit / (AT.rb * AT.mu_s), 0.0);
    let x0 = static_equilibrium(&AT, 76.8, 0.0);
    let mut integrator = Integrator::at_equilibrium(&AT, &ramp.start);
    let exact = Exact::sticking(&AT, &x0, RAMPED_DRIVE, RAMPED_SLOPE);
    let torque = exact.sticking_torque(&AT);
    let entry = exact
        // The switching rule's threshold: rb mu_s Fn (1 + BREAKAWAY_TOLERANCE).
        .first_reaching(&torque, limit * (1.0 + BREAKAWAY_TOLERANCE), 0.0, H)
        .expect("it breaks in the step");
    let switches = ramped(&mut integrator, &ramp);
    let first = switches[0];
    assert_eq!(first.kind, SwitchKind::Breakaway(Direction::Forward));
    assert!(
        (first.offset - entry).abs() < 1e-12,
        "{} vs {entry}",
        first.offset
    );
    assert!((first.breakaway_torque - limit).abs() < 1e-9);
}

#[test]
fn ramped_torques_while_slipping_follow_the_exact_solution() {
    let ramp = torque_ramp(800.0, 0.0);
    let mut x0 = static_equilibrium(&AT, 76.8, 0.0);
    for i in [4, 5, 7] {
        x0[i] = 1.0;
    }
    let exact = Exact::slipping(
        &AT,
        &x0,
        1.0,
        Linear::constant(800.0),
        RAMPED_DRIVE,
        RAMPED_SLOPE,
    );
    assert!(exact.below(&-exact.slip_velocity(), 0.0, 0.0, H, 400));
    let mut integrator = slipping_at(x0, &ramp.start);
    assert!(ramped(&mut integrator, &ramp).is_empty());
    assert_close(integrator.state(), &exact.state(H), 1e-11);
    // The friction torque the accelerations see at the end is the kinetic one of Fn.
    let (_, friction) = integrator.accelerations_and_friction(&ramp.at(H));
    assert_eq!(friction, AT.rb * AT.mu_k * 800.0);
    let end = ramp.at(H);
    assert!((end.drive_torque - 85.8).abs() < 1e-12 && (end.slope_torque + 4.0).abs() < 1e-12);
}

/// Slipping forward at 1 rad/s with the brake force ramping from `start` by `rate` over the
/// step: the exact solution with friction from the force while it is positive and none while
/// it is not, split at the sign change.
fn through_zero(start: f64, rate: f64) -> (Integrator, LoadRamp, State) {
    let ramp = LoadRamp {
        start: Loads {
            normal_force: start,
            drive_torque: 76.8,
            slope_torque: 0.0,
        },
        slope: Loads {
            normal_force: rate,
            ..Loads::default()
        },
    };
    let mut x0 = static_equilibrium(&AT, 76.8, 0.0);
    for i in [4, 5, 7] {
        x0[i] = 1.0;
    }
    let zero = -start / rate;
    assert!(zero > 0.0 && zero < H);
    let drive = Linear::constant(76.8);
    let piece =
        |x: &State, force: Linear| Exact::slipping(&AT, x, 1.0, force, drive, Linear::default());
    let (first, second) = if start > 0.0 {
        (Linear { start, slope: rate }, Linear::default())
    } else {
        (
            Linear::default(),
            Linear {
                start: 0.0,
                slope: rate,
            },
        )
    };
    let before = piece(&x0, first);
    assert!(before.below(&-before.slip_velocity(), 0.0, 0.0, zero, 200));
    let middle = before.state(zero);
    let after = piece(&middle, second);
    assert!(after.below(&-after.slip_velocity(), 0.0, 0.0, H - zero, 200));
    (slipping_at(x0, &ramp.start), ramp, after.state(H - zero))
}

#[test]
fn a_brake_force_ramped_through_zero_lifts_the_pads_inside_the_step() {
    // 400 N falling by 1e5 N/s: zero at 4 ms, inside the fifth internal piece.
    let (mut integrator, ramp, expected) = through_zero(400.0, -1e5);
    assert!(ramped(&mut integrator, &ramp).is_empty());
    assert_close(integrator.state(), &expected, 1e-11);
    let (_, friction) = integrator.accelerations_and_friction(&ramp.at(H));
    assert_eq!(friction, 0.0);
}

#[test]
fn a_brake_force_ramped_up_through_zero_closes_the_pads_inside_the_step() {
    // -300 N rising by 1e5 N/s: the pads touch at 3 ms and press to 700 N.
    let (mut integrator, ramp, expected) = through_zero(-300.0, 1e5);
    assert!(ramped(&mut integrator, &ramp).is_empty());
    assert_close(integrator.state(), &expected, 1e-11);
    let (_, friction) = integrator.accelerations_and_friction(&ramp.at(H));
    assert!(
        (friction - AT.rb * AT.mu_k * 700.0).abs() < 1e-9,
        "{friction}"
    );
}
