//! The FMI 3.0 Co-Simulation exports of the BrakeGroan FMU: the model of the `brakegroan` crate
//! behind `fmi_layer::export_fmi3!` (all `unsafe` is the layer's).

#![forbid(unsafe_code)]

fmi_layer::export_fmi3!(brakegroan::model::BrakeGroanModel);
