//! The instance's life-cycle phases, apart from the instance: the FMU-state format stores them
//! and the ABIs' call tables are written over them.

/// Where the instance is in its life cycle (FMI 2.0 section 4.2.4; FMI 3.0 has these and
/// more). A bit each, so that an ABI module's allowed-phase masks are unions.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u16)]
pub enum Phase {
    Instantiated = 1 << 0,
    InitializationMode = 1 << 1,
    StepComplete = 1 << 2,
    StepInProgress = 1 << 3,
    StepFailed = 1 << 4,
    StepCanceled = 1 << 5,
    Terminated = 1 << 6,
    Error = 1 << 7,
    Fatal = 1 << 8,
}

impl Phase {
    /// Every phase, in bit order.
    pub const ALL: [Phase; 9] = [
        Phase::Instantiated,
        Phase::InitializationMode,
        Phase::StepComplete,
        Phase::StepInProgress,
        Phase::StepFailed,
        Phase::StepCanceled,
        Phase::Terminated,
        Phase::Error,
        Phase::Fatal,
    ];

    /// Whether initialization is over (the model's motion exists).
    pub fn started(self) -> bool {
        !matches!(self, Phase::Instantiated | Phase::InitializationMode)
    }
}
