//! Instances are independent: four instances stepped in four threads at once give, bit for bit,
//! the results of the same four runs one after the other, through the FMI 2.0 C ABI
//! (`brakegroan::fmi2::*`, with logEvents on and a recording logger per instance), through the
//! layer's FMI 3.0 functions for the model, and through `brakegroan::instance::Instance`.

mod common;

use brakegroan::instance::{Instance, Logger, Status};
use brakegroan::model::BrakeGroanModel;
use brakegroan::model_description::{self as md, vr};
use brakegroan::physics::{self, Parameters};
use fmi_test_support::threads::{self, Input, Outcome, sequential_then_threaded};
use std::ffi::CStr;
use std::sync::{Arc, Mutex};

use md::group::{INPUTS, REAL_OUTPUTS as OUTPUTS};

/// One run: vehicle, step, duration, and whether the brake force is given as a slope
/// (fmi2SetRealInputDerivatives; FMI 3.0 has none and holds the values) instead of held values.
#[derive(Clone, Copy, Debug)]
struct Scenario {
    manual: bool,
    h: f64,
    steps: usize,
    ramp: bool,
}

const SCENARIOS: [Scenario; 4] = [
    Scenario {
        manual: false,
        h: 1e-4,
        steps: 5000,
        ramp: false,
    },
    Scenario {
        manual: true,
        h: 1e-4,
        steps: 5000,
        ramp: false,
    },
    Scenario {
        manual: false,
        h: 1e-3,
        steps: 500,
        ramp: true,
    },
    Scenario {
        manual: true,
        h: 2.5e-4,
        steps: 2000,
        ramp: true,
    },
];

impl Scenario {
    fn vehicle(&self) -> Parameters {
        if self.manual {
            Parameters::MANUAL
        } else {
            Parameters::AUTOMATIC
        }
    }

    /// (drive torque, slope torque): AT drives, MT stands on the slope.
    fn torques(&self) -> (f64, f64) {
        if self.manual {
            (0.0, 76.8)
        } else {
            (76.8, 0.0)
        }
    }

    /// The paper's brake release, starting early so that 0.5 s show the groan.
    fn force(&self, t: f64) -> f64 {
        let (td, tv) = self.torques();
        let line = physics::slip_line(&self.vehicle(), td, tv);
        line + 15.0 - 30.0 * ((t + 0.15) / 0.4).tanh()
    }

    fn force_rate(&self, t: f64) -> f64 {
        let c = ((t + 0.15) / 0.4).cosh();
        -30.0 / 0.4 / (c * c)
    }
}

impl threads::Scenario for Scenario {
    const LOG_CATEGORIES: &'static [&'static CStr] = &[c"logEvents"];
    const OUTPUTS: &'static [u32] = &OUTPUTS;
    const INTEGER_OUTPUTS: &'static [u32] = &[vr::STICK_SLIP_TRANSITIONS];

    fn parameters(&self) -> Vec<(u32, f64)> {
        let p = self.vehicle();
        vec![
            (vr::JD, p.jd),
            (vr::KD, p.kd),
            (vr::CT, p.ct),
            (vr::DD, p.dd),
            (vr::DT, p.dt),
        ]
    }

    fn start_inputs(&self) -> (&'static [u32], Vec<f64>) {
        let (td, tv) = self.torques();
        (&INPUTS, vec![self.force(0.0), td, tv])
    }

    fn inputs(&self, t: f64) -> Vec<Input> {
        vec![Input {
            vr: INPUTS[0],
            value: self.force(t),
            slope: self.ramp.then(|| self.force_rate(t)),
        }]
    }

    fn step_size(&self) -> f64 {
        self.h
    }

    fn steps(&self) -> usize {
        self.steps
    }
}

// ------------------------------------------------------------------------------------------
// Through the instance.

struct Collect(Arc<Mutex<Vec<String>>>);

impl Logger for Collect {
    fn log(&self, _: Status, _: &str, message: &str) {
        self.0.lock().unwrap().push(message.to_string());
    }
}

fn run_instance(s: Scenario) -> Outcome {
    use threads::Scenario as _;
    let events = Arc::new(Mutex::new(Vec::new()));
    let mut i = Instance::new(
        &fmi_layer::fmi2::NAMES,
        Box::new(Collect(events.clone())),
        true,
    );
    assert_eq!(i.set_debug_logging(true, &["logEvents"]), Status::Ok);
    assert_eq!(i.setup_experiment(0.0, None), Status::Ok);
    for (vr, value) in s.parameters() {
        assert_eq!(i.set_real(&[vr], &[value]), Status::Ok);
    }
    assert_eq!(i.enter_initialization(), Status::Ok);
    let (vrs, values) = s.start_inputs();
    assert_eq!(i.set_real(vrs, &values), Status::Ok);
    assert_eq!(i.exit_initialization(), Status::Ok);
    let mut outcome = Outcome::of_steps(&s, |t, h, inputs| {
        for input in inputs {
            assert_eq!(i.set_real(&[input.vr], &[input.value]), Status::Ok);
            if let Some(slope) = input.slope {
                let status = i.set_input_derivatives(&[input.vr], &[1], &[slope]);
                assert_eq!(status, Status::Ok);
            }
        }
        assert_eq!(i.do_step(t, h), Status::Ok);
        let mut out = vec![0.0; OUTPUTS.len()];
        assert_eq!(i.get_real(&OUTPUTS, &mut out), Status::Ok);
        out
    });
    outcome.integers = vec![0];
    assert_eq!(
        i.get_integer(&[vr::STICK_SLIP_TRANSITIONS], &mut outcome.integers),
        Status::Ok
    );
    drop(i);
    outcome.events = std::mem::take(&mut *events.lock().unwrap());
    outcome
}

/// The scenarios one after the other, then in four threads released together; each of them
/// groans (switches between stick and slip, each switch logged).
fn compare(run: fn(Scenario, usize) -> Outcome) {
    let sequential = sequential_then_threaded(&SCENARIOS, run);
    for (s, o) in SCENARIOS.iter().zip(&sequential) {
        let transitions = o.integers[0];
        assert!(
            transitions > 4 && o.events.len() >= transitions as usize,
            "{s:?}: the scenario should groan ({transitions} switches, {} events)",
            o.events.len()
        );
    }
}

#[test]
fn four_instances_in_four_threads_match_sequential_runs_through_the_c_abi() {
    compare(|s, k| threads::run_fmi2::<common::BrakeGroan, _>(s, &format!("thread{k}")));
}

#[test]
fn four_instances_in_four_threads_match_sequential_runs_through_fmi3() {
    compare(|s, _| threads::run_fmi3::<BrakeGroanModel, _>(s));
}

#[test]
fn four_instances_in_four_threads_match_sequential_runs_through_instance() {
    compare(|s, _| run_instance(s));
}

#[test]
fn the_c_abi_and_the_instance_agree() {
    let s = SCENARIOS[2];
    let a = threads::run_fmi2::<common::BrakeGroan, _>(s, "x");
    assert_eq!(a, run_instance(s));
}
