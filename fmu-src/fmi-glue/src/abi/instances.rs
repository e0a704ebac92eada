//! The instances of this library: a handle table (an fmi2Component or fmi3Instance is a
//! slot index, a serial number and a mark, never an address), the guard every call runs
//! through ([`call`]: one call at a time per instance, panics caught), instantiation and
//! freeing.

use std::cell::UnsafeCell;
use std::ffi::{c_int, c_void};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicU8, AtomicUsize, Ordering};

use super::logger::LogSink;
use crate::state::{Func, Standard};
use crate::status::{Fault, Log, Status};
use crate::{Instance, Model};

/// fmi2Component / fmi3Instance: a handle into this library's table, never dereferenced.
pub type Component = *mut c_void;

/// The component a call was given, on that call's contract: the importer does not free the
/// instance before the call returns (FMI 2.0 section 2.1.2, FMI 3.0 section 2.2.2: an
/// instance's functions are not called concurrently). Every function here takes one.
#[derive(Clone, Copy)]
pub struct Live(Component);

impl Live {
    /// # Safety
    /// No fmi2FreeInstance / fmi3FreeInstance of `c` runs until the call that received `c`
    /// has returned.
    #[inline(always)]
    pub unsafe fn new(c: Component) -> Self {
        Live(c)
    }
}

fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// What every model's entry starts with, read before the entry is taken for one of this
/// model's: one process may link several models' glue, and their entries share the table.
#[repr(C)]
struct Header {
    /// the fmi2Component value this instance was handed out as (see [`components`]); set
    /// once, right after the slot is taken
    handle: AtomicUsize,
    /// the model type's tag
    kind: u64,
}

/// An instance, behind its fmi2Component: a [`Header`] first (`repr(C)`), whatever `M`.
#[repr(C)]
struct Entry<M: Model> {
    header: Header,
    /// 1 + the [`Func`] running on the instance (as u8), 0 when idle
    running: AtomicU8,
    /// the instance's logger and standard, for refusing an overlapping call (the instance
    /// is busy)
    log: LogSink,
    standard: Standard,
    instance: UnsafeCell<Instance<M>>,
}

