//! Switching functions that cross zero only between the two ends of an internal piece: a
//! breakaway limit just under a peak of the sticking torque, a slip velocity that dips just
//! below zero and back, each for a microsecond and for 50 ns; and the near misses by the same
//! margins, which must not switch. This is the case the screening of pieces exists for.

use super::reference::{Exact, Linear, assert_close, bisect, integrator_at};
use crate::physics::{
    BREAKAWAY_TOLERANCE, Contact, Direction, Loads, Parameters, State, static_equilibrium,
};
use crate::solver::{Integrator, LoadRamp, Switch, SwitchKind};

const AT: Parameters = Parameters::AUTOMATIC;
const H: f64 = 0.01;
const DURATIONS: [f64; 2] = [1e-6, 5e-8];

/// The normal force whose breakaway threshold is `limit`: the switching rule breaks a stick
/// once the shear torque exceeds rb mu_s Fn (1 + BREAKAWAY_TOLERANCE) (docs/model.md).
fn force_for_threshold(limit: f64) -> f64 {
    limit / threshold_per_newton()
}

/// The breakaway threshold per newton of brake force.
fn threshold_per_newton() -> f64 {
    AT.rb * AT.mu_s * (1.0 + BREAKAWAY_TOLERANCE)
}

fn step(integrator: &mut Integrator, loads: &Loads) -> Vec<Switch> {
    step_under(integrator, &LoadRamp::constant(*loads))
}

fn step_under(integrator: &mut Integrator, ramp: &LoadRamp) -> Vec<Switch> {
    let mut switches = Vec::new();
    integrator.step(ramp, H, &mut |s| switches.push(s)).unwrap();
    switches
}

/// AT's creep torque with the brake force `force` rising at `rate` N/s.
fn rising_force(force: f64, rate: f64) -> LoadRamp {
    LoadRamp {
        start: Loads {
            normal_force: force,
            drive_torque: 76.8,
            slope_torque: 0.0,
        },
        slope: Loads {
            normal_force: rate,
            ..Loads::default()
        },
    }
}

/// Where `t` falls within its internal piece of a step of `H` (0: at a piece start).
fn place_in_piece(integrator: &Integrator, t: f64) -> f64 {
    let pieces = (H / integrator.max_piece()).ceil();
    (t / (H / pieces)).fract()
}

/// AT sticking at the static equilibrium of `s` 76.8 N.m, rotor and pad moving together at
/// `s` 0.1 rad/s: the shear torque swings above the load with the 54.6 Hz brake mode.
fn swinging_stick(s: f64) -> (State, Exact) {
    let mut x = static_equilibrium(&AT, s * 76.8, 0.0);
    x[5] = s * 0.1;
    x[6] = s * 0.1;
    let exact = Exact::sticking(&AT, &x, Linear::constant(s * 76.8), Linear::default());
    (x, exact)
}

#[test]
fn a_breakaway_limit_just_under_a_peak_of_the_sticking_torque_breaks_at_its_entry() {
    for (s, direction) in [(1.0, Direction::Forward), (-1.0, Direction::Backward)] {
        let (x0, exact) = swinging_stick(s);
        let torque = exact.sticking_torque(&AT) * s;
        let peak = exact.first_extremum(&torque, 0.0, H, true);
        let (top, _, bend) = exact.value(&torque, peak);
        for duration in DURATIONS {
            // T(t) ~ top + bend (t - peak)^2 / 2: above top - depth for `duration`.
            let depth = -bend * (0.5 * duration).powi(2) / 2.0;
            let limit = top - depth;
            let above = |t: f64| exact.value(&torque, t).0 - limit;
            let entry = bisect(&above, peak - duration, peak);
            let exit = bisect(&above, peak + duration, peak);
            assert!(
                ((exit - entry) / duration - 1.0).abs() < 1e-2,
                "{}",
                exit - entry
            );
            assert!(exact.below(&torque, limit, 0.0, peak - duration, 400));
            let loads = Loads {
                normal_force: force_for_threshold(limit),
                drive_torque: s * 76.8,
                slope_torque: 0.0,
            };
            let mut integrator = integrator_at(x0, Contact::Sticking, &loads);
            let inside = place_in_piece(&integrator, peak);
            assert!(
                inside > 0.1 && inside < 0.9,
                "the peak is inside a piece: {inside}"
            );
            let switches = step(&mut integrator, &loads);
            let first = switches.first().expect("the graze breaks the stick");
            assert_eq!(first.kind, SwitchKind::Breakaway(direction), "{duration}");
            assert!(
                (first.offset - entry).abs() < 1e-3 * duration,
                "{s} {duration}: {} vs {entry}",
                first.offset
            );
            assert!((first.torque * s - limit).abs() < 1e-9 && first.torque * s > 0.0);
        }
    }
}

