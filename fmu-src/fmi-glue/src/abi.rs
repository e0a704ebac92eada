//! The C ABI of FMI 2.0 (section 2.1): with [`crate::abi3`] (FMI 3.0) the only modules with
//! `unsafe` code and raw pointers. [`export_fmi2!`](crate::export_fmi2) emits one
//! `extern "C"` trampoline per FMI function; each delegates to a function here that checks
//! its pointers, catches panics, and hands safe Rust types to [`Instance`]. The instance
//! table, the call guard and the pointer checks here serve both standards.
//!
//! # Safety
//! Every `pub unsafe fn` here has the contract of the FMI function it implements (FMI 2.0,
//! section 2.1): non-NULL arrays hold at least `n` elements, and non-NULL strings are
//! NUL-terminated. NULL is always checked. An fmi2Component and an fmi2FMUstate are handles,
//! never dereferenced: any value is safe (a freed, forged or another FMU's one is refused).
#![allow(clippy::missing_safety_doc)]

use std::cell::UnsafeCell;
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicU8, AtomicUsize, Ordering};

use super::instance::{self, Instance};
use super::state::{Func, Standard};
use super::state_store::Handle;
use super::status::{Fault, Log, Status};
use super::Model;

pub type Component = *mut c_void;
pub type RawFmuState = *mut c_void;

/// fmi2CallbackLogger: (env, instanceName, status, category, message, ...).
pub type LoggerFn =
    unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char, ...);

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

/// fmi3LogMessageCallback: (instanceEnvironment, status, category, message), FMI 3.0
/// section 2.3.1.
pub type LogMessageFn = unsafe extern "C" fn(*mut c_void, c_int, *const c_char, *const c_char);

/// The importer's logger and its environment pointer (FMI 2.0: also a copy of the
/// instance name; FMI 3.0: whether loggingOn allows any call).
#[derive(Clone)]
pub enum LogSink {
    Fmi2 { logger: Option<LoggerFn>, env: *mut c_void, name: CString },
    Fmi3 { logger: Option<LogMessageFn>, env: *mut c_void, logging_on: bool },
}

pub(crate) fn c_string(s: &str) -> CString {
    CString::new(s.replace('\0', " ")).unwrap_or_default()
}

impl Log for LogSink {
    /// Sends one message. FMI 2.0: `%` is doubled because the message is the logger's
    /// format string; FMI 3.0: `#` is doubled, its escape character (`#vr#` names a
    /// variable).
    fn emit(&self, status: Status, category: &str, message: &str) {
        let category = c_string(category);
        let status = status as c_int;
        match self {
            LogSink::Fmi2 { logger: Some(logger), env, name } => {
                let message = c_string(&message.replace('%', "%%"));
                // SAFETY: the importer promised a valid logger; every string is
                // NUL-terminated and outlives the call.
                unsafe { logger(*env, name.as_ptr(), status, category.as_ptr(), message.as_ptr()) }
            }
            LogSink::Fmi3 { logger: Some(logger), env, .. } => {
                let message = c_string(&message.replace('#', "##"));
                // SAFETY: as above
                unsafe { logger(*env, status, category.as_ptr(), message.as_ptr()) }
            }
            _ => {}
        }
    }
}

impl LogSink {
    /// For messages outside an instance's own logging (a refused overlapping call): FMI
    /// 3.0 calls no logger when loggingOn was false.
    fn emit_outside(&self, status: Status, category: &str, message: &str) {
        if !matches!(self, LogSink::Fmi3 { logging_on: false, .. }) {
            self.emit(status, category, message);
        }
    }
}

/// A borrowed C string; `None` for NULL or invalid UTF-8.
pub(crate) unsafe fn str_arg<'a>(p: *const c_char) -> Option<&'a str> {
    if p.is_null() {
        None
    } else {
        CStr::from_ptr(p).to_str().ok()
    }
}

