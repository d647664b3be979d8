//! The layer's FMI 3.0 Co-Simulation rules through the C ABI, against the minimal model (whose
//! `y` passes a whole number at exactly known instants: `y = gain u t` from 0). Each rule is
//! read from the FMI 3.0 standard:
//! - section 4.2 and its state machine: which functions each state allows; a call outside its
//!   states is an error;
//! - section 4.2.2 (intermediate update mode): inside `intermediateUpdate` an FMU without
//!   intermediate-update variables allows no call on the instance; we also defer
//!   `fmi3FreeInstance` from there until the running call returns, as FMI 2.0's layer does;
//! - section 4.2.1 (`fmi3DoStep`): with early return, `lastSuccessfulTime` is the time the FMU
//!   reached, in the importer's frame (`currentCommunicationPoint` plus the time advanced), and
//!   the importer goes on from there; with event mode, `eventHandlingNeeded` at an event;
//! - section 2.2.6.4 (FMU states): a state belongs to the instance that made it; its
//!   serialized bytes move it to another instance of the same FMU;
//! - section 2.2.6.2 (getters and setters): `nValues` is the number of values, the sum of the
//!   variables' sizes (1 for scalars).

use fmi_layer::fmi3::{self as f3, Fmi3Instance};
use fmi_layer_tests::model_description::vr;
use fmi_layer_tests::{Accumulator, Bare, Full, PANIC_INPUT, StatesOnly};
use fmi_test_support::fmi2::{ERROR, FATAL, OK, fix_crc};
use fmi_test_support::fmi3::{Answer, Fmu3, assert_refused};
use std::ptr::{null, null_mut};
use std::sync::{Arc, Mutex};

type Full3 = Fmu3<Accumulator<Full>>;
type M = Accumulator<Full>;

fn y<F: fmi_layer_tests::Flavour>(fmu: &Fmu3<Accumulator<F>>) -> f64 {
    fmu.get(&[vr::Y])[0]
}

// ------------------------------------------------------------------------------------------
// The state machine.

/// The states of section 4.2's Co-Simulation state machine that the model reaches.
#[derive(Clone, Copy, Debug, PartialEq)]
enum State {
    Instantiated,
    InitializationMode,
    StepMode,
    EventMode,
    Terminated,
}

/// An instance of the full model brought into `state`, instantiated with eventModeUsed (so
/// that event mode is reachable: leaving initialization enters it, section 4.2).
fn in_state(state: State) -> Full3 {
    let fmu = Full3::new(true, false, None);
    unsafe {
        if state == State::Instantiated {
            return fmu;
        }
        fmu.ok(f3::fmi3EnterInitializationMode::<M>(
            fmu.c, 0, 0.0, 0.0, 0, 0.0,
        ));
        if state == State::InitializationMode {
            return fmu;
        }
        fmu.ok(f3::fmi3ExitInitializationMode::<M>(fmu.c));
        if state == State::EventMode {
            return fmu;
        }
        fmu.ok(f3::fmi3EnterStepMode::<M>(fmu.c));
        if state == State::Terminated {
            fmu.ok(f3::fmi3Terminate::<M>(fmu.c));
        }
    }
    fmu
}

type Attempt = fn(Fmi3Instance) -> i32;

/// The calls whose allowed states the standard's state machine draws, and those states.
fn state_machine_rows() -> Vec<(&'static str, Attempt, &'static [State])> {
    use State::*;
    vec![
        (
            "fmi3EnterInitializationMode",
            |c| unsafe { f3::fmi3EnterInitializationMode::<M>(c, 0, 0.0, 0.0, 0, 0.0) },
            &[Instantiated],
        ),
        (
            "fmi3ExitInitializationMode",
            |c| unsafe { f3::fmi3ExitInitializationMode::<M>(c) },
            &[InitializationMode],
        ),
        (
            "fmi3EnterEventMode",
            |c| unsafe { f3::fmi3EnterEventMode::<M>(c) },
            &[StepMode],
        ),
        (
            "fmi3EnterStepMode",
            |c| unsafe { f3::fmi3EnterStepMode::<M>(c) },
            &[EventMode],
        ),
        (
            "fmi3UpdateDiscreteStates",
            |c| unsafe {
                let mut flags = [0u8; 5];
                let mut next = 0.0;
                let [a, b, cc, d, e] = &mut flags;
                f3::fmi3UpdateDiscreteStates::<M>(c, a, b, cc, d, e, &mut next)
            },
            &[EventMode],
        ),
        (
            "fmi3Terminate",
            |c| unsafe { f3::fmi3Terminate::<M>(c) },
            &[StepMode, EventMode],
        ),
        (
            "fmi3DoStep",
            |c| unsafe {
                let (mut a, mut b, mut e, mut last) = (0u8, 0u8, 0u8, 0.0);
                f3::fmi3DoStep::<M>(c, 0.0, 0.25, 1, &mut a, &mut b, &mut e, &mut last)
            },
            &[StepMode],
        ),
        (
            "fmi3GetFloat64",
            |c| unsafe {
                let mut v = 0.0;
                f3::fmi3GetFloat64::<M>(c, &vr::Y, 1, &mut v, 1)
            },
            // Section 4.2: getters from initialization mode on, and after termination.
            &[InitializationMode, StepMode, EventMode, Terminated],
        ),
        (
            "fmi3SetFloat64",
            |c| unsafe { f3::fmi3SetFloat64::<M>(c, &vr::U, 1, &2.0, 1) },
            // Inputs may be set before initialization, in it, and between steps and events.
            &[Instantiated, InitializationMode, StepMode, EventMode],
        ),
    ]
}

