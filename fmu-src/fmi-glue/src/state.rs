//! The state machines of Co-Simulation (standard, section 4.2.4) and Model Exchange
//! (section 3.2.3) and, per function, the mask of states it may be called in. The two share
//! instantiated, initializationMode, terminated, error and fatal; their other states are
//! disjoint, so one mask per function serves both.

/// The interface an instance was instantiated for (fmi2Type, section 2.1.5).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interface {
    ModelExchange = 0,
    CoSimulation = 1,
}

/// States of an instance. `StepInProgress`/`StepCanceled` never occur: this FMU does not
/// run asynchronously.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u16)]
pub enum State {
    Instantiated = 1 << 0,
    InitializationMode = 1 << 1,
    StepComplete = 1 << 2,
    StepFailed = 1 << 3,
    Terminated = 1 << 4,
    Error = 1 << 5,
    Fatal = 1 << 6,
    EventMode = 1 << 7,
    ContinuousTimeMode = 1 << 8,
}

impl State {
    pub const ALL: [State; 9] = [
        State::Instantiated,
        State::InitializationMode,
        State::StepComplete,
        State::StepFailed,
        State::Terminated,
        State::Error,
        State::Fatal,
        State::EventMode,
        State::ContinuousTimeMode,
    ];

    /// The states an instance of `interface` can be in.
    pub fn of(interface: Interface) -> impl Iterator<Item = State> {
        State::ALL.into_iter().filter(move |s| match s {
            State::StepComplete | State::StepFailed => interface == Interface::CoSimulation,
            State::EventMode | State::ContinuousTimeMode => interface == Interface::ModelExchange,
            _ => true,
        })
    }

    pub fn name(self) -> &'static str {
        match self {
            State::Instantiated => "instantiated",
            State::InitializationMode => "initializationMode",
            State::StepComplete => "stepComplete",
            State::StepFailed => "stepFailed",
            State::Terminated => "terminated",
            State::Error => "error",
            State::Fatal => "fatal",
            State::EventMode => "eventMode",
            State::ContinuousTimeMode => "continuousTimeMode",
        }
    }
}

const INST: u16 = State::Instantiated as u16;
const INIT: u16 = State::InitializationMode as u16;
const DONE: u16 = State::StepComplete as u16;
const FAIL: u16 = State::StepFailed as u16;
const TERM: u16 = State::Terminated as u16;
const ERR: u16 = State::Error as u16;
const FATAL: u16 = State::Fatal as u16;
const EVENT: u16 = State::EventMode as u16;
const CONT: u16 = State::ContinuousTimeMode as u16;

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
    EnterEventMode,
    NewDiscreteStates,
    EnterContinuousTimeMode,
    CompletedIntegratorStep,
    SetTime,
    SetContinuousStates,
    GetDerivatives,
    GetEventIndicators,
    GetContinuousStates,
    GetNominalsOfContinuousStates,
}