#[test]
fn a_breakaway_limit_just_over_a_peak_of_the_sticking_torque_holds() {
    for s in [1.0, -1.0] {
        let (x0, exact) = swinging_stick(s);
        let torque = exact.sticking_torque(&AT) * s;
        let peak = exact.first_extremum(&torque, 0.0, H, true);
        let (top, _, bend) = exact.value(&torque, peak);
        for duration in DURATIONS {
            let limit = top + -bend * (0.5 * duration).powi(2) / 2.0;
            assert!(exact.below(&torque, limit, 0.0, H, 400));
            let loads = Loads {
                normal_force: force_for_threshold(limit),
                drive_torque: s * 76.8,
                slope_torque: 0.0,
            };
            let mut integrator = integrator_at(x0, Contact::Sticking, &loads);
            let switches = step(&mut integrator, &loads);
            assert!(switches.is_empty(), "{s} {duration}: {switches:?}");
            assert_eq!(integrator.contact(), Contact::Sticking);
            assert_close(integrator.state(), &exact.state(H), 1e-12);
        }
    }
}

/// AT slipping forward under 2000 N and 76.8 N.m from the static equilibrium, the drive,
/// rotor and tire at `speed` and the brake at rest: the slip velocity falls with the
/// brake's 95 Hz swing superposed, so its first trough can be tuned to graze zero.
fn dipping_slip(speed: f64) -> (State, Exact, Loads) {
    let loads = Loads {
        normal_force: 2000.0,
        drive_torque: 76.8,
        slope_torque: 0.0,
    };
    let mut x = static_equilibrium(&AT, loads.drive_torque, 0.0);
    for i in [4, 5, 7] {
        x[i] = speed;
    }
    let exact = Exact::slipping(
        &AT,
        &x,
        1.0,
        Linear::constant(loads.normal_force),
        Linear::constant(loads.drive_torque),
        Linear::default(),
    );
    (x, exact, loads)
}

/// The start speed whose slip velocity's first trough is `depth(curvature)` below zero (a
/// negative depth: above), by the secant method (the trough is nearly linear in the speed).
fn tuned_speed(depth: &dyn Fn(f64) -> f64) -> f64 {
    let miss = |speed: f64| {
        let (_, exact, _) = dipping_slip(speed);
        let c = exact.slip_velocity();
        let trough = exact.first_extremum(&c, 1e-4, H, false);
        let (low, _, bend) = exact.value(&c, trough);
        low + depth(bend)
    };
    let (mut a, mut b) = (0.2, 0.3);
    let (mut fa, mut fb) = (miss(a), miss(b));
    for _ in 0..50 {
        if fb == 0.0 || fa == fb {
            break;
        }
        let c = b - fb * (b - a) / (fb - fa);
        (a, fa) = (b, fb);
        b = c;
        fb = miss(b);
    }
    b
}

#[test]
fn a_slip_velocity_dipping_just_below_zero_stops_the_slip_at_its_entry() {
    for duration in DURATIONS {
        let depth = |bend: f64| bend * (0.5 * duration).powi(2) / 2.0;
        let (x0, exact, loads) = dipping_slip(tuned_speed(&depth));
        let c = exact.slip_velocity();
        let trough = exact.first_extremum(&c, 1e-4, H, false);
        let below = |t: f64| -exact.value(&c, t).0;
        let entry = bisect(&below, trough - duration, trough);
        let exit = bisect(&below, trough + duration, trough);
        assert!(
            ((exit - entry) / duration - 1.0).abs() < 1e-2,
            "{}",
            exit - entry
        );
        let negated = -c.clone();
        assert!(exact.below(&negated, 0.0, 1e-6, trough - duration, 400));
        let mut integrator = integrator_at(x0, Contact::Slipping(Direction::Forward), &loads);
        let inside = place_in_piece(&integrator, trough);
        assert!(
            inside > 0.1 && inside < 0.9,
            "the trough is inside a piece: {inside}"
        );
        let switches = step(&mut integrator, &loads);
        let first = switches.first().expect("the dip ends the slip");
        assert!(
            (first.offset - entry).abs() < 1e-3 * duration,
            "{duration}: {} vs {entry}",
            first.offset
        );
        // The friction law at that instant (paper Eq. 11 on the exact state): the pad holds.
        let x = exact.state(entry);
        let sticking = Exact::sticking(
            &AT,
            &{
                let mut y = x;
                y[6] = y[5];
                y
            },
            Linear::constant(76.8),
            Linear::default(),
        );
        let shear = sticking.value(&sticking.sticking_torque(&AT), 0.0).0;
        assert!(
            shear.abs() < AT.rb * AT.mu_s * loads.normal_force,
            "{shear}"
        );
        assert_eq!(first.kind, SwitchKind::Stick);
        assert!(
            (first.torque - shear).abs() < 1e-6,
            "{} vs {shear}",
            first.torque
        );
    }
}

