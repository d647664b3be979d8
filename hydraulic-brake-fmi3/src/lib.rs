//! The FMI 3.0 Co-Simulation exports of the HydraulicBrake FMU: the model of the
//! `hydraulic-brake` crate behind `fmi_layer::export_fmi3!` (all `unsafe` is the layer's).

#![forbid(unsafe_code)]

fmi_layer::export_fmi3!(hydraulic_brake::model::HydraulicBrakeModel);
