//! The smallest model on the generic FMI layer, for the layer's own tests through both C ABIs:
//! `y' = gain u`, one input, one parameter, one output. Its modelDescription declares none of the
//! optional capabilities (no FMU states, no input interpolation, no output derivatives), so
//! every capability the layer refuses by default is refused here; the [`StatesOnly`] flavour
//! declares FMU states without serialization, the one combination between. `tests/` drive it
//! as an importer would.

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

/// One instance: what was set and the output.
pub struct Accumulator<F: Flavour = Bare> {
    inputs: Inputs,
    parameters: Parameters,
    outputs: Outputs,
    flavour: PhantomData<F>,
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
            flavour: PhantomData,
        }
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
        _: f64,
        h: f64,
        _: &[f64],
        _: &mut dyn EventSink,
    ) -> Result<(), StepError> {
        self.outputs.y += self.parameters.gain * self.inputs.u * h;
        Ok(())
    }

    fn payload(&self) -> f64 {
        self.outputs.y
    }

    fn restore(&mut self, reals: &[(u32, f64, f64)], y: &f64) -> Result<(), String> {
        for &(vr, value, _) in reals {
            *md::real_slot(&mut self.inputs, &mut self.parameters, vr).ok_or("unknown")? = value;
        }
        self.outputs.y = *y;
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