#[test]
fn each_call_is_taken_exactly_in_the_states_the_standard_allows_it() {
    use State::*;
    for state in [
        Instantiated,
        InitializationMode,
        StepMode,
        EventMode,
        Terminated,
    ] {
        for (name, attempt, allowed) in state_machine_rows() {
            let fmu = in_state(state);
            let status = attempt(fmu.c);
            if allowed.contains(&state) {
                assert_eq!(status, OK, "{name} in {state:?}: {:#?}", fmu.messages());
            } else {
                assert_refused(&fmu, status, name, &[]);
            }
        }
    }
}

#[test]
fn event_mode_is_refused_to_an_importer_that_did_not_ask_for_it() {
    // Section 4.2: without eventModeUsed the importer never enters event mode.
    let fmu = Full3::running(&[1.0], false, None);
    let status = unsafe { f3::fmi3EnterEventMode::<M>(fmu.c) };
    assert_refused(&fmu, status, "fmi3EnterEventMode", &["eventModeUsed"]);
    fmu.ok(fmu.step(0.0, 0.5).status);
}

#[test]
fn fmi3_reset_returns_any_live_state_to_instantiated_with_the_start_values() {
    for state in [
        State::InitializationMode,
        State::StepMode,
        State::EventMode,
        State::Terminated,
    ] {
        let fmu = in_state(state);
        if state == State::StepMode {
            fmu.ok(fmu.set(&[vr::U], &[3.0]));
            fmu.ok(fmu.step(0.0, 0.5).status);
        }
        fmu.ok(unsafe { f3::fmi3Reset::<M>(fmu.c) });
        // Instantiated again: getters are refused, initialization can start, and the start
        // values are back (y = 0, u = 0).
        let mut v = f64::NAN;
        let status = unsafe { f3::fmi3GetFloat64::<M>(fmu.c, &vr::Y, 1, &mut v, 1) };
        assert_refused(&fmu, status, "fmi3GetFloat64", &[]);
        unsafe {
            fmu.ok(f3::fmi3EnterInitializationMode::<M>(
                fmu.c, 0, 0.0, 0.0, 0, 0.0,
            ));
        }
        assert_eq!(fmu.get(&[vr::U, vr::Y]), [0.0, 0.0], "after {state:?}");
    }
}

// ------------------------------------------------------------------------------------------
// Intermediate update, early return, event mode.

/// A running instance of the full model, u = 1 (so y = t), with an intermediateUpdate callback.
fn rising(early_return_allowed: bool, answer: Answer) -> Full3 {
    Full3::running(&[1.0], early_return_allowed, Some(answer))
}

#[test]
fn each_event_inside_a_step_is_an_intermediate_update_at_its_instant() {
    // Without early return the step completes; canReturnEarly is false at each update.
    let fmu = rising(false, Answer::ReturnEarly);
    let step = fmu.step(0.0, 2.5);
    assert_eq!((step.status, step.early_return), (OK, false));
    assert_eq!(step.last_successful_time, 2.5);
    assert_eq!(fmu.updates(), [(1.0, false), (2.0, false)]);
    assert_eq!(y(&fmu), 2.5);
}

#[test]
fn an_early_return_stops_at_the_event_and_the_importer_goes_on_from_there() {
    let fmu = rising(true, Answer::ReturnEarly);
    let step = fmu.step(0.0, 2.5);
    assert_eq!((step.status, step.early_return), (OK, true));
    // Section 4.2.1: the FMU stopped at the event the importer asked for, y = t = 1 there.
    assert!((step.last_successful_time - 1.0).abs() <= 1e-13, "{step:?}");
    assert!((y(&fmu) - 1.0).abs() <= 1e-13);
    assert_eq!(fmu.updates(), [(1.0, true)]);
    // No event mode was asked for: no event handling.
    assert!(!step.event_handling_needed);
    // Going on from lastSuccessfulTime: the next event, then the rest.
    *fmu.importer.answer.lock().unwrap() = Answer::Continue;
    let t = step.last_successful_time;
    let rest = fmu.step(t, 2.5 - t);
    assert_eq!((rest.status, rest.early_return), (OK, false));
    assert_eq!(rest.last_successful_time, 2.5);
    assert!((y(&fmu) - 2.5).abs() <= 1e-13);
}

