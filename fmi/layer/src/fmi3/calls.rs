//! FMI 3.0's Co-Simulation call-sequence rules as data: the states of its state machine (FMI 3.0
//! sections 2.3 and 4.2) and one allowed-states mask per call, checked in one place. The
//! shared core's [`Phase`] and the instance's event-mode flag give the state.

use crate::phase::Phase;
use State::*;

/// A state of the FMI 3.0 Co-Simulation state machine that this FMU can be in (it has no
/// configuration modes and no clocks; intermediate update mode lasts one callback).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u16)]
pub enum State {
    Instantiated = 1 << 0,
    InitializationMode = 1 << 1,
    EventMode = 1 << 2,
    StepMode = 1 << 3,
    Terminated = 1 << 4,
    Error = 1 << 5,
    Fatal = 1 << 6,
}

impl State {
    /// The state of an instance in `phase`, in event mode or not.
    pub const fn of(phase: Phase, event_mode: bool) -> State {
        match phase {
            Phase::Instantiated => Instantiated,
            Phase::InitializationMode => InitializationMode,
            Phase::StepComplete
            | Phase::StepInProgress
            | Phase::StepFailed
            | Phase::StepCanceled => {
                if event_mode {
                    EventMode
                } else {
                    StepMode
                }
            }
            Phase::Terminated => Terminated,
            Phase::Error => Error,
            Phase::Fatal => Fatal,
        }
    }
}

const fn mask(states: &[State]) -> u16 {
    let mut bits = 0;
    let mut i = 0;
    while i < states.len() {
        bits |= states[i] as u16;
        i += 1;
    }
    bits
}

const ALIVE: u16 = mask(&[
    Instantiated,
    InitializationMode,
    EventMode,
    StepMode,
    Terminated,
    Error,
]);
const READABLE: u16 = ALIVE & !(Instantiated as u16);

/// Every call on an instance, grouped by the states it is allowed in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Call {
    SetDebugLogging,
    FreeInstance,
    EnterInitializationMode,
    ExitInitializationMode,
    EnterEventMode,
    EnterStepMode,
    UpdateDiscreteStates,
    Terminate,
    Reset,
    Get,
    Set,
    FmuState,
    /// The FMU-state functions that serialize.
    SerializedFmuState,
    GetOutputDerivatives,
    DoStep,
    /// A function of a capability the FMU does not have: refused with the reason.
    Unsupported,
}

impl Call {
    /// The states in which the call is allowed.
    pub const fn allowed(self) -> u16 {
        match self {
            Call::SetDebugLogging
            | Call::FreeInstance
            | Call::Reset
            | Call::FmuState
            | Call::SerializedFmuState
            | Call::Unsupported => ALIVE,
            Call::EnterInitializationMode => Instantiated as u16,
            Call::ExitInitializationMode => InitializationMode as u16,
            Call::EnterEventMode | Call::DoStep => StepMode as u16,
            Call::EnterStepMode | Call::UpdateDiscreteStates => EventMode as u16,
            Call::Terminate => mask(&[EventMode, StepMode]),
            Call::Get => READABLE,
            Call::Set => mask(&[Instantiated, InitializationMode, EventMode, StepMode]),
            Call::GetOutputDerivatives => mask(&[StepMode, Terminated, Error]),
        }
    }

    pub const fn allowed_in(self, state: State) -> bool {
        self.allowed() & state as u16 != 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn masks_follow_the_standard_state_machine() {
        // FMI 3.0 section 4.2 (Co-Simulation state machine), a few rows read off it.
        assert!(Call::DoStep.allowed_in(StepMode));
        assert!(!Call::DoStep.allowed_in(EventMode));
        assert!(!Call::DoStep.allowed_in(InitializationMode));
        assert!(Call::EnterEventMode.allowed_in(StepMode));
        assert!(Call::EnterStepMode.allowed_in(EventMode));
        assert!(!Call::EnterStepMode.allowed_in(StepMode));
        assert!(Call::UpdateDiscreteStates.allowed_in(EventMode));
        assert!(!Call::UpdateDiscreteStates.allowed_in(StepMode));
        assert!(Call::Set.allowed_in(Instantiated));
        assert!(!Call::Set.allowed_in(Terminated));
        assert!(!Call::Get.allowed_in(Instantiated));
        assert!(Call::Terminate.allowed_in(EventMode));
        assert!(!Call::Reset.allowed_in(Fatal));
        // ExitInitializationMode leads to event mode only when the importer uses it.
        assert_eq!(State::of(Phase::StepComplete, true), EventMode);
        assert_eq!(State::of(Phase::StepComplete, false), StepMode);
    }
}
