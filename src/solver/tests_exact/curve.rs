//! The friction curve in the solver: curve points that change nothing but the bookkeeping,
//! held against ramped forces, and the stability threshold of steady sliding against the
//! linearisation (`physics::critical_slope`).

use crate::physics::{
    self, Contact, Direction, Loads, Parameters, State, critical_slope, index, slip_velocity,
};
use crate::solver::{Integrator, LoadRamp, Motion, SwitchKind};

const AT: Parameters = Parameters::AUTOMATIC;

fn with_curve(p: Parameters, points: &[(f64, f64)]) -> Parameters {
    let mut p = p;
    for (i, &(u, mu)) in points.iter().enumerate() {
        p.friction_speed[i] = u;
        p.friction_coefficient[i] = mu;
    }
    p
}

/// The AT vehicle's static equilibrium under the creep torque with the rotor slipping forward
/// at `v` over the pad, as a motion in `segment` of the curve.
fn slipping_forward(v: f64, segment: usize) -> Motion {
    let mut state = physics::static_equilibrium(&AT, 76.8, 0.0);
    state[index::ROTOR_SPEED] = state[index::BRAKE_SPEED] + v;
    Motion {
        state,
        contact: Contact::Slipping(Direction::Forward),
        transitions: 0,
        segment,
        curve_crossings: 0,
    }
}

/// The AT force step (1200 N to 900 N at 0.05 s under the creep torque), stepped at `h` to
/// `t_end`: the slip velocity at every 1e-2 s, the stick-slip and curve point counts.
fn force_step(p: &Parameters, h: f64, t_end: f64, ramped: bool) -> (Vec<f64>, u64, u64) {
    let force = |t: f64| if t < 0.05 - 1e-12 { 1200.0 } else { 900.0 };
    let loads = |t: f64| Loads {
        normal_force: force(t),
        drive_torque: 76.8,
        slope_torque: 0.0,
    };
    let mut integrator = Integrator::at_equilibrium(p, &loads(0.0));
    let n = (t_end / h).round() as usize;
    let every = (1e-2 / h).round() as usize;
    let mut samples = vec![0.0];
    for k in 0..n {
        let t = k as f64 * h;
        let ramp = if ramped {
            // A ramp of no effect on the force (1e-300 N/s), through the ramped code path.
            LoadRamp {
                start: loads(t),
                slope: Loads {
                    normal_force: 1e-300,
                    ..Loads::default()
                },
            }
        } else {
            LoadRamp::constant(loads(t))
        };
        integrator.step(&ramp, h, &mut |_| {}).unwrap();
        if (k + 1) % every == 0 {
            samples.push(slip_velocity(integrator.state()));
        }
    }
    (
        samples,
        integrator.transitions(),
        integrator.curve_crossings(),
    )
}

/// A curve of equal coefficients is Coulomb friction: its points are crossed and counted, and
/// change nothing else (the switch only moves to the next segment's watch).
#[test]
fn points_of_a_flat_curve_are_crossed_and_change_nothing() {
    let flat = with_curve(
        AT,
        &[(0.0, 0.4), (0.01, 0.4), (0.03, 0.4), (0.1, 0.4), (0.2, 0.4)],
    );
    for h in [1e-2, 1e-3] {
        let (coulomb, transitions, none) = force_step(&AT, h, 0.3, false);
        let (curve, curve_transitions, crossings) = force_step(&flat, h, 0.3, false);
        assert_eq!(none, 0);
        assert_eq!(curve_transitions, transitions);
        assert!(crossings >= 8, "{crossings}");
        for (a, b) in coulomb.iter().zip(&curve) {
            assert!((a - b).abs() <= 1e-12, "h {h}: {a} vs {b}");
        }
    }
}