#[test]
fn an_earlier_return_time_than_the_event_is_honoured() {
    // Section 4.2.1: the FMU may return at any time up to the one the importer asked for.
    unsafe extern "C" fn early_at_half(
        _env: *mut std::ffi::c_void,
        _time: f64,
        _set: u8,
        _get: u8,
        _finished: u8,
        can_return_early: u8,
        requested: *mut u8,
        at: *mut f64,
    ) {
        assert_eq!(can_return_early, 1);
        unsafe {
            *requested = 1;
            *at = 0.5;
        }
    }
    let importer = Box::new(fmi_test_support::fmi3::Importer::new(Answer::Continue));
    let token = std::ffi::CString::new(fmi_layer_tests::model_description::GUID).unwrap();
    let c = unsafe {
        f3::fmi3InstantiateCoSimulation::<M>(
            c"half".as_ptr(),
            token.as_ptr(),
            null(),
            0,
            0,
            0,
            1,
            null(),
            0,
            &*importer as *const _ as *mut std::ffi::c_void,
            Some(fmi_test_support::fmi3::log_message),
            Some(early_at_half),
        )
    };
    let fmu = Full3::adopt(c, importer);
    unsafe {
        fmu.ok(f3::fmi3EnterInitializationMode::<M>(
            fmu.c, 0, 0.0, 0.0, 0, 0.0,
        ));
        fmu.ok(fmu.set(&[vr::U], &[1.0]));
        fmu.ok(f3::fmi3ExitInitializationMode::<M>(fmu.c));
    }
    let step = fmu.step(0.0, 2.5);
    assert_eq!((step.status, step.early_return), (OK, true));
    assert_eq!(step.last_successful_time, 0.5);
    assert_eq!(y(&fmu), 0.5);
}

#[test]
fn in_event_mode_a_step_returns_at_each_event_with_event_handling_needed() {
    let fmu = Full3::new(true, true, Some(Answer::Continue));
    unsafe {
        fmu.ok(f3::fmi3EnterInitializationMode::<M>(
            fmu.c, 0, 0.0, 0.0, 0, 0.0,
        ));
        fmu.ok(fmu.set(&[vr::U], &[1.0]));
        fmu.ok(f3::fmi3ExitInitializationMode::<M>(fmu.c));
        // Section 4.2: with eventModeUsed, initialization is left into event mode.
        fmu.ok(f3::fmi3EnterStepMode::<M>(fmu.c));
    }
    let mut t = 0.0;
    let mut stops = Vec::new();
    while t < 2.5 {
        let step = fmu.step(t, 2.5 - t);
        fmu.ok(step.status);
        if step.early_return {
            assert!(step.event_handling_needed, "{step:?}");
            stops.push(step.last_successful_time);
            unsafe {
                fmu.ok(f3::fmi3EnterEventMode::<M>(fmu.c));
                fmu.ok(f3::fmi3EnterStepMode::<M>(fmu.c));
            }
        }
        t = step.last_successful_time;
    }
    assert_eq!(stops.len(), 2, "{stops:?}");
    for (stop, event) in stops.iter().zip([1.0, 2.0]) {
        assert!((stop - event).abs() <= 1e-13, "{stops:?}");
    }
    assert!((y(&fmu) - 2.5).abs() <= 1e-12);
}

#[test]
fn without_fmu_states_the_step_never_returns_early() {
    // Returning early rewinds, which needs FMU states: the states-less model completes.
    let fmu = Fmu3::<Accumulator<Bare>>::running(&[1.0], true, Some(Answer::ReturnEarly));
    let step = fmu.step(0.0, 2.5);
    assert_eq!((step.status, step.early_return), (OK, false));
    // And it tells the importer so: canReturnEarly is false at each update.
    assert_eq!(fmu.updates(), [(1.0, false), (2.0, false)]);
    assert_eq!(y(&fmu), 2.5);
}

#[test]
fn last_successful_time_is_in_the_frame_of_a_master_adding_up_its_steps() {
    // A master that adds up h = 0.1 drifts from the FMU's exact clock; each early return must
    // lie between the point it passed and that point plus its step, and going on from it must
    // be accepted (section 4.2.1).
    let fmu = Full3::running(&[0.7], true, Some(Answer::ReturnEarly));
    let mut t = 0.0f64;
    let (mut returns, mut steps) = (0, 0);
    while steps < 100 {
        let h = 0.1;
        let step = fmu.step(t, h);
        fmu.ok(step.status);
        let last = step.last_successful_time;
        assert!(t <= last && last <= t + h, "t = {t}: {step:?}");
        if step.early_return {
            returns += 1;
            t = last;
        } else {
            assert_eq!(last, t + h);
            t += h;
            steps += 1;
        }
    }
    // y = 0.7 t passes 1..=6 in the 10 s run (7 at t = 10.0 is its end, within rounding).
    assert!((6..=7).contains(&returns), "{returns}");
}

// ------------------------------------------------------------------------------------------
// Calls from inside intermediateUpdate.