impl Func {
    pub const ALL: [Func; 41] = [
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
        Func::EnterEventMode,
        Func::NewDiscreteStates,
        Func::EnterContinuousTimeMode,
        Func::CompletedIntegratorStep,
        Func::SetTime,
        Func::SetContinuousStates,
        Func::GetDerivatives,
        Func::GetEventIndicators,
        Func::GetContinuousStates,
        Func::GetNominalsOfContinuousStates,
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
            Func::EnterEventMode => "fmi2EnterEventMode",
            Func::NewDiscreteStates => "fmi2NewDiscreteStates",
            Func::EnterContinuousTimeMode => "fmi2EnterContinuousTimeMode",
            Func::CompletedIntegratorStep => "fmi2CompletedIntegratorStep",
            Func::SetTime => "fmi2SetTime",
            Func::SetContinuousStates => "fmi2SetContinuousStates",
            Func::GetDerivatives => "fmi2GetDerivatives",
            Func::GetEventIndicators => "fmi2GetEventIndicators",
            Func::GetContinuousStates => "fmi2GetContinuousStates",
            Func::GetNominalsOfContinuousStates => "fmi2GetNominalsOfContinuousStates",
        }
    }

    /// The interface a function belongs to; `None` for the common ones (section 2.1).
    pub fn interface(self) -> Option<Interface> {
        match self {
            Func::SetRealInputDerivatives
            | Func::GetRealOutputDerivatives
            | Func::DoStep
            | Func::CancelStep
            | Func::GetStatus
            | Func::GetRealStatus
            | Func::GetIntegerStatus
            | Func::GetBooleanStatus
            | Func::GetStringStatus => Some(Interface::CoSimulation),
            Func::EnterEventMode
            | Func::NewDiscreteStates
            | Func::EnterContinuousTimeMode
            | Func::CompletedIntegratorStep
            | Func::SetTime
            | Func::SetContinuousStates
            | Func::GetDerivatives
            | Func::GetEventIndicators
            | Func::GetContinuousStates
            | Func::GetNominalsOfContinuousStates => Some(Interface::ModelExchange),
            _ => None,
        }
    }

    /// The states this function may be called in (sections 3.2.3 and 4.2.4). Getters also
    /// answer in the error state, for debugging; FMU-state functions in every state but fatal.
    pub fn allowed(self) -> u16 {
        const ALIVE: u16 = INST | INIT | DONE | FAIL | TERM | ERR | EVENT | CONT;
        match self {
            Func::SetDebugLogging | Func::Reset => ALIVE,
            // the memory is released in every state, also after fmi2Fatal
            Func::FreeInstance => ALIVE | FATAL,
            Func::SetupExperiment | Func::EnterInitializationMode => INST,
            Func::ExitInitializationMode => INIT,
            Func::Terminate => DONE | FAIL | EVENT | CONT,
            Func::GetReal | Func::GetInteger | Func::GetBoolean | Func::GetString => {
                INIT | DONE | FAIL | TERM | ERR | EVENT | CONT
            }
            Func::SetReal => INST | INIT | DONE | EVENT | CONT,
            Func::SetInteger | Func::SetBoolean | Func::SetString => INST | INIT | DONE | EVENT,
            Func::GetFMUstate
            | Func::SetFMUstate
            | Func::FreeFMUstate
            | Func::SerializedFMUstateSize
            | Func::SerializeFMUstate
            | Func::DeSerializeFMUstate => ALIVE,
            Func::GetDirectionalDerivative => INIT | DONE | FAIL | TERM | ERR | EVENT | CONT,
            Func::SetRealInputDerivatives => INST | INIT | DONE,
            Func::GetRealOutputDerivatives => DONE | FAIL | TERM | ERR,
            Func::DoStep => DONE,
            Func::CancelStep => 0,
            Func::GetStatus
            | Func::GetRealStatus
            | Func::GetIntegerStatus
            | Func::GetBooleanStatus
            | Func::GetStringStatus => DONE | FAIL | TERM,
            Func::EnterEventMode => EVENT | CONT,
            Func::NewDiscreteStates | Func::EnterContinuousTimeMode => EVENT,
            // SetTime in event mode is for pure discrete-time FMUs only (table, note g)
            Func::CompletedIntegratorStep | Func::SetContinuousStates | Func::SetTime => CONT,
            Func::GetDerivatives | Func::GetEventIndicators | Func::GetContinuousStates => {
                INIT | EVENT | CONT | TERM | ERR
            }
            Func::GetNominalsOfContinuousStates => INST | INIT | EVENT | CONT | TERM | ERR,
        }
    }

    pub fn allows(self, s: State) -> bool {
        self.allowed() & s as u16 != 0
    }
}