/// A falling curve's switches and segments: every crossing is reported as a curve point of the
/// current slip direction, the stick-slip transitions are counted apart, and a run split by
/// restoring its motion mid-way goes on identically.
#[test]
fn curve_points_are_reported_apart_from_stick_slip() {
    let p = with_curve(AT, &[(0.0, 0.5), (0.01, 0.44), (0.02, 0.41), (0.05, 0.38)]);
    let loads = Loads {
        normal_force: 900.0,
        drive_torque: 76.8,
        slope_torque: 0.0,
    };
    let mut integrator = Integrator::at_equilibrium(&p, &loads);
    integrator.resolve_contact(&loads, &mut |_| {});
    let (mut kinds, mut torques) = (Vec::new(), Vec::new());
    let mut saved = None;
    for k in 0..300 {
        if k == 150 {
            saved = Some(*integrator.motion());
        }
        integrator
            .step(&LoadRamp::constant(loads), 1e-3, &mut |s| {
                kinds.push(s.kind);
                torques.push(s.torque);
            })
            .unwrap();
        // After every step the segment is the one the slip speed is in: no point was passed
        // unseen.
        if let Contact::Slipping(direction) = integrator.contact() {
            let u = direction.sign() * slip_velocity(integrator.state());
            let j = integrator.motion().segment;
            let curve = p.friction_curve();
            let upper = if j + 1 < curve.points() {
                curve.speed(j + 1)
            } else {
                f64::INFINITY
            };
            assert!(
                u >= curve.speed(j) - 1e-12 && u <= upper + 1e-12,
                "step {k}: slip speed {u} outside segment {j}"
            );
        }
    }
    // A point's switch reports the kinetic torque there, s rb mu(point) Fn, with the table's
    // coefficients; a slip rises through the points after a breakaway and falls through them
    // before it sticks.
    let coefficients = [0.5, 0.44, 0.41, 0.38];
    let mut last = None;
    for (kind, torque) in kinds.iter().zip(&torques) {
        match *kind {
            SwitchKind::CurvePoint {
                point,
                direction,
                rising,
            } => {
                let expected = direction.sign() * AT.rb * coefficients[point] * 900.0;
                assert!(
                    (torque - expected).abs() < 1e-12 * expected.abs(),
                    "{kind:?}"
                );
                if let Some(SwitchKind::Breakaway(_)) = last {
                    assert!(rising, "the first point after a breakaway: {kind:?}");
                }
            }
            SwitchKind::Stick => {
                if let Some(SwitchKind::CurvePoint { point, rising, .. }) = last {
                    assert!(
                        !rising && point == 1,
                        "the last point before a stick: {last:?}"
                    );
                }
            }
            _ => {}
        }
        last = Some(*kind);
    }
    let points = kinds.iter().filter(|k| k.is_curve_point()).count() as u64;
    assert_eq!(points, integrator.curve_crossings());
    assert!(points >= 6, "{kinds:?}");
    let sticks = kinds
        .iter()
        .filter(|k| matches!(k, SwitchKind::Stick | SwitchKind::Breakaway(_)))
        .count() as u64;
    assert_eq!(
        sticks + 1,
        integrator.transitions(),
        "the first breakaway at the start"
    );
    for kind in &kinds {
        if let SwitchKind::CurvePoint { point, .. } = kind {
            assert!((1..4).contains(point), "{kind:?}");
        }
    }
    // the segment follows the slip speed
    if let Contact::Slipping(direction) = integrator.contact() {
        let u = direction.sign() * slip_velocity(integrator.state());
        let curve = p.friction_curve();
        assert!(u >= curve.speed(integrator.motion().segment) * (1.0 - 1e-12));
    }
    // restoring the motion into a fresh integrator continues identically
    let mut replay = Integrator::at_equilibrium(&p, &loads);
    replay.set_motion(saved.unwrap());
    for _ in 150..300 {
        replay
            .step(&LoadRamp::constant(loads), 1e-3, &mut |_| {})
            .unwrap();
    }
    assert_eq!(replay.motion(), integrator.motion());
}

/// A force ramp whose slope is zero goes through the coupled polynomial; it must give the held
/// force's exponential result to rounding.
#[test]
fn a_ramp_of_zero_force_rate_is_the_held_force() {
    let p = with_curve(AT, &[(0.0, 0.5), (0.01, 0.44), (0.02, 0.41), (0.05, 0.38)]);
    let (held, t1, c1) = force_step(&p, 1e-3, 0.3, false);
    let (ramped, t2, c2) = force_step(&p, 1e-3, 0.3, true);
    assert_eq!((t1, c1), (t2, c2));
    for (a, b) in held.iter().zip(&ramped) {
        assert!((a - b).abs() <= 1e-11, "{a} vs {b}");
    }
}

