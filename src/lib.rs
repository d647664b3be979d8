//! BrakeGroan: the four-degree-of-freedom friction-coupled brake/driveline torsional model of
//! brake creep-groan, as an FMI 2.0 Co-Simulation FMU.
//!
//! Layers, each depending only on those above it:
//! - [`physics`]: parameters, equations of motion, friction law, modal analysis;
//! - [`solver`]: exact propagation between switches and location of the switches;
//! - [`instance`]: the FMI-version-independent instance (variables, state machine, logging);
//! - `fmi2`: the FMI 2.0 C ABI, the only place with `unsafe`.

pub mod fmi2;
pub mod instance;
pub mod model_description;
pub mod physics;
pub mod solver;