/// `n` elements at `p`; `None` for a NULL or misaligned pointer with n > 0.
pub(crate) unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if p.is_null() || !p.is_aligned() || n > isize::MAX as usize / size_of::<T>() {
        None
    } else {
        Some(std::slice::from_raw_parts(p, n))
    }
}

pub(crate) unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if p.is_null() || !p.is_aligned() || n > isize::MAX as usize / size_of::<T>() {
        None
    } else {
        Some(std::slice::from_raw_parts_mut(p, n))
    }
}

#[cold]
pub(crate) fn null(what: &str) -> Fault {
    Fault::Refused(format!("{what} is NULL, misaligned or too long"))
}

fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// An instance, behind its fmi2Component.
#[repr(C)]
struct Shell<M> {
    /// the fmi2Component value this instance was handed out as (see [`components`]); set
    /// once, right after the slot is taken
    handle: AtomicUsize,
    /// the model type's tag: one process may link several models' glue
    kind: u64,
    /// 1 + the [`Func`] running on the instance (as u8), 0 when idle
    running: AtomicU8,
    /// the instance's logger and standard, for refusing an overlapping call (the instance
    /// is busy)
    log: LogSink,
    standard: Standard,
    instance: UnsafeCell<Instance<M>>,
}

const fn kind<M: Model>() -> u64 {
    0xA11E_F0C0_0000_0000 ^ crate::state_store::salt(M::INFO.guid) as u64
}

/// fmi2Component values are handles, like FMU states: a table slot index, a serial number
/// and a mark, never an address. A freed, forged or another FMU's component is looked up
/// in this library's table and refused, never read.
mod components {
    use std::ffi::c_void;
    use std::sync::atomic::{AtomicPtr, AtomicUsize, Ordering};

    const INDEX_BITS: u32 = 16;
    /// the most instances of one FMU alive at a time in a process
    pub const SLOTS: usize = 1 << INDEX_BITS;
    const INDEX: usize = SLOTS - 1;
    #[cfg(target_pointer_width = "64")]
    const MARK: usize = 0xC0DE << 48;
    #[cfg(target_pointer_width = "64")]
    const SERIAL: usize = 0xFFFF_FFFF << INDEX_BITS;
    #[cfg(target_pointer_width = "32")]
    const MARK: usize = 0b10 << 30;
    #[cfg(target_pointer_width = "32")]
    const SERIAL: usize = 0x3FFF << INDEX_BITS;
    const MARK_MASK: usize = !(SERIAL | INDEX);

    static TABLE: [AtomicPtr<c_void>; SLOTS] =
        [const { AtomicPtr::new(std::ptr::null_mut()) }; SLOTS];
    static COUNTER: AtomicUsize = AtomicUsize::new(0);

    /// A free slot for `shell`, and the handle naming it; `None` when all are taken.
    pub fn insert(shell: *mut c_void) -> Option<(usize, usize)> {
        let start = COUNTER.fetch_add(1, Ordering::Relaxed);
        (0..SLOTS).map(|k| (start + k) & INDEX).find_map(|i| {
            TABLE[i]
                .compare_exchange(std::ptr::null_mut(), shell, Ordering::AcqRel, Ordering::Relaxed)
                .ok()
                .map(|_| (i, MARK | ((start << INDEX_BITS) & SERIAL) | i))
        })
    }

    /// The pointer in the slot a handle names (its owner compares the handle it stored).
    #[inline]
    pub fn get(handle: usize) -> *mut c_void {
        if handle & MARK_MASK != MARK {
            return std::ptr::null_mut();
        }
        TABLE[handle & INDEX].load(Ordering::Acquire)
    }

    /// Empties the slot of `handle` if it still holds `shell`; false if it did not.
    pub fn remove(handle: usize, shell: *mut c_void) -> bool {
        TABLE[handle & INDEX]
            .compare_exchange(shell, std::ptr::null_mut(), Ordering::AcqRel, Ordering::Relaxed)
            .is_ok()
    }
}