/// Steady sliding of the AT vehicle at `v0` under force `force` on a straight falling curve
/// of slope `slope` with no static peak (mu_s = mu(0)), the brake's speed nudged by `kick`:
/// `(largest |v - v0| over the first and over the last 0.2 s, stick-slip transitions)` over
/// `t_end`.
fn perturbed_sliding(slope: f64, force: f64, v0: f64, kick: f64, t_end: f64) -> (f64, f64, u64) {
    let mu0 = 0.45;
    let mut p = with_curve(AT, &[(0.0, mu0), (1.0, mu0 + slope)]);
    p.mu_s = mu0;
    let torque = AT.rb * force * (mu0 + slope * v0);
    let drive = (AT.dd + AT.dt) * v0 + torque;
    // Rigid rotation of drive, rotor and tire at v0 against the drags; the brake at rest,
    // deflected by the friction torque.
    let mut x = State::zeros();
    x[index::DRIVE_ANGLE] = (drive - AT.dd * v0) / AT.kd;
    x[index::TIRE_ANGLE] = -AT.dt * v0 / AT.kt;
    x[index::BRAKE_ANGLE] = torque / AT.kb;
    x[index::DRIVE_SPEED] = v0;
    x[index::ROTOR_SPEED] = v0;
    x[index::TIRE_SPEED] = v0;
    x[index::BRAKE_SPEED] = kick;
    let loads = Loads {
        normal_force: force,
        drive_torque: drive,
        slope_torque: 0.0,
    };
    let mut integrator = Integrator::at_equilibrium(&p, &loads);
    integrator.set_motion(Motion {
        state: x,
        contact: Contact::Slipping(Direction::Forward),
        transitions: 0,
        segment: 0,
        curve_crossings: 0,
    });
    let h = 1e-3;
    let n = (t_end / h).round() as usize;
    let window = (0.2 / h).round() as usize;
    let (mut early, mut late) = (0.0f64, 0.0f64);
    for k in 0..n {
        integrator
            .step(&LoadRamp::constant(loads), h, &mut |_| {})
            .unwrap();
        let deviation = (slip_velocity(integrator.state()) - v0).abs();
        if k < window {
            early = early.max(deviation);
        }
        if k >= n - window {
            late = late.max(deviation);
        }
    }
    (early, late, integrator.transitions())
}

/// Just above the critical slope (less steep) a nudged steady slide settles; just below it the
/// nudge grows into stick-slip: the brake groans. The threshold is the linearisation's.
#[test]
fn steady_sliding_groans_just_beyond_the_critical_slope() {
    let force = physics::slip_line(&AT, 76.8, 0.0);
    let (critical, _) = critical_slope(&AT, force, 100.0).unwrap();
    let (v0, kick) = (0.1, -0.02);
    let (early, late, transitions) = perturbed_sliding(0.8 * critical, force, v0, kick, 3.0);
    assert_eq!(transitions, 0);
    assert!(late < 0.05 * early, "settles: {early} -> {late}");
    let (early, late, transitions) = perturbed_sliding(1.2 * critical, force, v0, kick, 3.0);
    assert!(transitions > 0, "groans: {early} -> {late}");
    // a rising curve at the same mean slides smoothly
    let (early, late, transitions) = perturbed_sliding(-critical, force, v0, kick, 3.0);
    assert_eq!(transitions, 0);
    assert!(late < 0.05 * early, "{early} -> {late}");
}

/// A brake force ramping inside every step (input derivatives) on a falling curve: the coupled
/// polynomial carries the time-varying slope term `rb b Fn(t)`, so the result does not depend on
/// how the ramp is cut into steps.
#[test]
fn a_ramped_force_on_a_falling_curve_does_not_depend_on_the_step() {
    let p = with_curve(AT, &[(0.0, 0.5), (0.01, 0.44), (0.02, 0.41), (0.05, 0.38)]);
    let force = |t: f64| 1200.0 - 1500.0 * t;
    let run = |h: f64| {
        let start = Loads {
            normal_force: force(0.0),
            drive_torque: 76.8,
            slope_torque: 0.0,
        };
        let mut integrator = Integrator::at_equilibrium(&p, &start);
        let mut samples = Vec::new();
        let n = (0.3 / h).round() as usize;
        let every = (1e-2 / h).round() as usize;
        let mut crossings = 0;
        for k in 0..n {
            let t = k as f64 * h;
            let ramp = LoadRamp {
                start: Loads {
                    normal_force: force(t),
                    ..start
                },
                slope: Loads {
                    normal_force: -1500.0,
                    ..Loads::default()
                },
            };
            integrator
                .step(&ramp, h, &mut |s| {
                    crossings += s.kind.is_curve_point() as u64
                })
                .unwrap();
            if (k + 1) % every == 0 {
                samples.push(slip_velocity(integrator.state()));
            }
        }
        (samples, crossings, integrator.transitions())
    };
    let (base, crossings, transitions) = run(1e-2);
    assert!(
        crossings >= 10 && transitions >= 1,
        "{crossings} {transitions}"
    );
    for h in [1e-3, 1e-4] {
        let (other, c, t) = run(h);
        assert_eq!((c, t), (crossings, transitions));
        for (a, b) in base.iter().zip(&other) {
            assert!((a - b).abs() <= 1e-10, "h {h}: {a} vs {b}");
        }
    }
}

