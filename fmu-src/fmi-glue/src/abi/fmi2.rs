//! The FMI 2.0 functions of its own C types (section 2.1): instantiation with
//! fmi2CallbackFunctions, the Get/Set of Real, Integer and Boolean, the step and its status,
//! and fmi2EventInfo.

use std::ffi::{c_char, c_int, c_void};
use std::panic::{catch_unwind, AssertUnwindSafe};

use super::common::{SafeGet, SafeSet};
use super::instances::{call, register, Component, Live};
use super::logger::{LogSink, LoggerFn};
use super::pointers::{array, array_mut, c_string, null, out_arg, str_arg, str_elements};
use crate::instance;
use crate::state::{Func, Standard};
use crate::status::Fault;
use crate::{Instance, Model};

/// fmi2CallbackFunctions.
#[repr(C)]
pub struct CallbackFunctions {
    pub logger: Option<LoggerFn>,
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    pub step_finished: Option<unsafe extern "C" fn(*mut c_void, c_int)>,
    pub component_environment: *mut c_void,
}

/// fmi2EventInfo: five fmi2Boolean (C int), then fmi2Real (section 3.2.2).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct EventInfo {
    pub new_discrete_states_needed: c_int,
    pub terminate_simulation: c_int,
    pub nominals_of_continuous_states_changed: c_int,
    pub values_of_continuous_states_changed: c_int,
    pub next_event_time_defined: c_int,
    pub next_event_time: f64,
}

impl From<instance::EventInfo> for EventInfo {
    fn from(e: instance::EventInfo) -> Self {
        EventInfo {
            new_discrete_states_needed: e.new_discrete_states_needed as c_int,
            terminate_simulation: e.terminate_simulation as c_int,
            nominals_of_continuous_states_changed: e.nominals_of_continuous_states_changed as c_int,
            values_of_continuous_states_changed: e.values_of_continuous_states_changed as c_int,
            next_event_time_defined: e.next_event_time.is_some() as c_int,
            next_event_time: e.next_event_time.unwrap_or(0.0),
        }
    }
}

pub unsafe fn instantiate<M: Model>(
    name: *const c_char,
    fmu_type: c_int,
    guid: *const c_char,
    resources: *const c_char,
    callbacks: *const CallbackFunctions,
    logging_on: c_int,
) -> Component {
    let guid_ptr_is_null = guid.is_null();
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: NULL (refused) or the importer's callbacks (the function's contract)
        let cb = unsafe { callbacks.as_ref() }?;
        // SAFETY: instanceName is NULL or NUL-terminated (fmi2 instantiate's contract)
        let instance_name = unsafe { str_arg(name) };
        let log = LogSink::Fmi2 {
            logger: cb.logger,
            env: cb.component_environment,
            name: c_string(instance_name.unwrap_or("?")),
        };
        // SAFETY: fmuGUID is NULL or NUL-terminated (fmi2 instantiate's contract)
        let guid = unsafe { str_arg(guid) };
        let guid = (!guid_ptr_is_null).then(|| guid.unwrap_or("<not UTF-8>"));
        // SAFETY: fmuResourceLocation is NULL or NUL-terminated (fmi2 instantiate's contract)
        let resources = unsafe { str_arg(resources) };
        let new = |log| {
            let mut inst = Instance::<M>::new(log, fmu_type, guid, logging_on != 0)?;
            inst.set_resource_location(resources);
            Ok(inst)
        };
        register::<M>(log, Standard::Fmi2, instance_name, new)
    }));
    result.ok().flatten().unwrap_or(std::ptr::null_mut())
}

pub unsafe fn set_debug_logging<M: Model>(
    c: Live,
    on: c_int,
    n: usize,
    categories: *const *const c_char,
) -> c_int {
    let f = |inst: &mut Instance<M>| {
        // SAFETY: categories[] holds n elements, or is NULL (the function's contract)
        let cats = unsafe { array(categories, n, "categories[]") }?;
        // SAFETY: each name is NULL or a NUL-terminated string (the function's contract)
        let names: Vec<Option<&str>> = cats.iter().map(|p| unsafe { str_arg(*p) }).collect();
        inst.set_debug_logging(on != 0, &names)
    };
    call::<M>(c, Func::SetDebugLogging, f)
}

/// `tolerance` and `stop` are (defined, value) pairs.
pub fn setup_experiment<M: Model>(
    c: Live,
    tolerance: (c_int, f64),
    start: f64,
    stop: (c_int, f64),
) -> c_int {
    let defined = |(flag, value): (c_int, f64)| (flag != 0).then_some(value);
    let f =
        |inst: &mut Instance<M>| inst.setup_experiment(defined(tolerance), start, defined(stop));
    call::<M>(c, Func::SetupExperiment, f)
}

/// fmi2Get{Real, Integer, Boolean}: `get` is the instance's getter of that type.
pub unsafe fn get<M: Model, T>(
    c: Live,
    func: Func,
    (vr, n): (*const u32, usize),
    v: *mut T,
    get: SafeGet<M, T>,
) -> c_int {
    let f = |inst: &mut Instance<M>| {
        // SAFETY: vr[] holds n elements or is NULL (fmi2 get's contract)
        let vr = unsafe { array(vr, n, "vr[]") }?;
        // SAFETY: value[] holds n elements of ours to write, or is NULL (the function's contract)
        let v = unsafe { array_mut(v, n, "value[]") }?;
        get(inst, vr, v)
    };
    call::<M>(c, func, f)
}

