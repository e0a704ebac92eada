//! The operations a program is made of: one byte picks the next. Both standards perform
//! every one; an operation a standard lacks does that standard's nearest call.

/// One operation of a program.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Op {
    /// fmi2SetupExperiment; fmi3EnterInitializationMode with the experiment
    Experiment,
    /// fmi2EnterInitializationMode; fmi3EnterInitializationMode
    EnterInitialization,
    ExitInitialization,
    /// fmi3EnterStepMode; fmi2GetStatus of every kind
    EnterStepMode,
    /// a step from the FMU's time (sometimes another), then every output read and checked
    Step,
    SetReal,
    GetReal,
    /// Integer, Boolean (forged bytes in FMI 3.0) and a type the FMU has no variables of
    OtherType,
    Terminate,
    Reset,
    GetState,
    SetState,
    FreeState,
    /// serialize, corrupt or truncate, deserialize
    SerializeState,
    /// a made-up FMU-state handle: never dereferenced, refused
    MadeUpState,
    /// fmi2GetRealStatus and fmi2GetBooleanStatus; fmi3EvaluateDiscreteStates
    Statuses,
    SetDebugLogging,
    /// NULL arrays with non-zero lengths, NULL out-arguments
    NullArrays,
    EnterEventMode,
    /// fmi2NewDiscreteStates; fmi3UpdateDiscreteStates
    NewDiscreteStates,
    EnterContinuousTimeMode,
    SetTime,
    /// the current state, perturbed, sometimes with a wrong length
    SetContinuousStates,
    GetDerivatives,
    /// event indicators, nominals and counts
    EventIndicators,
    CompletedIntegratorStep,
    /// a made-up instance handle: never read, refused
    MadeUpInstance,
    /// the same library's functions of the other standard on this instance
    OtherStandard,
    /// free the instance and make a new one (the old one's FMU states died with it)
    Reinstantiate,
}

use Op::*;

/// The operations by their byte (modulo the length): steps, Sets and state vectors more
/// often than the rest.
const BY_BYTE: [Op; 33] = [
    Experiment,
    EnterInitialization,
    ExitInitialization,
    EnterStepMode,
    Step,
    Step,
    Step,
    SetReal,
    SetReal,
    GetReal,
    OtherType,
    Terminate,
    Reset,
    GetState,
    SetState,
    FreeState,
    SerializeState,
    MadeUpState,
    Statuses,
    SetDebugLogging,
    NullArrays,
    EnterEventMode,
    NewDiscreteStates,
    EnterContinuousTimeMode,
    SetTime,
    SetContinuousStates,
    SetContinuousStates,
    GetDerivatives,
    EventIndicators,
    CompletedIntegratorStep,
    MadeUpInstance,
    OtherStandard,
    Reinstantiate,
];

impl Op {
    pub fn from_byte(b: u8) -> Op {
        BY_BYTE[b as usize % BY_BYTE.len()]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every operation has a byte.
    #[test]
    fn every_operation_is_reachable() {
        let all = [
            Experiment,
            EnterInitialization,
            ExitInitialization,
            EnterStepMode,
            Step,
            SetReal,
            GetReal,
            OtherType,
            Terminate,
            Reset,
            GetState,
            SetState,
            FreeState,
            SerializeState,
            MadeUpState,
            Statuses,
            SetDebugLogging,
            NullArrays,
            EnterEventMode,
            NewDiscreteStates,
            EnterContinuousTimeMode,
            SetTime,
            SetContinuousStates,
            GetDerivatives,
            EventIndicators,
            CompletedIntegratorStep,
            MadeUpInstance,
            OtherStandard,
            Reinstantiate,
        ];
        for op in all {
            assert!((0..=255).any(|b| Op::from_byte(b) == op), "{op:?}");
        }
    }
}
