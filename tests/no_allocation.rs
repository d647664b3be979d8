//! No heap allocation per `fmi2DoStep` in steady state, counted by a global allocator: the AT
//! paper scenario runs through the instance (as the C ABI drives it) once to warm up (the
//! propagators of both contact states are built at their first use), then keeps stepping with
//! switches every few milliseconds, setting the input before and reading every output after each
//! step, while the allocations of this thread are counted. Also prints the in-memory sizes of an
//! instance and its integrator.

use brakegroan::instance::{Instance, Silent, Snapshot, Status};
use brakegroan::physics::{self, Parameters};
use brakegroan::solver::Integrator;

mod common;

use common::alloc::allocations_in;

#[global_allocator]
static GLOBAL: common::alloc::Counting = common::alloc::Counting;

const FORCE: u32 = 1;
const DRIVE_TORQUE: u32 = 2;
const SLOPE_TORQUE: u32 = 3;
/// The Real outputs (slipVelocity ... brakeTorque) and the Integer switch count.
const REAL_OUTPUTS: [u32; 14] = [
    100, 101, 102, 103, 104, 105, 106, 107, 108, 109, 110, 111, 112, 113,
];
const TRANSITIONS: u32 = 115;

fn paper_force(t: f64) -> f64 {
    let slip_line = physics::slip_line(&Parameters::AUTOMATIC, 76.8, 0.0);
    slip_line + 15.0 - 30.0 * (t.min(2.0) / 0.4).tanh()
}

fn transitions(instance: &mut Instance) -> i32 {
    let mut n = [0];
    assert_eq!(instance.get_integer(&[TRANSITIONS], &mut n), Status::Ok);
    n[0]
}

#[test]
fn steady_state_steps_do_not_allocate() {
    let h = 1e-4;
    let mut instance = Instance::new(&fmi_layer::fmi2::NAMES, Box::new(Silent), false);
    assert_eq!(instance.setup_experiment(0.0, Some(10.0)), Status::Ok);
    assert_eq!(instance.enter_initialization(), Status::Ok);
    assert_eq!(
        instance.set_real(
            &[FORCE, DRIVE_TORQUE, SLOPE_TORQUE],
            &[paper_force(0.0), 76.8, 0.0]
        ),
        Status::Ok
    );
    assert_eq!(instance.exit_initialization(), Status::Ok);
    let mut outputs = [0.0; REAL_OUTPUTS.len()];
    let mut k = 0u64;
    let mut step = |instance: &mut Instance, outputs: &mut [f64; 14]| {
        let t = k as f64 * h;
        assert_eq!(instance.set_real(&[FORCE], &[paper_force(t)]), Status::Ok);
        assert_eq!(instance.do_step(t, h), Status::Ok);
        assert_eq!(instance.get_real(&REAL_OUTPUTS, outputs), Status::Ok);
        k += 1;
    };
    // Warm-up: the 2 s scenario, through its first slip (the slipping propagator is built then).
    for _ in 0..20_000 {
        step(&mut instance, &mut outputs);
    }
    let before = transitions(&mut instance);
    assert!(before > 100, "the groan developed: {before} switches");
    // Steady state: 2 s more of the stick-slip limit cycle under the settled force.
    let allocations = allocations_in(|| {
        for _ in 0..20_000 {
            step(&mut instance, &mut outputs);
        }
    });
    let switches = transitions(&mut instance) - before;
    assert!(switches > 100, "the steady state switches: {switches}");
    assert!(outputs.iter().all(|v| v.is_finite()));
    assert_eq!(
        allocations, 0,
        "{allocations} heap allocations in 20000 steps with {switches} switches"
    );
}

/// One step of the paper scenario with the force's derivative set, after restoring `saved`.
fn interpolated_step(instance: &mut Instance, k: u64, saved: Option<&Snapshot>) {
    let h = 1e-4;
    let t = k as f64 * h;
    let rate = (paper_force(t + h) - paper_force(t)) / h;
    assert_eq!(instance.set_real(&[FORCE], &[paper_force(t)]), Status::Ok);
    assert_eq!(
        instance.set_input_derivatives(&[FORCE], &[1], &[rate]),
        Status::Ok
    );
    if let Some(saved) = saved {
        assert_eq!(instance.restore(saved), Status::Ok);
    }
    assert_eq!(instance.do_step(t, h), Status::Ok);
}