/// The output derivatives while slipping on a sloped segment: the state's first and second
/// derivatives and the friction torque's rate, against the slipping equations with the friction
/// torque `s rb Fn mu(|v|)` read off the table at the state's own slip speed (not through the
/// solver's sloped matrix), under a ramped force and ramped loads.
#[test]
fn rates_on_a_sloped_segment_follow_the_friction_torque_of_the_table() {
    let p = with_curve(AT, &[(0.0, 0.5), (0.05, 0.38), (1.0, 0.30)]);
    let motion = slipping_forward(0.3, 1);
    let x = motion.state;
    let ramp = LoadRamp {
        start: Loads {
            normal_force: 1500.0,
            drive_torque: 76.8,
            slope_torque: 0.0,
        },
        slope: Loads {
            normal_force: -2000.0,
            drive_torque: 300.0,
            slope_torque: 50.0,
        },
    };
    let mut integrator = Integrator::at_equilibrium(&p, &ramp.start);
    integrator.set_motion(motion);
    let (first, second, torque_rate) = integrator.rates(&ramp, 0.0);

    let v = slip_velocity(&x);
    let b = (0.30 - 0.38) / (1.0 - 0.05);
    let mu = 0.38 + b * (v - 0.05);
    let system = physics::slipping_system(&p);
    let torque = p.rb * 1500.0 * mu;
    let expected_first = system.a * x + system.g * nalgebra::SVector::from([76.8, 0.0, torque]);
    let slip_rate = expected_first[index::ROTOR_SPEED] - expected_first[index::BRAKE_SPEED];
    let expected_torque_rate = p.rb * (-2000.0 * mu + 1500.0 * b * slip_rate);
    let expected_second = system.a * expected_first
        + system.g * nalgebra::SVector::from([300.0, 50.0, expected_torque_rate]);
    assert!(
        (torque_rate - expected_torque_rate).abs() < 1e-9 * expected_torque_rate.abs(),
        "{torque_rate} against {expected_torque_rate}"
    );
    for i in 0..8 {
        assert!(
            (first[i] - expected_first[i]).abs() < 1e-9 * (1.0 + expected_first[i].abs()),
            "first[{i}]: {} against {}",
            first[i],
            expected_first[i]
        );
        assert!(
            (second[i] - expected_second[i]).abs() < 1e-9 * (1.0 + expected_second[i].abs()),
            "second[{i}]: {} against {}",
            second[i],
            expected_second[i]
        );
    }
    // The outputs at that instant: the friction torque of the table at the slip speed, and the
    // accelerations of the same equations.
    let (accelerations, friction) = integrator.accelerations_and_friction(&ramp.start);
    assert!(
        (friction - torque).abs() < 1e-12 * torque,
        "{friction} against {torque}"
    );
    let speeds = [
        index::DRIVE_SPEED,
        index::ROTOR_SPEED,
        index::BRAKE_SPEED,
        index::TIRE_SPEED,
    ];
    for (acceleration, i) in accelerations.iter().zip(speeds) {
        let expected = expected_first[i];
        assert!(
            (acceleration - expected).abs() < 1e-9 * (1.0 + expected.abs()),
            "{i}"
        );
    }
    // A falling segment under a falling force: the slope term is not negligible here.
    assert!(
        (1500.0 * b * slip_rate).abs() > 1e-3 * (2000.0 * mu),
        "{slip_rate}"
    );
}

