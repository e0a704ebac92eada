//! The FMI 3.0 functions of its own C types (sections 2.2 and 2.3): instantiation, the
//! typed Get/Set with nValues, fmi3DoStep's and fmi3UpdateDiscreteStates's out-arguments.

use std::ffi::{c_char, c_int};
use std::panic::{catch_unwind, AssertUnwindSafe};

use super::fmi2;
use super::instances::{call, register, Component};
use super::logger::{LogMessageFn, LogSink};
use super::pointers::{c_string, null, slice, slice_mut, str_arg};
use crate::instance::{EventInfo, StepEnd};
use crate::state::{Func, Interface, Standard};
use crate::status::{Fault, Status};
use crate::{Instance, Model};

/// fmi3InstantiateModelExchange and fmi3InstantiateCoSimulation. `options` is
/// (eventModeUsed, earlyReturnAllowed), false for Model Exchange. The resource path, the
/// visible flag, the required intermediate variables and the intermediate update callback
/// are not used: this FMU reads no resources, shows nothing and offers no intermediate
/// update (`providesIntermediateUpdate` false).
pub unsafe fn instantiate<M: Model>(
    interface: Interface,
    name: *const c_char,
    token: *const c_char,
    logging_on: u8,
    options: (u8, u8),
    env: *mut std::ffi::c_void,
    logger: Option<LogMessageFn>,
) -> Component {
    let result = catch_unwind(AssertUnwindSafe(|| {
        let log = LogSink::Fmi3 { logger, env, logging_on: logging_on != 0 };
        let token = (!token.is_null()).then(|| str_arg(token).unwrap_or("<not UTF-8>"));
        let options = (options.0 != 0, options.1 != 0);
        let new = |log| Instance::<M>::new_fmi3(log, interface, token, logging_on != 0, options);
        register::<M>(log, Standard::Fmi3, str_arg(name), new)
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
            logger(env, Status::Error as c_int, category.as_ptr(), message.as_ptr());
        }
    }));
    std::ptr::null_mut()
}

