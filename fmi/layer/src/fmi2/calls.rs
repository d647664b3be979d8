//! FMI 2.0's call-sequence rules as data: one allowed-phases mask per call, checked in one place
//! (FMI 2.0 section 4.2.4, Co-Simulation state machine). The phases are the shared core's; the
//! table is this version's.

use crate::instance::Instance;
use crate::log::Status;
use crate::model::Model;
use crate::phase::Phase;
use Phase::*;

const fn mask(phases: &[Phase]) -> u16 {
    let mut bits = 0;
    let mut i = 0;
    while i < phases.len() {
        bits |= phases[i] as u16;
        i += 1;
    }
    bits
}

const ALIVE: u16 = mask(&[
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    StepCanceled,
    Terminated,
    Error,
]);
const READABLE: u16 = ALIVE & !(Instantiated as u16);
const SETTABLE: u16 = mask(&[Instantiated, InitializationMode, StepComplete]);
const STEPPING: u16 = mask(&[StepComplete, StepInProgress, StepFailed, Terminated]);

/// Every call on an instance, with the phases it is allowed in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Call {
    SetDebugLogging,
    FreeInstance,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetReal,
    GetInteger,
    GetBoolean,
    GetString,
    SetReal,
    SetInteger,
    SetBoolean,
    SetString,
    GetFmuState,
    SetFmuState,
    FreeFmuState,
    SerializedFmuStateSize,
    SerializeFmuState,
    DeserializeFmuState,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
}

impl Call {
    /// The phases in which the call is allowed.
    #[inline]
    pub const fn allowed(self) -> u16 {
        match self {
            Call::SetDebugLogging => ALIVE | StepInProgress as u16,
            Call::FreeInstance | Call::Reset => ALIVE,
            Call::SetupExperiment | Call::EnterInitializationMode => Instantiated as u16,
            Call::ExitInitializationMode => InitializationMode as u16,
            Call::Terminate => mask(&[StepComplete, StepFailed]),
            Call::GetReal | Call::GetInteger | Call::GetBoolean | Call::GetString => READABLE,
            Call::GetDirectionalDerivative => READABLE,
            Call::SetReal | Call::SetInteger | Call::SetBoolean | Call::SetString => SETTABLE,
            Call::SetRealInputDerivatives => SETTABLE,
            Call::GetFmuState
            | Call::SetFmuState
            | Call::FreeFmuState
            | Call::SerializedFmuStateSize
            | Call::SerializeFmuState
            | Call::DeserializeFmuState => ALIVE,
            Call::GetRealOutputDerivatives => {
                mask(&[StepComplete, StepFailed, StepCanceled, Terminated, Error])
            }
            // After fmi2Discard the state is the step's start (nothing was done): a retry
            // with a smaller step is accepted there as well.
            Call::DoStep => mask(&[StepComplete, StepFailed]),
            Call::CancelStep => StepInProgress as u16,
            Call::GetStatus => STEPPING,
        }
    }

    /// Whether the call is allowed in `phase`.
    #[inline]
    pub const fn allowed_in(self, phase: Phase) -> bool {
        self.allowed() & phase as u16 != 0
    }
}

/// The call-sequence check of an instance, by this table.
pub trait CallSequence {
    /// `Ok` if `call` (named `name` in messages) is allowed now, otherwise the logged refusal.
    fn check(&self, call: Call, name: &str) -> Result<(), Status>;
}

impl<M: Model> CallSequence for Instance<M> {
    #[inline]
    fn check(&self, call: Call, name: &str) -> Result<(), Status> {
        if call.allowed_in(self.phase()) {
            Ok(())
        } else {
            Err(self.refuse_out_of_sequence(name))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn masks_follow_the_standard_table() {
        // FMI 2.0 section 4.2.4: a few rows read off the table.
        assert!(Call::DoStep.allowed_in(StepComplete));
        assert!(!Call::DoStep.allowed_in(InitializationMode));
        assert!(!Call::DoStep.allowed_in(Terminated));
        assert!(Call::SetReal.allowed_in(Instantiated));
        assert!(!Call::SetReal.allowed_in(Terminated));
        assert!(!Call::GetReal.allowed_in(Instantiated));
        assert!(Call::GetReal.allowed_in(Error));
        assert!(!Call::Terminate.allowed_in(Error));
        assert!(Call::Reset.allowed_in(Error));
        assert!(!Call::Reset.allowed_in(Fatal));
        assert!(!Call::SetupExperiment.allowed_in(InitializationMode));
        assert!(Call::CancelStep.allowed_in(StepInProgress));
        assert!(!Call::CancelStep.allowed_in(StepComplete));
    }
}
