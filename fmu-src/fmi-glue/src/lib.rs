//! Generic FMI 2.0 and FMI 3.0 glue, Co-Simulation and Model Exchange in one library (FMI
//! 2.0.5 chapters 2-4, FMI 3.0.2 chapters 2-4). Knows nothing of robots: a model plugs in
//! through [`Model`] (its table of [`Variable`]s and its equations), and one library exports
//! both standards.
//!
//! - [`variables`]: the table's rows (names, causality, units, start values, roles); value
//!   references are positions in the table. [`values`]: the values by type, owned by the glue,
//!   and the typed keys a model reads them by ([`lookup!`]). [`token`]: the GUID /
//!   instantiation token, a fingerprint of the description.
//! - [`state`]: the state machines of both interfaces and each function's mask of allowed
//!   states, per standard. [`status`]: the one error enum and its status.
//! - [`instance`]: the safe implementation of every FMI function, one file per concern;
//!   [`state_store`]: the FMU states an instance owns; [`serialize`]: their byte format.
//! - [`abi`]: what the `extern "C"` trampolines call (pointer checks, panic guards, the
//!   importer's logger, the handle table), a shared core and one module per standard; all
//!   `unsafe` and raw pointers live there.
//! - `export.rs`, `export3.rs`: the [`export_fmi2!`] and [`export_fmi3!`] macros that emit the
//!   trampolines, checked against [`fmi2_types`] and [`fmi3_types`].
//!
//! - `fixtures` (tests, and the feature `fixtures`): the test models.
//!
//! The description written from a model, and its dependencies found by running it, are
//! the build side's (the crate `fmi-describe`), which no FMU links.
//!
//! An FMU is a cdylib whose library is two lines, `fmi_glue::export_fmi2!(MyModel);` and
//! `fmi_glue::export_fmi3!(MyModel);`.
// the workspace's unsafe rules apply (Cargo.toml): unsafe code in `abi` alone

#[allow(unsafe_code)]
pub mod abi;
mod export;
mod export3;
mod trampolines;

/// An FMU's library: exports the FMI 2.0 ([`export_fmi2!`]) and FMI 3.0 ([`export_fmi3!`])
/// functions of a [`Model`] type, the whole of an FMU crate's `lib.rs`.
#[macro_export]
macro_rules! export {
    ($model:ty) => {
        $crate::export_fmi2!($model);
        $crate::export_fmi3!($model);
    };
}
#[cfg(any(test, feature = "fixtures"))]
pub mod fixtures;
pub mod fmi2_types;
pub mod fmi3_types;
pub mod instance;
pub mod resources;
pub mod serialize;
pub mod state;
pub mod state_store;
pub mod status;
#[cfg(test)]
mod tests;
pub mod token;
pub mod values;
pub mod variables;

pub use instance::Instance;
pub use state::{Interface, Standard};
pub use status::{Fault, Log, Silent, Status};
pub use values::{ValueStore, Values};
pub use variables::{Variable, VariableKind};

use model_description::{CoSimulationCapabilities, DefaultExperiment, Unit};

/// How a model's step can end short of the communication point.
#[derive(Clone, Debug, PartialEq)]
pub struct StepFailure {
    /// how far the model got, in seconds from the step's start; its state is valid there
    pub advanced: f64,
    pub message: String,
    /// shorter communication steps would succeed: fmi2Terminated stays false, so that a
    /// master retries instead of ending the run (section 4.2.3)
    pub retry: bool,
}