/// Masters that interpolate inputs set a derivative before every step, and some restore a
/// saved state before a step to retry it: neither allocates once warmed up.
#[test]
fn steps_with_input_derivatives_and_state_restores_do_not_allocate() {
    let mut instance = Instance::new(&fmi_layer::fmi2::NAMES, Box::new(Silent), false);
    assert_eq!(instance.setup_experiment(0.0, None), Status::Ok);
    assert_eq!(instance.enter_initialization(), Status::Ok);
    assert_eq!(instance.set_real(&[FORCE], &[paper_force(0.0)]), Status::Ok);
    assert_eq!(instance.exit_initialization(), Status::Ok);
    for k in 0..20_000 {
        interpolated_step(&mut instance, k, None);
    }
    let allocations = allocations_in(|| {
        for k in 20_000..22_000 {
            interpolated_step(&mut instance, k, None);
        }
    });
    assert_eq!(
        allocations, 0,
        "{allocations} allocations with input derivatives"
    );
    // Saved once, restored before every step: each retries the step from t = 2.2 s.
    let saved = instance.snapshot();
    let allocations = allocations_in(|| {
        for _ in 0..2_000 {
            interpolated_step(&mut instance, 22_000, Some(&saved));
        }
    });
    assert_eq!(allocations, 0, "{allocations} allocations with restores");
}

#[test]
fn the_counter_sees_allocations() {
    let n = allocations_in(|| {
        std::hint::black_box(vec![1u8; 100]);
    });
    assert_eq!(n, 1);
}

#[test]
fn instance_and_integrator_sizes() {
    let instance = std::mem::size_of::<Instance>();
    let integrator = std::mem::size_of::<Integrator>();
    // Printed for BENCHMARKS.md (`cargo test --test no_allocation -- --nocapture`).
    println!(
        "size_of::<Instance>() = {instance} bytes, size_of::<Integrator>() = {integrator} bytes"
    );
    // An instance holds its integrator (both contact states' systems and cached propagators)
    // inline: a few kilobytes, no more.
    assert!(integrator <= instance, "{integrator} > {instance}");
    assert!(instance < 16 * 1024, "{instance} bytes");
}

/// The same steady state through the FMI 3.0 C ABI (`fmi_layer::fmi3`, what the FMI 3.0
/// library exports), as three kinds of master drive it: without callbacks; with an
/// `intermediateUpdate` callback told of every switch; and with early return allowed but never
/// asked for (the FMU then keeps the step's start to rewind to). None allocates once warm.
#[test]
fn fmi3_steady_state_steps_do_not_allocate() {
    use fmi_layer::fmi3 as f3;
    use fmi_test_support::fmi3::{Answer, Fmu3};
    type M = brakegroan::model::BrakeGroanModel;
    for (early_return_allowed, answer) in [
        (false, None),
        (false, Some(Answer::Continue)),
        (true, Some(Answer::Continue)),
    ] {
        let fmu = Fmu3::<M>::running(&[paper_force(0.0), 76.8, 0.0], early_return_allowed, answer);
        // The test's importer records each update: room for them, so that it allocates nothing.
        fmu.importer.updates.lock().unwrap().reserve(100_000);
        let h = 1e-4;
        let mut outputs = [0.0; REAL_OUTPUTS.len()];
        let mut step = |k: u64| unsafe {
            let t = k as f64 * h;
            let force = paper_force(t);
            assert_eq!(f3::fmi3SetFloat64::<M>(fmu.c, &FORCE, 1, &force, 1), 0);
            let done = fmu.step(t, h);
            assert_eq!((done.status, done.early_return), (0, false));
            let n = REAL_OUTPUTS.len();
            let status =
                f3::fmi3GetFloat64::<M>(fmu.c, REAL_OUTPUTS.as_ptr(), n, outputs.as_mut_ptr(), n);
            assert_eq!(status, 0);
        };
        for k in 0..20_000 {
            step(k);
        }
        let updates = fmu.updates().len();
        let allocations = allocations_in(|| {
            for k in 20_000..40_000 {
                step(k);
            }
        });
        let switches = fmu.updates().len() - updates;
        assert!(
            answer.is_none() || switches > 100,
            "the steady state switches: {switches}"
        );
        assert_eq!(
            allocations, 0,
            "{allocations} heap allocations in 20000 FMI 3.0 steps (early return allowed: \
             {early_return_allowed}, callback: {answer:?}, {switches} updates)"
        );
    }
}