#[test]
fn a_slip_velocity_dipping_just_short_of_zero_slips_on() {
    for duration in DURATIONS {
        let depth = |bend: f64| -bend * (0.5 * duration).powi(2) / 2.0;
        let (x0, exact, loads) = dipping_slip(tuned_speed(&depth));
        let c = exact.slip_velocity();
        let trough = exact.first_extremum(&c, 1e-4, H, false);
        assert!(exact.value(&c, trough).0 > 0.0);
        assert!(exact.below(&-c.clone(), 0.0, 1e-6, H, 400));
        let mut integrator = integrator_at(x0, Contact::Slipping(Direction::Forward), &loads);
        let switches = step(&mut integrator, &loads);
        assert!(switches.is_empty(), "{duration}: {switches:?}");
        assert_close(integrator.state(), &exact.state(H), 1e-12);
    }
}

/// The same graze while the brake force ramps up slowly (0.01 N/s: the threshold rises by
/// 7e-10 N.m over the microsecond): the piece's end values must be taken at the ramped force
/// of the piece's end, and the stick still breaks at the graze's entry.
#[test]
fn a_graze_under_a_slowly_rising_force_breaks_at_its_entry() {
    const RATE: f64 = 0.01;
    let (x0, exact) = swinging_stick(1.0);
    let torque = exact.sticking_torque(&AT);
    let peak = exact.first_extremum(&torque, 0.0, H, true);
    let (top, _, bend) = exact.value(&torque, peak);
    let duration = DURATIONS[0];
    let depth = -bend * (0.5 * duration).powi(2) / 2.0;
    let limit = top - depth;
    // the force whose threshold is `limit` at the peak
    let force = force_for_threshold(limit) - RATE * peak;
    let ramp = rising_force(force, RATE);
    // the expectation's own threshold, not the solver's LoadRamp::at
    let above = |t: f64| exact.value(&torque, t).0 - threshold_per_newton() * (force + RATE * t);
    let entry = bisect(&above, peak - duration, peak);
    let mut integrator = integrator_at(x0, Contact::Sticking, &ramp.start);
    let switches = step_under(&mut integrator, &ramp);
    let first = switches.first().expect("the graze breaks the stick");
    assert_eq!(first.kind, SwitchKind::Breakaway(Direction::Forward));
    assert!(
        (first.offset - entry).abs() < 1e-3 * duration,
        "{} vs {entry}",
        first.offset
    );
}

/// A shear torque rising through a threshold that rises too (1 N/s of force), the crossing
/// inside a piece: seen from the piece's end, where the threshold is the ramped force's there.
#[test]
fn a_torque_rising_through_a_rising_threshold_breaks_where_they_meet() {
    const RATE: f64 = 1.0;
    let (x0, exact) = swinging_stick(1.0);
    let torque = exact.sticking_torque(&AT);
    let peak = exact.first_extremum(&torque, 0.0, H, true);
    let (start_torque, top) = (exact.value(&torque, 0.0).0, exact.value(&torque, peak).0);
    let force = force_for_threshold(0.5 * (start_torque + top));
    let ramp = rising_force(force, RATE);
    // the expectation's own threshold, not the solver's LoadRamp::at
    let above = |t: f64| exact.value(&torque, t).0 - threshold_per_newton() * (force + RATE * t);
    let meet = bisect(&above, 0.0, peak);
    let mut integrator = integrator_at(x0, Contact::Sticking, &ramp.start);
    let inside = place_in_piece(&integrator, meet);
    assert!(inside > 0.1 && inside < 0.9, "inside a piece: {inside}");
    let switches = step_under(&mut integrator, &ramp);
    let first = switches.first().expect("the stick breaks");
    assert_eq!(first.kind, SwitchKind::Breakaway(Direction::Forward));
    assert!(
        (first.offset - meet).abs() < 1e-9,
        "{} vs {meet}",
        first.offset
    );
}