/// The internal pieces bound the phase a piece spans of the fastest motion (`PIECE_PHASE`
/// radians), so that a switching function turns at most once inside one. A falling segment
/// adds the rate `rb Fn |b| (1/Jr + 1/Jb)` to the slipping equations: on a steep curve under a
/// large force that rate, not the vehicle's own modes, sets the piece length. Checked against
/// the eigenvalues of the slipping equations with the slope (`physics::friction_sloped`).
#[test]
fn a_steep_curve_shortens_the_pieces_to_the_rates_its_slope_adds() {
    use crate::solver::integrator::PIECE_PHASE;
    let slope = (0.05 - 0.5) / 0.01;
    let p = with_curve(AT, &[(0.0, 0.5), (0.01, 0.05), (1.0, 0.05)]);
    let force = 5000.0;
    let loads = Loads {
        normal_force: force,
        drive_torque: 76.8,
        slope_torque: 0.0,
    };
    let sloped = physics::friction_sloped(&physics::slipping_system(&p), p.rb * force * slope);
    let fastest = physics::eigenvalues(&sloped)
        .unwrap()
        .iter()
        .map(|l| l.norm())
        .fold(0.0, f64::max);
    // The slope's rate is what matters here: far beyond the vehicle's own fastest mode.
    assert!(fastest > 10.0 * physics::spectral_radius(&p), "{fastest}");
    let mut integrator = Integrator::at_equilibrium(&p, &loads);
    let h = 1e-2;
    // A step of the same length under a small force first: its division must not be reused.
    let small = Loads {
        normal_force: 100.0,
        ..loads
    };
    for loads in [small, loads] {
        integrator
            .step(&LoadRamp::constant(loads), h, &mut |_| {})
            .unwrap();
    }
    let (_, pieces, piece) = integrator.division;
    assert!(
        piece * fastest <= PIECE_PHASE,
        "{pieces} pieces of {piece} s"
    );
    // ... and no shorter than the bound on that rate needs (within the bound's slack, the
    // vehicle's own rate added to the slope's).
    assert!(
        piece * fastest > 0.5 * PIECE_PHASE,
        "{pieces} pieces of {piece} s"
    );

    // A gentle slope, whose rate is half the vehicle's fastest: the pieces are shorter than
    // Coulomb friction's, for both rates together.
    let own = physics::spectral_radius(&AT);
    let gentle = -0.5 * own / (AT.rb * force * (1.0 / AT.jr + 1.0 / AT.jb));
    let p = with_curve(
        AT,
        &[
            (0.0, 0.5),
            (0.1, 0.5 + 0.1 * gentle),
            (1.0, 0.5 + 0.1 * gentle),
        ],
    );
    let mut integrator = Integrator::at_equilibrium(&p, &loads);
    integrator
        .step(&LoadRamp::constant(loads), h, &mut |_| {})
        .unwrap();
    let (_, _, piece) = integrator.division;
    let coulomb = PIECE_PHASE / own;
    assert!(
        piece < coulomb / 1.4 && piece > coulomb / 1.6,
        "{piece} against {coulomb}"
    );
}

/// A friction curve set while slipping (a tunable change between steps) and a motion restored
/// with a segment its curve does not have (an FMU state of another table): the segment is found
/// from the slip speed, and the next step is the one an integrator with that curve from the
/// start takes.
#[test]
fn a_curve_set_or_a_state_restored_mid_slip_finds_its_segment() {
    let points = [(0.0, 0.5), (0.1, 0.45), (0.2, 0.40), (0.5, 0.38)];
    let curved = with_curve(AT, &points);
    let loads = Loads {
        normal_force: 1000.0,
        drive_torque: 76.8,
        slope_torque: 0.0,
    };
    let slipping = |segment| slipping_forward(0.3, segment);
    // 0.3 rad/s lies between the points at 0.2 and 0.5: segment 2, counting from 0.
    let mut reference = Integrator::at_equilibrium(&curved, &loads);
    reference.set_motion(slipping(2));
    let mut tuned = Integrator::at_equilibrium(&AT, &loads);
    tuned.set_motion(slipping(0));
    tuned.set_friction(&curved);
    assert_eq!(tuned.motion().segment, 2);
    let mut restored = Integrator::at_equilibrium(&curved, &loads);
    restored.set_motion(slipping(7));
    assert_eq!(restored.motion().segment, 2);
    let step = |i: &mut Integrator| {
        i.step(&LoadRamp::constant(loads), 1e-3, &mut |_| {})
            .unwrap();
        *i.state()
    };
    let expected = step(&mut reference);
    assert_eq!(step(&mut tuned), expected);
    assert_eq!(step(&mut restored), expected);
    // Back to Coulomb friction: the segment is 0 again and the step is Coulomb's.
    let mut coulomb = Integrator::at_equilibrium(&AT, &loads);
    coulomb.set_motion(slipping(0));
    let mut untuned = Integrator::at_equilibrium(&curved, &loads);
    untuned.set_motion(slipping(2));
    untuned.set_friction(&AT);
    assert_eq!(untuned.motion().segment, 0);
    assert_eq!(step(&mut untuned), step(&mut coulomb));
}