/// The calling-sequence table of one interface (generated from the masks), as Markdown: a
/// row per function of that interface, a column per state, `x` where the call is allowed.
pub fn table_markdown(interface: Interface) -> String {
    let mut t = String::from("| function |");
    for s in State::of(interface) {
        t += &format!(" {} |", s.name());
    }
    t += "\n|---|";
    t += &"---|".repeat(State::of(interface).count());
    t.push('\n');
    for f in Func::ALL.into_iter().filter(|f| f.interface().is_none_or(|i| i == interface)) {
        t += &format!("| {} |", f.name());
        for s in State::of(interface) {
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
    /// (stepInProgress, stepCanceled: no asynchronous steps) are left out. In the fatal
    /// column this FMU still accepts fmi2FreeInstance, to release the memory (section 2.1.3
    /// forbids every other call). Model Exchange functions are not in this table.
    #[rustfmt::skip]
    const CO_SIMULATION: [(&str, &[&str]); 31] = [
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

    /// FMI 2.0.5, section 3.2.3, the table of the Model Exchange calling sequence, with the
    /// same fatal-column convention. fmi2SetTime in eventMode (note g) is for pure
    /// discrete-time FMUs, which this glue's models (they have continuous states) are not.
    #[rustfmt::skip]
    const MODEL_EXCHANGE: [(&str, &[&str]); 32] = [
        ("fmi2SetDebugLogging", &["instantiated", "initializationMode", "terminated", "error", "eventMode", "continuousTimeMode"]),
        ("fmi2FreeInstance", &["instantiated", "initializationMode", "terminated", "error", "fatal", "eventMode", "continuousTimeMode"]),
        ("fmi2SetupExperiment", &["instantiated"]),
        ("fmi2EnterInitializationMode", &["instantiated"]),
        ("fmi2ExitInitializationMode", &["initializationMode"]),
        ("fmi2Terminate", &["eventMode", "continuousTimeMode"]),
        ("fmi2Reset", &["instantiated", "initializationMode", "terminated", "error", "eventMode", "continuousTimeMode"]),
        ("fmi2GetReal", &["initializationMode", "terminated", "error", "eventMode", "continuousTimeMode"]),
        ("fmi2GetInteger", &["initializationMode", "terminated", "error", "eventMode", "continuousTimeMode"]),
        ("fmi2GetBoolean", &["initializationMode", "terminated", "error", "eventMode", "continuousTimeMode"]),
        ("fmi2GetString", &["initializationMode", "terminated", "error", "eventMode", "continuousTimeMode"]),
        ("fmi2SetReal", &["instantiated", "initializationMode", "eventMode", "continuousTimeMode"]),
        ("fmi2SetInteger", &["instantiated", "initializationMode", "eventMode"]),
        ("fmi2SetBoolean", &["instantiated", "initializationMode", "eventMode"]),
        ("fmi2SetString", &["instantiated", "initializationMode", "eventMode"]),
        ("fmi2GetFMUstate", &["instantiated", "initializationMode", "terminated", "error", "eventMode", "continuousTimeMode"]),
        ("fmi2SetFMUstate", &["instantiated", "initializationMode", "terminated", "error", "eventMode", "continuousTimeMode"]),
        ("fmi2FreeFMUstate", &["instantiated", "initializationMode", "terminated", "error", "eventMode", "continuousTimeMode"]),
        ("fmi2SerializedFMUstateSize", &["instantiated", "initializationMode", "terminated", "error", "eventMode", "continuousTimeMode"]),
        ("fmi2SerializeFMUstate", &["instantiated", "initializationMode", "terminated", "error", "eventMode", "continuousTimeMode"]),
        ("fmi2DeSerializeFMUstate", &["instantiated", "initializationMode", "terminated", "error", "eventMode", "continuousTimeMode"]),
        ("fmi2GetDirectionalDerivative", &["initializationMode", "terminated", "error", "eventMode", "continuousTimeMode"]),
        ("fmi2EnterEventMode", &["eventMode", "continuousTimeMode"]),
        ("fmi2NewDiscreteStates", &["eventMode"]),
        ("fmi2EnterContinuousTimeMode", &["eventMode"]),
        ("fmi2CompletedIntegratorStep", &["continuousTimeMode"]),
        ("fmi2SetTime", &["continuousTimeMode"]),
        ("fmi2SetContinuousStates", &["continuousTimeMode"]),
        ("fmi2GetDerivatives", &["initializationMode", "terminated", "error", "eventMode", "continuousTimeMode"]),
        ("fmi2GetEventIndicators", &["initializationMode", "terminated", "error", "eventMode", "continuousTimeMode"]),
        ("fmi2GetContinuousStates", &["initializationMode", "terminated", "error", "eventMode", "continuousTimeMode"]),
        ("fmi2GetNominalsOfContinuousStates", &["instantiated", "initializationMode", "terminated", "error", "eventMode", "continuousTimeMode"]),
    ];

    fn assert_table(interface: Interface, table: &[(&str, &[&str])]) {
        let funcs: Vec<Func> = Func::ALL
            .into_iter()
            .filter(|f| f.interface().is_none_or(|i| i == interface))
            .collect();
        let names: Vec<&str> = funcs.iter().map(|f| f.name()).collect();
        let listed: Vec<&str> = table.iter().map(|r| r.0).collect();
        assert_eq!(names, listed, "the functions of {interface:?}");
        for (f, (name, states)) in funcs.iter().zip(table) {
            let ours: Vec<&str> =
                State::of(interface).filter(|s| f.allows(*s)).map(|s| s.name()).collect();
            assert_eq!(ours, *states, "{name} ({interface:?})");
        }
    }

    #[test]
    fn masks_match_the_co_simulation_calling_sequence_table() {
        assert_table(Interface::CoSimulation, &CO_SIMULATION);
    }

    #[test]
    fn masks_match_the_model_exchange_calling_sequence_table() {
        assert_table(Interface::ModelExchange, &MODEL_EXCHANGE);
    }

    #[test]
    fn readme_shows_the_generated_tables() {
        let readme = include_str!("../../../README.md");
        for interface in [Interface::CoSimulation, Interface::ModelExchange] {
            let table = table_markdown(interface);
            assert!(readme.contains(&table), "README.md lacks:\n{table}");
        }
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
