//! The FMI 3.0 Co-Simulation C ABI of the layer for BrakeGroan, called as an importer calls it:
//! pointer and argument checks, the state machine, instantiation refusals, intermediate update
//! and early return at the stick-slip switches, a re-entrant call refused, FMU states shared
//! with FMI 2.0. The FMI 2.0 instance (tests/common) is the reference where results must agree.

mod common;

use common::{ERROR, Fmu, OK, md};
use fmi_layer::fmi3::{self as f3, step::EVENT_TOLERANCE};
use fmi_test_support::fmi3::{Answer, Importer, assert_refused, log_message};

/// The model under test, through the layer's generic FMI 3.0 functions.
type Model = brakegroan::model::BrakeGroanModel;
type Fmu3 = fmi_test_support::fmi3::Fmu3<Model>;
use std::ffi::c_void;
use std::ptr::{null, null_mut};

const SLIP_LINE: f64 = 76.8 / (0.12 * 0.6);

/// The AT release force, sampled at the communication point and held over the step.
fn paper_force(t: f64) -> f64 {
    SLIP_LINE + 15.0 - 30.0 * (t / 0.4).tanh()
}

#[test]
fn null_foreign_and_fmi2_instances_are_refused_without_a_crash() {
    let fmi2 = Fmu::running([1000.0, 76.8, 0.0]);
    let mut foreign = [0u64; 64];
    for c in [null_mut(), foreign.as_mut_ptr() as *mut c_void, fmi2.c] {
        let mut value = 0.0;
        let (mut a, mut b, mut e, mut t) = (0u8, 0u8, 0u8, 0.0);
        let vr = md::vr::SLIP_VELOCITY;
        unsafe {
            assert_eq!(f3::fmi3GetFloat64::<Model>(c, &vr, 1, &mut value, 1), ERROR);
            assert_eq!(
                f3::fmi3DoStep::<Model>(c, 0.0, 1e-3, 1, &mut a, &mut b, &mut e, &mut t),
                ERROR
            );
            assert_eq!(f3::fmi3Terminate::<Model>(c), ERROR);
            f3::fmi3FreeInstance::<Model>(c);
        }
    }
    // The FMI 2.0 instance was left alone by fmi3FreeInstance and still steps.
    fmi2.ok(fmi2.step(0.0, 1e-3));
}

#[test]
fn calls_out_of_the_state_machine_are_refused_by_name() {
    // FMI 3.0 section 4.2: DoStep in step mode only, event-mode calls in event mode only.
    let fmu = Fmu3::new(false, false, None);
    let s = fmu.step(0.0, 1e-3);
    assert_refused(
        &fmu,
        s.status,
        "fmi3DoStep",
        &["not allowed in Instantiated"],
    );
    let fmu = Fmu3::running(&[1000.0, 76.8, 0.0], false, None);
    let s = unsafe { f3::fmi3EnterStepMode::<Model>(fmu.c) };
    assert_refused(&fmu, s, "fmi3EnterStepMode", &["StepMode"]);
    let s = unsafe { f3::fmi3EnterEventMode::<Model>(fmu.c) };
    assert_refused(&fmu, s, "fmi3EnterEventMode", &["eventModeUsed"]);
    let s = unsafe { f3::fmi3SetTime::<Model>(fmu.c, 1.0) };
    assert_refused(&fmu, s, "fmi3SetTime", &["Co-Simulation only"]);
    let (vr, mut clock) = (md::vr::STICKING, 0u8);
    let s = unsafe { f3::fmi3GetClock::<Model>(fmu.c, &vr, 1, &mut clock) };
    assert_refused(&fmu, s, "fmi3GetClock", &["no Clock variable", "114"]);
    // Still usable.
    assert_eq!(fmu.step(0.0, 1e-3).status, OK);
}

#[test]
fn null_arrays_and_mismatched_lengths_are_refused() {
    let fmu = Fmu3::running(&[1000.0, 76.8, 0.0], false, None);
    let vrs = md::group::REAL_OUTPUTS;
    let mut values = [0.0; 14];
    let s = unsafe { f3::fmi3GetFloat64::<Model>(fmu.c, null(), 14, values.as_mut_ptr(), 14) };
    assert_refused(&fmu, s, "fmi3GetFloat64", &["valueReferences[] is NULL"]);
    let s = unsafe { f3::fmi3GetFloat64::<Model>(fmu.c, vrs.as_ptr(), 14, null_mut(), 14) };
    assert_refused(&fmu, s, "fmi3GetFloat64", &["values[] is NULL"]);
    let s =
        unsafe { f3::fmi3GetFloat64::<Model>(fmu.c, vrs.as_ptr(), 14, values.as_mut_ptr(), 13) };
    assert_refused(
        &fmu,
        s,
        "fmi3GetFloat64",
        &["nValues 13", "nValueReferences 14"],
    );
    let (mut a, mut b, mut t) = (0u8, 0u8, 0.0);
    let s =
        unsafe { f3::fmi3DoStep::<Model>(fmu.c, 0.0, 1e-3, 1, &mut a, &mut b, null_mut(), &mut t) };
    assert_refused(&fmu, s, "fmi3DoStep", &["earlyReturn"]);
    // Zero elements with NULL arrays are fine, and time (value reference 0) reads as time.
    assert_eq!(
        unsafe { f3::fmi3GetFloat64::<Model>(fmu.c, null(), 0, null_mut(), 0) },
        OK
    );
    assert_eq!(fmu.step(0.0, 1e-3).status, OK);
    assert_eq!(
        fmu.get(&[f3::TIME_VALUE_REFERENCE, md::vr::DRIVE_TORQUE]),
        [1e-3, 76.8]
    );
}

