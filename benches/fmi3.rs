//! Criterion benchmarks of the FMI 3.0 layer against the FMI 2.0 one, in-process through the
//! layer's generic C-ABI functions (the code the two libraries export): the whole 2 s AT paper
//! scenario (force sampled at each communication point, held over the step) at h = 1e-3, per
//! run one instance from instantiation to free. FMI 3.0 without callback, with an
//! `intermediateUpdate` callback that never asks to return, and with early return at every
//! switch (the master then finishes the step from lastSuccessfulTime, same inputs).
//!
//! `cargo bench --bench fmi3`

use brakegroan::fmi2;
use brakegroan::model::BrakeGroanModel as Model;
use brakegroan::model_description as md;
use criterion::{Criterion, criterion_group, criterion_main};
use fmi_layer::fmi3 as f3;
use std::ffi::{CString, c_void};
use std::hint::black_box;
use std::ptr::{null, null_mut};
use std::time::Duration;

const H: f64 = 1e-3;
const STEPS: usize = 2000;

fn force(t: f64) -> f64 {
    76.8 / (0.12 * 0.6) + 15.0 - 30.0 * (t / 0.4).tanh()
}

unsafe extern "C" fn return_early(
    _env: *mut c_void,
    time: f64,
    _set: u8,
    _get: u8,
    _finished: u8,
    can_return_early: u8,
    requested: *mut u8,
    early_return_time: *mut f64,
) {
    unsafe {
        *requested = can_return_early;
        *early_return_time = time;
    }
}

unsafe extern "C" fn never_return(
    _env: *mut c_void,
    _time: f64,
    _set: u8,
    _get: u8,
    _finished: u8,
    _can_return_early: u8,
    _requested: *mut u8,
    _early_return_time: *mut f64,
) {
}

/// The scenario through the FMI 2.0 functions; returns the switch count.
fn run_fmi2(forces: &[f64]) -> i32 {
    let guid = CString::new(md::GUID).unwrap();
    let callbacks = [0usize; 5]; // fmi2CallbackFunctions, all NULL
    unsafe {
        let c = fmi2::fmi2Instantiate(
            c"bench".as_ptr(),
            1,
            guid.as_ptr(),
            null(),
            callbacks.as_ptr() as *const fmi2::CallbackFunctions,
            0,
            0,
        );
        fmi2::fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0);
        fmi2::fmi2EnterInitializationMode(c);
        fmi2::fmi2SetReal(c, &md::vr::BRAKE_NORMAL_FORCE, 1, &forces[0]);
        fmi2::fmi2ExitInitializationMode(c);
        for (i, f) in forces.iter().enumerate() {
            fmi2::fmi2SetReal(c, &md::vr::BRAKE_NORMAL_FORCE, 1, f);
            assert_eq!(fmi2::fmi2DoStep(c, i as f64 * H, H, 1), 0);
        }
        let mut n = 0;
        fmi2::fmi2GetInteger(c, &md::vr::STICK_SLIP_TRANSITIONS, 1, &mut n);
        fmi2::fmi2FreeInstance(c);
        n
    }
}

/// The scenario through the FMI 3.0 functions; returns the switch and doStep counts.
fn run_fmi3(
    forces: &[f64],
    early_return_allowed: bool,
    update: Option<f3::IntermediateUpdateCallback>,
) -> (i32, usize) {
    let guid = CString::new(md::GUID).unwrap();
    let mut calls = 0;
    unsafe {
        let c = f3::fmi3InstantiateCoSimulation::<Model>(
            c"bench".as_ptr(),
            guid.as_ptr(),
            null(),
            0,
            0,
            0,
            early_return_allowed as u8,
            null(),
            0,
            null_mut(),
            None,
            update,
        );
        f3::fmi3EnterInitializationMode::<Model>(c, 0, 0.0, 0.0, 0, 0.0);
        f3::fmi3SetFloat64::<Model>(c, &md::vr::BRAKE_NORMAL_FORCE, 1, &forces[0], 1);
        f3::fmi3ExitInitializationMode::<Model>(c);
        let (mut event, mut terminate, mut early, mut last) = (0u8, 0u8, 0u8, 0.0);
        for (i, f) in forces.iter().enumerate() {
            let (mut t, mut h) = (i as f64 * H, H);
            loop {
                f3::fmi3SetFloat64::<Model>(c, &md::vr::BRAKE_NORMAL_FORCE, 1, f, 1);
                let status = f3::fmi3DoStep::<Model>(
                    c,
                    t,
                    h,
                    1,
                    &mut event,
                    &mut terminate,
                    &mut early,
                    &mut last,
                );
                assert_eq!(status, 0);
                calls += 1;
                if early == 0 {
                    break;
                }
                t = last;
                h = (i + 1) as f64 * H - last;
            }
        }
        let mut n = 0;
        f3::fmi3GetInt32::<Model>(c, &md::vr::STICK_SLIP_TRANSITIONS, 1, &mut n, 1);
        f3::fmi3FreeInstance::<Model>(c);
        (n, calls)
    }
}

fn scenario(c: &mut Criterion) {
    let forces: Vec<f64> = (0..STEPS).map(|k| force(k as f64 * H)).collect();
    let switches = run_fmi2(&forces);
    assert_eq!(run_fmi3(&forces, false, None).0, switches);
    let (early_switches, calls) = run_fmi3(&forces, true, Some(return_early));
    assert_eq!(early_switches, switches);
    eprintln!(
        "2 s AT scenario, h = {H}: {switches} switches; early return: {calls} fmi3DoStep calls"
    );
    let mut g = c.benchmark_group("2 s AT scenario, h = 1e-3");
    g.sample_size(20).measurement_time(Duration::from_secs(6));
    g.bench_function("FMI 2.0", |b| b.iter(|| run_fmi2(black_box(&forces))));
    g.bench_function("FMI 3.0, no callback", |b| {
        b.iter(|| run_fmi3(black_box(&forces), false, None))
    });
    g.bench_function("FMI 3.0, callback, no early return", |b| {
        b.iter(|| run_fmi3(black_box(&forces), true, Some(never_return)))
    });
    g.bench_function("FMI 3.0, early return at every switch", |b| {
        b.iter(|| run_fmi3(black_box(&forces), true, Some(return_early)))
    });
    g.finish();
}

criterion_group!(benches, scenario);
criterion_main!(benches);
