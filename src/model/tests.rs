//! BrakeGroan through the layer's version-independent instance API: call sequence, values,
//! time, FMU state, derivatives and logging.

use super::*;
use crate::instance::{Call, CallSequence, Category, Instance, Logger, Phase, Snapshot, Status};
use fmi_layer::SnapshotError;
use std::sync::{Arc, Mutex};

type Messages = Arc<Mutex<Vec<(Status, String, String)>>>;

/// A logger that keeps every message it is given.
struct Capture(Messages);

impl Logger for Capture {
    fn log(&self, status: Status, category: &str, message: &str) {
        self.0
            .lock()
            .unwrap()
            .push((status, category.to_string(), message.to_string()));
    }
}

fn instance() -> (Instance, Messages) {
    let messages = Messages::default();
    (
        Instance::new(
            &fmi_layer::fmi2::NAMES,
            Box::new(Capture(messages.clone())),
            false,
        ),
        messages,
    )
}

const FORCE: u32 = md::vr::BRAKE_NORMAL_FORCE;
const SLIP: u32 = md::vr::SLIP_VELOCITY;

/// The AT paper brake force (notes): slip line + 15 N - 30 N tanh(t / 0.4).
fn paper_force(t: f64) -> f64 {
    76.8 / (0.12 * 0.6) + 15.0 - 30.0 * (t / 0.4).tanh()
}

fn started(stop: Option<f64>) -> (Instance, Messages) {
    started_with(stop, &[])
}

/// Initialized for the AT paper scenario, with `values` (by value reference) set first.
fn started_with(stop: Option<f64>, values: &[(u32, f64)]) -> (Instance, Messages) {
    let (mut i, m) = instance();
    assert_eq!(i.setup_experiment(0.0, stop), Status::Ok);
    assert_eq!(i.enter_initialization(), Status::Ok);
    for &(vr, value) in values {
        assert_eq!(i.set_real(&[vr], &[value]), Status::Ok);
    }
    assert_eq!(i.set_real(&[FORCE], &[paper_force(0.0)]), Status::Ok);
    assert_eq!(i.exit_initialization(), Status::Ok);
    (i, m)
}

fn real(i: &mut Instance, vr: u32) -> f64 {
    let mut v = [0.0];
    assert_eq!(i.get_real(&[vr], &mut v), Status::Ok);
    v[0]
}

/// Steps the paper scenario from the instance's time for `n` steps of `h`; returns slip
/// velocity after each.
fn paper_steps(i: &mut Instance, n: usize, h: f64) -> Vec<f64> {
    (0..n)
        .map(|_| {
            let t = i.time();
            assert_eq!(i.set_real(&[FORCE], &[paper_force(t)]), Status::Ok);
            assert_eq!(i.do_step(t, h), Status::Ok);
            real(i, SLIP)
        })
        .collect()
}

#[test]
fn calls_out_of_sequence_are_refused_with_their_name() {
    let (mut i, m) = instance();
    assert_eq!(i.check(Call::DoStep, "DoStep"), Err(Status::Error));
    assert!(m.lock().unwrap().last().unwrap().2.contains("fmi2DoStep"));
    assert!(i.check(Call::GetReal, "GetReal").is_err());
    i.enter_initialization();
    assert!(i.check(Call::SetupExperiment, "SetupExperiment").is_err());
    i.exit_initialization();
    assert!(i.check(Call::DoStep, "DoStep").is_ok());
    i.terminate();
    assert!(i.check(Call::DoStep, "DoStep").is_err());
    assert!(i.check(Call::Terminate, "Terminate").is_err());
    assert!(i.check(Call::Reset, "Reset").is_ok());
}

#[test]
fn refused_values_leave_every_stored_value_as_it_was() {
    let (mut i, m) = started(None);
    let before = real(&mut i, FORCE);
    // One good value and one NaN in the same call: nothing changes.
    assert_eq!(
        i.set_real(&[md::vr::DRIVE_TORQUE, FORCE], &[10.0, f64::NAN]),
        Status::Error
    );
    assert_eq!(real(&mut i, FORCE), before);
    assert_eq!(real(&mut i, md::vr::DRIVE_TORQUE), 76.8);
    assert!(
        m.lock()
            .unwrap()
            .last()
            .unwrap()
            .2
            .contains("brakeNormalForce")
    );
    // Fixed parameters after initialization, outputs, unknown references.
    assert_eq!(i.set_real(&[md::vr::JD], &[5.0]), Status::Error);
    assert_eq!(real(&mut i, md::vr::JD), 9.54);
    assert_eq!(i.set_real(&[SLIP], &[1.0]), Status::Error);
    assert_eq!(i.set_real(&[9999], &[1.0]), Status::Error);
    // A tunable parameter outside physics is refused by name and value.
    assert_eq!(i.set_real(&[md::vr::MU_S], &[0.1]), Status::Error);
    assert!(m.lock().unwrap().last().unwrap().2.contains("mu_s = 0.1"));
    assert_eq!(
        i.set_real(&[md::vr::MU_S, md::vr::MU_K], &[0.5, 0.3]),
        Status::Ok
    );
    assert_eq!(real(&mut i, md::vr::MU_K), 0.3);
}