#[test]
fn instantiation_refusals_return_null_with_the_reason() {
    let importer = Importer::new(Answer::Continue);
    let env = &importer as *const Importer as *mut c_void;
    let logger = Some(log_message as f3::LogMessageCallback);
    unsafe {
        let c = f3::fmi3InstantiateCoSimulation::<Model>(
            c"x".as_ptr(),
            c"{not-the-token}".as_ptr(),
            null(),
            0,
            0,
            0,
            0,
            null(),
            0,
            env,
            logger,
            None,
        );
        assert!(c.is_null());
        let vr = md::vr::DRIVE_TORQUE;
        let c = f3::fmi3InstantiateCoSimulation::<Model>(
            c"x".as_ptr(),
            common::guid().as_ptr(),
            null(),
            0,
            0,
            0,
            0,
            &vr,
            1,
            env,
            logger,
            None,
        );
        assert!(c.is_null());
        let c = f3::fmi3InstantiateModelExchange::<Model>(
            c"x".as_ptr(),
            common::guid().as_ptr(),
            null(),
            0,
            0,
            env,
            logger,
        );
        assert!(c.is_null());
    }
    let texts: Vec<String> = importer
        .log
        .0
        .lock()
        .unwrap()
        .iter()
        .map(|m| m.text.clone())
        .collect();
    assert_eq!(texts.len(), 3, "{texts:?}");
    assert!(
        texts[0].starts_with("fmi3InstantiateCoSimulation: instantiationToken {not-the-token}")
    );
    assert!(
        texts[1].contains("requiredIntermediateVariables"),
        "{texts:?}"
    );
    assert!(
        texts[2].starts_with("fmi3InstantiateModelExchange:"),
        "{texts:?}"
    );
}

/// Steps the AT release from 0 by `h` to `end`, restarting at lastSuccessfulTime after each
/// early return with the same inputs; returns the early-return times and the final outputs.
fn release(fmu: &Fmu3, h: f64, end: f64) -> (Vec<f64>, Vec<f64>) {
    let mut returns = Vec::new();
    let n = (end / h).round() as usize;
    for i in 0..n {
        let (mut t, mut length) = (i as f64 * h, h);
        loop {
            fmu.ok(fmu.set(&[md::vr::BRAKE_NORMAL_FORCE], &[paper_force(i as f64 * h)]));
            let s = fmu.step(t, length);
            fmu.ok(s.status);
            if !s.early_return {
                break;
            }
            returns.push(s.last_successful_time);
            t = s.last_successful_time;
            length = (i + 1) as f64 * h - t;
        }
    }
    (returns, fmu.get(&md::group::REAL_OUTPUTS))
}

#[test]
fn early_return_stops_at_each_switch_of_the_full_step() {
    let inputs = [paper_force(0.0), 76.8, 0.0];
    // Reference: the full steps, reporting each switch through intermediate update.
    let full = Fmu3::running(&inputs, true, Some(Answer::Continue));
    let (none, end_full) = release(&full, 1e-3, 0.5);
    assert!(none.is_empty());
    let switches: Vec<f64> = full.updates().iter().map(|u| u.0).collect();
    assert!(switches.len() >= 8, "{switches:?}");
    assert!(full.updates().iter().all(|u| u.1), "canReturnEarly");

    let early = Fmu3::running(&inputs, true, Some(Answer::ReturnEarly));
    let (returns, end_early) = release(&early, 1e-3, 0.5);
    assert_eq!(returns.len(), switches.len());
    // Each switch taken before the return (reported once, not again when the step goes on),
    // at its time up to EVENT_TOLERANCE and the rounding of the clock.
    assert_eq!(early.updates().len(), switches.len());
    for (r, s) in returns.iter().zip(&switches) {
        assert!((r - s).abs() <= EVENT_TOLERANCE, "returned {r}, switch {s}");
    }
    for (a, b) in end_early.iter().zip(&end_full) {
        assert!((a - b).abs() <= 1e-9 * (1.0 + b.abs()), "{a} vs {b}");
    }
    assert!(
        early.messages().iter().all(|m| m.status == OK),
        "{:?}",
        early.messages()
    );

    // Without earlyReturnAllowed the same request is not offered and changes nothing.
    let refused = Fmu3::running(&inputs, false, Some(Answer::ReturnEarly));
    let (returns, end) = release(&refused, 1e-3, 0.5);
    assert!(returns.is_empty());
    assert!(
        refused.updates().iter().all(|u| !u.1),
        "canReturnEarly must be false"
    );
    assert_eq!(end, end_full);
}

