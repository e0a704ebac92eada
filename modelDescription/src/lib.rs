//! FMI 2.0 model description (standard, section 2.2): the types a model declares its
//! interface with, the `modelDescription.xml` writer, and a checker that reads the XML back;
//! and the FMI 3.0 `modelDescription.xml` (FMI 3.0.2, section 2.4) of the same description.
//! Knows nothing of any particular model. An FMU declares Co-Simulation, and Model Exchange
//! too when it has [`ModelDescription::model_exchange`] (both in one library, section 2.3).

mod check;
mod html;
mod write;
mod write3;
pub mod xml;

pub use check::check;
pub use html::{number, to_html};
pub use write::to_xml;
pub use write3::{time_value_reference, to_xml3};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    Local,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Initial {
    Exact,
    Approx,
    Calculated,
}

/// The type element of a ScalarVariable with its start value (section 2.2.7).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Type {
    Real {
        unit: Option<&'static str>,
        start: Option<f64>,
    },
    Integer {
        start: Option<i32>,
        min: Option<i32>,
        max: Option<i32>,
    },
    Boolean {
        start: Option<bool>,
    },
    /// UTF-8 text (FMI 2.0 section 2.2.7, FMI 3.0 section 2.4.7.5)
    String {
        start: Option<&'static str>,
    },
}

/// The standard a description is written for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fmi {
    V2,
    V3,
}

impl Type {
    /// The FMI 2.0 element name (section 2.2.7).
    pub fn xml_name(&self) -> &'static str {
        self.name_in(Fmi::V2)
    }
    /// The element name in `fmi`: FMI 3.0 names the width (`Float64`, `Int32`, section 2.4.7).
    pub fn name_in(&self, fmi: Fmi) -> &'static str {
        match (self, fmi) {
            (Type::Real { .. }, Fmi::V2) => "Real",
            (Type::Real { .. }, Fmi::V3) => "Float64",
            (Type::Integer { .. }, Fmi::V2) => "Integer",
            (Type::Integer { .. }, Fmi::V3) => "Int32",
            (Type::Boolean { .. }, _) => "Boolean",
            (Type::String { .. }, _) => "String",
        }
    }
    pub fn has_start(&self) -> bool {
        match self {
            Type::Real { start, .. } => start.is_some(),
            Type::Integer { start, .. } => start.is_some(),
            Type::Boolean { start } => start.is_some(),
            Type::String { start } => start.is_some(),
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScalarVariable {
    pub name: &'static str,
    pub value_reference: u32,
    pub description: &'static str,
    pub causality: Causality,
    pub variability: Variability,
    /// `None` leaves the standard's default for the causality/variability pair.
    pub initial: Option<Initial>,
    pub ty: Type,
    /// for a state derivative: the 1-based index of its state (`<Real derivative>`, 2.2.7)
    pub derivative: Option<usize>,
}

impl ScalarVariable {
    /// The effective `initial` (section 2.2.7, table of defaults).
    /// Whether this variable is an initial unknown (section 2.2.8), given whether it is a
    /// continuous state or a state derivative of a model with `<Derivatives>`.
    pub fn is_initial_unknown(&self, state_or_derivative: bool) -> bool {
        let calculated = self.effective_initial() != Some(Initial::Exact);
        match self.causality {
            Causality::Output => calculated,
            Causality::CalculatedParameter => true,
            _ => calculated && state_or_derivative,
        }
    }

    pub fn effective_initial(&self) -> Option<Initial> {
        self.initial.or(match self.causality {
            Causality::Parameter => Some(Initial::Exact),
            Causality::CalculatedParameter | Causality::Output => Some(Initial::Calculated),
            Causality::Local if self.variability == Variability::Constant => Some(Initial::Exact),
            Causality::Local => Some(Initial::Calculated),
            Causality::Input => None,
        })
    }
}

/// Exponents of the SI base units of a unit, and of rad (FMI 2.0 section 2.2.2, FMI 3.0
/// section 2.4.3: kg, m, s, A, K, mol, cd, rad).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct BaseUnit {
    pub kg: i32,
    pub m: i32,
    pub s: i32,
    pub a: i32,
    pub k: i32,
    pub mol: i32,
    pub cd: i32,
    pub rad: i32,
}

impl BaseUnit {
    /// A dimensionless unit; `BaseUnit { m: 1, ..BaseUnit::ONE }` etc. in const context.
    pub const ONE: BaseUnit = BaseUnit { kg: 0, m: 0, s: 0, a: 0, k: 0, mol: 0, cd: 0, rad: 0 };

    /// The exponents with their attribute names, in the standard's order.
    pub fn exponents(&self) -> [(&'static str, i32); 8] {
        [
            ("kg", self.kg),
            ("m", self.m),
            ("s", self.s),
            ("A", self.a),
            ("K", self.k),
            ("mol", self.mol),
            ("cd", self.cd),
            ("rad", self.rad),
        ]
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Unit {
    pub name: &'static str,
    pub base: BaseUnit,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DefaultExperiment {
    pub start_time: f64,
    pub stop_time: f64,
    pub step_size: f64,
    /// the relative tolerance an importer's solver, or the FMU's own, works to
    pub tolerance: f64,
}

/// Capability flags of the `<CoSimulation>` element (section 4.3.1).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CoSimulationCapabilities {
    pub can_handle_variable_communication_step_size: bool,
    pub can_interpolate_inputs: bool,
    pub max_output_derivative_order: u32,
    pub can_run_asynchronuously: bool,
    pub can_be_instantiated_only_once_per_process: bool,
    pub can_not_use_memory_management_functions: bool,
    pub can_get_and_set_fmu_state: bool,
    pub can_serialize_fmu_state: bool,
    pub provides_directional_derivative: bool,
}

/// Capability flags of the `<ModelExchange>` element (section 3.3.1).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ModelExchangeCapabilities {
    pub completed_integrator_step_not_needed: bool,
    pub can_be_instantiated_only_once_per_process: bool,
    pub can_not_use_memory_management_functions: bool,
    pub can_get_and_set_fmu_state: bool,
    pub can_serialize_fmu_state: bool,
    pub provides_directional_derivative: bool,
}

#[derive(Clone, Debug, PartialEq)]
pub struct ModelDescription {
    pub model_name: &'static str,
    pub model_identifier: &'static str,
    pub guid: &'static str,
    pub description: &'static str,
    pub author: &'static str,
    pub version: &'static str,
    pub generation_tool: &'static str,
    pub capabilities: CoSimulationCapabilities,
    /// `Some`: the FMU also offers Model Exchange, with the same modelIdentifier
    pub model_exchange: Option<ModelExchangeCapabilities>,
    /// the value references of the event indicators (FMI 2.0 counts them in
    /// `numberOfEventIndicators`, section 2.2.1; FMI 3.0 lists them, section 2.4.8)
    pub event_indicators: Vec<u32>,
    pub units: Vec<Unit>,
    /// (name, description)
    pub log_categories: Vec<(&'static str, &'static str)>,
    pub default_experiment: DefaultExperiment,
    /// ordered by value reference; the XML lists them in this order (1-based indices)
    pub variables: Vec<ScalarVariable>,
    /// the `dependencies` of the unknowns of `<ModelStructure>`
    pub dependencies: Dependencies,
}

/// How a known enters an unknown (`dependenciesKind`, FMI 2.0.5 section 2.2.8, FMI 3.0.2
/// section 2.4.8): without structure, or times a factor that is a constant, a function of
/// fixed parameters, or of tunable ones. (`discrete`, a factor of discrete-time variables,
/// needs discrete states, which no model here has.)
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DependencyKind {
    Dependent,
    Constant,
    Fixed,
    Tunable,
}

impl DependencyKind {
    pub fn xml_name(self) -> &'static str {
        match self {
            DependencyKind::Dependent => "dependent",
            DependencyKind::Constant => "constant",
            DependencyKind::Fixed => "fixed",
            DependencyKind::Tunable => "tunable",
        }
    }
}

/// A known an unknown depends on: its value reference and how it enters.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Dependency {
    pub known: u32,
    pub kind: DependencyKind,
}

/// The dependencies of the unknowns of `<ModelStructure>`, each unknown by its value
/// reference with its knowns ascending. An unknown missing here depends on every known (the
/// attribute is left out).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Dependencies {
    /// outputs and state derivatives in event and continuous-time mode and at communication
    /// points, on inputs, continuous states and parameters (FMI 3.0.2's knowns; FMI 2.0's
    /// leave the parameters out, section 2.2.8)
    pub running: Vec<(u32, Vec<Dependency>)>,
    /// initial unknowns in initialization mode, on inputs and variables with initial exact
    pub initial: Vec<(u32, Vec<Dependency>)>,
}

