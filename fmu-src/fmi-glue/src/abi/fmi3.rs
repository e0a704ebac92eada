//! The FMI 3.0 functions of its own C types (sections 2.2 and 2.3): instantiation, the
//! typed Get/Set with nValues, fmi3DoStep's and fmi3UpdateDiscreteStates's out-arguments.

use std::ffi::{c_char, c_int};
use std::panic::{catch_unwind, AssertUnwindSafe};

use super::fmi2;
use super::instances::{call, register, Component, Live};
use super::logger::{LogMessageFn, LogSink};
use super::pointers::{array, array_mut, c_string, out_arg, str_arg, str_elements};
use crate::instance::{EventInfo, StepEnd};
use crate::state::{Func, Interface, Standard};
use crate::status::{Fault, Status};
use crate::{Instance, Model};

/// fmi3InstantiateModelExchange and fmi3InstantiateCoSimulation. `names` is
/// (instanceName, instantiationToken, resourcePath); `options` (eventModeUsed,
/// earlyReturnAllowed), false for Model Exchange. The visible flag, the required
/// intermediate variables and the intermediate update callback are not used: this FMU
/// shows nothing and offers no intermediate update (`providesIntermediateUpdate` false).
pub unsafe fn instantiate<M: Model>(
    interface: Interface,
    (name, token, resources): (*const c_char, *const c_char, *const c_char),
    logging_on: u8,
    options: (u8, u8),
    env: *mut std::ffi::c_void,
    logger: Option<LogMessageFn>,
) -> Component {
    let result = catch_unwind(AssertUnwindSafe(|| {
        let log = LogSink::Fmi3 { logger, env, logging_on: logging_on != 0 };
        // SAFETY: instantiationToken is NULL or NUL-terminated (fmi3 instantiate's contract)
        let token = (!token.is_null()).then(|| unsafe { str_arg(token) }.unwrap_or("<not UTF-8>"));
        let options = (options.0 != 0, options.1 != 0);
        // SAFETY: resourcePath is NULL or NUL-terminated (fmi3 instantiate's contract)
        let resources = unsafe { str_arg(resources) };
        let new = |log| {
            let mut inst =
                Instance::<M>::new_fmi3(log, interface, token, logging_on != 0, options)?;
            inst.set_resource_path(resources);
            Ok(inst)
        };
        // SAFETY: instanceName is NULL or NUL-terminated (fmi3 instantiate's contract)
        let name = unsafe { str_arg(name) };
        register::<M>(log, Standard::Fmi3, name, new)
    }));
    result.ok().flatten().unwrap_or(std::ptr::null_mut())
}

/// fmi3InstantiateScheduledExecution: this FMU has no `<ScheduledExecution>` element, so
/// it returns NULL with the reason (section 2.3.1).
pub unsafe fn instantiate_scheduled_execution(
    env: *mut std::ffi::c_void,
    logger: Option<LogMessageFn>,
) -> Component {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        if let Some(logger) = logger {
            let category = c_string("logStatusError");
            let message = c_string(
                "fmi3InstantiateScheduledExecution: this FMU offers Model Exchange and \
                 Co-Simulation, not Scheduled Execution",
            );
            // SAFETY: the importer's logger; both strings outlive the call
            unsafe { logger(env, Status::Error as c_int, category.as_ptr(), message.as_ptr()) };
        }
    }));
    std::ptr::null_mut()
}

/// `tolerance` and `stop` are (defined, value) pairs.
pub fn enter_initialization_mode<M: Model>(
    c: Live,
    tolerance: (u8, f64),
    start: f64,
    stop: (u8, f64),
) -> c_int {
    let defined = |(flag, value): (u8, f64)| (flag != 0).then_some(value);
    let f = |inst: &mut Instance<M>| {
        inst.enter_initialization_mode_with(defined(tolerance), start, defined(stop))
    };
    call::<M>(c, Func::EnterInitializationMode, f)
}

/// nValues must be nValueReferences: every variable of this FMU is a scalar (section
/// 2.2.6.2: arrays count their elements).
fn scalars(nvr: usize, n_values: usize) -> Result<(), Fault> {
    if nvr == n_values {
        Ok(())
    } else {
        Err(Fault::Refused(format!(
            "nValues = {n_values} but the {nvr} value references name {nvr} scalars"
        )))
    }
}

pub use super::common::{SafeGet, SafeSet};

