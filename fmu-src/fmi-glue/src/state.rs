//! The state machines of FMI 2.0 (Co-Simulation, section 4.2.4; Model Exchange, section
//! 3.2.3) and FMI 3.0 (sections 2.3, 3.2 and 4.2) and, per function, the mask of states it
//! may be called in. The interfaces share instantiated, initializationMode, terminated, error
//! and fatal; FMI 3.0's Step Mode is FMI 2.0's stepComplete. One mask per function and
//! standard serves every interface.

/// The interface an instance was instantiated for (fmi2Type, section 2.1.5; the
/// fmi3Instantiate* function called).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interface {
    ModelExchange = 0,
    CoSimulation = 1,
}

/// The standard an instance was instantiated through: its functions, state names and rules.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Standard {
    Fmi2 = 2,
    Fmi3 = 3,
}

/// States of an instance. `StepInProgress`/`StepCanceled` (FMI 2.0) never occur: this FMU
/// does not run asynchronously; nor do FMI 3.0's configuration, reconfiguration, clock
/// activation and intermediate update modes: it has no structural parameters, clocks or
/// intermediate update. FMI 3.0 has no stepFailed and no error state (an fmi3Error enters
/// Terminated, section 2.3.1).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u16)]
pub enum State {
    Instantiated = 1 << 0,
    InitializationMode = 1 << 1,
    /// FMI 3.0: Step Mode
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

    /// The states an instance of `interface` can be in under `standard`.
    pub fn of(interface: Interface, standard: Standard) -> impl Iterator<Item = State> {
        let cs = interface == Interface::CoSimulation;
        let fmi3 = standard == Standard::Fmi3;
        State::ALL.into_iter().filter(move |s| match s {
            State::StepComplete => cs,
            State::StepFailed | State::Error => !fmi3 && (cs || *s == State::Error),
            // FMI 3.0 Co-Simulation has an Event Mode (with eventModeUsed)
            State::EventMode => !cs || fmi3,
            State::ContinuousTimeMode => !cs,
            _ => true,
        })
    }

