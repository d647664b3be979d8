//! Switching cases on small hand-checked states, and the independence of results from the
//! communication step.

use super::*;
use crate::physics::{slip_velocity, sticking_torque};

const AT: Parameters = Parameters::AUTOMATIC;
const LOAD: f64 = 76.8;

fn at_rest(normal_force: f64) -> (Integrator, Loads) {
    let loads = Loads {
        normal_force,
        drive_torque: LOAD,
        slope_torque: 0.0,
    };
    (Integrator::at_equilibrium(&AT, &loads), loads)
}

fn run(integrator: &mut Integrator, ramp: &LoadRamp, h: f64) -> Vec<Switch> {
    let mut switches = Vec::new();
    integrator.step(ramp, h, &mut |s| switches.push(s)).unwrap();
    switches
}

/// The slip line: the force at which rb mu_s Fn equals the static load.
fn slip_line() -> f64 {
    physics::slip_line(&AT, LOAD, 0.0)
}

#[test]
fn a_brake_above_the_slip_line_holds_the_static_equilibrium() {
    let (mut integrator, loads) = at_rest(slip_line() * 1.01);
    let start = *integrator.state();
    let switches = run(&mut integrator, &LoadRamp::constant(loads), 0.5);
    assert!(switches.is_empty(), "{switches:?}");
    assert_eq!(integrator.contact(), Contact::Sticking);
    for i in 0..STATES {
        assert!(
            (integrator.state()[i] - start[i]).abs() < 1e-12,
            "{:?}",
            integrator.state()
        );
    }
}

#[test]
fn stick_to_slip_at_the_start_of_a_step_when_the_force_drops_below_the_slip_line() {
    let (mut integrator, mut loads) = at_rest(slip_line() + 10.0);
    run(&mut integrator, &LoadRamp::constant(loads), 1e-3);
    loads.normal_force = slip_line() - 10.0;
    let switches = run(&mut integrator, &LoadRamp::constant(loads), 1e-3);
    assert_eq!(switches[0].offset, 0.0);
    assert_eq!(switches[0].kind, SwitchKind::Breakaway(Direction::Forward));
    // At rest the pad carries the whole static load (Eq. 8).
    assert!((switches[0].torque - LOAD).abs() < 1e-9);
}

#[test]
fn stick_to_slip_inside_a_step_at_the_instant_a_ramped_force_crosses_the_slip_line() {
    // At rest the shear torque stays 76.8 N.m, so the breakaway is where rb mu_s Fn(t) = 76.8:
    // with Fn = slip_line + 5 - 1000 t that is t = 5 ms exactly.
    let (mut integrator, loads) = at_rest(slip_line() + 5.0);
    let ramp = LoadRamp {
        start: loads,
        slope: Loads {
            normal_force: -1000.0,
            ..Loads::default()
        },
    };
    let switches = run(&mut integrator, &ramp, 0.01);
    let first = switches[0];
    assert_eq!(first.kind, SwitchKind::Breakaway(Direction::Forward));
    assert!((first.offset - 5e-3).abs() < 1e-12, "{}", first.offset);
}

#[test]
fn slip_to_stick_where_the_slip_velocity_reaches_zero() {
    let (mut integrator, mut loads) = at_rest(slip_line());
    loads.normal_force = slip_line() - 30.0;
    let ramp = LoadRamp::constant(loads);
    integrator.resolve_contact(&loads, &mut |_| {});
    assert_eq!(integrator.contact(), Contact::Slipping(Direction::Forward));
    let before = *integrator.motion();
    let switches = run(&mut integrator, &ramp, 0.02);
    let stick = switches
        .iter()
        .find(|s| s.kind == SwitchKind::Stick)
        .expect("the slip ends in a stick");
    assert!(stick.torque.abs() <= stick.breakaway_torque);
    // Independent check with the matrix exponential (not the Taylor series that located it):
    // slip velocity is zero at the instant and positive a nanosecond before.
    let system = physics::slipping_system(&AT);
    let friction = AT.rb * AT.mu_k * loads.normal_force;
    let v = SVector::from([LOAD, 0.0, friction]);
    let at = |t: f64| Propagator::new(&system, t).apply(&before.state, &v, &SVector::zeros());
    assert!(
        slip_velocity(&at(stick.offset)).abs() < 1e-12,
        "{}",
        slip_velocity(&at(stick.offset))
    );
    assert!(slip_velocity(&at(stick.offset - 1e-9)) > 0.0);
    // No zero crossing between the breakaway and this stick: sampled on a fine grid.
    for k in 1..1000 {
        let t = stick.offset * k as f64 / 1000.0;
        assert!(
            slip_velocity(&at(t)) > 0.0,
            "crossing before the located one at {t}"
        );
    }
}