#[test]
fn parameters_outside_physics_are_refused_at_initialization() {
    let (mut i, m) = instance();
    i.enter_initialization();
    assert_eq!(i.set_real(&[md::vr::KB], &[-1.0]), Status::Ok);
    assert_eq!(i.exit_initialization(), Status::Error);
    assert!(m.lock().unwrap().last().unwrap().2.contains("kb = -1"));
    assert_eq!(i.phase(), Phase::InitializationMode);
}

#[test]
fn steps_must_start_at_the_current_time_and_stay_before_the_stop_time() {
    let (mut i, m) = started(Some(0.01));
    assert_eq!(i.do_step(0.001, 1e-3), Status::Error);
    let text = m.lock().unwrap().last().unwrap().2.clone();
    assert!(
        text.contains("0.001") && text.contains("current time 0"),
        "{text}"
    );
    assert_eq!(i.do_step(0.0, 0.0), Status::Error);
    assert_eq!(i.do_step(0.0, -1e-3), Status::Error);
    for k in 0..10 {
        assert_eq!(i.do_step(k as f64 * 1e-3, 1e-3), Status::Ok, "step {k}");
    }
    assert_eq!(i.do_step(0.01, 1e-3), Status::Error);
    // Ten steps of 1e-3 are exactly 0.01 on the instance's clock (start + n h).
    assert_eq!(i.time(), 0.01);
}

#[test]
fn the_clock_does_not_drift() {
    let (mut i, _) = started(None);
    for k in 0..10_000 {
        assert_eq!(i.do_step(k as f64 * 1e-4, 1e-4), Status::Ok);
    }
    assert_eq!(i.time(), 10_000.0 * 1e-4);
}

#[test]
fn a_restored_state_continues_identically() {
    let (mut i, _) = started(None);
    paper_steps(&mut i, 3000, 1e-4);
    let saved = i.snapshot();
    let first = paper_steps(&mut i, 2000, 1e-4);
    assert_eq!(i.restore(&saved), Status::Ok);
    let again = paper_steps(&mut i, 2000, 1e-4);
    assert_eq!(first, again);
    // Through the byte format, in another instance.
    let bytes = saved.to_bytes::<BrakeGroanModel>();
    let (mut other, _) = instance();
    assert_eq!(
        other.restore(&Snapshot::from_bytes::<BrakeGroanModel>(&bytes).unwrap()),
        Status::Ok
    );
    assert_eq!(paper_steps(&mut other, 2000, 1e-4), first);
}

#[test]
fn reset_reproduces_the_first_run_bit_for_bit() {
    let (mut i, _) = started(None);
    let first = paper_steps(&mut i, 4000, 1e-4);
    // Change a tunable parameter and an input before resetting: both return to start values.
    assert_eq!(
        i.set_real(&[md::vr::MU_K, md::vr::DRIVE_TORQUE], &[0.3, 50.0]),
        Status::Ok
    );
    assert_eq!(i.reset(), Status::Ok);
    assert_eq!(i.phase(), Phase::Instantiated);
    assert_eq!(i.setup_experiment(0.0, None), Status::Ok);
    assert_eq!(i.enter_initialization(), Status::Ok);
    assert_eq!(real(&mut i, md::vr::MU_K), 0.4);
    assert_eq!(real(&mut i, md::vr::DRIVE_TORQUE), 76.8);
    i.set_real(&[FORCE], &[paper_force(0.0)]);
    i.exit_initialization();
    assert_eq!(paper_steps(&mut i, 4000, 1e-4), first);
}