/// Calls `inside` from the first intermediate update of a 0 → 2.5 step and returns the
/// instance, the step's status and the status `inside` got.
fn from_inside(inside: fn(Fmi3Instance) -> i32) -> (Full3, i32, i32) {
    let fmu = rising(true, Answer::Continue);
    let got = Arc::new(Mutex::new(None));
    let (c, seen) = (fmu.c as usize, got.clone());
    *fmu.importer.inside.lock().unwrap() = Some(Box::new(move || {
        let mut seen = seen.lock().unwrap();
        if seen.is_none() {
            *seen = Some(inside(c as Fmi3Instance));
        }
    }));
    let step = fmu.step(0.0, 2.5);
    let status = got.lock().unwrap().expect("the callback ran");
    (fmu, step.status, status)
}

#[test]
fn every_function_called_from_inside_intermediate_update_is_refused_and_the_step_goes_on() {
    let mut calls: Vec<(&str, Attempt)> = state_machine_rows()
        .into_iter()
        .map(|(name, attempt, _)| (name, attempt))
        .collect();
    calls.extend([
        (
            "fmi3SetDebugLogging",
            (|c| unsafe { f3::fmi3SetDebugLogging::<M>(c, 1, 0, null()) }) as Attempt,
        ),
        ("fmi3Reset", |c| unsafe { f3::fmi3Reset::<M>(c) }),
        ("fmi3GetFMUState", |c| unsafe {
            let mut s = null_mut();
            f3::fmi3GetFMUState::<M>(c, &mut s)
        }),
        ("fmi3SerializedFMUStateSize", |c| unsafe {
            let mut n = 0;
            f3::fmi3SerializedFMUStateSize::<M>(c, null_mut(), &mut n)
        }),
        ("fmi3GetOutputDerivatives", |c| unsafe {
            let mut v = 0.0;
            f3::fmi3GetOutputDerivatives::<M>(c, &vr::Y, 1, &1, &mut v, 1)
        }),
        ("fmi3SetTime", |c| unsafe { f3::fmi3SetTime::<M>(c, 1.0) }),
        ("fmi3GetFloat32", |c| unsafe {
            let mut v = 0.0f32;
            f3::fmi3GetFloat32::<M>(c, &vr::Y, 1, &mut v, 1)
        }),
        ("fmi3GetInt32", |c| unsafe {
            let mut v = 0i32;
            f3::fmi3GetInt32::<M>(c, &vr::Y, 1, &mut v, 1)
        }),
        ("fmi3GetUInt64", |c| unsafe {
            let mut v = 0u64;
            f3::fmi3GetUInt64::<M>(c, &vr::Y, 1, &mut v, 1)
        }),
        ("fmi3GetBoolean", |c| unsafe {
            let mut v = 0u8;
            f3::fmi3GetBoolean::<M>(c, &vr::Y, 1, &mut v, 1)
        }),
        ("fmi3GetString", |c| unsafe {
            let mut v = null();
            f3::fmi3GetString::<M>(c, &vr::Y, 1, &mut v, 1)
        }),
        ("fmi3GetBinary", |c| unsafe {
            let (mut size, mut v) = (0usize, null());
            f3::fmi3GetBinary::<M>(c, &vr::Y, 1, &mut size, &mut v, 1)
        }),
        ("fmi3GetClock", |c| unsafe {
            let mut v = 0u8;
            f3::fmi3GetClock::<M>(c, &vr::Y, 1, &mut v)
        }),
        ("fmi3SetFloat32", |c| unsafe {
            f3::fmi3SetFloat32::<M>(c, &vr::U, 1, &2.0, 1)
        }),
        ("fmi3SetInt64", |c| unsafe {
            f3::fmi3SetInt64::<M>(c, &vr::U, 1, &2, 1)
        }),
        ("fmi3SetBoolean", |c| unsafe {
            f3::fmi3SetBoolean::<M>(c, &vr::U, 1, &1, 1)
        }),
        ("fmi3SetString", |c| unsafe {
            f3::fmi3SetString::<M>(c, &vr::U, 1, &c"2".as_ptr(), 1)
        }),
        ("fmi3SetBinary", |c| unsafe {
            let byte = 2u8;
            f3::fmi3SetBinary::<M>(c, &vr::U, 1, &1, &(&byte as *const u8), 1)
        }),
        ("fmi3SetClock", |c| unsafe {
            f3::fmi3SetClock::<M>(c, &vr::U, 1, &1)
        }),
        ("fmi3GetNumberOfVariableDependencies", |c| unsafe {
            let mut n = 0;
            f3::fmi3GetNumberOfVariableDependencies::<M>(c, vr::Y, &mut n)
        }),
        ("fmi3SetFMUState", |c| unsafe {
            f3::fmi3SetFMUState::<M>(c, null_mut())
        }),
        ("fmi3FreeFMUState", |c| unsafe {
            let mut s = null_mut();
            f3::fmi3FreeFMUState::<M>(c, &mut s)
        }),
        ("fmi3SerializeFMUState", |c| unsafe {
            let mut bytes = [0u8; 8];
            f3::fmi3SerializeFMUState::<M>(c, null_mut(), bytes.as_mut_ptr(), 8)
        }),
        ("fmi3DeserializeFMUState", |c| unsafe {
            let (bytes, mut s) = ([0u8; 8], null_mut());
            f3::fmi3DeserializeFMUState::<M>(c, bytes.as_ptr(), 8, &mut s)
        }),
        ("fmi3GetDirectionalDerivative", |c| unsafe {
            let mut v = 0.0;
            f3::fmi3GetDirectionalDerivative::<M>(c, &vr::Y, 1, &vr::U, 1, &1.0, 1, &mut v, 1)
        }),
        ("fmi3EnterConfigurationMode", |c| unsafe {
            f3::fmi3EnterConfigurationMode::<M>(c)
        }),
        ("fmi3EvaluateDiscreteStates", |c| unsafe {
            f3::fmi3EvaluateDiscreteStates::<M>(c)
        }),
        ("fmi3EnterContinuousTimeMode", |c| unsafe {
            f3::fmi3EnterContinuousTimeMode::<M>(c)
        }),
        ("fmi3ActivateModelPartition", |c| unsafe {
            f3::fmi3ActivateModelPartition::<M>(c, vr::U, 1.0)
        }),
    ]);
    for (name, call) in calls {
        let (fmu, step, inside) = from_inside(call);
        assert_eq!(inside, ERROR, "{name} from inside");
        // The refusal names the function and why, through the instance's logger.
        let messages = fmu.take_messages();
        let refusal = messages
            .iter()
            .find(|m| m.status == ERROR)
            .unwrap_or_else(|| panic!("{name}: no message: {messages:#?}"));
        assert!(
            refusal
                .text
                .starts_with(&format!("{name}: called from inside")),
            "{refusal:?}"
        );
        // The step went on as if nothing had been called.
        assert_eq!(step, OK, "{name}");
        assert_eq!(y(&fmu), 2.5, "{name}");
        assert_eq!(fmu.updates(), [(1.0, true), (2.0, true)], "{name}");
    }
}