/// The shell a component names, if it is a live instance of this model. Nothing is read
/// but this library's own table and the shells in it.
#[inline]
unsafe fn shell<'a, M: Model>(c: Component) -> Option<&'a Shell<M>> {
    let p = components::get(c.addr()) as *const Shell<M>;
    // SAFETY: the table holds only live shells made by instantiate (of some model linked
    // in this library); handle and kind, the first fields of every Shell<_> (repr(C)), say
    // whether it is this one and of this model
    let shell = p.as_ref()?;
    (shell.handle.load(Ordering::Relaxed) == c.addr() && shell.kind == const { kind::<M>() })
        .then_some(shell)
}

/// Runs `f` on the instance behind `c`: NULL, freed or another FMU's instance gives
/// fmi2Error, a panic fmi2Fatal. A call while another runs on the same instance (from
/// the logger callback, or from another thread) is refused with fmi2Error: an instance's
/// functions must not overlap (section 2.1.2), and the running call is unaffected.
pub(crate) unsafe fn call<M: Model>(
    c: Component,
    func: Func,
    f: impl FnOnce(&mut Instance<M>) -> Result<(), Fault>,
) -> c_int {
    let Some(shell) = shell::<M>(c) else {
        return Status::Error as c_int;
    };
    let code = func as u8 + 1;
    if let Err(other) =
        shell.running.compare_exchange(0, code, Ordering::Acquire, Ordering::Relaxed)
    {
        overlapping(shell, func, other);
        return Status::Error as c_int;
    }
    // SAFETY: `running` makes this the only reference to the instance until it is reset
    let inst = &mut *shell.instance.get();
    let result = catch_unwind(AssertUnwindSafe(|| {
        let r = f(inst);
        inst.finish(func, r)
    }));
    let status = match result {
        Ok(status) => status as c_int,
        Err(payload) => {
            let what = panic_text(payload.as_ref());
            catch_unwind(AssertUnwindSafe(|| inst.panicked(func, &what))).unwrap_or(Status::Fatal)
                as c_int
        }
    };
    shell.running.store(0, Ordering::Release);
    status
}

#[cold]
fn overlapping<M>(shell: &Shell<M>, func: Func, running: u8) {
    let standard = shell.standard;
    let other = Func::ALL.iter().find(|g| **g as u8 + 1 == running);
    let other = other.map_or("another function", |g| g.name(standard));
    let msg = format!(
        "{}: called while {other} runs on this instance (from the logger callback or another \
         thread); calls on one instance must not overlap; refused, the running call is \
         unaffected",
        func.name(standard)
    );
    let emit = || shell.log.emit_outside(Status::Error, "logStatusError", &msg);
    let _ = catch_unwind(AssertUnwindSafe(emit));
}

pub unsafe fn instantiate<M: Model>(
    name: *const c_char,
    fmu_type: c_int,
    guid: *const c_char,
    callbacks: *const CallbackFunctions,
    logging_on: c_int,
) -> Component {
    let result = catch_unwind(AssertUnwindSafe(|| {
        let cb = callbacks.as_ref()?;
        let instance_name = str_arg(name);
        let log = LogSink::Fmi2 {
            logger: cb.logger,
            env: cb.component_environment,
            name: c_string(instance_name.unwrap_or("?")),
        };
        let guid = (!guid.is_null()).then(|| str_arg(guid).unwrap_or("<not UTF-8>"));
        let new = |log| Instance::<M>::new(log, fmu_type, guid, logging_on != 0);
        make_shell::<M>(log, Standard::Fmi2, instance_name, new)
    }));
    result.ok().flatten().unwrap_or(std::ptr::null_mut())
}