    pub fn name(self, standard: Standard) -> &'static str {
        match (self, standard) {
            (State::Instantiated, Standard::Fmi2) => "instantiated",
            (State::InitializationMode, Standard::Fmi2) => "initializationMode",
            (State::StepComplete, Standard::Fmi2) => "stepComplete",
            (State::StepFailed, _) => "stepFailed",
            (State::Terminated, Standard::Fmi2) => "terminated",
            (State::Error, _) => "error",
            (State::Fatal, _) => "fatal",
            (State::EventMode, Standard::Fmi2) => "eventMode",
            (State::ContinuousTimeMode, Standard::Fmi2) => "continuousTimeMode",
            (State::Instantiated, Standard::Fmi3) => "Instantiated",
            (State::InitializationMode, Standard::Fmi3) => "Initialization Mode",
            (State::StepComplete, Standard::Fmi3) => "Step Mode",
            (State::Terminated, Standard::Fmi3) => "Terminated",
            (State::EventMode, Standard::Fmi3) => "Event Mode",
            (State::ContinuousTimeMode, Standard::Fmi3) => "Continuous-Time Mode",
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

macro_rules! functions {
    ($($f:ident: $fmi2:expr, $fmi3:expr;)*) => {
        /// The FMI functions that take an instance, of both standards: one variant per
        /// operation, named by each standard that has it.
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        pub enum Func { $($f,)* }

        impl Func {
            pub const ALL: [Func; [$(Func::$f,)*].len()] = [$(Func::$f,)*];

            /// (FMI 2.0 name, FMI 3.0 name); `None` where the standard lacks the function.
            const fn names(self) -> (Option<&'static str>, Option<&'static str>) {
                match self { $(Func::$f => ($fmi2, $fmi3),)* }
            }
        }
    };
}

functions! {
    SetDebugLogging: Some("fmi2SetDebugLogging"), Some("fmi3SetDebugLogging");
    FreeInstance: Some("fmi2FreeInstance"), Some("fmi3FreeInstance");
    SetupExperiment: Some("fmi2SetupExperiment"), None;
    EnterInitializationMode: Some("fmi2EnterInitializationMode"), Some("fmi3EnterInitializationMode");
    ExitInitializationMode: Some("fmi2ExitInitializationMode"), Some("fmi3ExitInitializationMode");
    Terminate: Some("fmi2Terminate"), Some("fmi3Terminate");
    Reset: Some("fmi2Reset"), Some("fmi3Reset");
    GetReal: Some("fmi2GetReal"), Some("fmi3GetFloat64");
    GetInteger: Some("fmi2GetInteger"), Some("fmi3GetInt32");
    GetBoolean: Some("fmi2GetBoolean"), Some("fmi3GetBoolean");
    GetString: Some("fmi2GetString"), Some("fmi3GetString");
    SetReal: Some("fmi2SetReal"), Some("fmi3SetFloat64");
    SetInteger: Some("fmi2SetInteger"), Some("fmi3SetInt32");
    SetBoolean: Some("fmi2SetBoolean"), Some("fmi3SetBoolean");
    SetString: Some("fmi2SetString"), Some("fmi3SetString");
    GetFMUstate: Some("fmi2GetFMUstate"), Some("fmi3GetFMUState");
    SetFMUstate: Some("fmi2SetFMUstate"), Some("fmi3SetFMUState");
    FreeFMUstate: Some("fmi2FreeFMUstate"), Some("fmi3FreeFMUState");
    SerializedFMUstateSize: Some("fmi2SerializedFMUstateSize"), Some("fmi3SerializedFMUStateSize");
    SerializeFMUstate: Some("fmi2SerializeFMUstate"), Some("fmi3SerializeFMUState");
    DeSerializeFMUstate: Some("fmi2DeSerializeFMUstate"), Some("fmi3DeserializeFMUState");
    GetDirectionalDerivative: Some("fmi2GetDirectionalDerivative"), Some("fmi3GetDirectionalDerivative");
    SetRealInputDerivatives: Some("fmi2SetRealInputDerivatives"), None;
    GetRealOutputDerivatives: Some("fmi2GetRealOutputDerivatives"), Some("fmi3GetOutputDerivatives");
    Fmi2DoStep: Some("fmi2DoStep"), None;
    // its out-arguments and its rules for a step that ends short differ: its own operation
    Fmi3DoStep: None, Some("fmi3DoStep");
    CancelStep: Some("fmi2CancelStep"), None;
    GetStatus: Some("fmi2GetStatus"), None;
    GetRealStatus: Some("fmi2GetRealStatus"), None;
    GetIntegerStatus: Some("fmi2GetIntegerStatus"), None;
    GetBooleanStatus: Some("fmi2GetBooleanStatus"), None;
    GetStringStatus: Some("fmi2GetStringStatus"), None;
    EnterEventMode: Some("fmi2EnterEventMode"), Some("fmi3EnterEventMode");
    NewDiscreteStates: Some("fmi2NewDiscreteStates"), Some("fmi3UpdateDiscreteStates");
    EnterContinuousTimeMode: Some("fmi2EnterContinuousTimeMode"), Some("fmi3EnterContinuousTimeMode");
    CompletedIntegratorStep: Some("fmi2CompletedIntegratorStep"), Some("fmi3CompletedIntegratorStep");
    SetTime: Some("fmi2SetTime"), Some("fmi3SetTime");
    SetContinuousStates: Some("fmi2SetContinuousStates"), Some("fmi3SetContinuousStates");
    GetDerivatives: Some("fmi2GetDerivatives"), Some("fmi3GetContinuousStateDerivatives");
    GetEventIndicators: Some("fmi2GetEventIndicators"), Some("fmi3GetEventIndicators");
    GetContinuousStates: Some("fmi2GetContinuousStates"), Some("fmi3GetContinuousStates");
    GetNominalsOfContinuousStates: Some("fmi2GetNominalsOfContinuousStates"), Some("fmi3GetNominalsOfContinuousStates");
    // FMI 3.0 only
    GetFloat32: None, Some("fmi3GetFloat32");
    GetInt8: None, Some("fmi3GetInt8");
    GetUInt8: None, Some("fmi3GetUInt8");
    GetInt16: None, Some("fmi3GetInt16");
    GetUInt16: None, Some("fmi3GetUInt16");
    GetUInt32: None, Some("fmi3GetUInt32");
    GetInt64: None, Some("fmi3GetInt64");
    GetUInt64: None, Some("fmi3GetUInt64");
    GetBinary: None, Some("fmi3GetBinary");
    GetClock: None, Some("fmi3GetClock");
    SetFloat32: None, Some("fmi3SetFloat32");
    SetInt8: None, Some("fmi3SetInt8");
    SetUInt8: None, Some("fmi3SetUInt8");
    SetInt16: None, Some("fmi3SetInt16");
    SetUInt16: None, Some("fmi3SetUInt16");
    SetUInt32: None, Some("fmi3SetUInt32");
    SetInt64: None, Some("fmi3SetInt64");
    SetUInt64: None, Some("fmi3SetUInt64");
    SetBinary: None, Some("fmi3SetBinary");
    SetClock: None, Some("fmi3SetClock");
    GetNumberOfVariableDependencies: None, Some("fmi3GetNumberOfVariableDependencies");
    GetVariableDependencies: None, Some("fmi3GetVariableDependencies");
    GetAdjointDerivative: None, Some("fmi3GetAdjointDerivative");
    EnterConfigurationMode: None, Some("fmi3EnterConfigurationMode");
    ExitConfigurationMode: None, Some("fmi3ExitConfigurationMode");
    GetIntervalDecimal: None, Some("fmi3GetIntervalDecimal");
    GetIntervalFraction: None, Some("fmi3GetIntervalFraction");
    GetShiftDecimal: None, Some("fmi3GetShiftDecimal");
    GetShiftFraction: None, Some("fmi3GetShiftFraction");
    SetIntervalDecimal: None, Some("fmi3SetIntervalDecimal");
    SetIntervalFraction: None, Some("fmi3SetIntervalFraction");
    SetShiftDecimal: None, Some("fmi3SetShiftDecimal");
    SetShiftFraction: None, Some("fmi3SetShiftFraction");
    EvaluateDiscreteStates: None, Some("fmi3EvaluateDiscreteStates");
    EnterStepMode: None, Some("fmi3EnterStepMode");
    GetNumberOfContinuousStates: None, Some("fmi3GetNumberOfContinuousStates");
    GetNumberOfEventIndicators: None, Some("fmi3GetNumberOfEventIndicators");
    ActivateModelPartition: None, Some("fmi3ActivateModelPartition");
}

impl Func {
    /// Does `standard` have this function?
    pub fn exists_in(self, standard: Standard) -> bool {
        match standard {
            Standard::Fmi2 => self.names().0.is_some(),
            Standard::Fmi3 => self.names().1.is_some(),
        }
    }

    /// The function's name in `standard`, else its name in the other one (a call through
    /// the other standard's export on this instance's handle).
    pub fn name(self, standard: Standard) -> &'static str {
        match (standard, self.names()) {
            (Standard::Fmi2, (Some(n), _)) | (Standard::Fmi3, (_, Some(n))) => n,
            (_, (two, three)) => two.or(three).unwrap_or("?"),
        }
    }

    /// The interface a function belongs to; `None` for the common ones (FMI 2.0 section
    /// 2.1; FMI 3.0 section 2.2). Scheduled Execution's fmi3ActivateModelPartition counts
    /// as common: this FMU offers no Scheduled Execution, so no state allows it.
    #[inline(always)]
    pub fn interface(self, standard: Standard) -> Option<Interface> {
        let fmi3 = standard == Standard::Fmi3;
        match self {
            Func::EnterEventMode | Func::NewDiscreteStates if fmi3 => None,
            Func::SetRealInputDerivatives
            | Func::GetRealOutputDerivatives
            | Func::Fmi2DoStep
            | Func::Fmi3DoStep
            | Func::CancelStep
            | Func::GetStatus
            | Func::GetRealStatus
            | Func::GetIntegerStatus
            | Func::GetBooleanStatus
            | Func::GetStringStatus
            | Func::EnterStepMode => Some(Interface::CoSimulation),
            Func::EnterEventMode
            | Func::NewDiscreteStates
            | Func::EnterContinuousTimeMode
            | Func::CompletedIntegratorStep
            | Func::SetTime
            | Func::SetContinuousStates
            | Func::GetDerivatives
            | Func::GetEventIndicators
            | Func::GetContinuousStates
            | Func::GetNominalsOfContinuousStates
            | Func::GetNumberOfContinuousStates
            | Func::GetNumberOfEventIndicators => Some(Interface::ModelExchange),
            _ => None,
        }
    }

    /// The states this function may be called in under `standard`: FMI 2.0 sections 3.2.3
    /// and 4.2.4 (getters also answer in the error state, for debugging; FMU-state functions
    /// in every state but fatal), FMI 3.0 the "Allowed Function Calls" of each state
    /// (sections 2.3.1-2.3.10, 3.2.1, 4.2.1). fmi2FreeInstance and fmi3FreeInstance also
    /// release the memory after a fatal error. Inlined: at a call site the function is a
    /// constant, so the mask folds to one of two constants (no table lookup per call).
    #[inline(always)]
    pub fn allowed(self, standard: Standard) -> u16 {
        match standard {
            Standard::Fmi2 => self.allowed_fmi2(),
            Standard::Fmi3 => self.allowed_fmi3(),
        }
    }

    #[inline(always)]
    fn allowed_fmi2(self) -> u16 {
        const ALIVE: u16 = INST | INIT | DONE | FAIL | TERM | ERR | EVENT | CONT;
        match self {
            Func::SetDebugLogging | Func::Reset => ALIVE,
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
            Func::Fmi2DoStep => DONE,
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
            _ => 0,
        }
    }

    #[inline(always)]
    fn allowed_fmi3(self) -> u16 {
        // FMU State Setable (section 2.3.1): every state after instantiation
        const SETTABLE: u16 = INST | INIT | EVENT | CONT | DONE | TERM;
        match self {
            Func::SetDebugLogging
            | Func::Reset
            | Func::GetFMUstate
            | Func::SetFMUstate
            | Func::FreeFMUstate
            | Func::SerializedFMUstateSize
            | Func::SerializeFMUstate
            | Func::DeSerializeFMUstate => SETTABLE,
            Func::FreeInstance => SETTABLE | FATAL,
            Func::EnterInitializationMode => INST,
            Func::EnterConfigurationMode => INST | EVENT | DONE,
            Func::GetNumberOfContinuousStates | Func::GetNumberOfEventIndicators => INST | EVENT,
            Func::ExitInitializationMode => INIT,
            // the Initialized super state: Event, Continuous-Time and Step Mode
            Func::Terminate => EVENT | CONT | DONE,
            Func::GetReal
            | Func::GetInteger
            | Func::GetBoolean
            | Func::GetString
            | Func::GetFloat32
            | Func::GetInt8
            | Func::GetUInt8
            | Func::GetInt16
            | Func::GetUInt16
            | Func::GetUInt32
            | Func::GetInt64
            | Func::GetUInt64
            | Func::GetBinary => SETTABLE,
            Func::SetReal
            | Func::SetInteger
            | Func::SetBoolean
            | Func::SetString
            | Func::SetFloat32
            | Func::SetInt8
            | Func::SetUInt8
            | Func::SetInt16
            | Func::SetUInt16
            | Func::SetUInt32
            | Func::SetInt64
            | Func::SetUInt64
            | Func::SetBinary => INST | INIT | EVENT | CONT | DONE,
            Func::GetClock | Func::SetClock => EVENT,
            Func::GetIntervalDecimal | Func::GetIntervalFraction => INIT | EVENT,
            Func::GetShiftDecimal
            | Func::GetShiftFraction
            | Func::SetIntervalDecimal
            | Func::SetIntervalFraction => INIT,
            Func::GetDirectionalDerivative | Func::GetAdjointDerivative => {
                INIT | EVENT | CONT | DONE | TERM
            }
            Func::GetContinuousStates | Func::GetDerivatives | Func::GetEventIndicators => {
                INIT | EVENT | CONT | TERM
            }
            Func::GetNominalsOfContinuousStates => INIT | EVENT | CONT | TERM,
            Func::NewDiscreteStates | Func::EvaluateDiscreteStates => EVENT,
            Func::EnterContinuousTimeMode | Func::EnterStepMode => EVENT,
            Func::EnterEventMode => CONT | DONE,
            Func::SetTime | Func::SetContinuousStates | Func::CompletedIntegratorStep => CONT,
            Func::GetRealOutputDerivatives => DONE | TERM,
            Func::Fmi3DoStep => DONE,
            Func::GetNumberOfVariableDependencies | Func::GetVariableDependencies => DONE | CONT,
            _ => 0,
        }
    }

    #[inline(always)]
    pub fn allows(self, standard: Standard, s: State) -> bool {
        self.allowed(standard) & s as u16 != 0
    }
}

/// The calling-sequence table of one interface of `standard` (generated from the masks), as
/// Markdown: a row per function of that interface, a column per state, `x` where the call
/// is allowed.
pub fn table_markdown(interface: Interface, standard: Standard) -> String {
    let mut t = String::from("| function |");
    for s in State::of(interface, standard) {
        t += &format!(" {} |", s.name(standard));
    }
    t += "\n|---|";
    t += &"---|".repeat(State::of(interface, standard).count());
    t.push('\n');
    for f in functions_of(interface, standard) {
        t += &format!("| {} |", f.name(standard));
        for s in State::of(interface, standard) {
            t += if f.allows(standard, s) { " x |" } else { "   |" };
        }
        t.push('\n');
    }
    t
}

/// The functions of `standard` an instance of `interface` has, in [`Func::ALL`] order.
pub fn functions_of(interface: Interface, standard: Standard) -> impl Iterator<Item = Func> {
    Func::ALL.into_iter().filter(move |f| {
        f.exists_in(standard) && f.interface(standard).is_none_or(|i| i == interface)
    })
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

    const FMI2: Standard = Standard::Fmi2;

    fn assert_table(interface: Interface, table: &[(&str, &[&str])]) {
        let funcs: Vec<Func> = functions_of(interface, FMI2).collect();
        let names: Vec<&str> = funcs.iter().map(|f| f.name(FMI2)).collect();
        let listed: Vec<&str> = table.iter().map(|r| r.0).collect();
        assert_eq!(names, listed, "the functions of {interface:?}");
        for (f, (name, states)) in funcs.iter().zip(table) {
            let ours: Vec<&str> = State::of(interface, FMI2)
                .filter(|s| f.allows(FMI2, *s))
                .map(|s| s.name(FMI2))
                .collect();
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
        for standard in [Standard::Fmi2, Standard::Fmi3] {
            for interface in [Interface::CoSimulation, Interface::ModelExchange] {
                let table = table_markdown(interface, standard);
                assert!(readme.contains(&table), "README.md lacks:\n{table}");
            }
        }
    }

    #[test]
    fn fatal_allows_nothing_but_free_instance_handled_outside_the_masks() {
        for standard in [Standard::Fmi2, Standard::Fmi3] {
            for f in [Func::Reset, Func::GetReal, Func::SetFMUstate, Func::Fmi2DoStep] {
                assert!(!f.allows(standard, State::Fatal), "{}", f.name(standard));
            }
        }
    }

    #[test]
    fn error_state_allows_recovery_and_debug_getters_only() {
        assert!(Func::Reset.allows(FMI2, State::Error));
        assert!(Func::SetFMUstate.allows(FMI2, State::Error));
        assert!(Func::GetReal.allows(FMI2, State::Error));
        assert!(!Func::Fmi2DoStep.allows(FMI2, State::Error));
        assert!(!Func::SetReal.allows(FMI2, State::Error));
        assert!(!Func::Terminate.allows(FMI2, State::Error));
    }

    /// FMI 3.0.2: the "Allowed Function Calls" of each state, as the standard lists them:
    /// the super state FMU State Setable (section 2.3.1) for every state after
    /// instantiation, Instantiated (2.3.2), Initialization Mode (2.3.3), the super state
    /// Initialized (2.3.4: Event, Continuous-Time and Step Mode), Event Mode (2.3.5),
    /// Terminated (2.3.10), Continuous-Time Mode (3.2.1) and Step Mode (4.2.1).
    /// `fmi3Set{VariableType}`/`fmi3Get{VariableType}` stand for the thirteen typed
    /// functions. The configuration, reconfiguration, clock activation and intermediate
    /// update modes are never entered (no structural parameters, clocks or intermediate
    /// update); in fatal this FMU accepts fmi3FreeInstance, to release the memory.
    fn fmi3_lists() -> Vec<(&'static str, Vec<&'static str>)> {
        const TYPES: [&str; 13] = [
            "Float32", "Float64", "Int8", "UInt8", "Int16", "UInt16", "Int32", "UInt32", "Int64",
            "UInt64", "Boolean", "String", "Binary",
        ];
        let get: Vec<&str> = TYPES.iter().map(|t| &*format!("fmi3Get{t}").leak()).collect();
        let set: Vec<&str> = TYPES.iter().map(|t| &*format!("fmi3Set{t}").leak()).collect();
        let with = |fixed: &[&'static str], typed: &[&Vec<&'static str>]| {
            let mut v = fixed.to_vec();
            for t in typed {
                v.extend(t.iter());
            }
            v
        };
        let settable = [
            "fmi3SetDebugLogging",
            "fmi3Reset",
            "fmi3FreeInstance",
            "fmi3GetFMUState",
            "fmi3SetFMUState",
            "fmi3FreeFMUState",
            "fmi3SerializedFMUStateSize",
            "fmi3SerializeFMUState",
            "fmi3DeserializeFMUState",
        ];
        let initialized = ["fmi3GetNominalsOfContinuousStates", "fmi3Terminate"];
        let lists = vec![
            (
                "Instantiated",
                with(
                    &[
                        "fmi3EnterInitializationMode",
                        "fmi3EnterConfigurationMode",
                        "fmi3GetNumberOfContinuousStates",
                        "fmi3GetNumberOfEventIndicators",
                    ],
                    &[&set, &get],
                ),
            ),
            (
                "Initialization Mode",
                with(
                    &[
                        "fmi3GetContinuousStateDerivatives",
                        "fmi3GetContinuousStates",
                        "fmi3GetNominalsOfContinuousStates",
                        "fmi3GetDirectionalDerivative",
                        "fmi3GetAdjointDerivative",
                        "fmi3GetEventIndicators",
                        "fmi3GetShiftDecimal",
                        "fmi3GetShiftFraction",
                        "fmi3GetIntervalDecimal",
                        "fmi3GetIntervalFraction",
                        "fmi3SetIntervalDecimal",
                        "fmi3SetIntervalFraction",
                        "fmi3ExitInitializationMode",
                    ],
                    &[&set, &get],
                ),
            ),
            (
                "Event Mode",
                with(
                    &[
                        "fmi3SetClock",
                        "fmi3GetClock",
                        "fmi3GetIntervalDecimal",
                        "fmi3GetIntervalFraction",
                        "fmi3GetDirectionalDerivative",
                        "fmi3GetAdjointDerivative",
                        "fmi3GetContinuousStates",
                        "fmi3GetContinuousStateDerivatives",
                        "fmi3GetEventIndicators",
                        "fmi3GetNumberOfContinuousStates",
                        "fmi3GetNumberOfEventIndicators",
                        "fmi3UpdateDiscreteStates",
                        "fmi3EvaluateDiscreteStates",
                        "fmi3EnterConfigurationMode",
                        "fmi3EnterContinuousTimeMode",
                        "fmi3EnterStepMode",
                    ],
                    &[&set, &get],
                ),
            ),
            (
                "Continuous-Time Mode",
                with(
                    &[
                        "fmi3SetTime",
                        "fmi3SetContinuousStates",
                        "fmi3GetContinuousStates",
                        "fmi3GetContinuousStateDerivatives",
                        "fmi3GetEventIndicators",
                        "fmi3CompletedIntegratorStep",
                        "fmi3EnterEventMode",
                        "fmi3GetDirectionalDerivative",
                        "fmi3GetAdjointDerivative",
                        "fmi3GetNumberOfVariableDependencies",
                        "fmi3GetVariableDependencies",
                    ],
                    &[&set, &get],
                ),
            ),
            (
                "Step Mode",
                with(
                    &[
                        "fmi3GetOutputDerivatives",
                        "fmi3GetDirectionalDerivative",
                        "fmi3GetAdjointDerivative",
                        "fmi3DoStep",
                        "fmi3EnterEventMode",
                        "fmi3EnterConfigurationMode",
                        "fmi3GetNumberOfVariableDependencies",
                        "fmi3GetVariableDependencies",
                    ],
                    &[&set, &get],
                ),
            ),
            (
                "Terminated",
                with(
                    &[
                        "fmi3GetContinuousStateDerivatives",
                        "fmi3GetContinuousStates",
                        "fmi3GetNominalsOfContinuousStates",
                        "fmi3GetEventIndicators",
                        "fmi3GetDirectionalDerivative",
                        "fmi3GetAdjointDerivative",
                        "fmi3GetOutputDerivatives",
                    ],
                    &[&get],
                ),
            ),
            ("fatal", vec!["fmi3FreeInstance"]),
        ];
        lists
            .into_iter()
            .map(|(state, mut fs)| {
                if state != "fatal" {
                    fs.extend(settable);
                }
                if matches!(state, "Event Mode" | "Continuous-Time Mode" | "Step Mode") {
                    fs.extend(initialized);
                }
                (state, fs)
            })
            .collect()
    }

    fn assert_fmi3(interface: Interface) {
        let lists = fmi3_lists();
        for f in functions_of(interface, Standard::Fmi3) {
            let name = f.name(Standard::Fmi3);
            let ours: Vec<&str> = State::of(interface, Standard::Fmi3)
                .filter(|s| f.allows(Standard::Fmi3, *s))
                .map(|s| s.name(Standard::Fmi3))
                .collect();
            let theirs: Vec<&str> = State::of(interface, Standard::Fmi3)
                .map(|s| s.name(Standard::Fmi3))
                .filter(|s| lists.iter().any(|(state, fs)| state == s && fs.contains(&name)))
                .collect();
            assert_eq!(ours, theirs, "{name} ({interface:?})");
        }
    }

    #[test]
    fn fmi3_masks_match_the_co_simulation_state_descriptions() {
        assert_fmi3(Interface::CoSimulation);
    }

    #[test]
    fn fmi3_masks_match_the_model_exchange_state_descriptions() {
        assert_fmi3(Interface::ModelExchange);
    }

    /// fmi3Functions.h declares 75 functions: the 71 that take an instance, fmi3GetVersion
    /// and the three fmi3Instantiate* functions.
    #[test]
    fn fmi3_has_seventy_one_instance_functions_and_fmi2_forty_one() {
        let count = |s| Func::ALL.iter().filter(|f| f.exists_in(s)).count();
        assert_eq!(count(Standard::Fmi3), 71);
        assert_eq!(count(Standard::Fmi2), 41);
    }

    /// What lets `Instance::require` refuse the other standard's functions with no check of
    /// its own on the hot path.
    #[test]
    fn a_function_a_standard_lacks_is_allowed_in_no_state_of_it() {
        for standard in [Standard::Fmi2, Standard::Fmi3] {
            for f in Func::ALL.into_iter().filter(|f| !f.exists_in(standard)) {
                assert_eq!(f.allowed(standard), 0, "{f:?} in {standard:?}");
            }
        }
    }

    #[test]
    fn an_fmi3_error_state_does_not_exist_it_is_terminated() {
        for i in [Interface::CoSimulation, Interface::ModelExchange] {
            assert!(
                State::of(i, Standard::Fmi3).all(|s| s != State::Error && s != State::StepFailed)
            );
        }
    }
}