#[test]
fn slip_reverses_when_the_brake_cannot_hold_at_zero_slip() {
    // Slipping backward under a 76.8 N.m forward load, with a breakaway torque of only 20 N.m:
    // when the slip velocity comes back to zero the pad cannot hold, and slip goes forward.
    let (mut integrator, mut loads) = at_rest(slip_line());
    loads.normal_force = 20.0 / (AT.rb * AT.mu_s);
    let mut motion = *integrator.motion();
    motion.state[index::ROTOR_SPEED] = -0.05;
    motion.contact = Contact::Slipping(Direction::Backward);
    integrator.set_motion(motion);
    let switches = run(&mut integrator, &LoadRamp::constant(loads), 0.01);
    let first = switches[0];
    assert_eq!(
        first.kind,
        SwitchKind::Reversal(Direction::Forward),
        "{switches:?}"
    );
    assert!(first.torque > first.breakaway_torque);
    assert_eq!(
        integrator.transitions() as usize,
        switches
            .iter()
            .filter(|s| !matches!(s.kind, SwitchKind::Reversal(_)))
            .count()
    );
}

#[test]
fn lifted_pads_mean_no_friction() {
    // A force ramp that goes negative mid-step: from then on nothing holds the rotor.
    let (mut integrator, loads) = at_rest(slip_line() * 2.0);
    let ramp = LoadRamp {
        start: loads,
        slope: Loads {
            normal_force: -loads.normal_force / 0.004,
            ..Loads::default()
        },
    };
    let switches = run(&mut integrator, &ramp, 0.01);
    // Breakaway where rb mu_s Fn(t) falls to the static load: Fn(t) = slip line at t = 2 ms.
    assert_eq!(switches[0].kind, SwitchKind::Breakaway(Direction::Forward));
    assert!((switches[0].offset - 0.002).abs() < 1e-12, "{switches:?}");
    // After lift-off at 4 ms nothing can stick: zero slip only reverses.
    for s in switches.iter().filter(|s| s.offset > 0.004) {
        assert!(matches!(s.kind, SwitchKind::Reversal(_)), "{switches:?}");
        assert_eq!(s.breakaway_torque, 0.0);
    }
    let (_, friction) = integrator.accelerations_and_friction(&ramp.at(0.01));
    assert_eq!(friction, 0.0);
}

/// The AT paper scenario (notes) with the force held over each step of `h`, sampled every
/// `sample` seconds up to `end`.
fn paper_run(h: f64, sample: f64, end: f64) -> Vec<(State, Contact, u64)> {
    let force = |t: f64| slip_line() + 15.0 - 30.0 * (t / 0.4).tanh();
    let (mut integrator, _) = at_rest(force(0.0));
    let per_sample = (sample / h).round() as usize;
    let mut samples = Vec::new();
    let mut k = 0usize;
    while samples.len() < (end / sample).round() as usize {
        // Held inputs change only at the coarsest grid's points, so every h sees the same.
        let t_held = ((k / per_sample) * per_sample) as f64 * h;
        let loads = Loads {
            normal_force: force(t_held),
            drive_torque: LOAD,
            slope_torque: 0.0,
        };
        integrator
            .step(&LoadRamp::constant(loads), h, &mut |_| {})
            .unwrap();
        k += 1;
        if k.is_multiple_of(per_sample) {
            let m = integrator.motion();
            samples.push((m.state, m.contact, m.transitions));
        }
    }
    samples
}

#[test]
fn results_do_not_depend_on_the_communication_step() {
    let coarse = paper_run(1e-2, 1e-2, 1.0);
    for h in [1e-3, 1e-4] {
        let fine = paper_run(h, 1e-2, 1.0);
        for (a, b) in coarse.iter().zip(&fine) {
            assert!(
                (slip_velocity(&a.0) - slip_velocity(&b.0)).abs() < 1e-9,
                "h = {h}"
            );
            assert_eq!(a.1, b.1);
            assert_eq!(a.2, b.2);
        }
    }
    assert!(coarse.last().unwrap().2 > 40, "the groan develops");
}

#[test]
fn sticking_keeps_rotor_and_brake_together() {
    let (mut integrator, loads) = at_rest(slip_line() + 15.0);
    let mut motion = *integrator.motion();
    motion.state[index::DRIVE_SPEED] = 0.2;
    integrator.set_motion(motion);
    run(&mut integrator, &LoadRamp::constant(loads), 0.05);
    if integrator.contact() == Contact::Sticking {
        let x = integrator.state();
        assert_eq!(x[index::ROTOR_SPEED], x[index::BRAKE_SPEED]);
        assert!(sticking_torque(&AT, x).abs() <= AT.rb * AT.mu_s * loads.normal_force);
    }
}
