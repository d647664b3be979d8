//! Criterion benchmarks of the core (no FMI): single steps with and without a switch, and the
//! whole 2 s AT paper scenario (notes: AT parameters, Td = 76.8 N.m, Tv = 0,
//! Fn(t) = Fn_hat + 15 - 30 tanh(t / 0.4) with Fn_hat = 76.8 / (0.12 * 0.6), held over each step).
//!
//! `cargo bench --bench core` (add `-- --quick` for a fast pass).

use brakegroan::physics::{self, Contact, Loads, Parameters};
use brakegroan::solver::{Integrator, LoadRamp, SwitchKind};
use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::time::Duration;

const P: Parameters = Parameters::AUTOMATIC;
const TD: f64 = 76.8;

fn slip_line() -> f64 {
    physics::slip_line(&P, TD, 0.0)
}

fn loads(normal_force: f64) -> Loads {
    Loads {
        normal_force,
        drive_torque: TD,
        slope_torque: 0.0,
    }
}

/// The paper's brake force at `t`.
fn force(t: f64) -> f64 {
    slip_line() + 15.0 - 30.0 * (t / 0.4).tanh()
}

/// The held force samples of a run of `t_end` seconds at step `h` (computed by the importer,
/// so outside the timed part).
fn forces(h: f64, t_end: f64) -> Vec<f64> {
    let n = (t_end / h).round() as usize;
    (0..n).map(|k| force(k as f64 * h)).collect()
}

/// The whole scenario from the static equilibrium; returns the switch count.
fn scenario(forces: &[f64], h: f64) -> u64 {
    let mut integrator = Integrator::at_equilibrium(&P, &loads(forces[0]));
    for &f in forces {
        integrator
            .step(&LoadRamp::constant(loads(f)), h, &mut |_| {})
            .expect("the scenario steps");
    }
    integrator.transitions()
}

/// The integrator at the start of the first step of `h` in the AT scenario whose step has a
/// switch of kind `kind` strictly inside it, with that step's loads.
fn before_switch(h: f64, wanted: fn(SwitchKind) -> bool) -> (Integrator, Loads) {
    let forces = forces(h, 2.0);
    let mut integrator = Integrator::at_equilibrium(&P, &loads(forces[0]));
    for &f in &forces {
        let before = integrator.clone();
        let mut inside = false;
        integrator
            .step(&LoadRamp::constant(loads(f)), h, &mut |s| {
                inside |= s.offset > 0.0 && wanted(s.kind)
            })
            .expect("the scenario steps");
        if inside {
            return (before, loads(f));
        }
    }
    panic!("no such switch in the scenario");
}

fn single_steps(c: &mut Criterion) {
    let h = 1e-4;
    let mut group = c.benchmark_group("step h=1e-4");

    // Sticking at the static equilibrium, brake well above the slip line: nothing switches.
    let held = loads(slip_line() + 15.0);
    let mut sticking = Integrator::at_equilibrium(&P, &held);
    group.bench_function("no switch, sticking", |b| {
        b.iter(|| {
            sticking
                .step(black_box(&LoadRamp::constant(held)), h, &mut |_| {})
                .unwrap()
        })
    });

    // Slipping at a speed the step cannot bring to zero: nothing switches.
    let slipping_loads = loads(slip_line() - 30.0);
    let mut slipping = Integrator::at_equilibrium(&P, &slipping_loads);
    slipping.resolve_contact(&slipping_loads, &mut |_| {});
    assert!(matches!(slipping.contact(), Contact::Slipping(_)));
    let mut motion = *slipping.motion();
    motion.state[physics::index::DRIVE_SPEED] = 50.0;
    motion.state[physics::index::ROTOR_SPEED] = 50.0;
    motion.state[physics::index::TIRE_SPEED] = 50.0;
    slipping.set_motion(motion);
    // One step first, so that the template carries the slipping propagator (built at first use).
    slipping
        .step(&LoadRamp::constant(slipping_loads), h, &mut |_| {})
        .unwrap();
    slipping.set_motion(motion);
    let start = *slipping.motion();
    group.bench_function("no switch, slipping", |b| {
        b.iter_batched_ref(
            || {
                let mut i = slipping.clone();
                i.set_motion(start);
                i
            },
            |i| {
                i.step(
                    black_box(&LoadRamp::constant(slipping_loads)),
                    h,
                    &mut |_| {},
                )
                .unwrap()
            },
            BatchSize::SmallInput,
        )
    });

    // The steps of the scenario that contain its first slip -> stick and its first breakaway
    // inside the step (the very first breakaway is at a step start).
    for (name, wanted) in [
        (
            "with a switch, slip -> stick",
            (|k| k == SwitchKind::Stick) as fn(SwitchKind) -> bool,
        ),
        ("with a switch, stick -> slip", |k| {
            matches!(k, SwitchKind::Breakaway(_))
        }),
    ] {
        let (integrator, step_loads) = before_switch(h, wanted);
        group.bench_function(name, |b| {
            b.iter_batched_ref(
                || integrator.clone(),
                |i| {
                    i.step(black_box(&LoadRamp::constant(step_loads)), h, &mut |_| {})
                        .unwrap()
                },
                BatchSize::SmallInput,
            )
        });
    }
    group.finish();
}

fn whole_scenario(c: &mut Criterion) {
    let mut group = c.benchmark_group("AT paper scenario 2 s");
    group.measurement_time(Duration::from_secs(8));
    for h in [1e-4, 1e-3] {
        let samples = forces(h, 2.0);
        assert_eq!(
            scenario(&samples, h),
            122,
            "the AT scenario switches 122 times"
        );
        group.bench_function(format!("h={h:e}"), |b| {
            b.iter(|| scenario(black_box(&samples), h))
        });
    }
    group.finish();
}

criterion_group!(benches, single_steps, whole_scenario);
criterion_main!(benches);