/// fmi3Get{Float64, Int32, Boolean}: `get` (which checks the state) fills the values of
/// the checked arrays.
pub unsafe fn get<M: Model, T>(
    c: Live,
    func: Func,
    (vr, nvr): (*const u32, usize),
    (v, n_values): (*mut T, usize),
    get: SafeGet<M, T>,
) -> c_int {
    let f = |inst: &mut Instance<M>| {
        scalars(nvr, n_values)?;
        // SAFETY: valueReferences[] holds nvr elements or is NULL (fmi3 get's contract)
        let vr = unsafe { array(vr, nvr, "valueReferences[]") }?;
        // SAFETY: values[] holds n_values elements of ours to write, or is NULL (the function's contract)
        let v = unsafe { array_mut(v, n_values, "values[]") }?;
        get(inst, vr, v)
    };
    call::<M>(c, func, f)
}

/// fmi3Set{Float64, Int32, Boolean}.
pub unsafe fn set<M: Model, T>(
    c: Live,
    func: Func,
    (vr, nvr): (*const u32, usize),
    (v, n_values): (*const T, usize),
    set: SafeSet<M, T>,
) -> c_int {
    let f = |inst: &mut Instance<M>| {
        scalars(nvr, n_values)?;
        // SAFETY: valueReferences[] holds nvr elements or is NULL (fmi3 set's contract)
        let vr = unsafe { array(vr, nvr, "valueReferences[]") }?;
        // SAFETY: values[] holds n_values elements, or is NULL (the function's contract)
        let v = unsafe { array(v, n_values, "values[]") }?;
        set(inst, vr, v)
    };
    call::<M>(c, func, f)
}

/// fmi3SetString: the FMU copies the strings (section 2.2.6.2); a NULL or non-UTF-8 element
/// is refused.
pub unsafe fn set_string<M: Model>(
    c: Live,
    (vr, nvr): (*const u32, usize),
    (v, n_values): (*const *const c_char, usize),
) -> c_int {
    let f = |inst: &mut Instance<M>| {
        scalars(nvr, n_values)?;
        // SAFETY: valueReferences[] holds nvr elements or is NULL (fmi3 set_string's contract)
        let vr = unsafe { array(vr, nvr, "valueReferences[]") }?;
        // SAFETY: values[] holds n_values elements, or is NULL (the function's contract)
        let v = unsafe { array(v, n_values, "values[]") }?;
        // SAFETY: each is NULL or a NUL-terminated string alive during the call (the contract)
        let strings = unsafe { str_elements(v, "values") }?;
        inst.set_string(vr, &strings)
    };
    call::<M>(c, Func::SetString, f)
}

/// Get/Set of a type this FMU has no variables of (Float32, the other integers,
/// Binary, Clock and the clocks' intervals and shifts): any value reference is refused,
/// none is fmi3OK. `values` is the first value array, checked like any other.
pub unsafe fn no_such_type<M: Model, T>(
    c: Live,
    func: Func,
    type_name: &'static str,
    (vr, nvr): (*const u32, usize),
    values: *const T,
) -> c_int {
    let f = |inst: &mut Instance<M>| {
        // SAFETY: valueReferences[] holds nvr elements or is NULL (fmi3 no_such_type's contract)
        let vr = unsafe { array(vr, nvr, "valueReferences[]") }?;
        // SAFETY: values[] holds nvr elements, or is NULL (the function's contract)
        unsafe { array(values, nvr, "values[]") }?;
        inst.no_variables_of_type(func, type_name, vr)
    };
    call::<M>(c, func, f)
}

/// The out-arguments of fmi3DoStep.
pub struct StepOut {
    /// always false: this FMU has no events
    pub event_handling_needed: *mut u8,
    pub terminate_simulation: *mut u8,
    pub early_return: *mut u8,
    pub last_successful_time: *mut f64,
}

/// fmi3DoStep: the out-arguments are written whenever the status is fmi3OK, fmi3Warning
/// or fmi3Discard (for fmi3Discard, lastSuccessfulTime is the unchanged time).
pub unsafe fn do_step<M: Model>(c: Live, t: f64, h: f64, out: StepOut) -> c_int {
    let f = |inst: &mut Instance<M>| {
        // SAFETY: eventHandlingNeeded is NULL or a value of ours to write (the function's contract)
        let event = unsafe { out_arg(out.event_handling_needed, "eventHandlingNeeded") }?;
        // SAFETY: terminateSimulation is NULL or ours to write (fmi3 do_step's contract)
        let stop = unsafe { out_arg(out.terminate_simulation, "terminateSimulation") }?;
        // SAFETY: earlyReturn is NULL or a value of ours to write (the function's contract)
        let early = unsafe { out_arg(out.early_return, "earlyReturn") }?;
        // SAFETY: lastSuccessfulTime is NULL or a value of ours to write (the function's contract)
        let last = unsafe { out_arg(out.last_successful_time, "lastSuccessfulTime") }?;
        let mut end = StepEnd::default();
        let r = inst.do_step_fmi3(t, h, &mut end);
        if matches!(r, Ok(()) | Err(Fault::Warning(_) | Fault::Discard(_))) {
            *event = 0;
            *stop = end.terminate_simulation as u8;
            *early = end.early_return as u8;
            *last = end.last_successful_time;
        }
        r
    };
    call::<M>(c, Func::Fmi3DoStep, f)
}