#[test]
fn every_switch_is_logged_when_log_events_is_on() {
    let (mut i, m) = started(None);
    assert_eq!(i.set_debug_logging(true, &["logEvents"]), Status::Ok);
    paper_steps(&mut i, 10_000, 1e-4);
    let mut transitions = [0];
    i.get_integer(&[md::vr::STICK_SLIP_TRANSITIONS], &mut transitions);
    let messages = m.lock().unwrap().clone();
    let switches = messages
        .iter()
        .filter(|(s, c, text)| *s == Status::Ok && c == "logEvents" && !text.contains("reversal"))
        .count();
    assert!(transitions[0] > 10);
    assert_eq!(switches, transitions[0] as usize);
    assert!(
        messages
            .iter()
            .any(|m| m.2.contains("stick -> slip (forward)"))
    );
    assert_eq!(i.set_debug_logging(true, &["logNothing"]), Status::Error);
}

#[test]
fn output_derivatives_agree_with_the_outputs_motion() {
    // While slipping under constant loads, d/dt slipVelocity is the relative acceleration, and
    // the difference of the outputs over a microsecond agrees with the mean of the derivatives
    // at both ends (trapezoid rule, error ~ dt^2).
    let (mut i, _) = started(None);
    i.set_real(&[FORCE], &[900.0]);
    i.do_step(0.0, 2e-3);
    // Every continuous Real output (the XML declares a derivative for each).
    let vrs = md::group::REAL_OUTPUTS;
    const N: usize = md::group::REAL_OUTPUTS.len();
    assert_eq!(vrs[0], SLIP);
    let sample = |i: &mut Instance| {
        let mut rates = [0.0; N];
        assert_eq!(
            i.get_output_derivatives(&vrs, &[1; N], &mut rates),
            Status::Ok
        );
        (vrs.map(|vr| real(i, vr)), rates)
    };
    let (now, rates_now) = sample(&mut i);
    let relative =
        real(&mut i, md::vr::ROTOR_ACCELERATION) - real(&mut i, md::vr::BRAKE_ACCELERATION);
    assert!((rates_now[0] - relative).abs() < 1e-9 * relative.abs().max(1.0));
    let dt = 1e-6;
    assert_eq!(i.do_step(i.time(), dt), Status::Ok);
    let (ahead, rates_ahead) = sample(&mut i);
    for k in 0..N {
        let difference = (ahead[k] - now[k]) / dt;
        let mean = 0.5 * (rates_now[k] + rates_ahead[k]);
        assert!(
            (difference - mean).abs() <= 1e-6 * mean.abs().max(1.0),
            "{k}: {difference} vs {mean}"
        );
    }
    assert_eq!(
        i.get_output_derivatives(&[SLIP], &[2], &mut [0.0]),
        Status::Error
    );
}

#[test]
fn a_ramped_force_moves_the_breakaway_instant() {
    // At rest the pad carries 76.8 N.m; a force falling at 1000 N/s from 5 N above the slip
    // line breaks away 5 ms in, inside a single 10 ms step.
    let (mut i, m) = instance();
    i.setup_experiment(0.0, None);
    i.enter_initialization();
    i.set_real(&[FORCE], &[76.8 / 0.072 + 5.0]);
    i.exit_initialization();
    i.set_debug_logging(true, &[]);
    assert_eq!(
        i.set_input_derivatives(&[FORCE], &[1], &[-1000.0]),
        Status::Ok
    );
    assert_eq!(
        i.set_input_derivatives(&[FORCE], &[2], &[0.0]),
        Status::Error
    );
    assert_eq!(i.do_step(0.0, 0.01), Status::Ok);
    let messages = m.lock().unwrap().clone();
    let first = messages
        .iter()
        .find(|m| m.2.contains("stick -> slip"))
        .unwrap();
    assert!(first.2.starts_with("t = 0.005000000000 s"), "{}", first.2);
    // The input moved along its derivative to the end of the step.
    assert!((real(&mut i, FORCE) - (76.8 / 0.072 + 5.0 - 10.0)).abs() < 1e-9);
}

#[test]
fn a_negative_force_is_reported_once_as_a_warning() {
    let (mut i, m) = started(None);
    assert_eq!(i.set_real(&[FORCE], &[-5.0]), Status::Warning);
    assert_eq!(i.set_real(&[FORCE], &[-6.0]), Status::Ok);
    let warnings = m
        .lock()
        .unwrap()
        .iter()
        .filter(|m| m.0 == Status::Warning)
        .count();
    assert_eq!(warnings, 1);
    assert_eq!(i.do_step(0.0, 1e-3), Status::Ok);
    assert_eq!(real(&mut i, md::vr::BRAKE_TORQUE), 0.0);
}