/// The static facts of a model that go into its description and its FMU (its instantiation
/// token is computed from them and the table, [`token`]). Everything here is the model's own:
/// the glue adds nothing of any particular model. Start from [`ModelInfo::DEFAULT`].
#[derive(Clone, Copy)]
pub struct ModelInfo {
    pub model_name: &'static str,
    pub model_identifier: &'static str,
    pub description: &'static str,
    /// `author` (FMI 2.0 section 2.2.1)
    pub author: &'static str,
    /// the model's `version`
    pub version: &'static str,
    /// `generationTool`
    pub generation_tool: &'static str,
    /// Unit definitions to draw from: the description declares those its variables use
    /// (a variable's unit missing here is an error of the description's check).
    pub units: &'static [Unit],
    pub default_experiment: DefaultExperiment,
    /// The Co-Simulation flags (section 4.3.1); the Model Exchange ones (section 3.3.1) follow
    /// from them. A model may turn off what [`CAPABILITIES`] offers, not turn on more.
    pub capabilities: CoSimulationCapabilities,
    /// The pages of `documentation/index.html` (section 2.4), in order, as paths relative
    /// to the FMU's folder (its crate's); the variable tables follow them.
    pub documentation: &'static [&'static str],
    /// `model.png` (section 2.4): a PNG file, relative to the FMU's folder, or none.
    pub icon: Option<&'static str>,
    /// Files of [`ModelInfo::resources_folder`] packed into the FMU's `resources/` (section
    /// 2.4), where the model finds them ([`Model::set_resources`]).
    pub resources: &'static [&'static str],
    /// Where [`ModelInfo::resources`] are, relative to the FMU's folder.
    pub resources_folder: &'static str,
}

impl ModelInfo {
    /// No names, no units, 0 to 1 s: what a binding's `..ModelInfo::DEFAULT` leaves.
    pub const DEFAULT: ModelInfo = ModelInfo {
        model_name: "",
        model_identifier: "",
        description: "",
        author: "",
        version: env!("CARGO_PKG_VERSION"),
        generation_tool: GENERATION_TOOL,
        units: &[],
        default_experiment: DefaultExperiment {
            start_time: 0.0,
            stop_time: 1.0,
            step_size: 0.01,
            tolerance: 1e-6,
        },
        capabilities: CAPABILITIES,
        documentation: &[],
        icon: None,
        resources: &[],
        resources_folder: "resources",
    };
}

/// The tool that writes the descriptions and packs the FMUs.
pub const GENERATION_TOOL: &str = concat!("build-fmu ", env!("CARGO_PKG_VERSION"));

/// What a [`Model::update`] follows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// before initialization ends: the initial state comes from the parameters
    Start,
    /// Co-Simulation: a Set or FMU-state restore between communication points
    BetweenSteps,
    /// Model Exchange: a state or input set by the importer's solver; evaluate also
    /// states just past an event indicator's zero, which the solver may try while it
    /// locates the event
    SolverTrial,
}

