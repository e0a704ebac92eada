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

/// Every calling-sequence table as JSON, for the tests of the built FMUs:
/// `{"fmi2": {"CoSimulation": {"states": [...], "functions": {"fmi2X": [states]}}, ...}}`,
/// the states and functions in table order.
pub fn tables_json() -> String {
    let quoted = |names: &mut dyn Iterator<Item = &str>| {
        names.map(|n| format!("\"{n}\"")).collect::<Vec<_>>().join(", ")
    };
    let mut standards = Vec::new();
    for (standard, key) in [(Standard::Fmi2, "fmi2"), (Standard::Fmi3, "fmi3")] {
        let mut interfaces = Vec::new();
        for (interface, name) in
            [(Interface::CoSimulation, "CoSimulation"), (Interface::ModelExchange, "ModelExchange")]
        {
            let states = quoted(&mut State::of(interface, standard).map(|s| s.name(standard)));
            let functions: Vec<String> = functions_of(interface, standard)
                .map(|f| {
                    let allowed = State::of(interface, standard)
                        .filter(|s| f.allows(standard, *s))
                        .map(|s| s.name(standard));
                    format!("      \"{}\": [{}]", f.name(standard), quoted(&mut { allowed }))
                })
                .collect();
            interfaces.push(format!(
                "    \"{name}\": {{\n     \"states\": [{states}],\n     \"functions\": {{\n{}\n     }}\n    }}",
                functions.join(",\n")
            ));
        }
        standards.push(format!("  \"{key}\": {{\n{}\n  }}", interfaces.join(",\n")));
    }
    format!("{{\n{}\n}}\n", standards.join(",\n"))
}

/// The functions of `standard` an instance of `interface` has, in [`Func::ALL`] order.
pub fn functions_of(interface: Interface, standard: Standard) -> impl Iterator<Item = Func> {
    Func::ALL.into_iter().filter(move |f| {
        f.exists_in(standard) && f.interface(standard).is_none_or(|i| i == interface)
    })
}