#[test]
fn a_call_from_inside_the_callback_is_refused_and_the_step_goes_on() {
    let fmu = Fmu3::running(
        &[paper_force(0.0), 76.8, 0.0],
        false,
        Some(Answer::Continue),
    );
    // At every update the callback reads `time` from the instance whose step is running.
    let statuses = std::sync::Arc::new(std::sync::Mutex::new(Vec::new()));
    let (c, seen) = (fmu.c as usize, statuses.clone());
    *fmu.importer.inside.lock().unwrap() = Some(Box::new(move || {
        let (mut value, vr) = (0.0, f3::TIME_VALUE_REFERENCE);
        let status =
            unsafe { f3::fmi3GetFloat64::<Model>(c as *mut c_void, &vr, 1, &mut value, 1) };
        seen.lock().unwrap().push(status);
    }));
    release(&fmu, 1e-3, 0.3);
    let statuses = statuses.lock().unwrap();
    assert_eq!(statuses.len(), fmu.updates().len());
    assert!(
        !statuses.is_empty() && statuses.iter().all(|&s| s == ERROR),
        "{statuses:?}"
    );
}

#[test]
fn event_mode_returns_at_each_switch_and_updates_nothing() {
    let importer = Box::new(Importer::new(Answer::Continue));
    let c = unsafe { fmi_test_support::fmi3::instantiate::<Model>(&importer, true, true, None) };
    let fmu = Fmu3::adopt(c, importer);
    let (mut flags, mut next) = ([9u8; 5], f64::NAN);
    unsafe {
        fmu.ok(f3::fmi3EnterInitializationMode::<Model>(
            fmu.c, 0, 0.0, 0.0, 0, 0.0,
        ));
        fmu.ok(fmu.set(&md::group::INPUTS, &[paper_force(0.0), 76.8, 0.0]));
        fmu.ok(f3::fmi3ExitInitializationMode::<Model>(fmu.c));
        // Initialization ends in event mode: no step before fmi3EnterStepMode.
        assert_eq!(fmu.step(0.0, 1e-3).status, ERROR);
        fmu.take_messages();
        let [a, b, c, d, e] = &mut flags;
        fmu.ok(f3::fmi3UpdateDiscreteStates::<Model>(
            fmu.c, a, b, c, d, e, &mut next,
        ));
        fmu.ok(f3::fmi3EnterStepMode::<Model>(fmu.c));
    }
    assert_eq!(flags, [0; 5]);
    let mut events = 0;
    let h = 1e-3;
    for i in 0..300 {
        let (mut t, mut length) = (i as f64 * h, h);
        loop {
            fmu.ok(fmu.set(&[md::vr::BRAKE_NORMAL_FORCE], &[paper_force(i as f64 * h)]));
            let s = fmu.step(t, length);
            fmu.ok(s.status);
            assert_eq!(s.early_return, s.event_handling_needed);
            if !s.early_return {
                break;
            }
            events += 1;
            unsafe {
                fmu.ok(f3::fmi3EnterEventMode::<Model>(fmu.c));
                fmu.ok(f3::fmi3EnterStepMode::<Model>(fmu.c));
            }
            t = s.last_successful_time;
            length = (i + 1) as f64 * h - t;
        }
    }
    assert!(events >= 2, "{events}");
}

#[test]
fn fmu_states_are_the_fmi2_states_byte_for_byte() {
    // Same model, same history: the versions share the FMU-state format.
    let inputs = [paper_force(0.0), 76.8, 0.0];
    let fmi2 = Fmu::running(inputs);
    let fmi3 = Fmu3::running(&inputs, false, None);
    for i in 0..250 {
        let force = [paper_force(i as f64 * 1e-3)];
        fmi2.ok(fmi2.set(&[md::vr::BRAKE_NORMAL_FORCE], &force));
        fmi2.ok(fmi2.step(i as f64 * 1e-3, 1e-3));
        fmi3.ok(fmi3.set(&[md::vr::BRAKE_NORMAL_FORCE], &force));
        fmi3.ok(fmi3.step(i as f64 * 1e-3, 1e-3).status);
    }
    let bytes = fmi3.serialized();
    assert_eq!(bytes, fmi2.serialized());
    // A damaged state is refused with the reason, by name.
    let mut state = null_mut();
    let s = unsafe {
        f3::fmi3DeserializeFMUState::<Model>(fmi3.c, bytes.as_ptr(), bytes.len() - 1, &mut state)
    };
    assert_refused(&fmi3, s, "fmi3DeserializeFMUState", &[]);
    assert!(state.is_null());
}