#[test]
fn terminate_from_inside_is_refused_and_allowed_after_the_step() {
    let (fmu, step, inside) = from_inside(|c| unsafe { f3::fmi3Terminate::<M>(c) });
    assert_eq!((step, inside), (OK, ERROR));
    fmu.ok(unsafe { f3::fmi3Terminate::<M>(fmu.c) });
    // Terminated: a step is refused, the values can still be read.
    assert_refused(&fmu, fmu.step(2.5, 0.1).status, "fmi3DoStep", &[]);
    assert_eq!(y(&fmu), 2.5);
}

#[test]
fn free_instance_from_inside_is_deferred_until_the_step_returns() {
    #[global_allocator]
    static GLOBAL: fmi_test_support::alloc::Counting = fmi_test_support::alloc::Counting;
    // Warm-up: what the layer keeps for the process on its first use (the panic hook, the
    // registry of live instances) is not the instance's.
    drop(from_inside(|_| OK));
    let mut outcome = (0, 0);
    let retained = fmi_test_support::alloc::retained_by(|| {
        let (fmu, step, _) = from_inside(|c| {
            unsafe { f3::fmi3FreeInstance::<M>(c) };
            OK
        });
        // The step completed before the instance went: its status and updates are whole.
        outcome = (step, fmu.updates().len());
        // The instance is gone: the test's own free must not run again.
        let fmu = std::mem::ManuallyDrop::new(fmu);
        drop(unsafe { std::ptr::read(&fmu.importer) });
    });
    assert_eq!(outcome, (OK, 2));
    assert_eq!(retained, 0, "bytes left after the deferred free");
}

// ------------------------------------------------------------------------------------------
// Instances of another model, FMU states across instances and models.

#[test]
fn an_instance_of_another_model_is_refused_through_its_own_logger_and_left_alone() {
    let other = Fmu3::<Accumulator<StatesOnly>>::running(&[1.0], false, None);
    other.ok(other.step(0.0, 0.5).status);
    let c = other.c;
    let mut v = f64::NAN;
    let statuses = unsafe {
        [
            f3::fmi3GetFloat64::<M>(c, &vr::Y, 1, &mut v, 1),
            f3::fmi3SetFloat64::<M>(c, &vr::U, 1, &5.0, 1),
            {
                let (mut a, mut b, mut e, mut last) = (0u8, 0u8, 0u8, 0.0);
                f3::fmi3DoStep::<M>(c, 0.5, 0.5, 1, &mut a, &mut b, &mut e, &mut last)
            },
            f3::fmi3Terminate::<M>(c),
        ]
    };
    assert_eq!(statuses, [ERROR; 4]);
    assert!(v.is_nan(), "nothing written");
    unsafe { f3::fmi3FreeInstance::<M>(c) };
    let messages = other.take_messages();
    assert_eq!(messages.len(), 5, "{messages:#?}");
    for (m, name) in messages.iter().zip([
        "fmi3GetFloat64",
        "fmi3SetFloat64",
        "fmi3DoStep",
        "fmi3Terminate",
        "fmi3FreeInstance",
    ]) {
        assert_eq!(m.status, ERROR);
        assert!(
            m.text
                .starts_with(&format!("{name}: the instance was made by another FMU's")),
            "{m:?}"
        );
    }
    // Untouched: still running, at t = 0.5 with y = 0.5, and it steps on.
    assert_eq!(other.get(&[vr::U, vr::Y]), [1.0, 0.5]);
    other.ok(other.step(0.5, 0.5).status);
    assert_eq!(other.get(&[vr::Y]), [1.0]);
}

