//! The one declaration of a model's variables: name, causality, variability, unit, start value,
//! description and accessors together. The model description and the accessors are both
//! derived from it, and a variable's value reference is its index in the table.

use model_description::{Causality, ScalarVariable, Type, Variability};

use super::state::State;

/// Type, start value and accessors of a variable.
pub enum VariableKind<M> {
    Real {
        unit: Option<&'static str>,
        start: Option<f64>,
        get: fn(&M) -> f64,
        set: Option<fn(&mut M, f64)>,
    },
    Integer {
        start: Option<i32>,
        min: Option<i32>,
        max: Option<i32>,
        get: fn(&M) -> i32,
        set: Option<fn(&mut M, i32)>,
    },
}

pub struct Variable<M> {
    pub name: &'static str,
    pub description: &'static str,
    pub causality: Causality,
    pub variability: Variability,
    pub kind: VariableKind<M>,
}

impl<M> Variable<M> {
    /// A fixed parameter (set before initialization ends).
    pub const fn parameter(
        name: &'static str,
        unit: Option<&'static str>,
        start: f64,
        description: &'static str,
        get: fn(&M) -> f64,
        set: fn(&mut M, f64),
    ) -> Self {
        Self {
            name,
            description,
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            kind: VariableKind::Real { unit, start: Some(start), get, set: Some(set) },
        }
    }

    /// The same variable, tunable (settable during stepping too).
    pub const fn tunable(mut self) -> Self {
        self.variability = Variability::Tunable;
        self
    }

    /// A fixed Integer parameter with bounds.
    pub const fn integer_parameter(
        name: &'static str,
        (start, min, max): (i32, i32, i32),
        description: &'static str,
        get: fn(&M) -> i32,
        set: fn(&mut M, i32),
    ) -> Self {
        Self {
            name,
            description,
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            kind: VariableKind::Integer {
                start: Some(start),
                min: Some(min),
                max: Some(max),
                get,
                set: Some(set),
            },
        }
    }

    /// A continuous Real input.
    pub const fn input(
        name: &'static str,
        unit: Option<&'static str>,
        start: f64,
        description: &'static str,
        get: fn(&M) -> f64,
        set: fn(&mut M, f64),
    ) -> Self {
        Self {
            name,
            description,
            causality: Causality::Input,
            variability: Variability::Continuous,
            kind: VariableKind::Real { unit, start: Some(start), get, set: Some(set) },
        }
    }

    /// A continuous Real output (initial calculated: no start value, not settable).
    pub const fn output(
        name: &'static str,
        unit: Option<&'static str>,
        description: &'static str,
        get: fn(&M) -> f64,
    ) -> Self {
        Self {
            name,
            description,
            causality: Causality::Output,
            variability: Variability::Continuous,
            kind: VariableKind::Real { unit, start: None, get, set: None },
        }
    }

    /// May this variable be set in state `s`? (sections 2.2.7 and 4.2.4): parameters before
    /// initialization ends, tunable parameters and inputs also while stepping, outputs never.
    pub fn settable_in(&self, s: State) -> bool {
        let before_end_of_init = matches!(s, State::Instantiated | State::InitializationMode);
        match (self.causality, self.variability) {
            (Causality::Input, _) | (Causality::Parameter, Variability::Tunable) => {
                before_end_of_init || s == State::StepComplete
            }
            (Causality::Parameter, _) => before_end_of_init,
            _ => false,
        }
    }

    pub fn type_name(&self) -> &'static str {
        match self.kind {
            VariableKind::Real { .. } => "Real",
            VariableKind::Integer { .. } => "Integer",
        }
    }

    pub fn scalar_variable(&self, value_reference: u32) -> ScalarVariable {
        let ty = match self.kind {
            VariableKind::Real { unit, start, .. } => Type::Real { unit, start },
            VariableKind::Integer { start, min, max, .. } => Type::Integer { start, min, max },
        };
        ScalarVariable {
            name: self.name,
            value_reference,
            description: self.description,
            causality: self.causality,
            variability: self.variability,
            initial: None,
            ty,
        }
    }
}

/// Applies every start value to a default model (instantiation and fmi2Reset).
pub fn with_start_values<M: super::Model>() -> M {
    let mut m = M::default();
    for v in M::VARIABLES {
        match v.kind {
            VariableKind::Real { start: Some(s), set: Some(set), .. } => set(&mut m, s),
            VariableKind::Integer { start: Some(s), set: Some(set), .. } => set(&mut m, s),
            _ => {}
        }
    }
    m
}
