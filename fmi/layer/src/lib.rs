//! A generic FMI 2.0 and FMI 3.0 Co-Simulation layer. A model implements one trait, [`Model`]: start
//! values, get/set of its variables, initialization, `do_step`, optionally output derivatives,
//! its FMU-state payload and its event log lines. The layer owns everything else:
//!
//! - [`description`]: the model's modelDescription.xml as `fmi-codegen` generates it;
//! - [`instance`]: the FMI-version-independent instance: phases, clock and time rules, input
//!   derivatives, argument checks of values, logging, FMU states;
//! - [`phase`]: the instance's life-cycle phases;
//! - [`state`]: the FMU-state envelope and its byte format around the model's payload, which
//!   the model reads with [`payload::Reader`];
//! - `guard`: the one guard around every call of both ABIs (instance pointer, magic and model
//!   identity, re-entrancy with a deferred free, `catch_unwind` and the quiet panic hook);
//! - [`fmi2`]: the FMI 2.0 C ABI and its call-sequence table (with `fmi3`, `guard` and the
//!   shared pointer checks in `abi`, the only places with `unsafe`); [`export_fmi2!`] emits a
//!   model's `extern "C"` symbols from a table;
//! - [`fmi3`]: the FMI 3.0 Co-Simulation C ABI beside it, on the same instance and model trait,
//!   with its own state-machine table; [`export_fmi3!`] emits a model's symbols. The model
//!   reports events inside a step through [`EventSink::event`]; the FMI 3.0 layer tells the
//!   importer (intermediate update) and returns early there when asked.

// Unsafe code is refused everywhere but in the C ABI module.
#![deny(unsafe_code)]

#[allow(unsafe_code)]
mod abi;
pub mod description;
#[allow(unsafe_code)]
pub mod fmi2;
#[allow(unsafe_code)]
pub mod fmi3;
#[allow(unsafe_code)]
mod guard;
pub mod instance;
pub mod log;
pub mod model;
pub mod payload;
pub mod phase;
pub mod state;

pub use description::{
    Capabilities, Causality, DefaultExperiment, ModelDescription, Variability, VariableInfo,
    VariableKind,
};
pub use instance::Instance;
pub use log::{Category, CategoryRefusal, LogFilter, Logger, Silent, Status};
pub use model::{EventSink, Flow, Model, SetReals, StepError, all_finite};
pub use payload::Reader;
pub use phase::Phase;
pub use state::{FmuState, SnapshotError};
