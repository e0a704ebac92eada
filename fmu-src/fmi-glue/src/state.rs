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
const FATAL: u8 = State::Fatal as u8;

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
    pub const ALL: [Func; 31] = [
        Func::SetDebugLogging,
        Func::FreeInstance,
        Func::SetupExperiment,
        Func::EnterInitializationMode,
        Func::ExitInitializationMode,
        Func::Terminate,
        Func::Reset,
        Func::GetReal,
        Func::GetInteger,
        Func::GetBoolean,
        Func::GetString,
        Func::SetReal,
        Func::SetInteger,
        Func::SetBoolean,
        Func::SetString,
        Func::GetFMUstate,
        Func::SetFMUstate,
        Func::FreeFMUstate,
        Func::SerializedFMUstateSize,
        Func::SerializeFMUstate,
        Func::DeSerializeFMUstate,
        Func::GetDirectionalDerivative,
        Func::SetRealInputDerivatives,
        Func::GetRealOutputDerivatives,
        Func::DoStep,
        Func::CancelStep,
        Func::GetStatus,
        Func::GetRealStatus,
        Func::GetIntegerStatus,
        Func::GetBooleanStatus,
        Func::GetStringStatus,
    ];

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
            Func::SetDebugLogging | Func::Reset => INST | INIT | DONE | FAIL | TERM | ERR,
            // the memory is released in every state, also after fmi2Fatal
            Func::FreeInstance => INST | INIT | DONE | FAIL | TERM | ERR | FATAL,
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

/// The calling-sequence table of this implementation (generated from the masks), as Markdown:
/// a row per function, a column per state, `x` where the call is allowed.
pub fn table_markdown() -> String {
    let mut t = String::from("| function |");
    for s in State::ALL {
        t += &format!(" {} |", s.name());
    }
    t += "\n|---|";
    t += &"---|".repeat(State::ALL.len());
    t.push('\n');
    for f in Func::ALL {
        t += &format!("| {} |", f.name());
        for s in State::ALL {
            t += if f.allows(s) { " x |" } else { "   |" };
        }
        t.push('\n');
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    /// FMI 2.0.5, section 4.2.4, the table of the co-simulation calling sequence: for each
    /// function the states it may be called in. Columns this FMU never reaches
    /// (stepInProgress, stepCanceled: no asynchronous steps) are left out. The fatal column
    /// allows only fmi2FreeInstance (section 2.1.3: no other call after fmi2Fatal).
    #[rustfmt::skip]
    const STANDARD: [(&str, &[&str]); 31] = [
        ("fmi2SetDebugLogging", &["instantiated", "initializationMode", "stepComplete", "stepFailed", "terminated", "error"]),
        ("fmi2FreeInstance", &["instantiated", "initializationMode", "stepComplete", "stepFailed", "terminated", "error", "fatal"]),
        ("fmi2SetupExperiment", &["instantiated"]),
        ("fmi2EnterInitializationMode", &["instantiated"]),
        ("fmi2ExitInitializationMode", &["initializationMode"]),
        ("fmi2Terminate", &["stepComplete", "stepFailed"]),
        ("fmi2Reset", &["instantiated", "initializationMode", "stepComplete", "stepFailed", "terminated", "error"]),
        ("fmi2GetReal", &["initializationMode", "stepComplete", "stepFailed", "terminated", "error"]),
        ("fmi2GetInteger", &["initializationMode", "stepComplete", "stepFailed", "terminated", "error"]),
        ("fmi2GetBoolean", &["initializationMode", "stepComplete", "stepFailed", "terminated", "error"]),
        ("fmi2GetString", &["initializationMode", "stepComplete", "stepFailed", "terminated", "error"]),
        ("fmi2SetReal", &["instantiated", "initializationMode", "stepComplete"]),
        ("fmi2SetInteger", &["instantiated", "initializationMode", "stepComplete"]),
        ("fmi2SetBoolean", &["instantiated", "initializationMode", "stepComplete"]),
        ("fmi2SetString", &["instantiated", "initializationMode", "stepComplete"]),
        ("fmi2GetFMUstate", &["instantiated", "initializationMode", "stepComplete", "stepFailed", "terminated", "error"]),
        ("fmi2SetFMUstate", &["instantiated", "initializationMode", "stepComplete", "stepFailed", "terminated", "error"]),
        ("fmi2FreeFMUstate", &["instantiated", "initializationMode", "stepComplete", "stepFailed", "terminated", "error"]),
        ("fmi2SerializedFMUstateSize", &["instantiated", "initializationMode", "stepComplete", "stepFailed", "terminated", "error"]),
        ("fmi2SerializeFMUstate", &["instantiated", "initializationMode", "stepComplete", "stepFailed", "terminated", "error"]),
        ("fmi2DeSerializeFMUstate", &["instantiated", "initializationMode", "stepComplete", "stepFailed", "terminated", "error"]),
        ("fmi2GetDirectionalDerivative", &["initializationMode", "stepComplete", "stepFailed", "terminated", "error"]),
        ("fmi2SetRealInputDerivatives", &["instantiated", "initializationMode", "stepComplete"]),
        ("fmi2GetRealOutputDerivatives", &["stepComplete", "stepFailed", "terminated", "error"]),
        ("fmi2DoStep", &["stepComplete"]),
        ("fmi2CancelStep", &[]),
        ("fmi2GetStatus", &["stepComplete", "stepFailed", "terminated"]),
        ("fmi2GetRealStatus", &["stepComplete", "stepFailed", "terminated"]),
        ("fmi2GetIntegerStatus", &["stepComplete", "stepFailed", "terminated"]),
        ("fmi2GetBooleanStatus", &["stepComplete", "stepFailed", "terminated"]),
        ("fmi2GetStringStatus", &["stepComplete", "stepFailed", "terminated"]),
    ];

    #[test]
    fn masks_match_the_standards_calling_sequence_table() {
        assert_eq!(Func::ALL.len(), STANDARD.len());
        for (f, (name, states)) in Func::ALL.iter().zip(STANDARD) {
            assert_eq!(f.name(), name);
            let ours: Vec<&str> =
                State::ALL.iter().filter(|s| f.allows(**s)).map(|s| s.name()).collect();
            assert_eq!(ours, states, "{name}");
        }
    }

    #[test]
    fn readme_shows_the_generated_table() {
        let readme = include_str!("../../../README.md");
        assert!(readme.contains(&table_markdown()), "README.md lacks:\n{}", table_markdown());
    }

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
