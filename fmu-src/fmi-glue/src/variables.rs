//! The one declaration of a model's variables: name, causality, variability, unit, start value
//! and description. The model description is written from it; a variable's value reference
//! is its index in the table, and the values are stored by type indexed the same way
//! ([`crate::values`]), so a Get is an array read.

use model_description::{Causality, ScalarVariable, Type, Unit, Variability};

use super::state::State;
use super::values::{string_position, ValueStore};
use super::Model;

/// The start value of a Real variable: typed, or derived from the model (e.g. another
/// model's initial state), so that no derived number is typed by hand.
#[derive(Clone, Copy, Debug)]
pub enum Start {
    Value(f64),
    Computed(fn() -> f64),
}

impl Start {
    pub fn value(self) -> f64 {
        match self {
            Start::Value(x) => x,
            Start::Computed(f) => f(),
        }
    }
}

/// Type and start value of a variable (an explicit tag: the type check of fmi2GetReal is
/// one byte compare).
#[derive(Clone, Copy, Debug)]
#[repr(u8)]
pub enum VariableKind {
    Real {
        unit: Option<&'static str>,
        start: Option<Start>,
    },
    Integer {
        start: Option<i32>,
        min: i32,
        max: i32,
    },
    Boolean {
        start: Option<bool>,
    },
    /// UTF-8 text; the FMU keeps its own copy of what it is given. `file`: it names a
    /// file (the model's resource files are among its values).
    String {
        start: Option<&'static str>,
        file: bool,
    },
}

/// What a variable is to Model Exchange (chapter 3).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Role {
    Plain,
    /// the time derivative of the continuous state named here; the derivatives' order in
    /// the table is the order of the state vector
    Derivative(&'static str),
    /// an event indicator (section 3.1): the model is defined while it is > 0, and the
    /// simulation ends where it reaches 0
    EventIndicator,
    /// an event indicator whose sign change marks where the right-hand side stops being
    /// smooth (section 3.1, a state event): the solver restarts there, the run goes on
    Switch,
}

#[derive(Clone, Copy, Debug)]
pub struct Variable {
    pub name: &'static str,
    pub description: &'static str,
    pub causality: Causality,
    pub variability: Variability,
    pub kind: VariableKind,
    pub role: Role,
}

impl Variable {
    const fn real(
        (name, description): (&'static str, &'static str),
        causality: Causality,
        variability: Variability,
        unit: Option<&'static str>,
        start: Option<Start>,
    ) -> Self {
        let kind = VariableKind::Real { unit, start };
        Self { name, description, causality, variability, kind, role: Role::Plain }
    }

    /// A fixed Real parameter (set before initialization ends).
    pub const fn parameter(
        name: &'static str,
        unit: Option<&'static str>,
        start: f64,
        description: &'static str,
    ) -> Self {
        let (c, v) = (Causality::Parameter, Variability::Fixed);
        Self::real((name, description), c, v, unit, Some(Start::Value(start)))
    }

    /// A fixed Real parameter whose start value `start` derives (e.g. from another
    /// model's initial state).
    pub const fn computed_parameter(
        name: &'static str,
        unit: Option<&'static str>,
        start: fn() -> f64,
        description: &'static str,
    ) -> Self {
        let (c, v) = (Causality::Parameter, Variability::Fixed);
        Self::real((name, description), c, v, unit, Some(Start::Computed(start)))
    }

    /// The same (Real) variable as a continuous input with start value `start`: another
    /// FMU's output, measured.
    pub const fn as_input(mut self, start: Start) -> Self {
        (self.causality, self.variability) = (Causality::Input, Variability::Continuous);
        if let VariableKind::Real { unit, .. } = self.kind {
            self.kind = VariableKind::Real { unit, start: Some(start) };
        }
        self
    }

    /// The same variable with another description.
    pub const fn described(mut self, description: &'static str) -> Self {
        self.description = description;
        self
    }

    /// The same variable, tunable (settable during stepping too).
    pub const fn tunable(mut self) -> Self {
        self.variability = Variability::Tunable;
        self
    }

    /// A fixed parameter of kind `kind`.
    const fn fixed_parameter(
        name: &'static str,
        kind: VariableKind,
        description: &'static str,
    ) -> Self {
        let (causality, variability) = (Causality::Parameter, Variability::Fixed);
        Self { name, description, causality, variability, kind, role: Role::Plain }
    }