#[test]
fn outputs_that_overflow_are_never_read_as_fine() {
    // Start loads near the largest float give a start state whose accelerations overflow: the
    // model must say its outputs are not all finite, so that the layer refuses the read
    // instead of handing out infinities with fmi2OK.
    let (mut i, _) = instance();
    assert_eq!(i.setup_experiment(0.0, None), Status::Ok);
    assert_eq!(i.enter_initialization(), Status::Ok);
    let loads = [1081.0, f64::MAX, f64::MAX];
    assert_eq!(i.set_real(&md::group::INPUTS, &loads), Status::Ok);
    let mut out = [0.0; md::group::REAL_OUTPUTS.len()];
    let status = i.get_real(&md::group::REAL_OUTPUTS, &mut out);
    assert!(
        out.iter().any(|v| !v.is_finite()),
        "the premise: some output overflows ({out:?})"
    );
    assert_eq!(status, Status::Error, "{out:?}");
}

#[test]
fn a_force_of_zero_is_not_negative() {
    // 0 N: the pads just touch, with no friction; nothing to warn about.
    let (mut i, m) = started(None);
    assert_eq!(i.set_real(&[FORCE], &[0.0]), Status::Ok);
    assert!(m.lock().unwrap().is_empty(), "{:?}", m.lock().unwrap());
    // A negative one is still reported.
    assert_eq!(i.set_real(&[FORCE], &[-0.5]), Status::Warning);
}

#[test]
fn a_state_with_parameters_outside_physics_is_refused() {
    // A state of this running instance whose inertia was made negative (as damaged bytes with a
    // good checksum could bring): refused, and the instance goes on where it was.
    let (mut i, _) = started(None);
    assert_eq!(i.do_step(0.0, 1e-3), Status::Ok);
    let mut state = i.snapshot();
    for real in state.reals.iter_mut().filter(|r| r.0 == md::vr::JD) {
        real.1 = -1.0;
    }
    let (jd, slip) = (real(&mut i, md::vr::JD), real(&mut i, SLIP));
    assert!(jd > 0.0);
    assert_eq!(i.restore(&state), Status::Error);
    assert_eq!((real(&mut i, md::vr::JD), real(&mut i, SLIP)), (jd, slip));
    assert_eq!(i.do_step(1e-3, 1e-3), Status::Ok);
}

// The FMU-state byte format, with BrakeGroan's payload.

fn sample() -> Snapshot {
    Snapshot {
        phase: Phase::StepComplete,
        start_time: 0.0,
        stop_time: Some(2.0),
        clock: (0.5, 1e-4, 1234, 0.5 + 1234.0 * 1e-4),
        reals: md::DESCRIPTION
            .settable_reals()
            .map(|v| (v.value_reference, v.value_reference as f64 * 0.5, 0.25))
            .collect(),
        payload: Payload {
            motion: Some(Motion {
                state: State::from([1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0]),
                contact: Contact::Slipping(Direction::Backward),
                transitions: 17,
                segment: 3,
                curve_crossings: 40_000_000_123,
            }),
            lifted_pads_reported: true,
        },
    }
}

#[test]
fn round_trip_is_exact() {
    // In each of the three contact states the motion can be in.
    for contact in [
        Contact::Sticking,
        Contact::Slipping(Direction::Forward),
        Contact::Slipping(Direction::Backward),
    ] {
        let mut s = sample();
        if let Some(motion) = &mut s.payload.motion {
            motion.contact = contact;
            // Pads that stick turn with the rotor.
            if contact == Contact::Sticking {
                use crate::physics::index;
                motion.state[index::BRAKE_SPEED] = motion.state[index::ROTOR_SPEED];
            }
        }
        assert_eq!(
            Snapshot::from_bytes::<BrakeGroanModel>(&s.to_bytes::<BrakeGroanModel>()).unwrap(),
            s,
            "{contact:?}"
        );
    }
}

#[test]
fn states_the_fmu_never_saves_are_refused() {
    let mut mid_step = sample();
    mid_step.phase = Phase::StepInProgress;
    let mut no_motion = sample();
    no_motion.payload.motion = None;
    let mut early_motion = sample();
    early_motion.phase = Phase::Instantiated;
    // a friction curve segment beyond the curve's points
    let mut far_segment = sample();
    if let Some(motion) = &mut far_segment.payload.motion {
        motion.segment = crate::physics::CURVE_POINTS;
    }
    for s in [mid_step, no_motion, early_motion, far_segment] {
        assert!(
            Snapshot::from_bytes::<BrakeGroanModel>(&s.to_bytes::<BrakeGroanModel>()).is_err(),
            "{s:?}"
        );
    }
}