const fn kind<M: Model>() -> u64 {
    0xA11E_F0C0_0000_0000 ^ crate::state_store::salt::<M>() as u64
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

    /// A free slot for `entry`, and the handle naming it; `None` when all are taken.
    pub fn insert(entry: *mut c_void) -> Option<(usize, usize)> {
        let start = COUNTER.fetch_add(1, Ordering::Relaxed);
        (0..SLOTS).map(|k| (start + k) & INDEX).find_map(|i| {
            TABLE[i]
                .compare_exchange(std::ptr::null_mut(), entry, Ordering::AcqRel, Ordering::Relaxed)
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

    /// Empties the slot of `handle` if it still holds `entry`; false if it did not.
    pub fn remove(handle: usize, entry: *mut c_void) -> bool {
        TABLE[handle & INDEX]
            .compare_exchange(entry, std::ptr::null_mut(), Ordering::AcqRel, Ordering::Relaxed)
            .is_ok()
    }
}

/// The entry a component names, if it is a live instance of this model. Nothing is read
/// but this library's own table and the shells in it.
#[inline]
fn entry<'a, M: Model>(Live(c): Live) -> Option<&'a Entry<M>> {
    let p = components::get(c.addr());
    // SAFETY: the table holds only live entries made by `register` (of some model linked
    // in this library), each an `Entry<_>` whose first field is its `Header` (repr(C)), so
    // the pointer is a valid `Header` whatever the model; `Live` keeps it alive for the call
    let header = unsafe { (p as *const Header).as_ref() }?;
    let ours =
        header.handle.load(Ordering::Relaxed) == c.addr() && header.kind == const { kind::<M>() };
    // SAFETY: the header says the entry is this model's, so it is an `Entry<M>`
    ours.then(|| unsafe { &*(p as *const Entry<M>) })
}

/// Runs `f` on the instance behind `c`: NULL, freed or another FMU's instance gives
/// fmi2Error, a panic fmi2Fatal. A call while another runs on the same instance (from
/// the logger callback, or from another thread) is refused with fmi2Error: an instance's
/// functions must not overlap (section 2.1.2), and the running call is unaffected.
pub fn call<M: Model>(
    c: Live,
    func: Func,
    f: impl FnOnce(&mut Instance<M>) -> Result<(), Fault>,
) -> c_int {
    let Some(entry) = entry::<M>(c) else {
        return Status::Error as c_int;
    };
    let code = func as u8 + 1;
    if let Err(other) =
        entry.running.compare_exchange(0, code, Ordering::Acquire, Ordering::Relaxed)
    {
        overlapping(entry, func, other);
        return Status::Error as c_int;
    }
    // SAFETY: `running` makes this the only reference to the instance until it is reset
    let inst = unsafe { &mut *entry.instance.get() };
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
    entry.running.store(0, Ordering::Release);
    status
}

#[cold]
fn overlapping<M: Model>(entry: &Entry<M>, func: Func, running: u8) {
    let standard = entry.standard;
    let other = Func::ALL.iter().find(|g| **g as u8 + 1 == running);
    let other = other.map_or("another function", |g| g.name(standard));
    let msg = format!(
        "{}: called while {other} runs on this instance (from the logger callback or another \
         thread); calls on one instance must not overlap; refused, the running call is \
         unaffected",
        func.name(standard)
    );
    let emit = || entry.log.emit_outside(Status::Error, "logStatusError", &msg);
    let _ = catch_unwind(AssertUnwindSafe(emit));
}

/// The instance `new` makes, in a entry in the table, as the handle an importer gets;
/// `None` (NULL) with the reason logged for an empty name, a refused instantiation or a
/// full table. Both standards' fmi*Instantiate* end here.
pub fn register<M: Model>(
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
            let entry = Box::into_raw(Box::new(Entry {
                header: Header { handle: AtomicUsize::new(0), kind: const { kind::<M>() } },
                running: AtomicU8::new(0),
                log,
                standard,
                instance: UnsafeCell::new(inst),
            }));
            match components::insert(entry as *mut c_void) {
                Some((_, handle)) => {
                    // SAFETY: the entry was just allocated and is in the table
                    unsafe { (*entry).header.handle.store(handle, Ordering::Relaxed) };
                    Some(std::ptr::without_provenance_mut(handle))
                }
                None => {
                    // SAFETY: the entry was just allocated and never handed out
                    let entry = unsafe { Box::from_raw(entry) };
                    let msg = format!(
                        "{prefix}: {} instances of this FMU are alive in this process: free some",
                        components::SLOTS
                    );
                    entry.log.emit(Status::Error, "logStatusError", &msg);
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
pub fn free_instance<M: Model>(c: Live) {
    let Some(entry) = entry::<M>(c) else {
        return;
    };
    let code = Func::FreeInstance as u8 + 1;
    if let Err(other) =
        entry.running.compare_exchange(0, code, Ordering::Acquire, Ordering::Relaxed)
    {
        overlapping(entry, Func::FreeInstance, other);
        return;
    }
    let p = entry as *const Entry<M> as *mut Entry<M>;
    if components::remove(entry.header.handle.load(Ordering::Relaxed), p as *mut c_void) {
        // SAFETY: p came from Box::into_raw in instantiate; removing it from the table
        // succeeded once, so this is the one free
        let _ = catch_unwind(AssertUnwindSafe(|| drop(unsafe { Box::from_raw(p) })));
    }
}

#[cfg(test)]
mod tests {
    use std::ffi::CString;

    use super::*;
    use crate::abi::common::simple;
    use crate::abi::fmi2::{instantiate, setup_experiment, CallbackFunctions};
    use crate::tests::Dahlquist;

    /// A Co-Simulation instance of the test model, without a logger.
    fn co_simulation_instance() -> Live {
        let guid = CString::new(crate::token::token::<Dahlquist>()).unwrap();
        let name = CString::new("test").unwrap();
        let cb = CallbackFunctions {
            logger: None,
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: std::ptr::null_mut(),
        };
        // SAFETY: valid strings and callbacks (copied by instantiate)
        let c = unsafe {
            instantiate::<Dahlquist>(name.as_ptr(), 1, guid.as_ptr(), std::ptr::null(), &cb, 0)
        };
        assert!(!c.is_null());
        // SAFETY: each test frees its instance last, from its own thread
        unsafe { Live::new(c) }
    }

    /// No panic crosses the C boundary: it becomes fmi2Fatal, after which only
    /// fmi2FreeInstance is accepted.
    #[test]
    fn a_panic_inside_a_call_becomes_fatal_and_only_free_instance_remains() {
        let c = co_simulation_instance();
        let status = call::<Dahlquist>(c, Func::Fmi2DoStep, |_| panic!("a bug"));
        assert_eq!(status, Status::Fatal as c_int);
        let step = call::<Dahlquist>(c, Func::Fmi2DoStep, |i| i.do_step(0.0, 0.1));
        assert_eq!(step, Status::Error as c_int);
        assert_eq!(simple::<Dahlquist>(c, Func::Reset, |i| i.reset()), Status::Error as c_int);
        free_instance::<Dahlquist>(c);
    }

    /// In a library that links two models, one model's component is refused by the other's
    /// functions (fmi2Error), its entry never taken for the other's; it stays usable.
    #[test]
    fn another_models_component_is_refused_and_stays_usable() {
        use crate::fixtures::Constant;
        let c = co_simulation_instance();
        let r =
            simple::<Constant>(c, Func::EnterInitializationMode, |i| i.enter_initialization_mode());
        assert_eq!(r, Status::Error as c_int);
        free_instance::<Constant>(c); // not its component: ignored
        let r = simple::<Dahlquist>(c, Func::EnterInitializationMode, |i| {
            i.enter_initialization_mode()
        });
        assert_eq!(r, Status::Ok as c_int);
        free_instance::<Dahlquist>(c);
    }

    /// A call on an instance while another runs on it (a logger that calls back in, or a
    /// second thread) is refused before it touches the instance; so is fmi2FreeInstance,
    /// and the running call completes.
    #[test]
    fn an_overlapping_call_is_refused_and_the_running_one_completes() {
        let c = co_simulation_instance();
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