impl Dependencies {
    /// The knowns of unknown `vr` (`initial`: in initialization mode), if known.
    pub fn of(&self, vr: u32, initial: bool) -> Option<&[Dependency]> {
        let list = if initial { &self.initial } else { &self.running };
        list.iter().find(|(u, _)| *u == vr).map(|(_, d)| d.as_slice())
    }
}

impl ModelDescription {
    /// `numberOfEventIndicators` (FMI 2.0, section 2.2.1).
    pub fn number_of_event_indicators(&self) -> usize {
        self.event_indicators.len()
    }
    /// 1-based indices of the outputs (ModelStructure/Outputs).
    pub fn output_indices(&self) -> Vec<usize> {
        self.indices_where(|v| v.causality == Causality::Output)
    }

    /// 1-based indices of the state derivatives (ModelStructure/Derivatives), in the order
    /// they are declared, which is the order of the state vector (section 2.2.8).
    pub fn derivative_indices(&self) -> Vec<usize> {
        self.indices_where(|v| v.derivative.is_some())
    }

    /// 1-based indices of the continuous states, in state-vector order.
    pub fn state_indices(&self) -> Vec<usize> {
        let d = self.derivative_indices();
        d.iter().filter_map(|&i| self.variables[i - 1].derivative).collect()
    }

    /// 1-based indices of the initial unknowns (section 2.2.8): outputs with initial
    /// approx/calculated, calculated parameters, and (once there are `<Derivatives>`) every
    /// state and derivative with initial approx/calculated; ascending, each once.
    pub fn initial_unknown_indices(&self) -> Vec<usize> {
        let states = self.state_indices();
        let derivatives = self.derivative_indices();
        (1..=self.variables.len())
            .filter(|i| {
                let state_or_derivative = states.contains(i) || derivatives.contains(i);
                self.variables[i - 1].is_initial_unknown(state_or_derivative)
            })
            .collect()
    }

    fn indices_where(&self, f: impl Fn(&ScalarVariable) -> bool) -> Vec<usize> {
        (1..=self.variables.len()).filter(|&i| f(&self.variables[i - 1])).collect()
    }
}
