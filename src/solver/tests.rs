//! Switching cases on small hand-checked states, and the independence of results from the
//! communication step.

use super::*;
use crate::physics::{
    self, Contact, Direction, Loads, Parameters, STATES, State, index, slip_velocity,
    sticking_torque,
};
use nalgebra::SVector;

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

/// `loads` with the brake force falling at 1000 N/s over the step.
fn force_falling_at_1000_n_per_s(loads: Loads) -> LoadRamp {
    LoadRamp {
        start: loads,
        slope: Loads {
            normal_force: -1000.0,
            ..Loads::default()
        },
    }
}

#[test]
fn stick_to_slip_inside_a_step_at_the_instant_a_ramped_force_crosses_the_slip_line() {
    // At rest the shear torque stays 76.8 N.m, so the breakaway is where rb mu_s Fn(t) = 76.8:
    // with Fn = slip_line + 5 - 1000 t that is t = 5 ms exactly.
    let (mut integrator, loads) = at_rest(slip_line() + 5.0);
    let ramp = force_falling_at_1000_n_per_s(loads);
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

/// Steps `integrator` to `end` at `h` under constant `loads`, collecting the switches and the
/// state at every multiple of `sample`.
fn run_sampled(
    integrator: &mut Integrator,
    loads: &Loads,
    h: f64,
    sample: f64,
    end: f64,
) -> (Vec<Switch>, Vec<State>) {
    let per_sample = (sample / h).round() as usize;
    let steps = (end / h).round() as usize;
    let mut switches = Vec::new();
    let mut samples = Vec::new();
    for k in 1..=steps {
        let t = (k - 1) as f64 * h;
        integrator
            .step(&LoadRamp::constant(*loads), h, &mut |mut s| {
                s.offset += t;
                switches.push(s)
            })
            .unwrap_or_else(|e| panic!("h = {h}, step {k}: {e}"));
        if k.is_multiple_of(per_sample) {
            samples.push(*integrator.state());
        }
    }
    (switches, samples)
}

const STEP_SIZES: [f64; 4] = [1e-2, 1e-3, 1e-4, 1.0];

#[test]
fn zero_loads_stay_at_rest_at_every_step_size() {
    // No force, no torque: zero torque against a zero limit holds (breakaway needs the torque to
    // exceed the limit), and the rest state is exactly zero.
    for force in [0.0, -0.0, -5.0] {
        let loads = Loads {
            normal_force: force,
            ..Loads::default()
        };
        for h in STEP_SIZES {
            let mut integrator = Integrator::at_equilibrium(&AT, &loads);
            integrator.resolve_contact(&loads, &mut |s| panic!("{s:?}"));
            let (switches, _) = run_sampled(&mut integrator, &loads, h, h, 2.0);
            assert!(switches.is_empty(), "Fn = {force}, h = {h}: {switches:?}");
            assert_eq!(integrator.contact(), Contact::Sticking);
            assert_eq!(*integrator.state(), State::zeros(), "Fn = {force}, h = {h}");
        }
    }
}

#[test]
fn releasing_the_brake_at_rest_with_zero_torques_stays_at_rest() {
    for h in STEP_SIZES {
        let mut loads = Loads {
            normal_force: 1000.0,
            ..Loads::default()
        };
        let mut integrator = Integrator::at_equilibrium(&AT, &loads);
        run_sampled(&mut integrator, &loads, h, h, 1.0);
        for force in [0.0, -0.0, -100.0] {
            loads.normal_force = force;
            integrator.resolve_contact(&loads, &mut |s| panic!("{s:?}"));
            let (switches, _) = run_sampled(&mut integrator, &loads, h, h, 1.0);
            assert!(switches.is_empty(), "h = {h}: {switches:?}");
            assert_eq!(*integrator.state(), State::zeros());
        }
    }
}

#[test]
fn a_released_driveline_coasts_down_freely() {
    // Pads lifted, no torques, the rotor spinning: no friction whatever the contact says, so the
    // motion is the slipping system's free response, exp(A t) x0 (matrix exponential), and the
    // only switches are reversals at zero slip.
    let loads = Loads {
        normal_force: -0.0,
        ..Loads::default()
    };
    let system = physics::slipping_system(&AT);
    for h in [1e-2, 1e-3, 1e-4] {
        let mut integrator = Integrator::at_equilibrium(&AT, &loads);
        let mut motion = *integrator.motion();
        motion.state[index::ROTOR_SPEED] = 0.3;
        motion.state[index::BRAKE_SPEED] = -0.1;
        motion.contact = Contact::Slipping(Direction::Forward);
        let start = motion.state;
        integrator.set_motion(motion);
        let (switches, samples) = run_sampled(&mut integrator, &loads, h, 0.05, 1.0);
        assert!(
            switches
                .iter()
                .all(|s| matches!(s.kind, SwitchKind::Reversal(_))),
            "h = {h}: {switches:?}"
        );
        for (k, x) in samples.iter().enumerate() {
            let t = (k + 1) as f64 * 0.05;
            let free =
                Propagator::new(&system, t).apply(&start, &SVector::zeros(), &SVector::zeros());
            assert!((x - free).amax() < 1e-12, "h = {h}, t = {t}: {x} vs {free}");
        }
    }
}

#[test]
fn a_force_exactly_on_the_slip_line_holds_at_every_step_size() {
    // rb mu_s Fn equals the static load to rounding: the exact law holds (breakaway needs the
    // torque to exceed the limit), however the sticking state's rounding drifts.
    let (_, loads) = at_rest(slip_line());
    for h in [1e-2, 1e-3, 1e-4] {
        let mut integrator = Integrator::at_equilibrium(&AT, &loads);
        integrator.resolve_contact(&loads, &mut |s| panic!("{s:?}"));
        let (switches, _) = run_sampled(&mut integrator, &loads, h, h, 2.0);
        assert!(switches.is_empty(), "h = {h}: {switches:?}");
        assert_eq!(integrator.contact(), Contact::Sticking);
        assert!(integrator.holds(&loads));
    }
}

fn equal_coefficients() -> Parameters {
    Parameters {
        mu_s: 0.4,
        mu_k: 0.4,
        ..AT
    }
}

/// First `t` in `(0, end]` where `f` turns positive, on a grid of `n` points then bisected.
fn first_positive(f: impl Fn(f64) -> f64, end: f64, n: usize) -> f64 {
    let k = (1..=n)
        .find(|&k| f(end * k as f64 / n as f64) > 0.0)
        .expect("a crossing");
    let (mut low, mut high) = (end * (k - 1) as f64 / n as f64, end * k as f64 / n as f64);
    for _ in 0..60 {
        let mid = 0.5 * (low + high);
        if f(mid) > 0.0 { high = mid } else { low = mid }
    }
    high
}

#[test]
fn equal_coefficients_are_the_plain_coulomb_law_at_every_step_size() {
    // mu_s = mu_k = 0.4 with the default brake force (below the slip line of 1600 N): slip at
    // once, stick, and breakaway where the shear torque reaches rb mu Fn again, where slip
    // departs tangentially. This chattered at h = 1e-4 (t = 0.0631 s) and with Fn = 1000 N at
    // h = 1e-3.
    let p = equal_coefficients();
    for force in [1081.6666666666667, 1000.0] {
        let loads = Loads {
            normal_force: force,
            drive_torque: LOAD,
            slope_torque: 0.0,
        };
        let runs: Vec<_> = [1e-2, 1e-3, 1e-4]
            .into_iter()
            .map(|h| {
                let mut integrator = Integrator::at_equilibrium(&p, &loads);
                let mut switches = Vec::new();
                integrator.resolve_contact(&loads, &mut |s| switches.push(s));
                let (more, samples) = run_sampled(&mut integrator, &loads, h, 1e-2, 1.0);
                switches.extend(more);
                (switches, samples)
            })
            .collect();
        let (switches, samples) = &runs[0];
        for (other, other_samples) in &runs[1..] {
            assert_eq!(other.len(), switches.len(), "Fn = {force}");
            for (a, b) in switches.iter().zip(other) {
                assert_eq!(a.kind, b.kind);
                assert!((a.offset - b.offset).abs() < 1e-12, "{a:?} vs {b:?}");
            }
            for (a, b) in samples.iter().zip(other_samples) {
                assert!((a - b).amax() < 1e-9, "Fn = {force}: {a} vs {b}");
            }
        }
        // The first slip and stick, independently: the slipping and sticking systems'
        // matrix exponentials and bisection on their event functions.
        let kinds: Vec<_> = switches.iter().map(|s| s.kind).collect();
        assert_eq!(
            kinds[..3],
            [
                SwitchKind::Breakaway(Direction::Forward),
                SwitchKind::Stick,
                SwitchKind::Breakaway(Direction::Forward)
            ]
        );
        let start = physics::static_equilibrium(&p, LOAD, 0.0);
        let slipping = physics::slipping_system(&p);
        let friction = p.rb * p.mu_k * force;
        let slip = SVector::from([LOAD, 0.0, friction]);
        let slipped =
            |t: f64| Propagator::new(&slipping, t).apply(&start, &slip, &SVector::zeros());
        let stop = first_positive(|t| -slip_velocity(&slipped(t)), 0.1, 1000);
        assert!(
            (switches[1].offset - stop).abs() < 1e-12,
            "{} vs {stop}",
            switches[1].offset
        );
        let (y, offset) = physics::reduce_sticking(&slipped(stop));
        let sticking = physics::sticking_system(&p);
        let stuck = SVector::from([LOAD, 0.0, offset, force]);
        let torque = |t: f64| {
            let y = Propagator::new(&sticking, t).apply(&y, &stuck, &SVector::zeros());
            sticking_torque(&p, &physics::expand_sticking(&y, offset))
        };
        let breakaway = stop + first_positive(|t| torque(t) - p.rb * p.mu_s * force, 0.1, 1000);
        assert!(
            (switches[2].offset - breakaway).abs() < 1e-9,
            "{} vs {breakaway}",
            switches[2].offset
        );
    }
}

#[test]
fn a_settled_stick_is_propagated_to_any_horizon() {
    // The defaults hold the static load (Eq. 8): a step of 1e4 s (1.2e7 pieces) completes in one
    // exact jump and ends in the static equilibrium, still sticking.
    let (mut integrator, loads) = at_rest(slip_line() + 15.0);
    let equilibrium = physics::static_equilibrium(&AT, LOAD, 0.0);
    assert!(1e4 / integrator.max_piece() > MAX_PIECES_PER_STEP);
    let switches = run(&mut integrator, &LoadRamp::constant(loads), 1e4);
    assert!(switches.is_empty(), "{switches:?}");
    assert_eq!(integrator.contact(), Contact::Sticking);
    assert!((integrator.state() - equilibrium).amax() < 1e-12);
    // A stick still ringing from a small knock decays to the same equilibrium; at 1e8 s too.
    for h in [1e4, 1e8] {
        let mut motion = *integrator.motion();
        motion.state[index::DRIVE_SPEED] = 1e-3;
        integrator.set_motion(motion);
        run(&mut integrator, &LoadRamp::constant(loads), h);
        assert_eq!(integrator.contact(), Contact::Sticking);
        assert!(
            (integrator.state() - equilibrium).amax() < 1e-12,
            "{}",
            integrator.state()
        );
    }
}

#[test]
fn a_settled_stick_needs_its_margin_to_the_limit_to_exceed_its_energy_and_rounding() {
    // 1 N (0.072 N.m of friction) over the slip line at rest: settled, any horizon; so is the
    // stick knocked at 1e-4 rad/s, and one at rest 1e-8 of the load over. Knocked at 1e-3 rad/s, the ringing's energy could carry the
    // torque to the limit, and at rest within 1e-12 of the limit the margin is inside the
    // solver's rounding allowance: nothing proves the stick holds, and the long step is refused.
    let long = |integrator: &mut Integrator, loads: Loads| {
        integrator.step(&LoadRamp::constant(loads), 1e4, &mut |_| {})
    };
    let (mut integrator, loads) = at_rest(slip_line() + 1.0);
    // the case under test: more pieces than a step may take
    assert!(1e4 / integrator.max_piece() > MAX_PIECES_PER_STEP);
    assert!(long(&mut integrator, loads).is_ok());
    assert_eq!(integrator.contact(), Contact::Sticking);
    let equilibrium = physics::static_equilibrium(&AT, LOAD, 0.0);
    for knock in [1e-4, 1e-3] {
        let (mut integrator, loads) = at_rest(slip_line() + 1.0);
        let mut motion = *integrator.motion();
        motion.state[index::DRIVE_SPEED] = knock;
        integrator.set_motion(motion);
        let result = long(&mut integrator, loads);
        if knock < 5e-4 {
            // rung down to the equilibrium, still stuck
            assert!(result.is_ok(), "{result:?}");
            assert!((integrator.state() - equilibrium).amax() < 1e-12);
        } else {
            assert!(
                matches!(result, Err(SolverError::TooStiff { .. })),
                "{result:?}"
            );
            assert_eq!(*integrator.motion(), motion);
        }
    }
    // 1e-8 of the load over the limit is far more than rounding: settled.
    let (mut integrator, loads) = at_rest(slip_line() * (1.0 + 1e-8));
    assert!(long(&mut integrator, loads).is_ok());
    assert!((integrator.state() - equilibrium).amax() < 1e-12);
    let (mut integrator, loads) = at_rest(slip_line() * (1.0 + 1e-12));
    let e = long(&mut integrator, loads).unwrap_err();
    assert!(matches!(e, SolverError::TooStiff { .. }), "{e}");
}

#[test]
fn a_long_step_that_could_switch_is_refused_before_it_starts() {
    // Slipping, or sticking near the limit, or with ramping loads: nothing proves the contact
    // holds, so the step is refused having done nothing (reached 0, motion unchanged).
    let (mut integrator, loads) = at_rest(slip_line() - 30.0);
    // the case under test: more pieces than a step may take
    assert!(1e4 / integrator.max_piece() > MAX_PIECES_PER_STEP);
    integrator.resolve_contact(&loads, &mut |_| {});
    let before = *integrator.motion();
    let e = integrator
        .step(&LoadRamp::constant(loads), 1e4, &mut |_| {})
        .unwrap_err();
    assert!(matches!(e, SolverError::TooStiff { .. }), "{e}");
    assert_eq!(e.reached(), 0.0);
    assert_eq!(*integrator.motion(), before);
    let (mut integrator, loads) = at_rest(slip_line() * (1.0 + 1e-12));
    let ramp = LoadRamp {
        start: loads,
        slope: Loads {
            normal_force: -1e-3,
            ..Loads::default()
        },
    };
    let before = *integrator.motion();
    assert!(integrator.step(&ramp, 1e4, &mut |_| {}).is_err());
    assert_eq!(*integrator.motion(), before);
    // Slipping under a force that would hold a stick for good: the slip must first stop, so a
    // settled stick's shortcut does not apply either.
    let (mut integrator, loads) = at_rest(slip_line() + 100.0);
    let mut motion = *integrator.motion();
    motion.state[index::ROTOR_SPEED] = 0.5;
    motion.contact = Contact::Slipping(Direction::Forward);
    integrator.set_motion(motion);
    let e = integrator
        .step(&LoadRamp::constant(loads), 1e4, &mut |_| {})
        .unwrap_err();
    assert!(matches!(e, SolverError::TooStiff { .. }), "{e}");
    assert_eq!(*integrator.motion(), motion);
}

#[test]
fn a_step_that_overflows_keeps_the_last_finite_motion_and_says_when() {
    // A drive torque near the overflow limit: the speeds leave the finite numbers within the
    // step; the motion is left at the last finite instant, which the error reports.
    let loads = Loads {
        normal_force: 0.0,
        drive_torque: 1e307,
        slope_torque: 0.0,
    };
    let mut integrator = Integrator::at_equilibrium(&AT, &Loads::default());
    integrator.resolve_contact(&loads, &mut |_| {});
    // the speeds overflow after about 11,300 pieces: a step of 20,000 holds the overflow (a
    // longer one only takes longer where an equation is wrong and nothing overflows)
    let h = 2e4 * integrator.max_piece();
    let e = integrator
        .step(&LoadRamp::constant(loads), h, &mut |_| {})
        .unwrap_err();
    let SolverError::NonFinite { at } = e else {
        panic!("{e}")
    };
    assert_eq!(e.reached(), at);
    assert!(at > 0.0 && at < h, "{at}");
    assert!(integrator.state().iter().all(|v| v.is_finite()));
}

#[test]
fn holds_says_whether_the_stick_carries_its_torque() {
    // At rest the stick carries the static load (76.8 N.m, Eq. 8): it holds on the slip line,
    // not 0.1 % below it; a slipping contact is consistent with any load.
    let (integrator, loads) = at_rest(slip_line());
    assert!(integrator.holds(&loads));
    let below = Loads {
        normal_force: slip_line() * 0.999,
        ..loads
    };
    assert!(!integrator.holds(&below));
    let mut slipping = integrator.clone();
    slipping.resolve_contact(&below, &mut |_| {});
    assert_eq!(slipping.contact(), Contact::Slipping(Direction::Forward));
    assert!(slipping.holds(&below));
}

#[test]
fn a_backward_load_breaks_away_backward_where_the_ramped_force_crosses_its_slip_line() {
    // -76.8 N.m at rest with Fn = slip line + 5 - 1000 t: breakaway backward at t = 5 ms.
    let loads = Loads {
        normal_force: slip_line() + 5.0,
        drive_torque: -LOAD,
        slope_torque: 0.0,
    };
    let mut integrator = Integrator::at_equilibrium(&AT, &loads);
    let ramp = force_falling_at_1000_n_per_s(loads);
    let switches = run(&mut integrator, &ramp, 0.01);
    assert_eq!(switches[0].kind, SwitchKind::Breakaway(Direction::Backward));
    assert!((switches[0].offset - 5e-3).abs() < 1e-12, "{switches:?}");
}

#[test]
fn solver_errors_say_what_failed_with_their_numbers() {
    let text = |e: SolverError| e.to_string();
    let chattering = text(SolverError::Chattering {
        switches: 33,
        at: 2.5e-3,
    });
    assert!(chattering.contains("chattering") && chattering.contains("33 switches"));
    assert!(
        chattering.contains("2.5e-3 s") && chattering.contains("at most 16 per internal piece")
    );
    let stiff = text(SolverError::TooStiff { pieces: 1.2e7 });
    assert!(stiff.contains("1.2e7 internal pieces") && stiff.contains("at most 1e7"));
    assert!(stiff.contains("smaller communication step"));
    let overflow = text(SolverError::NonFinite { at: 1e-4 });
    assert!(overflow.contains("non-finite after 1e-4 s"), "{overflow}");
}
