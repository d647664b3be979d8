//! The smallest model on the generic FMI layer, for the layer's own tests through both C ABIs:
//! `y' = gain u`, one input, one parameter, one output. Its modelDescription declares none of the
//! optional capabilities (no FMU states, no input interpolation, no output derivatives), so
//! every capability the layer refuses by default is refused here; the [`StatesOnly`] flavour
//! declares FMU states without serialization, the one combination between, and [`Full`] every
//! capability the layer implements (FMU states and their serialization, input derivatives,
//! first output derivatives).
//! Each flavour has its own static description, so to the layer the three are three models, as
//! two FMUs in one process are. `tests/` drive it as an importer would.
//!
//! With an input derivative `u'` the input moves along it over a step: `y` gains
//! `gain (u h + u' h^2 / 2)`. Some behaviours exist for the layer's tests: each time `y` passes
//! a whole number inside a step with a held input, the model reports a discrete event at that
//! instant (with a logEvents line), which drives FMI 3.0's intermediate update, early return
//! and event mode; each step writes a line in the model's own category logSteps; and an input
//! of exactly [`PANIC_INPUT`] makes its step panic, to show that a panic in a model stays in
//! the FMU.

#![forbid(unsafe_code)]

pub mod model_description {
    include!(concat!(env!("OUT_DIR"), "/model_description.rs"));
}

use fmi_layer::{Capabilities, EventSink, Model, ModelDescription, Reader, SetReals, StepError};
use model_description::{self as md, Inputs, Outputs, Parameters};
use std::marker::PhantomData;

/// Which capabilities the model declares: its modelDescription.
pub trait Flavour: Send + 'static {
    fn description() -> &'static ModelDescription;
}

/// The XML as written: no optional capability.
pub struct Bare;

impl Flavour for Bare {
    fn description() -> &'static ModelDescription {
        &md::DESCRIPTION
    }
}

/// The XML with `canGetAndSetFMUstate="true"` and `canSerializeFMUstate="false"`.
pub struct StatesOnly;

static STATES_ONLY: ModelDescription = ModelDescription {
    capabilities: Capabilities {
        can_get_and_set_fmu_state: true,
        can_serialize_fmu_state: false,
        ..md::DESCRIPTION.capabilities
    },
    ..md::DESCRIPTION
};

impl Flavour for StatesOnly {
    fn description() -> &'static ModelDescription {
        &STATES_ONLY
    }
}

/// The XML with `canGetAndSetFMUstate="true"`, `canSerializeFMUstate="true"`,
/// `canInterpolateInputs="true"` and `maxOutputDerivativeOrder="1"`.
pub struct Full;

static FULL: ModelDescription = ModelDescription {
    capabilities: Capabilities {
        can_get_and_set_fmu_state: true,
        can_serialize_fmu_state: true,
        can_interpolate_inputs: true,
        max_output_derivative_order: 1,
        ..md::DESCRIPTION.capabilities
    },
    ..md::DESCRIPTION
};

impl Flavour for Full {
    fn description() -> &'static ModelDescription {
        &FULL
    }
}

/// The input value that makes a step panic.
pub const PANIC_INPUT: f64 = -13.0;

/// The most events one step reports: the test model's own bound on its work, since a hostile
/// importer may set an input near the largest float.
pub const MAX_EVENTS_PER_STEP: usize = 64;

/// The times in `(now, now + h]` at which `y`, starting at `y0` and growing at `rate`, passes a
/// whole number, with that number: the first [`MAX_EVENTS_PER_STEP`] of them.
pub fn crossings(y0: f64, rate: f64, now: f64, h: f64) -> Vec<(f64, f64)> {
    let y1 = y0 + rate * h;
    let mut out = Vec::new();
    if rate == 0.0 || !y1.is_finite() {
        return out;
    }
    // The first whole number strictly beyond y0 in the direction of motion, up to y1.
    let mut k = if rate > 0.0 {
        y0.floor() + 1.0
    } else {
        y0.ceil() - 1.0
    };
    while ((rate > 0.0 && k <= y1) || (rate < 0.0 && k >= y1)) && out.len() < MAX_EVENTS_PER_STEP {
        out.push((now + (k - y0) / rate, k));
        k += rate.signum();
    }
    out
}