/// A held force that changes from step to step on a falling curve, the brake slipping under
/// each (500 N, 400 N, 450 N: the held-force propagator of each segment is cached for its
/// force) against the same steps through the ramped path (a force rate of 1e-300 N/s, the
/// coupled polynomial, no cache).
#[test]
fn a_held_force_changed_between_steps_on_a_falling_curve_is_the_ramped_path_s() {
    let p = with_curve(AT, &[(0.0, 0.5), (0.5, 0.44), (5.0, 0.41), (50.0, 0.38)]);
    let force = |t: f64| match t {
        t if t < 0.05 - 1e-12 => 500.0,
        t if t < 0.1 - 1e-12 => 400.0,
        _ => 450.0,
    };
    let run = |ramped: bool| {
        let loads = |t: f64| Loads {
            normal_force: force(t),
            drive_torque: 76.8,
            slope_torque: 0.0,
        };
        let mut integrator = Integrator::at_equilibrium(&p, &loads(0.0));
        let h = 1e-3;
        let mut samples = Vec::new();
        for k in 0..150 {
            let t = k as f64 * h;
            let slope = Loads {
                normal_force: if ramped { 1e-300 } else { 0.0 },
                ..Loads::default()
            };
            let ramp = LoadRamp {
                start: loads(t),
                slope,
            };
            integrator.step(&ramp, h, &mut |_| {}).unwrap();
            samples.push(slip_velocity(integrator.state()));
        }
        (samples, integrator.transitions())
    };
    let (held, transitions) = run(false);
    let (ramped, ramped_transitions) = run(true);
    assert_eq!(transitions, ramped_transitions);
    // It slips (and sticks again) under each of the three forces.
    for span in held.chunks(50) {
        assert!(span.iter().any(|v| *v > 0.01), "{span:?}");
    }
    for (a, b) in held.iter().zip(&ramped) {
        assert!((a - b).abs() <= 1e-10, "{a} vs {b}");
    }
}

/// A force ramping up from exactly 0 N while slipping on a falling curve: the first step starts
/// where the friction torque is zero, but its slope term grows with the force at once. Cut into
/// ten steps, the same ramp gives the same slip (the solution is exact, so it cannot depend on
/// where the ramp is cut).
#[test]
fn a_force_ramping_from_zero_on_a_falling_curve_does_not_depend_on_the_step() {
    let p = with_curve(AT, &[(0.0, 0.5), (0.5, 0.3), (1.0, 0.3)]);
    let start = Loads {
        normal_force: 0.0,
        drive_torque: 76.8,
        slope_torque: 0.0,
    };
    let rate = 20_000.0;
    let run = |steps: usize| {
        let mut integrator = Integrator::at_equilibrium(&p, &start);
        integrator.set_motion(slipping_forward(0.2, 0));
        let h = 1e-3 / steps as f64;
        for k in 0..steps {
            let ramp = LoadRamp {
                start: Loads {
                    normal_force: rate * k as f64 * h,
                    ..start
                },
                slope: Loads {
                    normal_force: rate,
                    ..Loads::default()
                },
            };
            integrator.step(&ramp, h, &mut |_| {}).unwrap();
        }
        assert_eq!(integrator.contact(), Contact::Slipping(Direction::Forward));
        slip_velocity(integrator.state())
    };
    let (one, ten) = (run(1), run(10));
    assert!((one - ten).abs() <= 1e-12, "{one} vs {ten}");
}