#[test]
fn damaged_bytes_are_refused() {
    let bytes = sample().to_bytes::<BrakeGroanModel>();
    for cut in [0, 3, 11, 16, bytes.len() - 1] {
        assert!(
            Snapshot::from_bytes::<BrakeGroanModel>(&bytes[..cut]).is_err(),
            "truncated at {cut}"
        );
    }
    for i in 0..bytes.len() {
        let mut flipped = bytes.clone();
        flipped[i] ^= 0x10;
        assert!(
            Snapshot::from_bytes::<BrakeGroanModel>(&flipped).is_err(),
            "bit flip at {i}"
        );
    }
    let mut foreign = bytes.clone();
    foreign[0] = b'X';
    assert_eq!(
        Snapshot::from_bytes::<BrakeGroanModel>(&foreign),
        Err(SnapshotError::BadMagic)
    );
}

#[test]
fn every_category_name_is_declared_in_the_xml() {
    for c in [
        Category::Events,
        Category::StatusWarning,
        Category::StatusError,
    ] {
        assert!(md::LOG_CATEGORIES.iter().any(|(n, _)| *n == c.name()));
    }
    assert!(md::LOG_CATEGORIES.iter().any(|(n, _)| *n == "logAll"));
}

fn sticking(i: &mut Instance) -> bool {
    let mut v = [false];
    assert_eq!(i.get_boolean(&[md::vr::STICKING], &mut v), Status::Ok);
    v[0]
}

/// The contact output is the contact that holds for the current inputs: above the slip line
/// the brake sticks; a force set below it (Eq. 8: 76.8 / (0.12 0.6) = 1066.7 N) breaks the
/// stick at the next step's start, and the outputs show that slip at once, before any step.
#[test]
fn the_contact_output_is_the_contact_that_holds_for_the_inputs() {
    let (mut i, _) = started(None);
    assert!(sticking(&mut i));
    assert_eq!(real(&mut i, SLIP), 0.0);
    assert_eq!(i.set_real(&[FORCE], &[900.0]), Status::Ok);
    assert!(!sticking(&mut i));
    assert_eq!(i.set_real(&[FORCE], &[1100.0]), Status::Ok);
    assert!(sticking(&mut i));
    // stepped below the slip line, the pad slips forward
    assert_eq!(i.set_real(&[FORCE], &[900.0]), Status::Ok);
    assert_eq!(i.do_step(0.0, 1e-3), Status::Ok);
    assert!(!sticking(&mut i));
    assert!(real(&mut i, SLIP) > 0.0);
}

/// In initialization mode the outputs are the start state the current values give: the
/// static equilibrium (the brake mount reacts the whole load, kb theta_b = 76.8 N.m); with a
/// parameter outside physics there is none, and the outputs read zero until it is fixed.
#[test]
fn outputs_in_initialization_mode_are_the_start_state_or_zero() {
    let (mut i, _) = instance();
    assert_eq!(i.setup_experiment(0.0, None), Status::Ok);
    assert_eq!(i.enter_initialization(), Status::Ok);
    assert_eq!(i.set_real(&[FORCE], &[paper_force(0.0)]), Status::Ok);
    let kb = Parameters::AUTOMATIC.kb;
    assert!((kb * real(&mut i, md::vr::BRAKE_ANGLE) - 76.8).abs() < 1e-9);
    assert!(sticking(&mut i));
    assert_eq!(i.set_real(&[md::vr::KB], &[-1.0]), Status::Ok);
    assert_eq!(real(&mut i, md::vr::BRAKE_ANGLE), 0.0);
    assert!(!sticking(&mut i));
    assert_eq!(i.set_real(&[md::vr::KB], &[kb]), Status::Ok);
    assert!((kb * real(&mut i, md::vr::BRAKE_ANGLE) - 76.8).abs() < 1e-9);
}

/// A state restored into an instance that was running with other fixed parameters (a stiffer
/// driveline) continues with the state's own: as the instance it was saved from does.
#[test]
fn a_restored_state_brings_its_own_dynamics() {
    let (mut i, _) = started(None);
    paper_steps(&mut i, 3000, 1e-4);
    let saved = i.snapshot();
    let first = paper_steps(&mut i, 2000, 1e-4);
    let (mut stiffer, _) = started_with(None, &[(md::vr::KD, 2.0 * Parameters::AUTOMATIC.kd)]);
    paper_steps(&mut stiffer, 10, 1e-4);
    assert_eq!(stiffer.restore(&saved), Status::Ok);
    assert_eq!(paper_steps(&mut stiffer, 2000, 1e-4), first);
}
