//! The layer's FMI 2.0 Co-Simulation rules through the C ABI, against the minimal model
//! (`y = gain u t` from 0). Each rule is read from the FMI 2.0 standard:
//! - section 4.2.4, the Co-Simulation state machine: which functions each state allows; a call
//!   outside its states is an error;
//! - section 2.1.5: a callback may not call the FMU back; the layer refuses such a call, and
//!   defers `fmi2FreeInstance` from inside a callback until the running call returns;
//! - section 4.2.2 (`fmi2DoStep`): `currentCommunicationPoint` is the FMU's time and the step
//!   size is positive;
//! - section 2.1.3: messages go through the logger with a category, the format a string to
//!   print as it is.

use fmi_layer::fmi2::CallbackFunctions as Fmi2CallbackFunctions;
use fmi_layer_tests::model_description::{self as md, vr};
use fmi_layer_tests::{Accumulator, PANIC_INPUT};
use fmi_test_support::fmi2::{
    self, ERROR, FATAL, Fmi2Exports, Fmu, Log, LoggerFn, OK, assert_refused, variadic,
};
use std::ffi::{c_char, c_int, c_void};
use std::ptr::{null, null_mut};
use std::sync::atomic::{AtomicUsize, Ordering::SeqCst};

fmi_test_support::fmi2_exports!(Exports: fmi_layer_tests::fmi2,
    guid = md::GUID, inputs = &md::group::INPUTS);

const F: fmi2::Fmi2Functions = Exports::FUNCTIONS;

#[test]
fn null_and_foreign_components_are_refused_by_every_export() {
    fmi2::refuses_null_and_foreign_components::<Exports>(std::mem::size_of::<Accumulator>() + 512);
}

/// The states of section 4.2.4 that the model reaches.
#[derive(Clone, Copy, Debug, PartialEq)]
enum State {
    Instantiated,
    InitializationMode,
    StepComplete,
    Terminated,
}

fn in_state(state: State) -> Fmu<Exports> {
    let fmu = Fmu::<Exports>::new();
    unsafe {
        if state == State::Instantiated {
            return fmu;
        }
        fmu.ok(fmu.setup());
        fmu.ok((F.enter_initialization_mode)(fmu.c));
        if state == State::InitializationMode {
            return fmu;
        }
        fmu.ok((F.exit_initialization_mode)(fmu.c));
        if state == State::Terminated {
            fmu.ok((F.terminate)(fmu.c));
        }
    }
    fmu
}

type Attempt = fn(*mut c_void) -> c_int;

fn state_machine_rows() -> Vec<(&'static str, Attempt, &'static [State])> {
    use State::*;
    vec![
        (
            "fmi2SetupExperiment",
            |c| unsafe { (F.setup_experiment)(c, 0, 0.0, 0.0, 0, 0.0) },
            &[Instantiated],
        ),
        (
            "fmi2EnterInitializationMode",
            |c| unsafe { (F.enter_initialization_mode)(c) },
            &[Instantiated],
        ),
        (
            "fmi2ExitInitializationMode",
            |c| unsafe { (F.exit_initialization_mode)(c) },
            &[InitializationMode],
        ),
        (
            "fmi2DoStep",
            |c| unsafe { (F.do_step)(c, 0.0, 0.25, 1) },
            &[StepComplete],
        ),
        (
            "fmi2Terminate",
            |c| unsafe { (F.terminate)(c) },
            &[StepComplete],
        ),
        (
            "fmi2GetReal",
            |c| unsafe {
                let mut v = 0.0;
                (F.get_real)(c, &vr::Y, 1, &mut v)
            },
            &[InitializationMode, StepComplete, Terminated],
        ),
        (
            // An input: settable before, in and after initialization (section 4.2.4).
            "fmi2SetReal",
            |c| unsafe { (F.set_real)(c, &vr::U, 1, &2.0) },
            &[Instantiated, InitializationMode, StepComplete],
        ),
        (
            // A fixed parameter: only before initialization ends (section 2.2.7, variability).
            "fmi2SetReal",
            |c| unsafe { (F.set_real)(c, &vr::GAIN, 1, &2.0) },
            &[Instantiated, InitializationMode],
        ),
        (
            // Only while an asynchronous step runs, which this FMU never has.
            "fmi2CancelStep",
            |c| unsafe { (F.cancel_step)(c) },
            &[],
        ),
    ]
}

