//! HydraulicBrake: passenger-car brake hydraulics of one wheel, from the pedal force to the pad
//! normal force that BrakeGroan's `brakeNormalForce` input takes. Pedal lever, vacuum booster
//! with run-out, master cylinder, a laminar line restriction, line compliance, and a floating
//! caliper whose piston crosses the seal rollback (the running clearance) before the pads clamp.
//! The equations, parameters and their sources: docs/hydraulic-brake.md.
#![forbid(unsafe_code)]

mod brake;
mod error;
mod parameters;
pub mod physics;
pub mod study;

pub use brake::{
    ABSOLUTE_TOLERANCE, HydraulicBrake, MAX_PEDAL_FORCE, MAX_STEP_SIZE, Outputs,
    RELATIVE_TOLERANCE, STATE_BYTES, STATE_LEN, pedal_force_for_normal_force,
};
pub use error::Error;
pub use parameters::{ParameterInfo, Parameters, Rule};