/// What a model provides to the glue: its variable table and its equations. The glue owns
/// the values ([`values::Values`]) and hands them to the equations. Models are autonomous
/// (time-invariant).
pub trait Model: Default + Clone + 'static {
    const INFO: ModelInfo;
    /// Every variable; the value reference of a variable is its index here.
    const VARIABLES: &'static [Variable];
    /// Where the values live: `Values<{ VARIABLES.len() }>`, with the number of String
    /// variables as a second parameter when there are any
    /// ([`values::strings_in`]).
    type Values: values::ValueStore;

    /// Recomputes every value that depends on the variables and the state (outputs, state
    /// variables, derivatives, event indicators) after a Set; in [`Phase::Start`] also the
    /// initial state. An error names the variable and the rule it breaks.
    fn update(&mut self, values: &mut Self::Values, phase: Phase) -> Result<(), String>;

    /// Advances the model by `h` seconds, inputs held (Co-Simulation), leaving every value
    /// up to date as [`Model::update`] does. `tolerance` is the relative tolerance of
    /// fmi2SetupExperiment if defined there, else the default experiment's (section 2.1.6).
    fn step(
        &mut self,
        values: &mut Self::Values,
        h: f64,
        tolerance: f64,
    ) -> Result<(), StepFailure>;

    /// The model's state; with the settable values it is all an FMU state holds. Its first
    /// nx values (nx = the derivative variables in the table, in their order) are the Model
    /// Exchange state vector; any values after them are memory the model keeps between
    /// accepted states ([`Model::accept`]).
    fn continuous_state(&self) -> &[f64];

    /// Restores a state taken by [`Model::continuous_state`], or (Model Exchange) only its
    /// first nx values, the state vector: the memory after it is then kept.
    fn set_continuous_state(&mut self, x: &[f64]) -> Result<(), String>;

    /// Model Exchange: does [`Model::accept`] need every completed integrator step
    /// (`completedIntegratorStepNotNeeded` false)?
    const NEEDS_COMPLETED_INTEGRATOR_STEP: bool = false;

    /// The FMU's resources folder, if the importer named one ([`resources`]): given to a
    /// fresh model at instantiation and reset, and to each FMU state set. A model that reads
    /// files resolves relative names against it.
    fn set_resources(&mut self, folder: Option<&std::path::Path>) {
        let _ = folder;
    }

    /// Exact partial derivatives along one direction of the knowns (FMI 2.0.5 section
    /// 2.1.9, FMI 3.0.2 section 2.2.11): `seed` and `tangent` are Real slots by value
    /// reference; `seed` holds the direction (0 elsewhere), and the model writes into
    /// `tangent` (zeroed) the derivative along it of every Real it computes (outputs,
    /// derivatives, states), from the same equations as [`Model::update`], not by
    /// differences. `initial` (Initialization Mode): the knowns are the inputs and
    /// parameters, and the initial state follows from them; otherwise the knowns are the
    /// continuous states, the inputs and the tunable parameters, the rest held. The glue
    /// has checked the call; an error names what the model cannot differentiate.
    fn directional(
        &self,
        values: &Self::Values,
        initial: bool,
        seed: &[f64],
        tangent: &mut [f64],
    ) -> Result<(), String>;

    /// A digest of what the model read from outside its values (a file's contents), and
    /// what that was, for the refusal: a serialized FMU state carries the digest, and one
    /// deserialized where the model reads something else is refused (FMI 2.0.5 section
    /// 2.1.8: the state restored is the state serialized).
    fn external_data(&self) -> Option<(u64, String)> {
        None
    }

    /// What the model warns of once it is initialized (a path file's tolerated faults, say),
    /// taken at fmi2ExitInitializationMode (fmi3ExitInitializationMode): each message is
    /// logged as a warning and the call returns fmi2Warning (fmi3Warning). Taken, so that
    /// each is told once.
    fn take_warnings(&mut self) -> Vec<String> {
        Vec::new()
    }

    /// Model Exchange: the importer accepted the current state (a completed integrator
    /// step, or an event that does not end the run); a model with memory beyond its state
    /// vector updates it here. The glue then calls [`Model::update`] before the next read.
    fn accept(&mut self, values: &Self::Values) {
        let _ = values;
    }
}

/// Log categories (`<LogCategories>`); errors and fatal errors always reach the logger.
pub const LOG_CATEGORIES: [(&str, &str); 5] = [
    ("logStatusWarning", "Messages of calls that return fmi2Warning"),
    ("logStatusDiscard", "Messages of calls that return fmi2Discard"),
    ("logStatusError", "Messages of calls that return fmi2Error (always logged)"),
    ("logStatusFatal", "Messages of calls that return fmi2Fatal (always logged)"),
    ("logEvents", "Initialization, reset, termination and FMU-state operations"),
];

/// The capability flags this glue makes true (section 4.3.1).
pub const CAPABILITIES: CoSimulationCapabilities = CoSimulationCapabilities {
    can_handle_variable_communication_step_size: true,
    can_interpolate_inputs: false,
    max_output_derivative_order: 0,
    can_run_asynchronuously: false,
    can_be_instantiated_only_once_per_process: false,
    can_not_use_memory_management_functions: true,
    can_get_and_set_fmu_state: true,
    can_serialize_fmu_state: true,
    provides_directional_derivative: true,
};
