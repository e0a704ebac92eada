//! The safe implementation of every FMI 2.0 and FMI 3.0 function (Co-Simulation and Model
//! Exchange) for a [`Model`]: one instance type, whose [`Standard`] names its functions and
//! states and picks the few rules that differ.
//! Each method checks the state machine first, then its arguments, and changes nothing when
//! it refuses. [`Instance::finish`] is the one place a result becomes a status.

use model_description::Causality;

use super::saved::{Handle, Saved};
use super::state::{Func, Interface, Standard, State};
use super::variables::{event_indicators, states_and_derivatives, with_start_values, Variable};
use super::{Model, Phase, StepFailure, LOG_CATEGORIES};

/// fmi2Status (FMI 2.0 section 2.1.3) and fmi3Status (FMI 3.0 section 2.2.3): the same
/// codes, without FMI 2.0's fmi2Pending, which this FMU never returns.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
#[repr(i32)]
pub enum Status {
    Ok = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
}

/// Where an instance's messages go: the importer's logger (`abi::LogSink`, behind the C
/// ABI), or nowhere ([`Silent`]).
pub trait Log {
    fn emit(&self, status: Status, category: &str, message: &str);
}

/// Drops every message (tests of the safe layer).
pub struct Silent;

impl Log for Silent {
    fn emit(&self, _: Status, _: &str, _: &str) {}
}

/// Why a call did not return fmi2OK. Under FMI 3.0 a Refused or an Error call enters
/// Terminated (section 2.3.1), from which fmi3Reset or fmi3SetFMUState recover.
#[derive(Clone, Debug, PartialEq)]
pub enum Fault {
    /// The call did its work, and the importer should read why (fmi2Warning), e.g. a
    /// model that asks to terminate.
    Warning(String),
    /// The call was refused before it did anything (wrong state, bad argument, unknown
    /// value reference, unsupported function): fmi2Error, the instance is unchanged.
    Refused(String),
    /// DoStep could not reach the communication point (fmi2Discard).
    Discard(String),
    /// The model cannot go on (fmi2Error): the instance enters the error state, from which
    /// fmi2Reset or fmi2SetFMUstate recover.
    Error(String),
    /// An internal bug (fmi2Fatal): only fmi2FreeInstance is left.
    Fatal(String),
}

impl Fault {
    pub fn status(&self) -> Status {
        match self {
            Fault::Warning(_) => Status::Warning,
            Fault::Refused(_) | Fault::Error(_) => Status::Error,
            Fault::Discard(_) => Status::Discard,
            Fault::Fatal(_) => Status::Fatal,
        }
    }
}

/// fmi2StatusKind (section 4.2.3).
pub const DO_STEP_STATUS: i32 = 0;
pub const PENDING_STATUS: i32 = 1;
pub const LAST_SUCCESSFUL_TIME: i32 = 2;
pub const TERMINATED: i32 = 3;

const EVENTS: usize = 4;

/// fmi2EventInfo (section 3.2.2), as returned by fmi2NewDiscreteStates.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EventInfo {
    pub new_discrete_states_needed: bool,
    pub terminate_simulation: bool,
    pub nominals_of_continuous_states_changed: bool,
    pub values_of_continuous_states_changed: bool,
    pub next_event_time: Option<f64>,
}

/// Everything an FMU state (fmi2GetFMUstate) holds: all but the logger.
#[derive(Clone)]
pub struct Core<M> {
    pub(super) interface: Interface,
    pub(super) standard: Standard,
    pub(super) model: M,
    pub(super) state: State,
    pub(super) time: f64,
    pub(super) stop_time: Option<f64>,
    /// fmi2SetupExperiment's tolerance, if defined there
    pub(super) tolerance: Option<f64>,
    /// a Set happened since the model last updated
    pub(super) dirty: bool,
    /// the model asked to end the simulation (GetBooleanStatus(fmi2Terminated))
    pub(super) wants_to_terminate: bool,
    /// fmi2ExitInitializationMode succeeded: the state evolves, parameters no longer set it
    pub(super) initialized: bool,
}

impl<M: Model> Core<M> {
    pub(super) fn fresh(interface: Interface, standard: Standard) -> Self {
        Core {
            interface,
            standard,
            model: with_start_values(),
            state: State::Instantiated,
            time: 0.0,
            stop_time: None,
            tolerance: None,
            dirty: true,
            wants_to_terminate: false,
            initialized: false,
        }
    }

    /// What the next [`Model::update`] follows.
    pub(super) fn phase(&self) -> Phase {
        match (self.initialized, self.interface) {
            (false, _) => Phase::Start,
            (true, Interface::CoSimulation) => Phase::CoSimulation,
            (true, Interface::ModelExchange) => Phase::ModelExchange,
        }
    }

    /// [`Model::update`], then the one check of every model's values: all finite.
    pub(super) fn update(&mut self) -> Result<(), String> {
        let phase = self.phase();
        self.model.update(phase)?;
        all_finite(&self.model)
    }
}

