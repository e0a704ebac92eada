//! The safe implementation of every FMI 2.0 and FMI 3.0 function (Co-Simulation and Model
//! Exchange) for a [`Model`]: one instance type, whose [`Standard`] names its functions and
//! states and picks the few rules that differ.
//! Each method checks the state machine first, then its arguments, and changes nothing when
//! it refuses. [`Instance::finish`] (in `report.rs`) is the one place a result becomes a
//! status. One file per concern:
//!
//! - here: the instance, what an FMU state holds ([`FmuState`]), instantiation, the
//!   state-machine gate ([`Instance::require`]);
//! - `report.rs`: results to statuses, and the logger;
//! - `lifecycle.rs`: logging, experiment, initialization, termination, reset;
//! - `get_set.rs`: Get and Set of every type;
//! - `co_simulation.rs`: the step and its status;
//! - `model_exchange.rs`: events, time, continuous states, derivatives, indicators;
//! - `derivatives.rs`: directional and adjoint derivatives;
//! - `fmu_states.rs`: get, set, free and (de)serialize FMU states.

mod co_simulation;
mod derivatives;
#[cfg(test)]
pub(crate) use derivatives::{role::INITIAL_UNKNOWN, roles as derivatives_roles};
mod fmu_states;
mod get_set;
mod lifecycle;
mod model_exchange;
pub use model_exchange::look_ahead;
mod report;

pub use co_simulation::{
    StepEnd, DO_STEP_STATUS, LAST_SUCCESSFUL_TIME, PENDING_STATUS, TERMINATED,
};
pub use model_exchange::EventInfo;

use crate::state::{Func, Interface, Standard, State};
use crate::state_store::StateStore;
use crate::status::{Fault, Log};
use crate::values::ValueStore;
use crate::variables::{event_indicators, start_values, states_and_derivatives};
use crate::{Model, Phase, LOG_CATEGORIES};
use get_set::real_runs;

/// The log category of [`Status::Ok`] messages (initialization, reset, FMU states).
const EVENTS: usize = 4;

/// Everything an FMU state (fmi2GetFMUstate) holds: all but the logger.
#[derive(Clone)]
pub struct FmuState<M: Model> {
    pub(crate) interface: Interface,
    pub(crate) standard: Standard,
    /// the model's equations and their memory
    pub(crate) model: M,
    /// every variable's value
    pub(crate) values: M::Values,
    pub(crate) state: State,
    pub(crate) time: f64,
    /// the experiment's start (fmi2SetupExperiment's startTime)
    pub(crate) start_time: f64,
    pub(crate) stop_time: Option<f64>,
    /// fmi2SetupExperiment's tolerance, if defined there
    pub(crate) tolerance: Option<f64>,
    /// a Set happened since the model last updated
    pub(crate) dirty: bool,
    /// the model asked to end the simulation (GetBooleanStatus(fmi2Terminated))
    pub(crate) wants_to_terminate: bool,
    /// fmi2ExitInitializationMode succeeded: the state evolves, parameters no longer set it
    pub(crate) initialized: bool,
}

impl<M: Model> FmuState<M> {
    pub(crate) fn fresh(interface: Interface, standard: Standard) -> Self {
        FmuState {
            interface,
            standard,
            model: M::default(),
            values: start_values::<M>(),
            state: State::Instantiated,
            time: 0.0,
            start_time: 0.0,
            stop_time: None,
            tolerance: None,
            dirty: true,
            wants_to_terminate: false,
            initialized: false,
        }
    }

    /// What the next [`Model::update`] follows.
    pub(crate) fn phase(&self) -> Phase {
        match (self.initialized, self.interface) {
            (false, _) => Phase::Start,
            (true, Interface::CoSimulation) => Phase::BetweenSteps,
            (true, Interface::ModelExchange) => Phase::SolverTrial,
        }
    }

    /// [`Model::update`], then the one check of every model's values: all finite.
    pub(crate) fn update(&mut self) -> Result<(), String> {
        let phase = self.phase();
        self.model.update(&mut self.values, phase)?;
        all_finite::<M>(&self.values)
    }
}

/// Every Real value of the model is finite (whatever the model computed: the importer reads
/// these, and a step starts from them). Branch-free over the table: in the high word of an
/// f64, (exponent bits + 1 << 20) reaches bit 31 exactly when the exponent is all ones
/// (inf or NaN); 32-bit lanes vectorize on baseline x86-64.
#[inline]
pub(crate) fn all_finite<M: Model>(values: &M::Values) -> Result<(), String> {
    const EXPONENT: u32 = 0x7FF0_0000;
    let values = values.reals();
    let any = values
        .iter()
        .fold(0u32, |acc, x| acc | (((x.to_bits() >> 32) as u32 & EXPONENT) + 0x0010_0000));
    if any & 0x8000_0000 == 0 {
        return Ok(());
    }
    non_finite::<M>(values)
}