/// `tolerance` and `stop` are (defined, value) pairs.
pub unsafe fn enter_initialization_mode<M: Model>(
    c: Component,
    tolerance: (u8, f64),
    start: f64,
    stop: (u8, f64),
) -> c_int {
    let defined = |(flag, value): (u8, f64)| (flag != 0).then_some(value);
    call::<M>(c, Func::EnterInitializationMode, |inst| {
        inst.enter_initialization_mode_with(defined(tolerance), start, defined(stop))
    })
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

/// The safe Get of a type: the value references, then the values to fill.
pub type SafeGet<M, T> = fn(&mut Instance<M>, &[u32], &mut [T]) -> Result<(), Fault>;
/// The safe Set of a type.
pub type SafeSet<M, T> = fn(&mut Instance<M>, &[u32], &[T]) -> Result<(), Fault>;

/// fmi3Get{Float64, Int32, Boolean}: `get` (which checks the state) fills the values of
/// the checked arrays.
pub unsafe fn get<M: Model, T>(
    c: Component,
    func: Func,
    (vr, nvr): (*const u32, usize),
    (v, n_values): (*mut T, usize),
    get: SafeGet<M, T>,
) -> c_int {
    call::<M>(c, func, |inst| {
        scalars(nvr, n_values)?;
        let vr = slice(vr, nvr).ok_or_else(|| null("valueReferences[]"))?;
        let v = slice_mut(v, n_values).ok_or_else(|| null("values[]"))?;
        get(inst, vr, v)
    })
}

/// fmi3Set{Float64, Int32, Boolean}.
pub unsafe fn set<M: Model, T>(
    c: Component,
    func: Func,
    (vr, nvr): (*const u32, usize),
    (v, n_values): (*const T, usize),
    set: SafeSet<M, T>,
) -> c_int {
    call::<M>(c, func, |inst| {
        scalars(nvr, n_values)?;
        let vr = slice(vr, nvr).ok_or_else(|| null("valueReferences[]"))?;
        let v = slice(v, n_values).ok_or_else(|| null("values[]"))?;
        set(inst, vr, v)
    })
}

/// Get/Set of a type this FMU has no variables of (Float32, the other integers, String,
/// Binary, Clock and the clocks' intervals and shifts): any value reference is refused,
/// none is fmi3OK. `values` is the first value array, checked like any other.
pub unsafe fn no_such_type<M: Model, T>(
    c: Component,
    func: Func,
    type_name: &'static str,
    (vr, nvr): (*const u32, usize),
    values: *const T,
) -> c_int {
    call::<M>(c, func, |inst| {
        let vr = slice(vr, nvr).ok_or_else(|| null("valueReferences[]"))?;
        slice(values, nvr).ok_or_else(|| null("values[]"))?;
        inst.no_variables_of_type(func, type_name, vr)
    })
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
pub unsafe fn do_step<M: Model>(c: Component, t: f64, h: f64, out: StepOut) -> c_int {
    call::<M>(c, Func::Fmi3DoStep, |inst| {
        let event =
            out.event_handling_needed.as_mut().ok_or_else(|| null("eventHandlingNeeded"))?;
        let stop = out.terminate_simulation.as_mut().ok_or_else(|| null("terminateSimulation"))?;
        let early = out.early_return.as_mut().ok_or_else(|| null("earlyReturn"))?;
        let last = out.last_successful_time.as_mut().ok_or_else(|| null("lastSuccessfulTime"))?;
        let mut end = StepEnd::default();
        let r = inst.do_step_fmi3(t, h, &mut end);
        if matches!(r, Ok(()) | Err(Fault::Warning(_) | Fault::Discard(_))) {
            *event = 0;
            *stop = end.terminate_simulation as u8;
            *early = end.early_return as u8;
            *last = end.last_successful_time;
        }
        r
    })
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
pub unsafe fn update_discrete_states<M: Model>(c: Component, out: DiscreteOut) -> c_int {
    call::<M>(c, Func::NewDiscreteStates, |inst| {
        let need = out.need_update.as_mut().ok_or_else(|| null("discreteStatesNeedUpdate"))?;
        let stop = out.terminate_simulation.as_mut().ok_or_else(|| null("terminateSimulation"))?;
        let nominals = out
            .nominals_changed
            .as_mut()
            .ok_or_else(|| null("nominalsOfContinuousStatesChanged"))?;
        let values =
            out.values_changed.as_mut().ok_or_else(|| null("valuesOfContinuousStatesChanged"))?;
        let defined =
            out.next_event_time_defined.as_mut().ok_or_else(|| null("nextEventTimeDefined"))?;
        let next = out.next_event_time.as_mut().ok_or_else(|| null("nextEventTime"))?;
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
    })
}

pub unsafe fn completed_integrator_step<M: Model>(
    c: Component,
    enter_event_mode: *mut u8,
    terminate: *mut u8,
) -> c_int {
    call::<M>(c, Func::CompletedIntegratorStep, |inst| {
        let event = enter_event_mode.as_mut().ok_or_else(|| null("enterEventMode"))?;
        let stop = terminate.as_mut().ok_or_else(|| null("terminateSimulation"))?;
        let (e, t) = inst.completed_integrator_step()?;
        (*event, *stop) = (e as u8, t as u8);
        Ok(())
    })
}

/// fmi3GetNumberOfContinuousStates and fmi3GetNumberOfEventIndicators (`f` checks the
/// state).
pub unsafe fn get_number<M: Model>(
    c: Component,
    func: Func,
    out: *mut usize,
    f: fn(&Instance<M>) -> Result<usize, Fault>,
) -> c_int {
    call::<M>(c, func, |inst| {
        let out = out.as_mut().ok_or_else(|| null("the output"))?;
        *out = f(inst)?;
        Ok(())
    })
}

pub unsafe fn set_debug_logging<M: Model>(
    c: Component,
    on: u8,
    n: usize,
    categories: *const *const c_char,
) -> c_int {
    fmi2::set_debug_logging::<M>(c, c_int::from(on != 0), n, categories)
}