/// Every value of the model is finite (whatever the model computed: the importer reads
/// these, and a step starts from them). Branch-free over the table: in the high word of an
/// f64, (exponent bits + 1 << 20) reaches bit 31 exactly when the exponent is all ones
/// (inf or NaN); 32-bit lanes vectorize on baseline x86-64.
#[inline]
pub(super) fn all_finite<M: Model>(model: &M) -> Result<(), String> {
    const EXPONENT: u32 = 0x7FF0_0000;
    let values = model.values();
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

/// How an FMI 3.0 Co-Simulation step ended (the out-arguments of fmi3DoStep, section
/// 4.2.1; eventHandlingNeeded is always false: no events).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepEnd {
    pub terminate_simulation: bool,
    pub early_return: bool,
    pub last_successful_time: f64,
}

pub struct Instance<M> {
    core: Core<M>,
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
    /// value references of the event indicators
    indicators: Box<[u32]>,
    /// the FMU states handed out and not yet freed: dropped with the instance
    saved: Saved<M>,
}

/// For each value reference, the number of Real variables from it on without a gap.
fn real_runs(variables: &[Variable]) -> Box<[u32]> {
    let mut runs = vec![0u32; variables.len()];
    for i in (0..variables.len()).rev() {
        if variables[i].is_real() {
            runs[i] = 1 + runs.get(i + 1).copied().unwrap_or(0);
        }
    }
    runs.into_boxed_slice()
}

