//! HydraulicBrake: passenger-car brake hydraulics of one wheel, from the pedal force to the pad
//! normal force that BrakeGroan's `brakeNormalForce` input takes. Pedal lever, vacuum booster
//! with run-out, master cylinder, a laminar line restriction, line compliance, and a floating
//! caliper whose piston crosses the seal rollback (the running clearance) before the pads clamp.
//! The equations, parameters and their sources: docs/hydraulic-brake.md.
//!
//! The crate is also the HydraulicBrake FMI 2.0 and 3.0 Co-Simulation FMU: [`model`] maps its
//! variables onto the library for the generic FMI layer (`fmi-layer`), and [`fmi2`] and
//! [`fmi3`] hold the C ABIs that `fmi_layer::export_fmi2!` and `export_fmi3!` emit (all `unsafe`
//! is the layer's). Each FMU's library is this crate built with one of the `fmi2` (default) and
//! `fmi3` features.
#![forbid(unsafe_code)]

mod brake;
pub mod dopri5;
mod error;
pub mod model;
pub mod model_description;
mod parameters;
pub mod physics;
pub mod study;

/// The FMI 2.0 Co-Simulation exports of the HydraulicBrake FMU.
#[cfg(feature = "fmi2")]
pub mod fmi2 {
    fmi_layer::export_fmi2!(crate::model::HydraulicBrakeModel);
}

/// The FMI 3.0 Co-Simulation exports of the HydraulicBrake FMU.
#[cfg(feature = "fmi3")]
pub mod fmi3 {
    fmi_layer::export_fmi3!(crate::model::HydraulicBrakeModel);
}

pub use brake::{
    ABSOLUTE_TOLERANCE, HydraulicBrake, MAX_PEDAL_FORCE, MAX_SOLVER_STEPS, MAX_STEP_SIZE, Outputs,
    RELATIVE_TOLERANCE, STATE_BYTES, STATE_LEN, pedal_force_for_normal_force,
};
pub use error::Error;
pub use parameters::{ParameterInfo, Parameters, Rule};