#[test]
fn a_state_belongs_to_its_instance_and_its_bytes_move_it_to_another() {
    let a = Full3::running(&[2.0], false, None);
    let b = Full3::running(&[1.0], false, None);
    a.ok(a.step(0.0, 0.5).status);
    let mut state = null_mut();
    unsafe { a.ok(f3::fmi3GetFMUState::<M>(a.c, &mut state)) };
    // Another instance's handle is not one of b's: refused, b unchanged.
    let status = unsafe { f3::fmi3SetFMUState::<M>(b.c, state) };
    assert_refused(&b, status, "fmi3SetFMUState", &[]);
    assert_eq!(b.get(&[vr::U, vr::Y]), [1.0, 0.0]);
    // Its bytes are the way over: b takes a's time, input and output, and steps on as a does.
    let bytes = a.serialized();
    let mut moved = null_mut();
    unsafe {
        b.ok(f3::fmi3DeserializeFMUState::<M>(
            b.c,
            bytes.as_ptr(),
            bytes.len(),
            &mut moved,
        ));
        b.ok(f3::fmi3SetFMUState::<M>(b.c, moved));
        b.ok(f3::fmi3FreeFMUState::<M>(b.c, &mut moved));
    }
    assert!(moved.is_null(), "a freed state's handle is set to NULL");
    assert_eq!(b.get(&[vr::U, vr::Y]), [2.0, 1.0]);
    a.ok(a.step(0.5, 0.25).status);
    b.ok(b.step(0.5, 0.25).status);
    assert_eq!(a.get(&[vr::Y]), b.get(&[vr::Y]));
    unsafe { a.ok(f3::fmi3FreeFMUState::<M>(a.c, &mut state)) };
}

#[test]
fn state_bytes_of_another_model_are_refused() {
    let a = Full3::running(&[2.0], false, None);
    let mut bytes = a.serialized();
    // The envelope names the model by its instantiation token after the 12-byte head; another
    // model's bytes carry another token (one digit changed, the checksum made good again).
    let at = bytes
        .windows(5)
        .position(|w| w == b"{5f0c")
        .expect("the token is in the bytes");
    bytes[at + 1] = b'6';
    fix_crc(&mut bytes);
    let mut state = null_mut();
    let status =
        unsafe { f3::fmi3DeserializeFMUState::<M>(a.c, bytes.as_ptr(), bytes.len(), &mut state) };
    assert_refused(&a, status, "fmi3DeserializeFMUState", &[]);
    assert!(state.is_null(), "no state handed out");
}

// ------------------------------------------------------------------------------------------
// Array sizes, logging categories, panics.

#[test]
fn value_counts_must_match_and_a_huge_count_stops_at_the_first_unknown_reference() {
    let fmu = Full3::running(&[1.0], false, None);
    let mut values = [7.0f64; 2];
    // nValues is the number of values: two scalars, two values.
    let status = unsafe {
        f3::fmi3GetFloat64::<M>(fmu.c, [vr::U, vr::Y].as_ptr(), 2, values.as_mut_ptr(), 1)
    };
    assert_refused(&fmu, status, "fmi3GetFloat64", &[]);
    assert_eq!(values, [7.0; 2], "a refused call writes nothing");
    // No Boolean variables: a Boolean read of any reference is refused, nothing written.
    let mut flag = [7u8];
    let status = unsafe { f3::fmi3GetBoolean::<M>(fmu.c, &vr::U, 1, flag.as_mut_ptr(), 1) };
    assert_refused(&fmu, status, "fmi3GetBoolean", &[]);
    assert_eq!(flag, [7]);
    let status = unsafe { f3::fmi3SetFloat64::<M>(fmu.c, &vr::U, 1, [3.0, 4.0].as_ptr(), 2) };
    assert_refused(&fmu, status, "fmi3SetFloat64", &[]);
    assert_eq!(fmu.get(&[vr::U]), [1.0]);
    // A count of 1e9 over two references, the second unknown: refused at it, nothing read
    // beyond (the arrays hold two entries).
    let vrs = [vr::U, 99];
    let status = unsafe {
        f3::fmi3GetFloat64::<M>(
            fmu.c,
            vrs.as_ptr(),
            1_000_000_000,
            values.as_mut_ptr(),
            1_000_000_000,
        )
    };
    assert_refused(&fmu, status, "fmi3GetFloat64", &["99"]);
}

