//! BrakeGroan: the four-degree-of-freedom friction-coupled brake/driveline torsional model of
//! brake creep-groan, as an FMI 2.0 Co-Simulation FMU.
//!
//! Layers, each depending only on those above it:
//! - [`physics`]: parameters, equations of motion, friction law, modal analysis;
//! - [`solver`]: exact propagation between switches and location of the switches;
//! - [`model`]: the model for the generic FMI layer (`fmi-layer`): its variables, snapshot
//!   payload and log texts;
//! - [`fmi2`]: the FMI 2.0 C ABI, emitted by `fmi_layer::export_fmi2!` (all `unsafe` is the
//!   layer's). The FMI 3.0 binary is the `brakegroan-fmi3` crate, built without this crate's
//!   `fmi2` feature so that it exports the fmi3 functions only.

#![forbid(unsafe_code)]

pub mod model;
pub mod model_description;
pub mod physics;
pub mod solver;

/// The FMI 2.0 Co-Simulation exports of the BrakeGroan FMU.
#[cfg(feature = "fmi2")]
pub mod fmi2 {
    fmi_layer::export_fmi2!(crate::model::BrakeGroanModel);
}

/// The layer's instance and logging types, for this model.
pub mod instance {
    pub use fmi_layer::fmi2::{Call, CallSequence};
    pub use fmi_layer::{Category, Logger, Phase, Silent, SnapshotError, Status};

    /// One BrakeGroan instance.
    pub type Instance = fmi_layer::Instance<crate::model::BrakeGroanModel>;
    /// An FMU state of BrakeGroan.
    pub type Snapshot = fmi_layer::FmuState<crate::model::Payload>;
}
