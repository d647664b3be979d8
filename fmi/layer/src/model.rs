//! The one trait a model implements: physics and its own state only. Everything FMI (the call
//! sequence, argument checks, the clock, input derivatives, logging, the FMU-state envelope)
//! is the layer's. A capability the model does not have is refused by the default method, with
//! the FMI function named; the XML's capability flags decide what is advertised.

use crate::description::ModelDescription;
use crate::payload::Reader;

/// Whether every value is finite: one test for the whole slice, without a branch per value.
#[inline]
pub fn all_finite(values: &[f64]) -> bool {
    values.iter().fold(true, |all, v| all & v.is_finite())
}

/// What the layer tells a model about the values a `SetReal` call brings.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SetReals {
    /// Initialization is over (fixed parameters were refused before reaching the model).
    pub started: bool,
    /// At least one parameter is among the values (otherwise inputs only: a fast path).
    pub parameters: bool,
}

/// Whether a model goes on after an event inside a step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Flow {
    Continue,
    /// Return early, at the event (FMI 3.0 `earlyReturnAllowed`; FMI 2.0 never asks).
    Stop,
}

/// Where a model reports what happens inside `exit_initialization` and `do_step`: its event log
/// lines (category logEvents) and the times of its discrete events.
pub trait EventSink {
    /// Whether event messages reach the logger: format them only then.
    fn logging(&self) -> bool;
    /// One event log line.
    fn log(&mut self, message: &str);
    /// A discrete event (e.g. a stick-slip switch) at `time` inside the current step.
    fn event(&mut self, time: f64) -> Flow;
    /// Whether lines of the model's own log category `category` (declared in its XML) reach
    /// the logger. A sink that does not tell categories apart follows logEvents.
    fn logging_in(&self, category: &'static str) -> bool {
        let _ = category;
        self.logging()
    }
    /// One line of the model's own log category `category`.
    fn log_in(&mut self, category: &'static str, message: &str) {
        let _ = category;
        self.log(message);
    }
}

/// Why a step failed.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum StepError {
    /// The step cannot be done; the model kept its state at the step's start (fmi2Discard:
    /// the master may retry with a smaller step).
    Failed(String),
    /// The model cannot go on (fmi2Fatal).
    Fatal(String),
}

/// A model for the layer. Value references reaching these methods were checked by the layer
/// against [`Model::description`] where the method says so.
pub trait Model: Send + Sized + 'static {
    /// The model's own part of an FMU state (everything that evolves and is not a settable
    /// value, the clock or the phase).
    type Payload: Clone + std::fmt::Debug + PartialEq + Send;

    /// Four bytes that open this model's serialized FMU states.
    const STATE_MAGIC: [u8; 4] = *b"FMUS";

    /// The generated `DESCRIPTION` of the model's XML.
    fn description() -> &'static ModelDescription;

    /// A model with every variable at its start value.
    fn new() -> Self;

    /// Called before every get call: recompute outputs if anything changed.
    fn refresh_outputs(&mut self) {}

    /// The Real outputs by slot (XML order), current after [`Model::refresh_outputs`]: the
    /// layer reads outputs from it without a call per value. `None`: every value through
    /// [`Model::real`].
    fn real_outputs(&self) -> Option<&[f64]> {
        None
    }

    /// Whether every value of [`Model::real_outputs`] is finite. A model that already tested
    /// them when it computed them says so here, and the layer's reads skip the test per value.
    fn real_outputs_finite(&self) -> bool {
        self.real_outputs().is_some_and(all_finite)
    }

    /// The value of Real variable `vr`; `None` if no Real variable has it.
    fn real(&self, vr: u32) -> Option<f64>;
    /// The value of Integer variable `vr`; `None` if no Integer variable has it.
    fn integer(&self, vr: u32) -> Option<i32> {
        let _ = vr;
        None
    }
    /// The value of Boolean variable `vr`; `None` if no Boolean variable has it.
    fn boolean(&self, vr: u32) -> Option<bool> {
        let _ = vr;
        None
    }

    /// Stores settable Reals, all or nothing. Each `vr` is a Real input or parameter, allowed
    /// now, with a finite value (checked by the layer). `Err` refuses every value with the
    /// reason; `Ok(Some(text))` accepts with a warning.
    fn set_reals(
        &mut self,
        vrs: &[u32],
        values: &[f64],
        what: SetReals,
    ) -> Result<Option<String>, String>;

    /// Entering initialization mode.
    fn enter_initialization(&mut self) {}

    /// Leaving initialization mode at `start_time`: the motion starts.
    fn exit_initialization(
        &mut self,
        start_time: f64,
        events: &mut dyn EventSink,
    ) -> Result<(), String>;

    /// Advances from `now` by `h` under inputs moving along `input_slopes` (one per Real input,
    /// in XML order), moving the inputs along with them. On `Err(StepError::Failed)` the model
    /// is back at `now`.
    fn do_step(
        &mut self,
        now: f64,
        h: f64,
        input_slopes: &[f64],
        events: &mut dyn EventSink,
    ) -> Result<(), StepError>;

    /// The input derivatives changed (the outputs shown may depend on them).
    fn input_derivatives_changed(&mut self) {}

    /// `values[k]` = first time derivative of continuous Real output `vrs[k]` now; each was
    /// checked by the layer (a continuous Real output, order within the XML's maximum).
    fn output_derivatives(
        &self,
        vrs: &[u32],
        values: &mut [f64],
        input_slopes: &[f64],
    ) -> Result<(), String> {
        let _ = (vrs, values, input_slopes);
        Err("the model provides no output derivatives".into())
    }

    /// The model's part of a new FMU state.
    fn payload(&self) -> Self::Payload;

    /// Restores the settable values of `reals` (every settable Real in XML order, as (value
    /// reference, value, first time derivative): the derivatives are the layer's) and a
    /// payload. All or nothing: `Err` leaves the model as it was.
    fn restore(
        &mut self,
        reals: &[(u32, f64, f64)],
        payload: &Self::Payload,
    ) -> Result<(), String> {
        let _ = (reals, payload);
        Err("the model cannot restore FMU states".into())
    }

    /// Appends the payload's bytes (explicit little-endian fields, never a memory image).
    fn write_payload(payload: &Self::Payload, out: &mut Vec<u8>) {
        let _ = (payload, out);
    }

    /// Reads a payload back from `bytes`, consuming them all; `started` says whether the
    /// envelope's phase is after initialization. Refuses what `payload` never produces.
    fn read_payload(bytes: &mut Reader, started: bool) -> Result<Self::Payload, &'static str> {
        let _ = (bytes, started);
        Err("the model cannot read FMU states")
    }
}