#[test]
fn huge_category_counts_are_read_up_to_the_first_invalid_entry() {
    let fmu = Full3::running(&[1.0], false, None);
    let categories = [c"logEvents".as_ptr(), null()];
    for n in [1_000_000_000usize, usize::MAX] {
        let status = unsafe { f3::fmi3SetDebugLogging::<M>(fmu.c, 1, n, categories.as_ptr()) };
        assert_refused(&fmu, status, "fmi3SetDebugLogging", &[]);
    }
    let bad = [c"noSuchCategory".as_ptr()];
    let status = unsafe { f3::fmi3SetDebugLogging::<M>(fmu.c, 1, 1, bad.as_ptr()) };
    assert_refused(&fmu, status, "fmi3SetDebugLogging", &["noSuchCategory"]);
    // The instance goes on, and logEvents alone turns on the event lines.
    fmu.ok(unsafe { f3::fmi3SetDebugLogging::<M>(fmu.c, 1, 1, categories.as_ptr()) });
    fmu.ok(fmu.step(0.0, 1.5).status);
    let lines: Vec<String> = fmu
        .take_messages()
        .into_iter()
        .filter(|m| m.status == OK)
        .map(|m| m.text)
        .collect();
    assert_eq!(lines, ["y passes 1 at t = 1"]);
}

#[test]
fn a_panic_in_the_model_is_an_error_status_and_the_instance_is_dead_but_freeable() {
    let fmu = Full3::running(&[PANIC_INPUT], false, None);
    let step = fmu.step(0.0, 0.1);
    let messages = fmu.take_messages();
    assert!(step.status == FATAL || step.status == ERROR, "{step:?}");
    let m = messages
        .iter()
        .rev()
        .find(|m| m.status >= ERROR)
        .expect("a message");
    assert!(
        m.text
            .starts_with("fmi3DoStep: internal error: the test model's step panics"),
        "{m:?}"
    );
    // Only freeing (and the getters of the error state, for a non-fatal one) remain.
    let again = fmu.step(0.0, 0.1);
    assert_ne!(again.status, OK);
}

#[test]
fn output_derivatives_are_the_rates_of_continuous_outputs() {
    let fmu = Full3::running(&[3.0], false, None);
    let rate = |vr: u32, order: i32| {
        let mut v = f64::NAN;
        let status = unsafe { f3::fmi3GetOutputDerivatives::<M>(fmu.c, &vr, 1, &order, &mut v, 1) };
        (status, v)
    };
    // y' = gain u = 3 (FMI 3.0 section 4.2.3, orders up to maxOutputDerivativeOrder).
    assert_eq!(rate(vr::Y, 1), (OK, 3.0));
    assert_eq!(rate(vr::Y, 2).0, ERROR);
    assert_eq!(rate(vr::U, 1).0, ERROR);
    fmu.ok(fmu.step(0.0, 0.5).status);
    assert_eq!(rate(vr::Y, 1), (OK, 3.0));
}

#[test]
fn event_lines_reach_the_logger_when_the_importer_takes_intermediate_updates() {
    // With an intermediateUpdate callback the step reports its events to the importer first;
    // the logEvents lines still come, for the events the step took.
    let fmu = Full3::running(&[1.0], false, Some(Answer::Continue));
    let events = [c"logEvents".as_ptr()];
    fmu.ok(unsafe { f3::fmi3SetDebugLogging::<M>(fmu.c, 1, 1, events.as_ptr()) });
    fmu.ok(fmu.step(0.0, 2.5).status);
    let lines: Vec<_> = fmu.take_messages().into_iter().map(|m| m.text).collect();
    assert_eq!(lines, ["y passes 1 at t = 1", "y passes 2 at t = 2"]);
}

#[test]
fn the_models_own_category_is_logged_alone_when_selected() {
    let fmu = Full3::running(&[2.0], false, Some(Answer::Continue));
    let own = [c"logSteps".as_ptr()];
    fmu.ok(unsafe { f3::fmi3SetDebugLogging::<M>(fmu.c, 1, 1, own.as_ptr()) });
    fmu.ok(fmu.step(0.0, 0.75).status);
    let lines: Vec<_> = fmu
        .take_messages()
        .into_iter()
        .map(|m| (m.category, m.text))
        .collect();
    assert_eq!(
        lines,
        [(
            "logSteps".to_string(),
            "step from t = 0 by 0.75: y' = 2".to_string()
        )]
    );
}

#[test]
fn early_returns_late_in_a_long_run_stop_at_the_event() {
    // After 1000 s, one ulp of time (1.1e-13 s) is more than an absolute event tolerance: the
    // FMU must still return at each event it was asked to (section 4.2.1), not complete the
    // step with a warning. y starts at 0 at t = 1000 and passes 1 at 1000 + 1/r.
    for k in 0..200 {
        let r = 1.0 + k as f64 * 0.0137;
        let fmu = Full3::running(&[0.0], true, Some(Answer::ReturnEarly));
        fmu.ok(fmu.step(0.0, 1000.0).status);
        fmu.ok(fmu.set(&[vr::U], &[r]));
        let step = fmu.step(1000.0, 1.0);
        assert_eq!(
            (step.status, step.early_return),
            (OK, true),
            "r = {r}: {step:?}"
        );
        let event = 1000.0 + 1.0 / r;
        let ulps = 16.0 * f64::EPSILON * 1000.0;
        assert!(
            (step.last_successful_time - event).abs() <= ulps,
            "r = {r}: {step:?}"
        );
        assert!((y(&fmu) - 1.0).abs() <= r * ulps, "r = {r}: {}", y(&fmu));
    }
}