/// The instance `new` makes, in a shell in the table, as the handle an importer gets;
/// `None` (NULL) with the reason logged for an empty name, a refused instantiation or a
/// full table. Both standards' fmi*Instantiate* end here.
pub(crate) fn make_shell<M: Model>(
    log: LogSink,
    standard: Standard,
    instance_name: Option<&str>,
    new: impl FnOnce(Box<dyn Log>) -> Result<Instance<M>, (Box<dyn Log>, String)>,
) -> Option<Component> {
    let prefix = match standard {
        Standard::Fmi2 => "fmi2Instantiate",
        Standard::Fmi3 => "fmi3Instantiate",
    };
    if instance_name.is_none_or(|n| n.trim().is_empty()) {
        let msg = format!("{prefix}: instanceName is NULL, empty or blank");
        log.emit(Status::Error, "logStatusError", &msg);
        return None;
    }
    match new(Box::new(log.clone())) {
        Ok(inst) => {
            let shell = Box::into_raw(Box::new(Shell {
                handle: AtomicUsize::new(0),
                kind: kind::<M>(),
                running: AtomicU8::new(0),
                log,
                standard,
                instance: UnsafeCell::new(inst),
            }));
            match components::insert(shell as *mut c_void) {
                Some((_, handle)) => {
                    // SAFETY: the shell was just allocated and is in the table
                    unsafe { (*shell).handle.store(handle, Ordering::Relaxed) };
                    Some(std::ptr::without_provenance_mut(handle))
                }
                None => {
                    // SAFETY: the shell was just allocated and never handed out
                    let shell = unsafe { Box::from_raw(shell) };
                    let msg = format!(
                        "{prefix}: {} instances of this FMU are alive in this process: free some",
                        components::SLOTS
                    );
                    shell.log.emit(Status::Error, "logStatusError", &msg);
                    None
                }
            }
        }
        Err((log, msg)) => {
            log.emit(Status::Error, "logStatusError", &format!("{prefix}: {msg}"));
            None
        }
    }
}

/// fmi2FreeInstance: also frees every FMU state the instance still holds. NULL, a freed or
/// a foreign component is ignored; during another call on the instance it is refused.
pub unsafe fn free_instance<M: Model>(c: Component) {
    let Some(shell) = shell::<M>(c) else {
        return;
    };
    let code = Func::FreeInstance as u8 + 1;
    if let Err(other) =
        shell.running.compare_exchange(0, code, Ordering::Acquire, Ordering::Relaxed)
    {
        overlapping(shell, Func::FreeInstance, other);
        return;
    }
    let p = shell as *const Shell<M> as *mut Shell<M>;
    if components::remove(shell.handle.load(Ordering::Relaxed), p as *mut c_void) {
        // SAFETY: p came from Box::into_raw in instantiate; removing it from the table
        // succeeded once, so this is the one free
        let _ = catch_unwind(AssertUnwindSafe(|| drop(Box::from_raw(p))));
    }
}

pub unsafe fn set_debug_logging<M: Model>(
    c: Component,
    on: c_int,
    n: usize,
    categories: *const *const c_char,
) -> c_int {
    call::<M>(c, Func::SetDebugLogging, |inst| {
        let cats = slice(categories, n).ok_or_else(|| null("categories[]"))?;
        let names: Vec<Option<&str>> = cats.iter().map(|p| str_arg(*p)).collect();
        inst.set_debug_logging(on != 0, &names)
    })
}

/// `tolerance` and `stop` are (defined, value) pairs.
pub unsafe fn setup_experiment<M: Model>(
    c: Component,
    tolerance: (c_int, f64),
    start: f64,
    stop: (c_int, f64),
) -> c_int {
    let defined = |(flag, value): (c_int, f64)| (flag != 0).then_some(value);
    call::<M>(c, Func::SetupExperiment, |inst| {
        inst.setup_experiment(defined(tolerance), start, defined(stop))
    })
}

pub unsafe fn simple<M: Model>(
    c: Component,
    func: Func,
    f: fn(&mut Instance<M>) -> Result<(), Fault>,
) -> c_int {
    call::<M>(c, func, f)
}

pub unsafe fn get_real<M: Model>(c: Component, vr: *const u32, n: usize, v: *mut f64) -> c_int {
    call::<M>(c, Func::GetReal, |inst| {
        let vr = slice(vr, n).ok_or_else(|| null("vr[]"))?;
        let v = slice_mut(v, n).ok_or_else(|| null("value[]"))?;
        inst.get_real(vr, v)
    })
}