#[cold]
#[inline(never)]
fn non_finite<M: Model>(values: &[f64]) -> Result<(), String> {
    let k = values.iter().position(|x| !x.is_finite()).unwrap_or(0);
    let name = M::VARIABLES.get(k).map_or("?", |v| v.name);
    Err(format!("{name} = {} is not finite (the model overflowed)", values[k]))
}

pub struct Instance<M: Model> {
    fmu: FmuState<M>,
    /// FMI 3.0 Co-Simulation: the importer handles events (fmi3InstantiateCoSimulation)
    event_mode_used: bool,
    /// FMI 3.0 Co-Simulation: fmi3DoStep may return early
    early_return_allowed: bool,
    log: Box<dyn Log>,
    /// bit i enables LOG_CATEGORIES[i]
    categories: u8,
    /// how many Real variables follow in a row from each value reference on (for the
    /// one-copy path of fmi2GetReal)
    real_runs: Box<[u32]>,
    /// value references of the continuous states' derivatives, in state order
    derivatives: Box<[u32]>,
    /// value references of the continuous states, in state order
    state_vrs: Box<[u32]>,
    /// value references of the event indicators
    indicators: Box<[u32]>,
    /// those of them that end the run where they reach 0 (the others mark joints)
    edges: Box<[u32]>,
    /// what each variable may be in a partial derivative (`derivatives::role`), found at
    /// the first partial derivative (an instance that never asks pays nothing)
    roles: std::cell::OnceCell<Box<[u8]>>,
    /// the FMU states handed out and not yet freed: dropped with the instance
    states: StateStore<M>,
    /// the resources folder the importer named ([`Model::set_resources`])
    pub(crate) resources: Option<std::path::PathBuf>,
    /// what the last GetString returned, valid until the next one (FMI 2.0 section 2.1.7)
    pub(crate) returned_strings: Vec<std::ffi::CString>,
}

const ALL_CATEGORIES: u8 = (1 << LOG_CATEGORIES.len()) - 1;

#[cold]
fn refused(msg: String) -> Fault {
    Fault::Refused(msg)
}

impl<M: Model> Instance<M> {
    /// fmi2Instantiate: refuses a foreign GUID or an unknown interface type.
    pub fn new(
        log: Box<dyn Log>,
        interface_type: i32,
        guid: Option<&str>,
        logging_on: bool,
    ) -> Result<Self, (Box<dyn Log>, String)> {
        let interface = match interface_type {
            0 => Interface::ModelExchange,
            1 => Interface::CoSimulation,
            k => {
                let msg =
                    format!("fmuType = {k}: must be fmi2ModelExchange (0) or fmi2CoSimulation (1)");
                return Err((log, msg));
            }
        };
        let guid = guid.ok_or("fmuGUID is NULL");
        Self::build(log, interface, Standard::Fmi2, guid, logging_on)
    }

    /// fmi3InstantiateModelExchange and fmi3InstantiateCoSimulation (FMI 3.0 section
    /// 2.3.1): refuses a foreign instantiation token; this FMU has an Event Mode in
    /// Co-Simulation (`hasEventMode`), so `event_mode_used` may be either.
    pub fn new_fmi3(
        log: Box<dyn Log>,
        interface: Interface,
        token: Option<&str>,
        logging_on: bool,
        (event_mode_used, early_return_allowed): (bool, bool),
    ) -> Result<Self, (Box<dyn Log>, String)> {
        let token = token.ok_or("instantiationToken is NULL");
        let mut inst = Self::build(log, interface, Standard::Fmi3, token, logging_on)?;
        let cs = interface == Interface::CoSimulation;
        (inst.event_mode_used, inst.early_return_allowed) =
            (cs && event_mode_used, cs && early_return_allowed);
        Ok(inst)
    }