/// The out-arguments of fmi3UpdateDiscreteStates.
pub struct DiscreteOut {
    pub need_update: *mut u8,
    pub terminate_simulation: *mut u8,
    pub nominals_changed: *mut u8,
    pub values_changed: *mut u8,
    pub next_event_time_defined: *mut u8,
    pub next_event_time: *mut f64,
}

/// fmi3UpdateDiscreteStates: the out-arguments are written also when it warns (it carries
/// terminateSimulation then).
pub unsafe fn update_discrete_states<M: Model>(c: Live, out: DiscreteOut) -> c_int {
    let f = |inst: &mut Instance<M>| {
        // SAFETY: discreteStatesNeedUpdate is NULL or a value of ours to write (the function's contract)
        let need = unsafe { out_arg(out.need_update, "discreteStatesNeedUpdate") }?;
        // SAFETY: terminateSimulation is NULL or ours to write (fmi3 update_discrete_states's contract)
        let stop = unsafe { out_arg(out.terminate_simulation, "terminateSimulation") }?;
        // SAFETY: nominalsOfContinuousStatesChanged is NULL or a value of ours to write (the function's contract)
        let nominals =
            unsafe { out_arg(out.nominals_changed, "nominalsOfContinuousStatesChanged") }?;
        // SAFETY: valuesOfContinuousStatesChanged is NULL or a value of ours to write (the function's contract)
        let values = unsafe { out_arg(out.values_changed, "valuesOfContinuousStatesChanged") }?;
        // SAFETY: nextEventTimeDefined is NULL or a value of ours to write (the function's contract)
        let defined = unsafe { out_arg(out.next_event_time_defined, "nextEventTimeDefined") }?;
        // SAFETY: nextEventTime is NULL or a value of ours to write (the function's contract)
        let next = unsafe { out_arg(out.next_event_time, "nextEventTime") }?;
        let mut e = EventInfo::default();
        let r = inst.new_discrete_states(&mut e);
        if matches!(r, Ok(()) | Err(Fault::Warning(_))) {
            *need = e.new_discrete_states_needed as u8;
            *stop = e.terminate_simulation as u8;
            *nominals = e.nominals_of_continuous_states_changed as u8;
            *values = e.values_of_continuous_states_changed as u8;
            *defined = e.next_event_time.is_some() as u8;
            *next = e.next_event_time.unwrap_or(0.0);
        }
        r
    };
    call::<M>(c, Func::NewDiscreteStates, f)
}

pub unsafe fn completed_integrator_step<M: Model>(
    c: Live,
    enter_event_mode: *mut u8,
    terminate: *mut u8,
) -> c_int {
    let f = |inst: &mut Instance<M>| {
        // SAFETY: enterEventMode is NULL or a value of ours to write (the function's contract)
        let event = unsafe { out_arg(enter_event_mode, "enterEventMode") }?;
        // SAFETY: terminateSimulation is NULL or ours to write (fmi3 completed_integrator_step's contract)
        let stop = unsafe { out_arg(terminate, "terminateSimulation") }?;
        let (e, t) = inst.completed_integrator_step()?;
        (*event, *stop) = (e as u8, t as u8);
        Ok(())
    };
    call::<M>(c, Func::CompletedIntegratorStep, f)
}

/// fmi3GetNumberOfContinuousStates and fmi3GetNumberOfEventIndicators (`f` checks the
/// state).
pub unsafe fn get_number<M: Model>(
    c: Live,
    func: Func,
    out: *mut usize,
    f: fn(&Instance<M>) -> Result<usize, Fault>,
) -> c_int {
    let f = |inst: &mut Instance<M>| {
        // SAFETY: the output is NULL or a value of ours to write (the function's contract)
        let out = unsafe { out_arg(out, "the output") }?;
        *out = f(inst)?;
        Ok(())
    };
    call::<M>(c, func, f)
}

pub unsafe fn set_debug_logging<M: Model>(
    c: Live,
    on: u8,
    n: usize,
    categories: *const *const c_char,
) -> c_int {
    // SAFETY: the same arguments, the same contract
    unsafe { fmi2::set_debug_logging::<M>(c, c_int::from(on != 0), n, categories) }
}
