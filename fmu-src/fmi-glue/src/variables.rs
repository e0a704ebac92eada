//! The one declaration of a model's variables: name, causality, variability, unit, start value
//! and description. The model description is written from it; a variable's value reference
//! is its index in the table, and the model keeps every value in one array indexed the same
//! way ([`super::Model::values`]), so a Get is an array read.

use model_description::{Causality, ScalarVariable, Type, Variability};

use super::state::State;

/// Type and start value of a variable (an explicit tag: the type check of fmi2GetReal is
/// one byte compare).
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(u8)]
pub enum VariableKind {
    Real {
        unit: Option<&'static str>,
        start: Option<f64>,
    },
    /// stored exactly in the model's f64 value array
    Integer {
        start: Option<i32>,
        min: i32,
        max: i32,
    },
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Variable {
    pub name: &'static str,
    pub description: &'static str,
    pub causality: Causality,
    pub variability: Variability,
    pub kind: VariableKind,
}

impl Variable {
    const fn real(
        (name, description): (&'static str, &'static str),
        causality: Causality,
        variability: Variability,
        unit: Option<&'static str>,
        start: Option<f64>,
    ) -> Self {
        Self { name, description, causality, variability, kind: VariableKind::Real { unit, start } }
    }

    /// A fixed Real parameter (set before initialization ends).
    pub const fn parameter(
        name: &'static str,
        unit: Option<&'static str>,
        start: f64,
        description: &'static str,
    ) -> Self {
        let (c, v) = (Causality::Parameter, Variability::Fixed);
        Self::real((name, description), c, v, unit, Some(start))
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
    ) -> Self {
        Self {
            name,
            description,
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            kind: VariableKind::Integer { start: Some(start), min, max },
        }
    }

    /// A continuous Real input.
    pub const fn input(
        name: &'static str,
        unit: Option<&'static str>,
        start: f64,
        description: &'static str,
    ) -> Self {
        let (c, v) = (Causality::Input, Variability::Continuous);
        Self::real((name, description), c, v, unit, Some(start))
    }

    /// A continuous Real output (initial calculated: no start value, not settable).
    pub const fn output(
        name: &'static str,
        unit: Option<&'static str>,
        description: &'static str,
    ) -> Self {
        let (c, v) = (Causality::Output, Variability::Continuous);
        Self::real((name, description), c, v, unit, None)
    }

    pub const fn is_real(&self) -> bool {
        matches!(self.kind, VariableKind::Real { .. })
    }

    /// Parameters and inputs: the values an importer sets and an FMU state must carry.
    pub fn is_settable(&self) -> bool {
        matches!(self.causality, Causality::Parameter | Causality::Input)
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

    pub fn start(&self) -> Option<f64> {
        match self.kind {
            VariableKind::Real { start, .. } => start,
            VariableKind::Integer { start, .. } => start.map(f64::from),
        }
    }

    pub fn scalar_variable(&self, value_reference: u32) -> ScalarVariable {
        let ty = match self.kind {
            VariableKind::Real { unit, start } => Type::Real { unit, start },
            VariableKind::Integer { start, min, max } => {
                Type::Integer { start, min: Some(min), max: Some(max) }
            }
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

/// The index of the variable called `name` in `table`. Meant for `const { }` blocks, where
/// a misspelt name fails to compile rather than panicking at run time.
pub const fn index_of(table: &[Variable], name: &str) -> usize {
    let mut i = 0;
    while i < table.len() {
        let (a, b) = (table[i].name.as_bytes(), name.as_bytes());
        if a.len() == b.len() {
            let mut k = 0;
            while k < a.len() && a[k] == b[k] {
                k += 1;
            }
            if k == a.len() {
                return i;
            }
        }
        i += 1;
    }
    panic!("no variable of that name in the table")
}

/// A default model with every start value applied (instantiation and fmi2Reset).
pub fn with_start_values<M: super::Model>() -> M {
    let mut m = M::default();
    for (slot, v) in m.values_mut().iter_mut().zip(M::VARIABLES) {
        if let Some(s) = v.start() {
            *slot = s;
        }
    }
    m
}
