//! The calling-sequence masks of `state.rs` against the standards' tables (FMI 2.0.5 sections
//! 3.2.3 and 4.2.4; FMI 3.0.2 sections 2.3, 3.2.1 and 4.2.1), transcribed here.

use crate::state::*;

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
        assert!(State::of(i, Standard::Fmi3).all(|s| s != State::Error && s != State::StepFailed));
    }
}