/// One instance: what was set and the output.
pub struct Accumulator<F: Flavour = Bare> {
    inputs: Inputs,
    parameters: Parameters,
    outputs: Outputs,
    /// The Real outputs by slot, for the layer's reads without a call per value.
    shown: [f64; 1],
    flavour: PhantomData<F>,
}

/// The model's own log category (declared in its XML).
pub const STEP_LOG: &str = "logSteps";

impl<F: Flavour> Accumulator<F> {
    fn set_y(&mut self, y: f64) {
        self.outputs.y = y;
        self.shown = [y];
    }
}

impl<F: Flavour> Model for Accumulator<F> {
    /// The output, the one value an FMU state holds beyond the settable Reals.
    type Payload = f64;

    fn description() -> &'static ModelDescription {
        F::description()
    }

    fn new() -> Self {
        Accumulator {
            inputs: Inputs::default(),
            parameters: md::start_parameters(),
            outputs: Outputs { y: 0.0 },
            shown: [0.0],
            flavour: PhantomData,
        }
    }

    fn real_outputs(&self) -> Option<&[f64]> {
        Some(&self.shown)
    }

    fn real(&self, vr: u32) -> Option<f64> {
        md::get_real(&self.inputs, &self.parameters, &self.outputs, vr)
    }

    fn set_reals(
        &mut self,
        vrs: &[u32],
        values: &[f64],
        _: SetReals,
    ) -> Result<Option<String>, String> {
        for (&vr, &value) in vrs.iter().zip(values) {
            *md::real_slot(&mut self.inputs, &mut self.parameters, vr).ok_or("not settable")? =
                value;
        }
        Ok(None)
    }

    fn exit_initialization(&mut self, _: f64, _: &mut dyn EventSink) -> Result<(), String> {
        Ok(())
    }

    fn do_step(
        &mut self,
        now: f64,
        h: f64,
        input_slopes: &[f64],
        events: &mut dyn EventSink,
    ) -> Result<(), StepError> {
        assert!(self.inputs.u != PANIC_INPUT, "the test model's step panics");
        let (gain, u, slope) = (self.parameters.gain, self.inputs.u, input_slopes[0]);
        if events.logging_in(STEP_LOG) {
            events.log_in(
                STEP_LOG,
                &format!("step from t = {now} by {h}: y' = {}", gain * u),
            );
        }
        // The step always completes: the layer rewinds for an early return.
        if slope == 0.0 {
            for (time, k) in crossings(self.outputs.y, gain * u, now, h) {
                if events.logging() {
                    events.log(&format!("y passes {k} at t = {time}"));
                }
                events.event(time);
            }
        }
        self.set_y(self.outputs.y + gain * (u * h + 0.5 * slope * h * h));
        self.inputs.u = u + slope * h;
        Ok(())
    }

    fn output_derivatives(&self, vrs: &[u32], values: &mut [f64], _: &[f64]) -> Result<(), String> {
        for (&vr, value) in vrs.iter().zip(values.iter_mut()) {
            // The layer passes continuous Real outputs only: y is the one.
            assert_eq!(vr, md::vr::Y);
            *value = self.parameters.gain * self.inputs.u;
        }
        Ok(())
    }

    fn payload(&self) -> f64 {
        self.outputs.y
    }

    fn restore(&mut self, reals: &[(u32, f64, f64)], y: &f64) -> Result<(), String> {
        for &(vr, value, _) in reals {
            *md::real_slot(&mut self.inputs, &mut self.parameters, vr).ok_or("unknown")? = value;
        }
        self.set_y(*y);
        Ok(())
    }

    fn write_payload(y: &f64, out: &mut Vec<u8>) {
        out.extend_from_slice(&y.to_le_bytes());
    }

    fn read_payload(bytes: &mut Reader, _: bool) -> Result<f64, &'static str> {
        bytes.f64()
    }
}

/// The FMI 2.0 Co-Simulation exports of the model as its XML declares it.
pub mod fmi2 {
    fmi_layer::export_fmi2!(crate::Accumulator);
}