pub unsafe fn set_real<M: Model>(c: Component, vr: *const u32, n: usize, v: *const f64) -> c_int {
    call::<M>(c, Func::SetReal, |inst| {
        let vr = slice(vr, n).ok_or_else(|| null("vr[]"))?;
        let v = slice(v, n).ok_or_else(|| null("value[]"))?;
        inst.set_real(vr, v)
    })
}

pub unsafe fn get_integer<M: Model>(
    c: Component,
    vr: *const u32,
    n: usize,
    v: *mut c_int,
) -> c_int {
    call::<M>(c, Func::GetInteger, |inst| {
        let vr = slice(vr, n).ok_or_else(|| null("vr[]"))?;
        let v = slice_mut(v, n).ok_or_else(|| null("value[]"))?;
        inst.get_integer(vr, v)
    })
}

pub unsafe fn set_integer<M: Model>(
    c: Component,
    vr: *const u32,
    n: usize,
    v: *const c_int,
) -> c_int {
    call::<M>(c, Func::SetInteger, |inst| {
        let vr = slice(vr, n).ok_or_else(|| null("vr[]"))?;
        let v = slice(v, n).ok_or_else(|| null("value[]"))?;
        inst.set_integer(vr, v)
    })
}

pub unsafe fn get_boolean<M: Model>(
    c: Component,
    vr: *const u32,
    n: usize,
    v: *mut c_int,
) -> c_int {
    call::<M>(c, Func::GetBoolean, |inst| {
        let vr = slice(vr, n).ok_or_else(|| null("vr[]"))?;
        let v = slice_mut(v, n).ok_or_else(|| null("value[]"))?;
        inst.get_boolean(vr, v)
    })
}

pub unsafe fn set_boolean<M: Model>(
    c: Component,
    vr: *const u32,
    n: usize,
    v: *const c_int,
) -> c_int {
    call::<M>(c, Func::SetBoolean, |inst| {
        let vr = slice(vr, n).ok_or_else(|| null("vr[]"))?;
        let v = slice(v, n).ok_or_else(|| null("value[]"))?;
        inst.set_boolean(vr, v)
    })
}

/// Get/Set of String: this glue's models have no such variables.
pub unsafe fn no_such_type<M: Model, T>(
    c: Component,
    func: Func,
    type_name: &'static str,
    vr: *const u32,
    n: usize,
    values: *const T,
) -> c_int {
    call::<M>(c, func, |inst| {
        let vr = slice(vr, n).ok_or_else(|| null("vr[]"))?;
        slice(values, n).ok_or_else(|| null("value[]"))?;
        inst.no_variables_of_type(func, type_name, vr)
    })
}

/// The handle an fmi2FMUstate stands for. It is never dereferenced: a foreign, freed or
/// forged value is looked up in the instance's table and refused there.
fn handle(state: RawFmuState) -> Option<Handle> {
    Handle::from_address(state.addr())
}

fn state_value(h: Handle) -> RawFmuState {
    std::ptr::without_provenance_mut(h.address())
}

pub unsafe fn get_fmu_state<M: Model>(c: Component, state: *mut RawFmuState) -> c_int {
    call::<M>(c, Func::GetFMUstate, |inst| {
        inst.require(Func::GetFMUstate)?;
        let slot = state.as_mut().ok_or_else(|| null("FMUstate*"))?;
        *slot = state_value(inst.get_fmu_state(handle(*slot))?);
        Ok(())
    })
}

pub unsafe fn set_fmu_state<M: Model>(c: Component, state: RawFmuState) -> c_int {
    call::<M>(c, Func::SetFMUstate, |inst| {
        inst.require(Func::SetFMUstate)?;
        inst.set_fmu_state(handle(state).ok_or_else(|| null("FMUstate"))?)
    })
}