#[test]
fn each_call_is_taken_exactly_in_the_states_the_standard_allows_it() {
    use State::*;
    for state in [Instantiated, InitializationMode, StepComplete, Terminated] {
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
fn reset_returns_to_instantiated_with_the_start_values() {
    for state in [
        State::InitializationMode,
        State::StepComplete,
        State::Terminated,
    ] {
        let fmu = in_state(state);
        if state == State::StepComplete {
            fmu.ok(fmu.set(&[vr::U], &[3.0]));
            fmu.ok(fmu.step(0.0, 0.5));
        }
        fmu.ok(unsafe { (F.reset)(fmu.c) });
        let mut v = f64::NAN;
        let status = unsafe { (F.get_real)(fmu.c, &vr::Y, 1, &mut v) };
        assert_refused(&fmu, status, "fmi2GetReal", &[]);
        fmu.ok(fmu.setup());
        fmu.ok(unsafe { (F.enter_initialization_mode)(fmu.c) });
        assert_eq!(
            fmu.get(&[vr::U, vr::GAIN, vr::Y]),
            [0.0, 1.0, 0.0],
            "after {state:?}"
        );
    }
}

#[test]
fn reset_keeps_the_log_settings() {
    // fmi2Reset returns the variables to their start values; the importer's debug logging
    // choice is its own, not the model's, and stays.
    let fmu = Fmu::<Exports>::running([2.0]);
    let events = [c"logEvents".as_ptr()];
    fmu.ok(unsafe { (F.set_debug_logging)(fmu.c, 1, 1, events.as_ptr()) });
    fmu.ok(unsafe { (F.reset)(fmu.c) });
    fmu.ok(fmu.setup());
    fmu.ok(unsafe { (F.enter_initialization_mode)(fmu.c) });
    fmu.ok(fmu.set(&[vr::U], &[2.0]));
    fmu.ok(unsafe { (F.exit_initialization_mode)(fmu.c) });
    fmu.take_messages();
    fmu.ok(fmu.step(0.0, 0.75));
    let lines: Vec<_> = fmu.take_messages().into_iter().map(|m| m.text).collect();
    assert_eq!(lines, ["y passes 1 at t = 0.5"]);
}

#[test]
fn steps_start_at_the_fmus_time_and_have_a_positive_size() {
    let fmu = Fmu::<Exports>::running([2.0]);
    fmu.ok(fmu.step(0.0, 0.5));
    for (t, h, word) in [
        (0.0, 0.5, "currentCommunicationPoint"),
        (0.7, 0.5, "currentCommunicationPoint"),
        (f64::NAN, 0.1, "currentCommunicationPoint"),
        (0.5, 0.0, "communicationStepSize"),
        (0.5, -0.1, "communicationStepSize"),
        (0.5, f64::NAN, "communicationStepSize"),
    ] {
        assert_refused(&fmu, fmu.step(t, h), "fmi2DoStep", &[word]);
    }
    // Nothing moved: y = 2 t at t = 0.5, and the next step from there is taken.
    assert_eq!(fmu.get(&[vr::Y]), [1.0]);
    fmu.ok(fmu.step(0.5, 0.25));
    assert_eq!(fmu.get(&[vr::Y]), [1.5]);
}

#[test]
fn unknown_references_and_null_arrays_are_refused_and_change_nothing() {
    let fmu = Fmu::<Exports>::running([2.0]);
    let mut values = [7.0; 2];
    let status = unsafe { (F.get_real)(fmu.c, [vr::U, 99].as_ptr(), 2, values.as_mut_ptr()) };
    assert_refused(&fmu, status, "fmi2GetReal", &["99"]);
    let status = unsafe { (F.set_real)(fmu.c, [vr::U, 99].as_ptr(), 2, [5.0, 5.0].as_ptr()) };
    assert_refused(&fmu, status, "fmi2SetReal", &["99"]);
    assert_eq!(fmu.get(&[vr::U]), [2.0], "all or nothing");
    // The output is not settable; a non-finite input is not a value.
    let status = fmu.set(&[vr::Y], &[1.0]);
    assert_refused(&fmu, status, "fmi2SetReal", &[]);
    let status = fmu.set(&[vr::U], &[f64::INFINITY]);
    assert_refused(&fmu, status, "fmi2SetReal", &[]);
    let status = unsafe { (F.get_real)(fmu.c, &vr::U, 1, null_mut()) };
    assert_refused(&fmu, status, "fmi2GetReal", &["NULL"]);
    let status = unsafe { (F.set_real)(fmu.c, null(), 1, [1.0].as_ptr()) };
    assert_refused(&fmu, status, "fmi2SetReal", &["NULL"]);
    // No Integer, Boolean or String variables: every reference is unknown.
    let mut i = [5 as c_int];
    let status = unsafe { (F.get_integer)(fmu.c, &vr::U, 1, i.as_mut_ptr()) };
    assert_refused(&fmu, status, "fmi2GetInteger", &[]);
    assert_eq!(i, [5]);
    let status = unsafe { (F.get_boolean)(fmu.c, &vr::U, 1, i.as_mut_ptr()) };
    assert_refused(&fmu, status, "fmi2GetBoolean", &[]);
    assert_eq!(i, [5]);
    assert_eq!(fmu.get(&[vr::U]), [2.0]);
}

#[test]
fn huge_category_counts_are_read_up_to_the_first_invalid_entry() {
    let fmu = Fmu::<Exports>::running([1.0]);
    let categories = [c"logEvents".as_ptr(), null()];
    for n in [1_000_000_000usize, usize::MAX] {
        let status = unsafe { (F.set_debug_logging)(fmu.c, 1, n, categories.as_ptr()) };
        assert_refused(&fmu, status, "fmi2SetDebugLogging", &[]);
    }
    let bad = [c"noSuchCategory".as_ptr()];
    let status = unsafe { (F.set_debug_logging)(fmu.c, 1, 1, bad.as_ptr()) };
    assert_refused(&fmu, status, "fmi2SetDebugLogging", &["noSuchCategory"]);
    // Each category the XML declares is one to select (section 2.1.5).
    for name in [
        c"logEvents",
        c"logSteps",
        c"logStatusWarning",
        c"logStatusError",
    ] {
        let one = [name.as_ptr()];
        fmu.ok(unsafe { (F.set_debug_logging)(fmu.c, 1, 1, one.as_ptr()) });
    }
    fmu.ok(unsafe { (F.set_debug_logging)(fmu.c, 1, 1, categories.as_ptr()) });
    fmu.ok(fmu.step(0.0, 2.5));
    let lines: Vec<_> = fmu
        .take_messages()
        .into_iter()
        .filter(|m| m.status == OK)
        .map(|m| (m.text, m.literal_format, m.instance))
        .collect();
    let expected = |k: u32| {
        (
            format!("y passes {k} at t = {k}"),
            true,
            "robust".to_string(),
        )
    };
    assert_eq!(lines, [expected(1), expected(2)]);
}

#[test]
fn a_panic_in_the_model_is_fatal_and_stays_in_the_fmu() {
    let fmu = Fmu::<Exports>::running([PANIC_INPUT]);
    let status = fmu.step(0.0, 0.1);
    assert_eq!(status, FATAL, "{:#?}", fmu.messages());
    let m = fmu.take_messages();
    assert!(
        m.last()
            .is_some_and(|m| m.text == "fmi2DoStep: internal error: the test model's step panics"),
        "{m:#?}"
    );
    // Fatal (section 4.2.4): nothing but freeing is allowed any more.
    assert_ne!(fmu.step(0.0, 0.1), OK);
    let mut v = 0.0;
    assert_ne!(unsafe { (F.get_real)(fmu.c, &vr::Y, 1, &mut v) }, OK);
    assert_ne!(unsafe { (F.reset)(fmu.c) }, OK);
}

// ------------------------------------------------------------------------------------------
// Calls from inside the logger.

/// An importer whose logger, at the first Error message, runs its action on the instance.
struct Calling {
    log: Log,
    c: AtomicUsize,
    action: fn(*mut c_void) -> c_int,
    /// The action's status (usize::MAX before it ran).
    got: AtomicUsize,
}

unsafe extern "C" fn calling_logger(
    env: *mut c_void,
    instance: *const c_char,
    status: c_int,
    category: *const c_char,
    format: *const c_char,
    arg: *const c_char,
) {
    let calling = unsafe { &*(env as *const Calling) };
    unsafe {
        fmi2::record(
            &calling.log as *const Log as *mut c_void,
            instance,
            status,
            category,
            format,
            arg,
        )
    };
    let c = calling.c.swap(0, SeqCst);
    if status == ERROR && c != 0 {
        let got = (calling.action)(c as *mut c_void);
        calling.got.store(got as usize, SeqCst);
    }
}

/// Instantiates with the calling logger, initializes with u = 2, and makes a refused call
/// (a step from the wrong time); returns that call's status and the importer.
fn refused_call_with(action: fn(*mut c_void) -> c_int) -> (c_int, Box<Calling>, *mut c_void) {
    let calling = Box::new(Calling {
        log: Log::default(),
        c: AtomicUsize::new(0),
        action,
        got: AtomicUsize::new(usize::MAX),
    });
    let callbacks = Box::new(Fmi2CallbackFunctions {
        logger: Some(variadic(calling_logger as LoggerFn)),
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: &*calling as *const Calling as *mut c_void,
    });
    let guid = fmi2::guid::<Exports>();
    let c = unsafe {
        (F.instantiate)(
            c"robust".as_ptr(),
            1,
            guid.as_ptr(),
            null(),
            &*callbacks,
            0,
            0,
        )
    };
    assert!(!c.is_null());
    unsafe {
        assert_eq!((F.setup_experiment)(c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!((F.enter_initialization_mode)(c), OK);
        assert_eq!((F.set_real)(c, &vr::U, 1, &2.0), OK);
        assert_eq!((F.exit_initialization_mode)(c), OK);
    }
    calling.c.store(c as usize, SeqCst);
    let status = unsafe { (F.do_step)(c, 5.0, 0.1, 1) };
    // The callbacks outlive every call (the instance keeps a pointer to them).
    std::mem::forget(callbacks);
    (status, calling, c)
}

#[test]
fn a_call_from_inside_the_logger_is_refused_and_the_instance_goes_on() {
    let (status, calling, c) = refused_call_with(|c| unsafe { (F.do_step)(c, 0.0, 0.5, 1) });
    assert_eq!(status, ERROR);
    assert_eq!(calling.got.load(SeqCst), ERROR as usize);
    let messages = calling.log.0.lock().unwrap().clone();
    assert!(
        messages
            .iter()
            .any(|m| m.text.starts_with("fmi2DoStep: called from inside")),
        "{messages:#?}"
    );
    unsafe {
        // The nested step did not run: the instance is still at t = 0 and steps from there.
        assert_eq!((F.do_step)(c, 0.0, 0.5, 1), OK);
        let mut y = 0.0;
        assert_eq!((F.get_real)(c, &vr::Y, 1, &mut y), OK);
        assert_eq!(y, 1.0);
        (F.free_instance)(c);
    }
}

#[test]
fn free_instance_from_inside_the_logger_is_deferred_until_the_call_returns() {
    #[global_allocator]
    static GLOBAL: fmi_test_support::alloc::Counting = fmi_test_support::alloc::Counting;
    // Warm-up: what the layer keeps for the process on its first use (the panic hook, the
    // registry of live instances) is not the instance's.
    drop(Fmu::<Exports>::running([1.0]));
    let mut status = OK;
    let retained = fmi_test_support::alloc::retained_by(|| {
        let (s, calling, c) = refused_call_with(|c| {
            unsafe { (F.free_instance)(c) };
            OK
        });
        status = s;
        assert_eq!(calling.got.load(SeqCst), OK as usize, "the free ran inside");
        let _ = c; // freed: never to be passed again
        drop(calling);
    });
    assert_eq!(status, ERROR, "the refused step's own status");
    // Everything but the callbacks the test leaked on purpose is returned.
    assert_eq!(
        retained,
        std::mem::size_of::<Fmi2CallbackFunctions>() as isize,
        "bytes left after the deferred free"
    );
}

// ------------------------------------------------------------------------------------------
// The model's own log category, lastSuccessfulTime.

#[test]
fn the_models_own_category_is_logged_alone_when_selected() {
    let fmu = Fmu::<Exports>::running([2.0]);
    let own = [c"logSteps".as_ptr()];
    fmu.ok(unsafe { (F.set_debug_logging)(fmu.c, 1, 1, own.as_ptr()) });
    fmu.ok(fmu.step(0.0, 0.75));
    let lines: Vec<_> = fmu
        .take_messages()
        .into_iter()
        .map(|m| (m.category, m.text))
        .collect();
    // One line of the step, none of logEvents (y passed 1 at t = 0.5).
    assert_eq!(
        lines,
        [(
            "logSteps".to_string(),
            "step from t = 0 by 0.75: y' = 2".to_string()
        )]
    );
}

#[test]
fn last_successful_time_is_the_end_of_the_last_step() {
    // Section 4.2.3: fmi2GetRealStatus(fmi2LastSuccessfulTime).
    const LAST_SUCCESSFUL_TIME: c_int = 2;
    let fmu = Fmu::<Exports>::running([2.0]);
    for (t, h) in [(0.0, 0.5), (0.5, 0.25)] {
        fmu.ok(fmu.step(t, h));
        let mut last = f64::NAN;
        fmu.ok(unsafe { (F.get_real_status)(fmu.c, LAST_SUCCESSFUL_TIME, &mut last) });
        assert_eq!(last, t + h);
    }
}

// ------------------------------------------------------------------------------------------
// Input and output derivatives, on the flavour that declares them (through the layer's generic
// FMI 2.0 functions: the library exports the flavour without them).

mod derivatives {
    use super::*;
    use fmi_layer::fmi2 as f2;
    use fmi_layer_tests::Full;
    type M = Accumulator<Full>;

    struct Running {
        c: *mut c_void,
        _log: Box<Log>,
        _callbacks: Box<Fmi2CallbackFunctions>,
    }

    impl Drop for Running {
        fn drop(&mut self) {
            unsafe { f2::fmi2FreeInstance::<M>(self.c) };
        }
    }

    fn running(u: f64) -> Running {
        let log = Box::<Log>::default();
        let callbacks = fmi2::callbacks::recording(&log);
        let guid = fmi2::guid::<Exports>();
        unsafe {
            let c = f2::fmi2Instantiate::<M>(
                c"full".as_ptr(),
                1,
                guid.as_ptr(),
                null(),
                &*callbacks,
                0,
                0,
            );
            assert!(!c.is_null());
            assert_eq!(f2::fmi2SetupExperiment::<M>(c, 0, 0.0, 0.0, 0, 0.0), OK);
            assert_eq!(f2::fmi2EnterInitializationMode::<M>(c), OK);
            assert_eq!(f2::fmi2SetReal::<M>(c, &vr::U, 1, &u), OK);
            // No motion before initialization ends: nothing to differentiate.
            let mut v = 0.0;
            assert_eq!(
                f2::fmi2GetRealOutputDerivatives::<M>(c, &vr::Y, 1, &1, &mut v),
                ERROR
            );
            assert_eq!(f2::fmi2ExitInitializationMode::<M>(c), OK);
            Running {
                c,
                _log: log,
                _callbacks: callbacks,
            }
        }
    }

    fn y(r: &Running) -> f64 {
        let mut v = f64::NAN;
        assert_eq!(unsafe { f2::fmi2GetReal::<M>(r.c, &vr::Y, 1, &mut v) }, OK);
        v
    }

    fn rate(r: &Running, vr: u32, order: c_int) -> (c_int, f64) {
        let mut v = f64::NAN;
        let status = unsafe { f2::fmi2GetRealOutputDerivatives::<M>(r.c, &vr, 1, &order, &mut v) };
        (status, v)
    }

    /// Section 4.2.1: an input derivative belongs to the value it came with; it holds until
    /// the input or its derivative is set again. y' = u, with u moving along the derivative.
    #[test]
    fn an_input_derivative_holds_until_the_input_is_set_again() {
        let r = running(1.0);
        unsafe {
            assert_eq!(
                f2::fmi2SetRealInputDerivatives::<M>(r.c, &vr::U, 1, &1, &2.0),
                OK
            );
            assert_eq!(f2::fmi2DoStep::<M>(r.c, 0.0, 0.5, 1), OK);
            // u: 1 -> 2 over the step, y = 0.5 + 2 * 0.5^2 / 2.
            assert_eq!(y(&r), 0.75);
            assert_eq!(f2::fmi2DoStep::<M>(r.c, 0.5, 0.5, 1), OK);
            // Still rising: u 2 -> 3, y gains 1.25.
            assert_eq!(y(&r), 2.0);
            assert_eq!(f2::fmi2SetReal::<M>(r.c, &vr::U, 1, &1.0), OK);
            assert_eq!(f2::fmi2DoStep::<M>(r.c, 1.0, 0.5, 1), OK);
            // Held now: y gains 0.5.
            assert_eq!(y(&r), 2.5);
            // Only first derivatives of Real inputs.
            assert_eq!(
                f2::fmi2SetRealInputDerivatives::<M>(r.c, &vr::U, 1, &2, &1.0),
                ERROR
            );
            assert_eq!(
                f2::fmi2SetRealInputDerivatives::<M>(r.c, &vr::Y, 1, &1, &1.0),
                ERROR
            );
            let nan = f64::NAN;
            assert_eq!(
                f2::fmi2SetRealInputDerivatives::<M>(r.c, &vr::U, 1, &1, &nan),
                ERROR
            );
            assert_eq!(f2::fmi2DoStep::<M>(r.c, 1.5, 0.5, 1), OK);
            assert_eq!(y(&r), 3.0, "the refusals set no derivative");
        }
    }

    /// Section 2.1.8: an FMU state is all the FMU needs to go on, the input derivatives too.
    #[test]
    fn an_fmu_state_brings_its_input_derivative_back() {
        let r = running(1.0);
        unsafe {
            assert_eq!(
                f2::fmi2SetRealInputDerivatives::<M>(r.c, &vr::U, 1, &1, &2.0),
                OK
            );
            let mut state = null_mut();
            assert_eq!(f2::fmi2GetFMUstate::<M>(r.c, &mut state), OK);
            assert_eq!(
                f2::fmi2SetRealInputDerivatives::<M>(r.c, &vr::U, 1, &1, &-4.0),
                OK
            );
            assert_eq!(f2::fmi2SetFMUstate::<M>(r.c, state), OK);
            assert_eq!(f2::fmi2DoStep::<M>(r.c, 0.0, 0.5, 1), OK);
            // The saved derivative, 2: y = 0.5 + 2 * 0.5^2 / 2.
            assert_eq!(y(&r), 0.75);
            assert_eq!(f2::fmi2FreeFMUstate::<M>(r.c, &mut state), OK);
        }
    }

    /// Section 4.2.1: fmi2GetRealOutputDerivatives of continuous Real outputs, orders up to
    /// maxOutputDerivativeOrder (1 here).
    #[test]
    fn output_derivatives_of_continuous_outputs_up_to_the_declared_order() {
        let r = running(3.0);
        assert_eq!(rate(&r, vr::Y, 1), (OK, 3.0));
        assert_eq!(rate(&r, vr::Y, 2).0, ERROR);
        assert_eq!(rate(&r, vr::Y, 0).0, ERROR);
        // An input and a parameter are continuous or Real, but not outputs.
        assert_eq!(rate(&r, vr::U, 1).0, ERROR);
        assert_eq!(rate(&r, vr::GAIN, 1).0, ERROR);
        assert_eq!(rate(&r, 99, 1).0, ERROR);
    }
}