    /// A fixed Integer parameter with bounds.
    pub const fn integer_parameter(
        name: &'static str,
        (start, min, max): (i32, i32, i32),
        description: &'static str,
    ) -> Self {
        let kind = VariableKind::Integer { start: Some(start), min, max };
        Self::fixed_parameter(name, kind, description)
    }

    /// A fixed String parameter.
    pub const fn string_parameter(
        name: &'static str,
        start: &'static str,
        description: &'static str,
    ) -> Self {
        let kind = VariableKind::String { start: Some(start), file: false };
        Self::fixed_parameter(name, kind, description)
    }

    /// This String names a file: the structure's samples try the model's resource files.
    pub const fn file_name(mut self) -> Self {
        if let VariableKind::String { start, .. } = self.kind {
            self.kind = VariableKind::String { start, file: true };
        }
        self
    }

    /// A fixed Boolean parameter.
    pub const fn boolean_parameter(
        name: &'static str,
        start: bool,
        description: &'static str,
    ) -> Self {
        Self::fixed_parameter(name, VariableKind::Boolean { start: Some(start) }, description)
    }

    /// A continuous Real input.
    pub const fn input(
        name: &'static str,
        unit: Option<&'static str>,
        start: f64,
        description: &'static str,
    ) -> Self {
        let (c, v) = (Causality::Input, Variability::Continuous);
        Self::real((name, description), c, v, unit, Some(Start::Value(start)))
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

    /// A continuous Real local variable (initial calculated), e.g. a state nobody reads.
    pub const fn local(
        name: &'static str,
        unit: Option<&'static str>,
        description: &'static str,
    ) -> Self {
        let (c, v) = (Causality::Local, Variability::Continuous);
        Self::real((name, description), c, v, unit, None)
    }

    /// The derivative of the continuous state `state` (a local, initial calculated).
    pub const fn derivative(
        name: &'static str,
        state: &'static str,
        unit: Option<&'static str>,
        description: &'static str,
    ) -> Self {
        let mut v = Self::local(name, unit, description);
        v.role = Role::Derivative(state);
        v
    }

    /// The same variable, as an event indicator.
    pub const fn event_indicator(mut self) -> Self {
        self.role = Role::EventIndicator;
        self
    }

    /// The same variable, as an event indicator of a discontinuity ([`Role::Switch`]).
    pub const fn switch_indicator(mut self) -> Self {
        self.role = Role::Switch;
        self
    }

    pub const fn is_real(&self) -> bool {
        matches!(self.kind, VariableKind::Real { .. })
    }

    /// Parameters and inputs: the values an importer sets and an FMU state must carry.
    pub fn is_settable(&self) -> bool {
        matches!(self.causality, Causality::Parameter | Causality::Input)
    }

    /// May this variable be set in state `s`? (sections 2.2.7, 3.2.3 and 4.2.4): parameters
    /// before initialization ends, tunable parameters and inputs also while stepping and in
    /// event mode, continuous inputs in continuous-time mode, others never.
    pub fn settable_in(&self, s: State) -> bool {
        let before_end_of_init = matches!(s, State::Instantiated | State::InitializationMode);
        match (self.causality, self.variability) {
            (Causality::Input, v) => {
                before_end_of_init
                    || matches!(s, State::StepComplete | State::EventMode)
                    || (s == State::ContinuousTimeMode && v == Variability::Continuous)
            }
            (Causality::Parameter, Variability::Tunable) => {
                before_end_of_init || matches!(s, State::StepComplete | State::EventMode)
            }
            (Causality::Parameter, _) => before_end_of_init,
            _ => false,
        }
    }

    /// The rule of fmi2SetReal for a value of this Real variable: finite. The same rule
    /// holds for a restored FMU state.
    pub fn check_real(&self, x: f64) -> Result<(), String> {
        if x.is_finite() {
            Ok(())
        } else {
            Err(format!("{} = {x} is not a finite number", self.name))
        }
    }

    /// The rule of fmi2SetInteger for a value of this Integer variable: within [min, max].
    pub fn check_integer(&self, x: i32) -> Result<(), String> {
        match self.kind {
            VariableKind::Integer { min, max, .. } if !(min..=max).contains(&x) => {
                Err(format!("{} = {x} is outside [{min}, {max}]", self.name))
            }
            _ => Ok(()),
        }
    }

    pub fn type_name(&self) -> &'static str {
        match self.kind {
            VariableKind::Real { .. } => "Real",
            VariableKind::Integer { .. } => "Integer",
            VariableKind::Boolean { .. } => "Boolean",
            VariableKind::String { .. } => "String",
        }
    }