/// How many of `vrs` from the first on are consecutive (first, first + 1, ...), at most
/// `max`: eight at a time by a branch-free test, then one by one in the eight with the gap.
fn run_length(vrs: &[u32], max: usize) -> usize {
    let Some(&first) = vrs.first() else { return 0 };
    let vrs = &vrs[..max.min(vrs.len())];
    let offset = |at: usize, i: usize| first.wrapping_add((at + i) as u32);
    let mut at = 0;
    for chunk in vrs.chunks_exact(8) {
        let gaps = (0..8).fold(0, |acc, i| acc | (chunk[i] ^ offset(at, i)));
        if gaps != 0 {
            break;
        }
        at += 8;
    }
    let rest = &vrs[at..];
    at + rest.iter().enumerate().position(|(i, vr)| *vr != offset(at, i)).unwrap_or(rest.len())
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
        let want = M::INFO.guid;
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
            core: Core::fresh(interface, standard),
            event_mode_used: false,
            early_return_allowed: false,
            log,
            categories: if logging_on { ALL_CATEGORIES } else { 0 },
            real_runs: real_runs(M::VARIABLES),
            derivatives: states.iter().map(|(_, d)| *d).collect(),
            indicators: event_indicators(M::VARIABLES).into_boxed_slice(),
            saved: Saved::default(),
        })
    }

    pub fn state(&self) -> State {
        self.core.state
    }

    pub fn interface(&self) -> Interface {
        self.core.interface
    }

    pub fn standard(&self) -> Standard {
        self.core.standard
    }

    /// Maps a result to fmi2Status, logs its message and moves to the error or fatal state.
    #[inline]
    pub fn finish(&mut self, func: Func, result: Result<(), Fault>) -> Status {
        match result {
            Ok(()) => Status::Ok,
            Err(fault) => self.fail(func, fault),
        }
    }

    #[cold]
    #[inline(never)]
    fn fail(&mut self, func: Func, fault: Fault) -> Status {
        let status = fault.status();
        let (Fault::Warning(msg)
        | Fault::Refused(msg)
        | Fault::Discard(msg)
        | Fault::Error(msg)
        | Fault::Fatal(msg)) = &fault;
        self.log(status, &format!("{}: {msg}", func.name(self.core.standard)));
        let fmi3 = self.core.standard == Standard::Fmi3;
        match fault {
            _ if self.core.state == State::Fatal => {}
            Fault::Fatal(_) => self.core.state = State::Fatal,
            // FMI 3.0 section 2.3.1: any fmi3Error enters Terminated; its getters then show
            // the values as they are, for debugging
            Fault::Error(_) | Fault::Refused(_) if fmi3 => {
                self.core.state = State::Terminated;
                self.core.dirty = false;
            }
            Fault::Error(_) => self.core.state = State::Error,
            _ => {}
        }
        status
    }

    /// A panic caught at the C boundary: the instance can only be freed now.
    pub fn panicked(&mut self, func: Func, what: &str) -> Status {
        self.core.state = State::Fatal;
        let name = func.name(self.core.standard);
        let msg = format!("{name}: internal error (panic: {what}); the instance is unusable");
        self.log(Status::Fatal, &msg);
        Status::Fatal
    }

    /// FMI 2.0 logs errors always; FMI 3.0 only in the enabled categories (loggingOn false:
    /// no call at all, section 2.3.1).
    fn log(&self, status: Status, msg: &str) {
        let category = match status {
            Status::Ok => EVENTS,
            s => s as usize - 1,
        };
        let always = status >= Status::Error && self.core.standard == Standard::Fmi2;
        if always || self.categories & (1 << category) != 0 {
            self.log.emit(status, LOG_CATEGORIES[category].0, msg);
        }
    }

    fn event(&self, msg: impl FnOnce() -> String) {
        if self.categories & (1 << EVENTS) != 0 {
            self.log.emit(Status::Ok, LOG_CATEGORIES[EVENTS].0, &msg());
        }
    }

    /// Refuses a call of the other interface, or one the current state does not allow
    /// (sections 3.2.3 and 4.2.4). A function the instance's standard lacks (the other
    /// standard's export called on this handle: one library, one handle table) has no state
    /// in its mask, so it is refused too.
    /// Inlined, so that the masks of a call site's function fold to constants; the refusal
    /// is out of line.
    #[inline(always)]
    pub fn require(&self, func: Func) -> Result<(), Fault> {
        let standard = self.core.standard;
        let other_interface = func.interface(standard).is_some_and(|i| i != self.core.interface);
        if !other_interface && func.allows(standard, self.core.state) {
            Ok(())
        } else {
            self.refusal(func)
        }
    }

    /// Why [`Instance::require`] refused `func`.
    #[cold]
    #[inline(never)]
    fn refusal(&self, func: Func) -> Result<(), Fault> {
        let standard = self.core.standard;
        if let Some(wanted) = func.interface(standard).filter(|i| *i != self.core.interface) {
            Err(refused(format!(
                "a {wanted:?} function, but this instance was instantiated for {:?}",
                self.core.interface
            )))
        } else if !func.exists_in(standard) {
            Err(refused(format!(
                "not a function of {standard:?}, through which this instance was made"
            )))
        } else {
            Err(refused(format!(
                "not allowed in state {} (illegal call sequence)",
                self.core.state.name(standard)
            )))
        }
    }

    /// Brings derived values up to date after a Set; in the error state getters show the
    /// values as they are, for debugging, and in Instantiated (FMI 3.0) the start values.
    /// A model that cannot be evaluated at the states a solver tries in continuous-time
    /// mode gives fmi2Discard (the solver may try others).
    fn refresh(&mut self) -> Result<(), Fault> {
        if self.core.dirty && !matches!(self.core.state, State::Error | State::Instantiated) {
            self.core.update().map_err(|e| match self.core.state {
                State::ContinuousTimeMode => Fault::Discard(e),
                _ => Fault::Error(e),
            })?;
            self.core.dirty = false;
        }
        Ok(())
    }

    pub fn set_debug_logging(
        &mut self,
        on: bool,
        categories: &[Option<&str>],
    ) -> Result<(), Fault> {
        self.require(Func::SetDebugLogging)?;
        let mut bits = 0u8;
        for c in categories {
            let name = c.ok_or_else(|| refused("a category name is NULL".into()))?;
            let i = LOG_CATEGORIES.iter().position(|(n, _)| *n == name).ok_or_else(|| {
                let known: Vec<&str> = LOG_CATEGORIES.iter().map(|c| c.0).collect();
                refused(format!("unknown log category {name:?}; known: {}", known.join(", ")))
            })?;
            bits |= 1 << i;
        }
        if categories.is_empty() {
            bits = ALL_CATEGORIES;
        }
        if on {
            self.categories |= bits;
        } else {
            self.categories &= !bits;
        }
        Ok(())
    }

    /// fmi2SetupExperiment (section 2.1.6): a defined tolerance is what [`Model::step`]
    /// works to, instead of the default experiment's.
    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<(), Fault> {
        self.require(Func::SetupExperiment)?;
        self.experiment(tolerance, start, stop)
    }

    /// The experiment's tolerance, start and stop (fmi2SetupExperiment; the arguments of
    /// fmi3EnterInitializationMode).
    fn experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<(), Fault> {
        if let Some(tol) = tolerance {
            if !(tol.is_finite() && tol > 0.0) {
                return Err(refused(format!("tolerance = {tol} must be finite and > 0")));
            }
        }
        if !start.is_finite() {
            return Err(refused(format!("startTime = {start} must be finite")));
        }
        if let Some(stop) = stop {
            if stop.is_nan() || stop < start {
                return Err(refused(format!(
                    "stopTime = {stop} must not be before startTime = {start}"
                )));
            }
        }
        self.core.time = start;
        self.core.stop_time = stop;
        self.core.tolerance = tolerance;
        Ok(())
    }

    /// fmi3EnterInitializationMode (FMI 3.0 section 2.3.2): the experiment, then
    /// Initialization Mode.
    pub fn enter_initialization_mode_with(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<(), Fault> {
        self.require(Func::EnterInitializationMode)?;
        self.experiment(tolerance, start, stop)?;
        self.enter_initialization_mode()
    }

    pub fn enter_initialization_mode(&mut self) -> Result<(), Fault> {
        self.require(Func::EnterInitializationMode)?;
        self.core.state = State::InitializationMode;
        self.event(|| format!("initialization mode at t = {}", self.core.time));
        Ok(())
    }

    pub fn exit_initialization_mode(&mut self) -> Result<(), Fault> {
        self.require(Func::ExitInitializationMode)?;
        self.core.dirty = true;
        self.refresh()?;
        self.core.state = match self.core.interface {
            Interface::CoSimulation if self.event_mode_used => State::EventMode,
            Interface::CoSimulation => State::StepComplete,
            Interface::ModelExchange => State::EventMode,
        };
        self.core.initialized = true;
        self.event(|| "initialization done".into());
        Ok(())
    }

    pub fn terminate(&mut self) -> Result<(), Fault> {
        self.require(Func::Terminate)?;
        self.core.state = State::Terminated;
        self.event(|| format!("terminated at t = {}", self.core.time));
        Ok(())
    }

    /// fmi2Reset: every start value again, back to the instantiated state.
    pub fn reset(&mut self) -> Result<(), Fault> {
        self.require(Func::Reset)?;
        self.core = Core::fresh(self.core.interface, self.core.standard);
        self.event(|| "reset to start values".into());
        Ok(())
    }

    /// The independent variable's value reference under FMI 3.0 (section 2.4.7.4: `time`,
    /// after the model's variables); FMI 2.0 has none.
    pub const TIME: u32 = M::VARIABLES.len() as u32;

    #[cold]
    fn variable(&self, vr: u32, type_name: &str) -> Result<&'static Variable, Fault> {
        match M::VARIABLES.get(vr as usize) {
            Some(v) if v.type_name() == type_name => Ok(v),
            Some(v) => Err(refused(format!(
                "value reference {vr} is {} {}, not {type_name}",
                v.type_name(),
                v.name
            ))),
            None if vr == Self::TIME && self.core.standard == Standard::Fmi3 => {
                Err(refused(format!(
                    "value reference {vr} is time, the independent variable: Float64, read only"
                )))
            }
            None => Err(refused(format!("unknown value reference {vr}"))),
        }
    }

    /// A value reference that starts no run of Real variables: under FMI 3.0 `time`, else
    /// refused with the reason.
    #[cold]
    #[inline(never)]
    fn not_a_real_run(&self, vr: u32) -> Result<f64, Fault> {
        if vr == Self::TIME && self.core.standard == Standard::Fmi3 {
            return Ok(self.core.time);
        }
        self.variable(vr, "Real").map(|_| 0.0)
    }

    /// fmi2GetReal: array reads, after the model brought derived values up to date. Each
    /// run of consecutive Real value references (as importers ask for the outputs) is one
    /// copy.
    pub fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), Fault> {
        self.require(Func::GetReal)?;
        self.refresh()?;
        let store = self.core.model.values();
        let n = vrs.len().min(values.len());
        let (mut vrs, mut values) = (&vrs[..n], &mut values[..n]);
        while let Some(&first) = vrs.first() {
            let start = first as usize;
            let run = self.real_runs.get(start).copied().unwrap_or(0) as usize;
            let mut len = run_length(vrs, run);
            match store.get(start..start + len) {
                Some(src) if len > 0 => values[..len].copy_from_slice(src),
                _ => (values[0], len) = (self.not_a_real_run(first)?, 1),
            }
            vrs = &vrs[len..];
            values = &mut values[len..];
        }
        Ok(())
    }

    pub fn get_integer(&mut self, vrs: &[u32], values: &mut [i32]) -> Result<(), Fault> {
        self.get_stored(Func::GetInteger, "Integer", vrs, values, |x| x as i32)
    }

    /// fmi2GetBoolean and fmi3GetBoolean: true (1) or false (0), as C's int (FMI 2.0) or
    /// bool (FMI 3.0, one byte).
    pub fn get_boolean<B: From<bool>>(
        &mut self,
        vrs: &[u32],
        values: &mut [B],
    ) -> Result<(), Fault> {
        self.get_stored(Func::GetBoolean, "Boolean", vrs, values, |x| B::from(x != 0.0))
    }

    /// An Integer or Boolean Get: each value of `type_name`, as `read` turns it into C's type.
    fn get_stored<T>(
        &mut self,
        func: Func,
        type_name: &str,
        vrs: &[u32],
        values: &mut [T],
        read: fn(f64) -> T,
    ) -> Result<(), Fault> {
        self.require(func)?;
        self.refresh()?;
        for (vr, out) in vrs.iter().zip(values.iter_mut()) {
            self.variable(*vr, type_name)?;
            *out = read(self.core.model.values()[*vr as usize]);
        }
        Ok(())
    }

    /// Get/Set of a type this model has no variables of.
    pub fn no_variables_of_type(
        &self,
        func: Func,
        type_name: &str,
        vrs: &[u32],
    ) -> Result<(), Fault> {
        self.require(func)?;
        match vrs.first() {
            Some(vr) => self.variable(*vr, type_name).map(|_| ()),
            None => Ok(()),
        }
    }

    /// Checks that `vr` names a variable of `type_name` settable now and `x` obeys its rule.
    fn check_set(&self, vr: u32, type_name: &str, x: f64) -> Result<&'static Variable, Fault> {
        let v = self.variable(vr, type_name)?;
        if !v.settable_in(self.core.state) {
            return Err(refused(format!(
                "{} ({:?}, {:?}) cannot be set in state {}",
                v.name,
                v.causality,
                v.variability,
                self.core.state.name(self.core.standard)
            )));
        }
        v.check_value(x).map_err(refused)?;
        Ok(v)
    }

    /// Stores checked values. While stepping, a tunable parameter the model refuses is
    /// rolled back with the others of the call, and the call refused.
    fn store(&mut self, pairs: impl Iterator<Item = (u32, f64)>, tunes: bool) -> Result<(), Fault> {
        let before = (tunes && self.core.initialized).then(|| self.core.model.clone());
        let store = self.core.model.values_mut();
        for (vr, x) in pairs {
            store[vr as usize] = x;
            self.core.dirty = true;
        }
        if let Some(before) = before {
            if let Err(rule) = self.core.update() {
                self.core.model = before;
                return Err(refused(format!("{rule}; the values were not applied")));
            }
            self.core.dirty = false;
        }
        Ok(())
    }

    /// fmi2SetReal: all values are checked before any is stored.
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), Fault> {
        self.require(Func::SetReal)?;
        let mut tunes = false;
        for (vr, x) in vrs.iter().zip(values) {
            tunes |= self.check_set(*vr, "Real", *x)?.causality == Causality::Parameter;
        }
        self.store(vrs.iter().copied().zip(values.iter().copied()), tunes)
    }

    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), Fault> {
        self.set_stored(Func::SetInteger, "Integer", vrs, values, f64::from)
    }

    /// fmi2SetBoolean and fmi3SetBoolean: any nonzero value is true, as in C (an FMI 3.0
    /// bool is read as its byte, so a forged one is no undefined behaviour).
    pub fn set_boolean<B: Copy + Into<i32>>(
        &mut self,
        vrs: &[u32],
        values: &[B],
    ) -> Result<(), Fault> {
        self.set_stored(Func::SetBoolean, "Boolean", vrs, values, |b| {
            if b.into() != 0 {
                1.0
            } else {
                0.0
            }
        })
    }

    /// An Integer or Boolean Set: all values checked, as `stored` turns them into the value
    /// array's f64, before any is stored.
    fn set_stored<T: Copy>(
        &mut self,
        func: Func,
        type_name: &str,
        vrs: &[u32],
        values: &[T],
        stored: fn(T) -> f64,
    ) -> Result<(), Fault> {
        self.require(func)?;
        let mut tunes = false;
        for (vr, x) in vrs.iter().zip(values) {
            tunes |= self.check_set(*vr, type_name, stored(*x))?.causality == Causality::Parameter;
        }
        self.store(vrs.iter().copied().zip(values.iter().map(|x| stored(*x))), tunes)
    }

    /// fmi2DoStep (FMI 2.0 section 4.2.2): a step that ends short is fmi2Discard, its state
    /// valid at fmi2LastSuccessfulTime.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), Fault> {
        self.require(Func::DoStep)?;
        let Some(failure) = self.advance(t, h)? else { return Ok(()) };
        self.core.state = State::StepFailed;
        self.core.wants_to_terminate = !failure.retry;
        Err(Fault::Discard(format!(
            "{}; the state at t = {} is valid (fmi2LastSuccessfulTime)",
            failure.message, self.core.time
        )))
    }

    /// fmi3DoStep (FMI 3.0 section 4.2.1), its out-arguments in `end` (written also when it
    /// warns). fmi3Discard means the FMU is as before the call, so a step that ends short
    /// is: an end of the model's domain, terminateSimulation with the time reached (and
    /// earlyReturn when allowed); a step shorter ones would pass, fmi3Discard if nothing
    /// moved, else an early return when allowed, else fmi3Error (the FMU is not where the
    /// importer thinks). This FMU has no events: eventHandlingNeeded stays false.
    pub fn do_step_fmi3(&mut self, t: f64, h: f64, end: &mut StepEnd) -> Result<(), Fault> {
        self.require(Func::DoStep3)?;
        let failure = self.advance(t, h)?;
        let reached = self.core.time;
        *end = StepEnd { last_successful_time: reached, ..StepEnd::default() };
        let Some(f) = failure else { return Ok(()) };
        if f.retry && f.advanced == 0.0 {
            return Err(Fault::Discard(format!(
                "{}; the FMU is still at t = {reached}",
                f.message
            )));
        }
        if f.retry && !self.early_return_allowed {
            return Err(Fault::Error(format!(
                "{}; the step stopped at t = {reached}, and earlyReturnAllowed is false: \
                 restore an FMU state (fmi3SetFMUState) or reset",
                f.message
            )));
        }
        end.terminate_simulation = !f.retry;
        end.early_return = self.early_return_allowed && reached < t + h;
        self.core.wants_to_terminate = !f.retry;
        let what = if f.retry { "returned early" } else { "terminateSimulation" };
        Err(Fault::Warning(format!("{}; {what} at t = {reached} (lastSuccessfulTime)", f.message)))
    }

    /// The checks and the model's step of fmi2DoStep and fmi3DoStep: `Some` failure when
    /// the step ended short, the instance's time then where the model's state is valid.
    #[inline(always)]
    fn advance(&mut self, t: f64, h: f64) -> Result<Option<StepFailure>, Fault> {
        if !(h.is_finite() && h > 0.0) {
            return Err(refused(format!("communicationStepSize = {h} must be finite and > 0")));
        }
        // importers accumulate t += h: compare relative to the step, not with ==
        let tol = 1e-6 * h + 8.0 * f64::EPSILON * t.abs();
        let offset = (t - self.core.time).abs();
        if offset.is_nan() || offset > tol {
            return Err(refused(format!(
                "currentCommunicationPoint = {t} but the FMU is at t = {}",
                self.core.time
            )));
        }
        if let Some(stop) = self.core.stop_time {
            if t + h > stop + tol {
                return Err(refused(format!(
                    "a step from {t} by {h} passes the stop time {stop} of the experiment"
                )));
            }
        }
        self.refresh()?;
        let tolerance = self.core.tolerance.unwrap_or(M::INFO.default_experiment.tolerance);
        let result = self.core.model.step(h, tolerance);
        if let Err(e) = all_finite(&self.core.model) {
            // a model bug: its claim of a valid state is false, nothing can be trusted
            return Err(Fault::Error(format!("{e} after a step from t = {t}")));
        }
        match result {
            Ok(()) => {
                self.core.time = t + h;
                Ok(None)
            }
            Err(failure) => {
                self.core.time = t + failure.advanced;
                Ok(Some(failure))
            }
        }
    }

    /// fmi2GetStatus and friends: only the kinds this FMU can answer (section 4.2.3).
    pub fn status_kind_unavailable(&self, func: Func, kind: i32) -> Result<(), Fault> {
        self.require(func)?;
        let why = match kind {
            DO_STEP_STATUS | PENDING_STATUS => "fmi2DoStep never returns fmi2Pending here",
            LAST_SUCCESSFUL_TIME => "fmi2LastSuccessfulTime is a Real status",
            TERMINATED => "fmi2Terminated is a Boolean status",
            _ => "unknown fmi2StatusKind",
        };
        Err(Fault::Discard(format!("status kind {kind} not available: {why}")))
    }

    pub fn real_status(&self, kind: i32) -> Result<f64, Fault> {
        match kind {
            LAST_SUCCESSFUL_TIME => self.require(Func::GetRealStatus).map(|_| self.core.time),
            k => self.status_kind_unavailable(Func::GetRealStatus, k).map(|_| 0.0),
        }
    }

    pub fn boolean_status(&self, kind: i32) -> Result<bool, Fault> {
        match kind {
            TERMINATED => {
                self.require(Func::GetBooleanStatus).map(|_| self.core.wants_to_terminate)
            }
            k => self.status_kind_unavailable(Func::GetBooleanStatus, k).map(|_| false),
        }
    }

    /// How many FMU states this instance holds (handed out and not freed).
    pub fn saved_states(&self) -> usize {
        self.saved.len()
    }

    /// Stores `core` in the state `into` names (a live state of this instance), or under a
    /// new handle (section 2.1.8: a non-NULL *FMUstate is overwritten).
    fn keep(&mut self, core: Core<M>, into: Option<Handle>) -> Result<Handle, Fault> {
        match into {
            Some(h) => {
                *self.saved.get_mut(h).map_err(refused)? = core;
                Ok(h)
            }
            None => self.saved.insert(core).map_err(refused),
        }
    }

    /// fmi2GetFMUstate: a copy of everything but the logger.
    pub fn get_fmu_state(&mut self, into: Option<Handle>) -> Result<Handle, Fault> {
        self.require(Func::GetFMUstate)?;
        let handle = self.keep(self.core.clone(), into)?;
        self.event(|| format!("FMU state saved at t = {}", self.core.time));
        Ok(handle)
    }

    /// fmi2SetFMUstate: also leaves the error state (section 2.1.3).
    pub fn set_fmu_state(&mut self, handle: Handle) -> Result<(), Fault> {
        self.require(Func::SetFMUstate)?;
        let saved = self.saved.get(handle).map_err(refused)?;
        if saved.interface != self.core.interface {
            return Err(refused(format!(
                "the FMU state was taken from a {:?} instance, this one is {:?}",
                saved.interface, self.core.interface
            )));
        }
        if saved.standard != self.core.standard {
            return Err(refused(format!(
                "the FMU state was taken through {:?}, this instance is {:?}",
                saved.standard, self.core.standard
            )));
        }
        self.core = saved.clone();
        self.event(|| format!("FMU state restored to t = {}", self.core.time));
        Ok(())
    }

    /// fmi2FreeFMUstate.
    pub fn free_fmu_state(&mut self, handle: Handle) -> Result<(), Fault> {
        self.require(Func::FreeFMUstate)?;
        self.saved.remove(handle).map(drop).map_err(refused)
    }

    /// fmi2SerializedFMUstateSize.
    pub fn serialized_size(&self, handle: Handle) -> Result<usize, Fault> {
        self.require(Func::SerializedFMUstateSize)?;
        Ok(self.saved.get(handle).map_err(refused)?.to_bytes().len())
    }

    /// fmi2SerializeFMUstate into a buffer of at least the serialized size.
    pub fn serialize(&self, handle: Handle, out: &mut [u8]) -> Result<(), Fault> {
        self.require(Func::SerializeFMUstate)?;
        let bytes = self.saved.get(handle).map_err(refused)?.to_bytes();
        if out.len() < bytes.len() {
            let msg = format!("buffer of {} bytes, the state needs {}", out.len(), bytes.len());
            return Err(refused(msg));
        }
        out[..bytes.len()].copy_from_slice(&bytes);
        Ok(())
    }

    /// fmi2DeSerializeFMUstate: refuses truncated, corrupted, foreign or invalid buffers
    /// (the values obey the rules of fmi2SetReal and initialization, see
    /// [`Core::from_bytes`]).
    pub fn deserialize(&mut self, bytes: &[u8], into: Option<Handle>) -> Result<Handle, Fault> {
        self.require(Func::DeSerializeFMUstate)?;
        let core = Core::from_bytes(bytes).map_err(refused)?;
        if core.standard != self.core.standard {
            return Err(refused(format!(
                "the state was serialized through {:?}, this instance is {:?}",
                core.standard, self.core.standard
            )));
        }
        self.keep(core, into)
    }

    /// fmi2EnterEventMode and fmi3EnterEventMode (FMI 3.0 Co-Simulation: only with
    /// eventModeUsed, section 4.2.1).
    pub fn enter_event_mode(&mut self) -> Result<(), Fault> {
        self.require(Func::EnterEventMode)?;
        if self.core.interface == Interface::CoSimulation && !self.event_mode_used {
            return Err(refused("eventModeUsed was false at instantiation".into()));
        }
        self.core.state = State::EventMode;
        Ok(())
    }

    /// fmi3EnterStepMode: from Event Mode to Step Mode (FMI 3.0 section 2.3.5).
    pub fn enter_step_mode(&mut self) -> Result<(), Fault> {
        self.require(Func::EnterStepMode)?;
        self.core.state = State::StepComplete;
        Ok(())
    }

    /// fmi3GetNumberOfContinuousStates (FMI 3.0 section 2.3.2).
    pub fn number_of_continuous_states(&self) -> Result<usize, Fault> {
        self.require(Func::GetNumberOfContinuousStates)?;
        Ok(self.derivatives.len())
    }

    /// fmi3GetNumberOfEventIndicators (FMI 3.0 section 2.3.2).
    pub fn number_of_event_indicators(&self) -> Result<usize, Fault> {
        self.require(Func::GetNumberOfEventIndicators)?;
        Ok(self.indicators.len())
    }

    /// fmi2NewDiscreteStates: this glue's models have no discrete states, so the only event
    /// is an indicator that reached 0, the edge of the model's domain: the simulation ends
    /// there (terminateSimulation, with a warning naming the indicator).
    pub fn new_discrete_states(&mut self, info: &mut EventInfo) -> Result<(), Fault> {
        self.require(Func::NewDiscreteStates)?;
        self.refresh()?;
        *info = EventInfo::default();
        let values = self.core.model.values();
        let ended = self.indicators.iter().find(|vr| values[**vr as usize] <= 0.0);
        if let Some(vr) = ended {
            let v = &M::VARIABLES[*vr as usize];
            let z = values[*vr as usize];
            info.terminate_simulation = true;
            self.core.wants_to_terminate = true;
            return Err(Fault::Warning(format!(
                "terminateSimulation at t = {}: {} = {z:.3e} <= 0 ({})",
                self.core.time, v.name, v.description
            )));
        }
        self.core.model.accept();
        self.core.dirty = true;
        Ok(())
    }

    /// fmi2EnterContinuousTimeMode.
    pub fn enter_continuous_time_mode(&mut self) -> Result<(), Fault> {
        self.require(Func::EnterContinuousTimeMode)?;
        self.core.state = State::ContinuousTimeMode;
        Ok(())
    }

    /// fmi2CompletedIntegratorStep: the model accepts the state; no step events, no
    /// request to terminate.
    pub fn completed_integrator_step(&mut self) -> Result<(bool, bool), Fault> {
        self.require(Func::CompletedIntegratorStep)?;
        if M::NEEDS_COMPLETED_INTEGRATOR_STEP {
            self.refresh()?;
            self.core.model.accept();
            self.core.dirty = true;
        }
        Ok((false, false))
    }

    /// fmi2SetTime. The models are autonomous: time is kept for the messages and the
    /// FMU state.
    pub fn set_time(&mut self, t: f64) -> Result<(), Fault> {
        self.require(Func::SetTime)?;
        if !t.is_finite() {
            return Err(refused(format!("time = {t} must be finite")));
        }
        self.core.time = t;
        Ok(())
    }

    fn check_nx(&self, n: usize) -> Result<(), Fault> {
        let nx = self.derivatives.len();
        if n == nx {
            Ok(())
        } else {
            Err(refused(format!("nx = {n}, this FMU has {nx} continuous states")))
        }
    }

    /// fmi2SetContinuousStates: all finite and exactly nx of them, else nothing changes.
    /// The model's memory beyond the state vector is kept.
    pub fn set_continuous_states(&mut self, x: &[f64]) -> Result<(), Fault> {
        self.require(Func::SetContinuousStates)?;
        self.check_nx(x.len())?;
        if let Some(k) = x.iter().position(|v| !v.is_finite()) {
            return Err(refused(format!("x[{k}] = {} is not a finite number", x[k])));
        }
        self.core.model.set_continuous_state(x).map_err(refused)?;
        self.core.dirty = true;
        Ok(())
    }

    /// fmi2GetContinuousStates: the first nx values of the model's state.
    pub fn get_continuous_states(&mut self, x: &mut [f64]) -> Result<(), Fault> {
        self.require(Func::GetContinuousStates)?;
        self.check_nx(x.len())?;
        self.refresh()?;
        let state = self.core.model.continuous_state();
        let head = state.get(..x.len()).ok_or_else(|| {
            Fault::Fatal(format!("the model has {} state values, fewer than nx", state.len()))
        })?;
        x.copy_from_slice(head);
        Ok(())
    }

    /// fmi2GetDerivatives: the derivative variables, in state order.
    pub fn get_derivatives(&mut self, dx: &mut [f64]) -> Result<(), Fault> {
        self.require(Func::GetDerivatives)?;
        self.check_nx(dx.len())?;
        self.refresh()?;
        let values = self.core.model.values();
        for (out, vr) in dx.iter_mut().zip(&self.derivatives) {
            *out = values[*vr as usize];
        }
        Ok(())
    }

    /// fmi2GetEventIndicators.
    pub fn get_event_indicators(&mut self, z: &mut [f64]) -> Result<(), Fault> {
        self.require(Func::GetEventIndicators)?;
        let nz = self.indicators.len();
        if z.len() != nz {
            return Err(refused(format!("ni = {}, this FMU has {nz} event indicators", z.len())));
        }
        self.refresh()?;
        let values = self.core.model.values();
        for (out, vr) in z.iter_mut().zip(&self.indicators) {
            *out = values[*vr as usize];
        }
        Ok(())
    }

    /// fmi2GetNominalsOfContinuousStates: 1.0 each (section 3.2.2: "1.0 when unknown").
    pub fn get_nominals(&self, nominals: &mut [f64]) -> Result<(), Fault> {
        self.require(Func::GetNominalsOfContinuousStates)?;
        self.check_nx(nominals.len())?;
        nominals.fill(1.0);
        Ok(())
    }

    /// A function whose capability flag is false.
    pub fn unsupported(&self, func: Func, why: &str) -> Result<(), Fault> {
        self.require(func)?;
        Err(refused(format!("not supported: {why}")))
    }
}

#[cfg(test)]
mod tests {
    use super::run_length;

    /// The run ends at the first gap wherever it is (in a chunk of eight or the rest), and
    /// at `max`.
    #[test]
    fn run_length_ends_at_the_first_gap_or_at_max() {
        assert_eq!(run_length(&[], 5), 0);
        for len in 1..20usize {
            for gap in 1..=len {
                let mut vrs: Vec<u32> = (5..5 + len as u32).collect();
                if gap < len {
                    vrs[gap] += 7;
                }
                assert_eq!(run_length(&vrs, usize::MAX), gap, "len {len}, gap at {gap}");
                assert_eq!(run_length(&vrs, 3), gap.min(3), "len {len}, gap at {gap}");
            }
        }
        // wrapping arithmetic, no overflow panic (in use max is a run within the table)
        assert_eq!(run_length(&[u32::MAX, 0, 1], 3), 3);
    }
}