pub unsafe fn free_fmu_state<M: Model>(c: Component, state: *mut RawFmuState) -> c_int {
    call::<M>(c, Func::FreeFMUstate, |inst| {
        inst.require(Func::FreeFMUstate)?;
        let slot = state.as_mut().ok_or_else(|| null("FMUstate*"))?;
        if let Some(h) = handle(*slot) {
            inst.free_fmu_state(h)?;
            *slot = std::ptr::null_mut();
        }
        Ok(())
    })
}

pub unsafe fn serialized_size<M: Model>(
    c: Component,
    state: RawFmuState,
    size: *mut usize,
) -> c_int {
    call::<M>(c, Func::SerializedFMUstateSize, |inst| {
        inst.require(Func::SerializedFMUstateSize)?;
        let h = handle(state).ok_or_else(|| null("FMUstate"))?;
        let out = size.as_mut().ok_or_else(|| null("size"))?;
        *out = inst.serialized_size(h)?;
        Ok(())
    })
}

pub unsafe fn serialize<M: Model>(
    c: Component,
    state: RawFmuState,
    bytes: *mut c_char,
    size: usize,
) -> c_int {
    call::<M>(c, Func::SerializeFMUstate, |inst| {
        inst.require(Func::SerializeFMUstate)?;
        let h = handle(state).ok_or_else(|| null("FMUstate"))?;
        let out = slice_mut(bytes as *mut u8, size).ok_or_else(|| null("serializedState"))?;
        inst.serialize(h, out)
    })
}

pub unsafe fn deserialize<M: Model>(
    c: Component,
    bytes: *const c_char,
    size: usize,
    state: *mut RawFmuState,
) -> c_int {
    call::<M>(c, Func::DeSerializeFMUstate, |inst| {
        inst.require(Func::DeSerializeFMUstate)?;
        let bytes = slice(bytes as *const u8, size).ok_or_else(|| null("serializedState"))?;
        let slot = state.as_mut().ok_or_else(|| null("FMUstate*"))?;
        *slot = state_value(inst.deserialize(bytes, handle(*slot))?);
        Ok(())
    })
}

pub unsafe fn do_step<M: Model>(c: Component, t: f64, h: f64) -> c_int {
    call::<M>(c, Func::Fmi2DoStep, |inst| inst.do_step(t, h))
}

pub unsafe fn unsupported<M: Model>(c: Component, func: Func, why: &'static str) -> c_int {
    call::<M>(c, func, |inst| inst.unsupported(func, why))
}

pub unsafe fn get_status<M: Model>(
    c: Component,
    func: Func,
    kind: c_int,
    value: *mut c_void,
) -> c_int {
    call::<M>(c, func, |inst| {
        if value.is_null() {
            return Err(null("value"));
        }
        inst.status_kind_unavailable(func, kind)
    })
}

pub unsafe fn get_real_status<M: Model>(c: Component, kind: c_int, value: *mut f64) -> c_int {
    call::<M>(c, Func::GetRealStatus, |inst| {
        let out = value.as_mut().ok_or_else(|| null("value"))?;
        *out = inst.real_status(kind)?;
        Ok(())
    })
}

pub unsafe fn get_boolean_status<M: Model>(c: Component, kind: c_int, value: *mut c_int) -> c_int {
    call::<M>(c, Func::GetBooleanStatus, |inst| {
        let out = value.as_mut().ok_or_else(|| null("value"))?;
        *out = inst.boolean_status(kind)? as c_int;
        Ok(())
    })
}

/// fmi2NewDiscreteStates: the event info is written also when the call warns (it carries
/// terminateSimulation then).
pub unsafe fn new_discrete_states<M: Model>(c: Component, info: *mut EventInfo) -> c_int {
    call::<M>(c, Func::NewDiscreteStates, |inst| {
        let out = info.as_mut().ok_or_else(|| null("fmi2EventInfo*"))?;
        let mut e = instance::EventInfo::default();
        let r = inst.new_discrete_states(&mut e);
        if matches!(r, Ok(()) | Err(Fault::Warning(_))) {
            *out = e.into();
        }
        r
    })
}