    /// Writes this variable's start value, if it has one, into its slot of `values`; `vr`
    /// is its value reference in `table`.
    pub fn apply_start(&self, vr: usize, table: &[Variable], values: &mut impl ValueStore) {
        match self.kind {
            VariableKind::Real { start: Some(s), .. } => values.reals_mut()[vr] = s.value(),
            VariableKind::Integer { start: Some(s), .. } => values.integers_mut()[vr] = s,
            VariableKind::Boolean { start: Some(s) } => values.booleans_mut()[vr] = s,
            VariableKind::String { start: Some(s), .. } => {
                values.strings_mut()[string_position(table, vr)] = s.to_string()
            }
            _ => {}
        }
    }

    /// The ScalarVariable of the variable at `value_reference` in `table`.
    pub fn scalar_variable(&self, value_reference: u32, table: &[Variable]) -> ScalarVariable {
        let ty = match self.kind {
            VariableKind::Real { unit, start } => {
                Type::Real { unit, start: start.map(Start::value) }
            }
            VariableKind::Integer { start, min, max } => {
                Type::Integer { start, min: Some(min), max: Some(max) }
            }
            VariableKind::Boolean { start } => Type::Boolean { start },
            VariableKind::String { start, .. } => Type::String { start },
        };
        ScalarVariable {
            name: self.name,
            value_reference,
            description: self.description,
            causality: self.causality,
            variability: self.variability,
            initial: None,
            ty,
            derivative: match self.role {
                Role::Derivative(state) => Some(index_of(table, state) + 1),
                _ => None,
            },
        }
    }
}

/// The value references of the continuous states and of their derivatives, in state-vector
/// order (the order of the derivatives in `table`).
pub fn states_and_derivatives(table: &[Variable]) -> Vec<(u32, u32)> {
    (0..table.len())
        .filter_map(|i| match table[i].role {
            Role::Derivative(state) => Some((index_of(table, state) as u32, i as u32)),
            _ => None,
        })
        .collect()
}

/// The value references of the event indicators, in table order.
pub fn event_indicators(table: &[Variable]) -> Vec<u32> {
    let indicator = |v: &Variable| matches!(v.role, Role::EventIndicator | Role::Switch);
    (0..table.len() as u32).filter(|i| indicator(&table[*i as usize])).collect()
}

/// The value references of the event indicators that end a run where they reach 0
/// ([`Role::EventIndicator`]), in table order.
pub fn domain_edges(table: &[Variable]) -> Vec<u32> {
    (0..table.len() as u32).filter(|i| table[*i as usize].role == Role::EventIndicator).collect()
}

/// The index of the variable called `name` in `table`. Meant for `const { }` blocks, where
/// a misspelt name fails to compile rather than panicking at run time.
pub const fn index_of(table: &[Variable], name: &str) -> usize {
    match find(table, name) {
        Some(i) => i,
        None => panic!("no variable of that name in the table"),
    }
}

/// The value reference of the variable `name` in `table`, if it has one (a `const fn`).
pub const fn find(table: &[Variable], name: &str) -> Option<usize> {
    let mut i = 0;
    while i < table.len() {
        let (a, b) = (table[i].name.as_bytes(), name.as_bytes());
        if a.len() == b.len() {
            let mut k = 0;
            while k < a.len() && a[k] == b[k] {
                k += 1;
            }
            if k == a.len() {
                return Some(i);
            }
        }
        i += 1;
    }
    None
}

/// A model's values with every start value applied (instantiation and fmi2Reset).
pub fn start_values<M: Model>() -> M::Values {
    let mut values = M::Values::default();
    for (vr, v) in M::VARIABLES.iter().enumerate() {
        v.apply_start(vr, M::VARIABLES, &mut values);
    }
    values
}

/// The definitions of `units` that a variable of `table` uses, in `units`' order (the
/// `<UnitDefinitions>` of its description), and `s` when defined: FMI 3.0's independent
/// variable `time` is in it (section 2.4.7.5).
pub fn units_used(units: &[Unit], table: &[Variable]) -> Vec<Unit> {
    let used = |name: &str| {
        name == "s"
            || table
                .iter()
                .any(|v| matches!(v.kind, VariableKind::Real { unit: Some(u), .. } if u == name))
    };
    units.iter().filter(|u| used(u.name)).copied().collect()
}