#[test]
fn damaged_state_bytes_are_refused_with_what_is_wrong() {
    // The envelope: magic "FMUS", format version 2, 2 reserved bytes, the payload's length,
    // the payload, and a CRC-32 of everything before it.
    let fmu = Full3::running(&[2.0], false, None);
    let good = fmu.serialized();
    let header = |version: u16, length: u32| {
        let mut b = b"FMUS".to_vec();
        b.extend_from_slice(&version.to_le_bytes());
        b.extend_from_slice(&[0, 0]);
        b.extend_from_slice(&length.to_le_bytes());
        b
    };
    let with_crc = |mut b: Vec<u8>| {
        b.extend_from_slice(&[0; 4]);
        fix_crc(&mut b);
        b
    };
    let mut other_magic = good.clone();
    other_magic[0] = b'X';
    let mut flipped = good.clone();
    flipped[20] ^= 1;
    // One byte more at the payload's end, its length and the checksum made good.
    let mut longer = good[..good.len() - 4].to_vec();
    longer.push(0);
    let length = (longer.len() - 12) as u32;
    longer[8..12].copy_from_slice(&length.to_le_bytes());
    let longer = with_crc(longer);
    // A clock whose time is beyond the largest float: base 1.5e308 plus one step of 1e308.
    // The envelope's fields after its 12 bytes: the token's length and the token, the phase,
    // the start time, the stop time's flag and value, then base, step, steps, summed time.
    let token = fmi_layer_tests::model_description::GUID.len();
    let base = 12 + 2 + token + 1 + 8 + 1 + 8;
    let mut far_clock = good.clone();
    far_clock[base..base + 8].copy_from_slice(&1.5e308f64.to_le_bytes());
    far_clock[base + 8..base + 16].copy_from_slice(&1e308f64.to_le_bytes());
    far_clock[base + 16..base + 24].copy_from_slice(&1u64.to_le_bytes());
    fix_crc(&mut far_clock);
    // A state saved in the middle of a step, which no FMU state is (phase code 3).
    let mut mid_step = good.clone();
    mid_step[12 + 2 + token] = 3;
    fix_crc(&mut mid_step);
    // A clock whose steps alone add up beyond the largest time: 2 steps of 1e308 s.
    let mut far_steps = good.clone();
    far_steps[base..base + 8].copy_from_slice(&1e-300f64.to_le_bytes());
    far_steps[base + 8..base + 16].copy_from_slice(&1e308f64.to_le_bytes());
    far_steps[base + 16..base + 24].copy_from_slice(&2u64.to_le_bytes());
    fix_crc(&mut far_steps);
    let cases: [(&str, Vec<u8>, &str); 10] = [
        (
            "steps beyond the largest time",
            far_steps,
            "clock out of range",
        ),
        (
            "a phase inside a step",
            mid_step,
            "a phase no FMU state is saved in",
        ),
        (
            "a clock beyond the largest time",
            far_clock,
            "clock out of range",
        ),
        ("a byte more", longer, "trailing bytes"),
        ("15 bytes", good[..15].to_vec(), "15 bytes are too few"),
        ("another magic", other_magic, "bad magic"),
        (
            "version 3",
            with_crc(header(3, 0)),
            "version 3 is not supported",
        ),
        (
            "a wrong length",
            with_crc(header(2, 7)),
            "declares 7 payload bytes but holds 0",
        ),
        ("a flipped bit", flipped, "checksum mismatch"),
        ("an empty payload", with_crc(header(2, 0)), "malformed"),
    ];
    for (what, bytes, words) in cases {
        let mut state = null_mut();
        let status = unsafe {
            f3::fmi3DeserializeFMUState::<M>(fmu.c, bytes.as_ptr(), bytes.len(), &mut state)
        };
        assert_refused(&fmu, status, "fmi3DeserializeFMUState", &[words]);
        assert!(state.is_null(), "{what}: no state handed out");
    }
    // The good bytes still go back in.
    let mut state = null_mut();
    unsafe {
        fmu.ok(f3::fmi3DeserializeFMUState::<M>(
            fmu.c,
            good.as_ptr(),
            good.len(),
            &mut state,
        ));
        fmu.ok(f3::fmi3FreeFMUState::<M>(fmu.c, &mut state));
    }
}

#[test]
fn an_output_that_overflows_is_refused_not_read() {
    // y = u h passes the largest float: the step is the model's, the read is the layer's, and
    // it must not hand out an infinity as fine.
    let fmu = Full3::running(&[f64::MAX], false, None);
    fmu.ok(fmu.step(0.0, 10.0).status);
    let mut y = 0.0;
    let status = unsafe { f3::fmi3GetFloat64::<M>(fmu.c, &vr::Y, 1, &mut y, 1) };
    assert_refused(&fmu, status, "fmi3GetFloat64", &["y is not finite"]);
}