    fn build(
        log: Box<dyn Log>,
        interface: Interface,
        standard: Standard,
        token: Result<&str, &str>,
        logging_on: bool,
    ) -> Result<Self, (Box<dyn Log>, String)> {
        let want = crate::token::token::<M>();
        let what = match standard {
            Standard::Fmi2 => "GUID",
            Standard::Fmi3 => "instantiationToken",
        };
        match token {
            Ok(g) if g == want => {}
            Ok(g) => return Err((log, format!("{what} {g} does not match this FMU's {want}"))),
            Err(e) => return Err((log, e.into())),
        }
        let states = states_and_derivatives(M::VARIABLES);
        if interface == Interface::ModelExchange && states.is_empty() {
            let msg = "Model Exchange: this FMU has no continuous states and offers \
                       Co-Simulation only";
            return Err((log, msg.into()));
        }
        Ok(Instance {
            fmu: FmuState::fresh(interface, standard),
            event_mode_used: false,
            early_return_allowed: false,
            log,
            categories: if logging_on { ALL_CATEGORIES } else { 0 },
            real_runs: real_runs(M::VARIABLES),
            derivatives: states.iter().map(|(_, d)| *d).collect(),
            state_vrs: states.iter().map(|(x, _)| *x).collect(),
            indicators: event_indicators(M::VARIABLES).into_boxed_slice(),
            edges: crate::variables::domain_edges(M::VARIABLES).into_boxed_slice(),
            roles: std::cell::OnceCell::new(),
            states: StateStore::default(),
            resources: None,
            returned_strings: Vec::new(),
        })
    }

    /// fmi2Instantiate's fmuResourceLocation, a `file:` URI ([`crate::resources`]), kept
    /// and handed to the model ([`Model::set_resources`]); another URI names no folder.
    pub fn set_resource_location(&mut self, uri: Option<&str>) {
        self.resources = uri.and_then(crate::resources::folder_from_uri);
        self.give_resources();
    }

    /// fmi3Instantiate*'s resourcePath, a native path, as
    /// [`Instance::set_resource_location`].
    pub fn set_resource_path(&mut self, path: Option<&str>) {
        self.resources = path.map(std::path::PathBuf::from);
        self.give_resources();
    }

    /// The model, for the glue's tests.
    #[cfg(test)]
    pub(crate) fn model(&self) -> &M {
        &self.fmu.model
    }

    /// Hands the resources folder to the model now in the instance.
    pub(crate) fn give_resources(&mut self) {
        self.fmu.model.set_resources(self.resources.as_deref());
    }

    pub fn state(&self) -> State {
        self.fmu.state
    }

    pub fn interface(&self) -> Interface {
        self.fmu.interface
    }

    pub fn standard(&self) -> Standard {
        self.fmu.standard
    }

    /// Refuses a call of the other interface, or one the current state does not allow
    /// (sections 3.2.3 and 4.2.4). A function the instance's standard lacks (the other
    /// standard's export called on this handle: one library, one handle table) has no state
    /// in its mask, so it is refused too.
    /// Inlined, so that the masks of a call site's function fold to constants; the refusal
    /// is out of line.
    #[inline(always)]
    pub fn require(&self, func: Func) -> Result<(), Fault> {
        let standard = self.fmu.standard;
        let other_interface = func.interface(standard).is_some_and(|i| i != self.fmu.interface);
        if !other_interface && func.allows(standard, self.fmu.state) {
            Ok(())
        } else {
            self.refusal(func)
        }
    }

    /// Why [`Instance::require`] refused `func`.
    #[cold]
    #[inline(never)]
    fn refusal(&self, func: Func) -> Result<(), Fault> {
        let standard = self.fmu.standard;
        if let Some(wanted) = func.interface(standard).filter(|i| *i != self.fmu.interface) {
            Err(refused(format!(
                "a {wanted:?} function, but this instance was instantiated for {:?}",
                self.fmu.interface
            )))
        } else if !func.exists_in(standard) {
            Err(refused(format!(
                "not a function of {standard:?}, through which this instance was made"
            )))
        } else {
            Err(refused(format!(
                "not allowed in state {} (illegal call sequence)",
                self.fmu.state.name(standard)
            )))
        }
    }

    /// Brings derived values up to date after a Set; in the error state getters show the
    /// values as they are, for debugging, and in Instantiated (FMI 3.0) the start values.
    /// A model that cannot be evaluated at the states a solver tries in continuous-time
    /// mode gives fmi2Discard (the solver may try others).
    fn refresh(&mut self) -> Result<(), Fault> {
        if self.fmu.dirty && !matches!(self.fmu.state, State::Error | State::Instantiated) {
            self.fmu.update().map_err(|e| match self.fmu.state {
                State::ContinuousTimeMode => Fault::Discard(e),
                _ => Fault::Error(e),
            })?;
            self.fmu.dirty = false;
        }
        Ok(())
    }

    /// A function whose capability flag is false.
    pub fn unsupported(&self, func: Func, why: &str) -> Result<(), Fault> {
        self.require(func)?;
        Err(refused(format!("not supported: {why}")))
    }
}