pub unsafe fn completed_integrator_step<M: Model>(
    c: Component,
    enter_event_mode: *mut c_int,
    terminate: *mut c_int,
) -> c_int {
    call::<M>(c, Func::CompletedIntegratorStep, |inst| {
        let event = enter_event_mode.as_mut().ok_or_else(|| null("enterEventMode"))?;
        let stop = terminate.as_mut().ok_or_else(|| null("terminateSimulation"))?;
        let (e, t) = inst.completed_integrator_step()?;
        (*event, *stop) = (e as c_int, t as c_int);
        Ok(())
    })
}

pub unsafe fn set_time<M: Model>(c: Component, t: f64) -> c_int {
    call::<M>(c, Func::SetTime, |inst| inst.set_time(t))
}

pub unsafe fn set_continuous_states<M: Model>(c: Component, x: *const f64, n: usize) -> c_int {
    call::<M>(c, Func::SetContinuousStates, |inst| {
        inst.set_continuous_states(slice(x, n).ok_or_else(|| null("x[]"))?)
    })
}

/// The four ME getters of a vector: `f` fills `n` values at `out`.
pub unsafe fn get_vector<M: Model>(
    c: Component,
    func: Func,
    out: *mut f64,
    n: usize,
    f: fn(&mut Instance<M>, &mut [f64]) -> Result<(), Fault>,
) -> c_int {
    call::<M>(c, func, |inst| {
        inst.require(func)?;
        f(inst, slice_mut(out, n).ok_or_else(|| null("the output array"))?)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dahlquist::Dahlquist;

    /// A Co-Simulation instance of the test model, without a logger.
    fn co_simulation_instance() -> Component {
        let guid = CString::new(Dahlquist::INFO.guid).unwrap();
        let name = CString::new("test").unwrap();
        let cb = CallbackFunctions {
            logger: None,
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: std::ptr::null_mut(),
        };
        // SAFETY: valid strings and callbacks (copied by instantiate)
        let c = unsafe { instantiate::<Dahlquist>(name.as_ptr(), 1, guid.as_ptr(), &cb, 0) };
        assert!(!c.is_null());
        c
    }

    /// No panic crosses the C boundary: it becomes fmi2Fatal, after which only
    /// fmi2FreeInstance is accepted.
    #[test]
    fn a_panic_inside_a_call_becomes_fatal_and_only_free_instance_remains() {
        let c = co_simulation_instance();
        // SAFETY: the component is used until freed below
        unsafe {
            let status = call::<Dahlquist>(c, Func::Fmi2DoStep, |_| panic!("a bug"));
            assert_eq!(status, Status::Fatal as c_int);
            assert_eq!(do_step::<Dahlquist>(c, 0.0, 0.1), Status::Error as c_int);
            assert_eq!(simple::<Dahlquist>(c, Func::Reset, |i| i.reset()), Status::Error as c_int);
            free_instance::<Dahlquist>(c);
        }
    }

    /// A call on an instance while another runs on it (a logger that calls back in, or a
    /// second thread) is refused before it touches the instance; so is fmi2FreeInstance,
    /// and the running call completes.
    #[test]
    fn an_overlapping_call_is_refused_and_the_running_one_completes() {
        let c = co_simulation_instance();
        // SAFETY: the component is used until freed below
        unsafe {
            let outer = call::<Dahlquist>(c, Func::SetupExperiment, |inst| {
                let inner = setup_experiment::<Dahlquist>(c, (0, 0.0), 0.0, (0, 0.0));
                assert_eq!(inner, Status::Error as c_int);
                free_instance::<Dahlquist>(c); // refused: the instance is in a call
                inst.setup_experiment(None, 0.0, None)
            });
            assert_eq!(outer, Status::Ok as c_int);
            let enter = simple::<Dahlquist>(c, Func::EnterInitializationMode, |i| {
                i.enter_initialization_mode()
            });
            assert_eq!(enter, Status::Ok as c_int, "the instance is alive and idle");
            free_instance::<Dahlquist>(c);
        }
    }
}
