//! The co-simulation state machine (standard, section 4.2.4) and, per function, the mask of
//! states it may be called in.

/// States of a co-simulation slave. `StepInProgress`/`StepCanceled` never occur: this FMU
/// does not run asynchronously.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum State {
    Instantiated = 1 << 0,
    InitializationMode = 1 << 1,
    StepComplete = 1 << 2,
    StepFailed = 1 << 3,
    Terminated = 1 << 4,
    Error = 1 << 5,
    Fatal = 1 << 6,
}

impl State {
    pub const ALL: [State; 7] = [
        State::Instantiated,
        State::InitializationMode,
        State::StepComplete,
        State::StepFailed,
        State::Terminated,
        State::Error,
        State::Fatal,
    ];

    pub fn name(self) -> &'static str {
        match self {
            State::Instantiated => "instantiated",
            State::InitializationMode => "initializationMode",
            State::StepComplete => "stepComplete",
            State::StepFailed => "stepFailed",
            State::Terminated => "terminated",
            State::Error => "error",
            State::Fatal => "fatal",
        }
    }
}

const INST: u8 = State::Instantiated as u8;
const INIT: u8 = State::InitializationMode as u8;
const DONE: u8 = State::StepComplete as u8;
const FAIL: u8 = State::StepFailed as u8;
const TERM: u8 = State::Terminated as u8;
const ERR: u8 = State::Error as u8;

/// The FMI functions that take an instance.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Func {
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
    GetFMUstate,
    SetFMUstate,
    FreeFMUstate,
    SerializedFMUstateSize,
    SerializeFMUstate,
    DeSerializeFMUstate,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    GetRealStatus,
    GetIntegerStatus,
    GetBooleanStatus,
    GetStringStatus,
}

impl Func {
    pub fn name(self) -> &'static str {
        match self {
            Func::SetDebugLogging => "fmi2SetDebugLogging",
            Func::FreeInstance => "fmi2FreeInstance",
            Func::SetupExperiment => "fmi2SetupExperiment",
            Func::EnterInitializationMode => "fmi2EnterInitializationMode",
            Func::ExitInitializationMode => "fmi2ExitInitializationMode",
            Func::Terminate => "fmi2Terminate",
            Func::Reset => "fmi2Reset",
            Func::GetReal => "fmi2GetReal",
            Func::GetInteger => "fmi2GetInteger",
            Func::GetBoolean => "fmi2GetBoolean",
            Func::GetString => "fmi2GetString",
            Func::SetReal => "fmi2SetReal",
            Func::SetInteger => "fmi2SetInteger",
            Func::SetBoolean => "fmi2SetBoolean",
            Func::SetString => "fmi2SetString",
            Func::GetFMUstate => "fmi2GetFMUstate",
            Func::SetFMUstate => "fmi2SetFMUstate",
            Func::FreeFMUstate => "fmi2FreeFMUstate",
            Func::SerializedFMUstateSize => "fmi2SerializedFMUstateSize",
            Func::SerializeFMUstate => "fmi2SerializeFMUstate",
            Func::DeSerializeFMUstate => "fmi2DeSerializeFMUstate",
            Func::GetDirectionalDerivative => "fmi2GetDirectionalDerivative",
            Func::SetRealInputDerivatives => "fmi2SetRealInputDerivatives",
            Func::GetRealOutputDerivatives => "fmi2GetRealOutputDerivatives",
            Func::DoStep => "fmi2DoStep",
            Func::CancelStep => "fmi2CancelStep",
            Func::GetStatus => "fmi2GetStatus",
            Func::GetRealStatus => "fmi2GetRealStatus",
            Func::GetIntegerStatus => "fmi2GetIntegerStatus",
            Func::GetBooleanStatus => "fmi2GetBooleanStatus",
            Func::GetStringStatus => "fmi2GetStringStatus",
        }
    }

    /// The states this function may be called in (section 4.2.4). Getters also answer in
    /// the error state, for debugging; FMU-state functions in every state but fatal.
    pub fn allowed(self) -> u8 {
        match self {
            Func::SetDebugLogging | Func::FreeInstance | Func::Reset => {
                INST | INIT | DONE | FAIL | TERM | ERR
            }
            Func::SetupExperiment | Func::EnterInitializationMode => INST,
            Func::ExitInitializationMode => INIT,
            Func::Terminate => DONE | FAIL,
            Func::GetReal | Func::GetInteger | Func::GetBoolean | Func::GetString => {
                INIT | DONE | FAIL | TERM | ERR
            }
            Func::SetReal | Func::SetInteger | Func::SetBoolean | Func::SetString => {
                INST | INIT | DONE
            }
            Func::GetFMUstate
            | Func::SetFMUstate
            | Func::FreeFMUstate
            | Func::SerializedFMUstateSize
            | Func::SerializeFMUstate
            | Func::DeSerializeFMUstate => INST | INIT | DONE | FAIL | TERM | ERR,
            Func::GetDirectionalDerivative => INIT | DONE | FAIL | TERM | ERR,
            Func::SetRealInputDerivatives => INST | INIT | DONE,
            Func::GetRealOutputDerivatives => DONE | FAIL | TERM | ERR,
            Func::DoStep => DONE,
            Func::CancelStep => 0,
            Func::GetStatus
            | Func::GetRealStatus
            | Func::GetIntegerStatus
            | Func::GetBooleanStatus
            | Func::GetStringStatus => DONE | FAIL | TERM,
        }
    }

    pub fn allows(self, s: State) -> bool {
        self.allowed() & s as u8 != 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fatal_allows_nothing_but_free_instance_handled_outside_the_masks() {
        for f in [Func::Reset, Func::GetReal, Func::SetFMUstate, Func::DoStep] {
            assert!(!f.allows(State::Fatal), "{}", f.name());
        }
    }

    #[test]
    fn error_state_allows_recovery_and_debug_getters_only() {
        assert!(Func::Reset.allows(State::Error));
        assert!(Func::SetFMUstate.allows(State::Error));
        assert!(Func::GetReal.allows(State::Error));
        assert!(!Func::DoStep.allows(State::Error));
        assert!(!Func::SetReal.allows(State::Error));
        assert!(!Func::Terminate.allows(State::Error));
    }
}