/// fmi2Set{Real, Integer, Boolean}: `set` is the instance's setter of that type.
pub unsafe fn set<M: Model, T>(
    c: Live,
    func: Func,
    (vr, n): (*const u32, usize),
    v: *const T,
    set: SafeSet<M, T>,
) -> c_int {
    let f = |inst: &mut Instance<M>| {
        // SAFETY: vr[] holds n elements or is NULL (fmi2 set's contract)
        let vr = unsafe { array(vr, n, "vr[]") }?;
        // SAFETY: value[] holds n elements, or is NULL (the function's contract)
        let v = unsafe { array(v, n, "value[]") }?;
        set(inst, vr, v)
    };
    call::<M>(c, func, f)
}

/// fmi2GetString: pointers to strings the instance keeps until the next GetString.
pub unsafe fn get_string<M: Model>(
    c: Live,
    vr: *const u32,
    n: usize,
    v: *mut *const c_char,
) -> c_int {
    let f = |inst: &mut Instance<M>| {
        // SAFETY: vr[] holds n elements or is NULL (fmi2 get_string's contract)
        let vr = unsafe { array(vr, n, "vr[]") }?;
        // SAFETY: value[] holds n elements of ours to write, or is NULL (the function's contract)
        let v = unsafe { array_mut(v, n, "value[]") }?;
        inst.get_string_pointers(vr, v)
    };
    call::<M>(c, Func::GetString, f)
}

/// fmi2SetString: the FMU copies the strings (section 2.1.7); a NULL or non-UTF-8 element
/// is refused.
pub unsafe fn set_string<M: Model>(
    c: Live,
    vr: *const u32,
    n: usize,
    v: *const *const c_char,
) -> c_int {
    let f = |inst: &mut Instance<M>| {
        // SAFETY: vr[] holds n elements or is NULL (fmi2 set_string's contract)
        let vr = unsafe { array(vr, n, "vr[]") }?;
        // SAFETY: value[] holds n elements, or is NULL (the function's contract)
        let v = unsafe { array(v, n, "value[]") }?;
        // SAFETY: each is NULL or a NUL-terminated string alive during the call (the contract)
        let strings = unsafe { str_elements(v, "value") }?;
        inst.set_string(vr, &strings)
    };
    call::<M>(c, Func::SetString, f)
}

pub fn get_status<M: Model>(c: Live, func: Func, kind: c_int, value: *mut c_void) -> c_int {
    let f = |inst: &mut Instance<M>| {
        if value.is_null() {
            return Err(null("value"));
        }
        inst.status_kind_unavailable(func, kind)
    };
    call::<M>(c, func, f)
}

pub unsafe fn get_real_status<M: Model>(c: Live, kind: c_int, value: *mut f64) -> c_int {
    let f = |inst: &mut Instance<M>| {
        // SAFETY: value is NULL or a value of ours to write (the function's contract)
        let out = unsafe { out_arg(value, "value") }?;
        *out = inst.real_status(kind)?;
        Ok(())
    };
    call::<M>(c, Func::GetRealStatus, f)
}

pub unsafe fn get_boolean_status<M: Model>(c: Live, kind: c_int, value: *mut c_int) -> c_int {
    let f = |inst: &mut Instance<M>| {
        // SAFETY: value is NULL or a value of ours to write (the function's contract)
        let out = unsafe { out_arg(value, "value") }?;
        *out = inst.boolean_status(kind)? as c_int;
        Ok(())
    };
    call::<M>(c, Func::GetBooleanStatus, f)
}

/// fmi2NewDiscreteStates: the event info is written also when the call warns (it carries
/// terminateSimulation then).
pub unsafe fn new_discrete_states<M: Model>(c: Live, info: *mut EventInfo) -> c_int {
    let f = |inst: &mut Instance<M>| {
        // SAFETY: fmi2EventInfo* is NULL or a value of ours to write (the function's contract)
        let out = unsafe { out_arg(info, "fmi2EventInfo*") }?;
        let mut e = instance::EventInfo::default();
        let r = inst.new_discrete_states(&mut e);
        if matches!(r, Ok(()) | Err(Fault::Warning(_))) {
            *out = e.into();
        }
        r
    };
    call::<M>(c, Func::NewDiscreteStates, f)
}

pub unsafe fn completed_integrator_step<M: Model>(
    c: Live,
    enter_event_mode: *mut c_int,
    terminate: *mut c_int,
) -> c_int {
    let f = |inst: &mut Instance<M>| {
        // SAFETY: enterEventMode is NULL or a value of ours to write (the function's contract)
        let event = unsafe { out_arg(enter_event_mode, "enterEventMode") }?;
        // SAFETY: terminateSimulation is NULL or ours to write (fmi2 completed_integrator_step's contract)
        let stop = unsafe { out_arg(terminate, "terminateSimulation") }?;
        let (e, t) = inst.completed_integrator_step()?;
        (*event, *stop) = (e as c_int, t as c_int);
        Ok(())
    };
    call::<M>(c, Func::CompletedIntegratorStep, f)
}
