//! HydraulicBrake instances are independent: four instances stepped in four threads at once
//! give, bit for bit, the results of the same four runs one after the other (every output of
//! every step and the logEvents messages), through the FMI 2.0 exports and through the layer's
//! FMI 3.0 functions for the model.

use fmi_test_support::threads::{self, Input, Outcome, sequential_then_threaded};
use hydraulic_brake::model::HydraulicBrakeModel;
use hydraulic_brake::model_description as md;
use md::group::{INPUTS, REAL_OUTPUTS as OUTPUTS};
use md::vr;
use std::ffi::CStr;

fmi_test_support::fmi2_exports!(HydraulicBrakeFmu: hydraulic_brake::fmi2,
    guid = md::GUID, inputs = &md::group::INPUTS);

/// One run: a pedal application to `peak` N and its release, on a brake with this line and
/// booster, in steps of `h`, the pedal force given with its slope (fmi2SetRealInputDerivatives;
/// FMI 3.0 has none and holds the values) or held over each step.
#[derive(Clone, Copy, Debug)]
struct Scenario {
    h: f64,
    ramp: bool,
    peak: f64,
    line_diameter: f64,
    line_length: f64,
    booster_gain: f64,
}

/// The defaults (3 mm, 3 m, gain 5: run-out at 270 N), a wider line, a longer one and a weaker
/// booster (run-out at 353 N); each application passes the run-out.
const SCENARIOS: [Scenario; 4] = [
    Scenario {
        h: 1e-3,
        ramp: true,
        peak: 320.0,
        line_diameter: 0.003,
        line_length: 3.0,
        booster_gain: 5.0,
    },
    Scenario {
        h: 2e-4,
        ramp: false,
        peak: 320.0,
        line_diameter: 0.003,
        line_length: 3.0,
        booster_gain: 5.0,
    },
    Scenario {
        h: 5e-4,
        ramp: true,
        peak: 400.0,
        line_diameter: 0.005,
        line_length: 3.0,
        booster_gain: 4.0,
    },
    Scenario {
        h: 1e-3,
        ramp: false,
        peak: 300.0,
        line_diameter: 0.003,
        line_length: 5.0,
        booster_gain: 5.0,
    },
];

/// Steps of 0.6 s: released for 0.1 s, 0.2 s up to the peak, 0.1 s held, 0.1 s down to zero,
/// released.
const DURATION: f64 = 0.6;

impl Scenario {
    /// The pedal force (N) and its slope (N/s) at `t`.
    fn pedal(&self, t: f64) -> (f64, f64) {
        let ramp = |t0: f64, f0: f64, t1: f64, f1: f64| {
            let slope = (f1 - f0) / (t1 - t0);
            ((f0 + slope * (t - t0)).max(0.0), slope)
        };
        match t {
            t if t < 0.1 - 1e-9 => (0.0, 0.0),
            t if t < 0.3 - 1e-9 => ramp(0.1, 0.0, 0.3, self.peak),
            t if t < 0.4 - 1e-9 => (self.peak, 0.0),
            t if t < 0.5 - 1e-9 => ramp(0.4, self.peak, 0.5, 0.0),
            _ => (0.0, 0.0),
        }
    }
}

impl threads::Scenario for Scenario {
    const LOG_CATEGORIES: &'static [&'static CStr] = &[c"logEvents"];
    const OUTPUTS: &'static [u32] = &OUTPUTS;
    const INTEGER_OUTPUTS: &'static [u32] = &[];

    fn parameters(&self) -> Vec<(u32, f64)> {
        vec![
            (vr::LINE_DIAMETER, self.line_diameter),
            (vr::LINE_LENGTH, self.line_length),
            (vr::BOOSTER_GAIN, self.booster_gain),
        ]
    }

    fn start_inputs(&self) -> (&'static [u32], Vec<f64>) {
        (&INPUTS, vec![0.0])
    }

    fn inputs(&self, t: f64) -> Vec<Input> {
        let (value, slope) = self.pedal(t);
        vec![Input {
            vr: vr::PEDAL_FORCE,
            value,
            slope: (self.ramp && slope != 0.0).then_some(slope),
        }]
    }

    fn step_size(&self) -> f64 {
        self.h
    }

    fn steps(&self) -> usize {
        (DURATION / self.h).round() as usize
    }
}

/// The scenarios one after the other, then in four threads released together; in each the pads
/// touch and lift off and the booster reaches run-out and leaves it, each logged.
fn compare(run: fn(Scenario, usize) -> Outcome) {
    let sequential = sequential_then_threaded(&SCENARIOS, run);
    for (s, o) in SCENARIOS.iter().zip(&sequential) {
        for event in [
            "pads touch",
            "booster at run-out",
            "below run-out again",
            "pads lift off",
        ] {
            let n = o.events.iter().filter(|e| e.contains(event)).count();
            assert_eq!(n, 1, "{s:?}: {event:?} logged {n} times: {:#?}", o.events);
        }
        // Released at the end: no pad force left.
        let at = OUTPUTS.iter().position(|&v| v == vr::BRAKE_NORMAL_FORCE);
        let normal_force = f64::from_bits(o.last[at.unwrap()]);
        assert_eq!(normal_force, 0.0, "{s:?}");
    }
}

#[test]
fn four_instances_in_four_threads_match_sequential_runs_through_fmi2() {
    compare(|s, k| threads::run_fmi2::<HydraulicBrakeFmu, _>(s, &format!("thread{k}")));
}

#[test]
fn four_instances_in_four_threads_match_sequential_runs_through_fmi3() {
    compare(|s, _| threads::run_fmi3::<HydraulicBrakeModel, _>(s));
}
