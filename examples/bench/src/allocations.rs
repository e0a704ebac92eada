//! Heap allocations per call on the hot path, counted by an allocator around the FMI
//! functions linked into this process.

use super::*;
use linked_fmu::fmi2_exports as linked;

struct Counting;
static ALLOCATIONS: AtomicU64 = AtomicU64::new(0);

// SAFETY: every call is System's with the same arguments; the count is an atomic
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: GlobalAlloc::alloc's contract, which the caller keeps, is System's
        unsafe {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
            System.alloc(layout)
        }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: GlobalAlloc::dealloc's contract, which the caller keeps, is System's
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: GlobalAlloc::realloc's contract, which the caller keeps, is System's
        unsafe {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
            System.realloc(ptr, layout, new_size)
        }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// DiffDriveRobot's FMI 2.0 functions, linked into this process (the FMU's library has the
/// same ones; the model's crate exports none).
mod linked_fmu {
    fmi_glue::export_fmi2!(diffdrive_robot::FmuModel, unmangled);
}

/// An instance of the linked-in FMU (fmuType 0 ME, 1 CS), initialized, without a logger.
///
/// # Safety
/// The loaded library is an FMU whose functions have the standard's types, and the
/// instances passed in are live.
pub(crate) unsafe fn linked_instance(guid: &CString, kind: c_int) -> Component {
    // SAFETY: linked_instance's contract (its # Safety), which its caller keeps
    unsafe {
        // the FMU copies what it keeps of the callbacks (fmi2Instantiate)
        let cb = fmi_glue::abi::fmi2::CallbackFunctions {
            logger: None,
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: null_mut(),
        };
        let c = linked::fmi2Instantiate(c"linked".as_ptr(), kind, guid.as_ptr(), null(), &cb, 0, 0);
        linked::fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0);
        linked::fmi2EnterInitializationMode(c);
        linked::fmi2ExitInitializationMode(c);
        c
    }
}

/// Allocations per call of fmi2DoStep and of fmi2GetReal (all outputs), linked in-process.
///
/// # Safety
/// The loaded library is an FMU whose functions have the standard's types, and the
/// instances passed in are live.
pub(crate) unsafe fn allocations(guid: &CString, outputs: &[u32]) -> (f64, f64) {
    // SAFETY: allocations's contract (its # Safety), which its caller keeps
    unsafe {
        let c = linked_instance(guid, 1);
        let mut out = vec![0.0; outputs.len()];
        let n = 10_000;
        let (mut in_step, mut in_get) = (0, 0);
        let mut t = 0.0;
        for _ in 0..n {
            let a = ALLOCATIONS.load(Ordering::Relaxed);
            linked::fmi2DoStep(c, t, 1e-3, 1);
            let b = ALLOCATIONS.load(Ordering::Relaxed);
            linked::fmi2GetReal(c, outputs.as_ptr(), outputs.len(), out.as_mut_ptr());
            let d = ALLOCATIONS.load(Ordering::Relaxed);
            in_step += b - a;
            in_get += d - b;
            t += 1e-3;
        }
        linked::fmi2FreeInstance(c);
        (in_step as f64 / n as f64, in_get as f64 / n as f64)
    }
}

/// Allocations per Model Exchange evaluation as a solver makes it (SetTime,
/// SetContinuousStates, GetDerivatives, GetEventIndicators), linked in-process.
///
/// # Safety
/// The loaded library is an FMU whose functions have the standard's types, and the
/// instances passed in are live.
pub(crate) unsafe fn model_exchange_allocations(guid: &CString) -> f64 {
    // SAFETY: model_exchange_allocations's contract (its # Safety), which its caller keeps
    unsafe {
        let c = linked_instance(guid, 0);
        let mut info = fmi_glue::abi::fmi2::EventInfo::default();
        linked::fmi2NewDiscreteStates(c, &mut info);
        linked::fmi2EnterContinuousTimeMode(c);
        let nx = states_and_derivatives(Robot::VARIABLES).len();
        let nz = fmi_glue::variables::event_indicators(Robot::VARIABLES).len();
        let (mut x, mut dx, mut z) = (vec![0.0; nx], vec![0.0; nx], vec![0.0; nz]);
        linked::fmi2GetContinuousStates(c, x.as_mut_ptr(), nx);
        let n = 10_000;
        let before = ALLOCATIONS.load(Ordering::Relaxed);
        for k in 0..n {
            let h = 1e-3;
            linked::fmi2SetTime(c, k as f64 * h);
            linked::fmi2SetContinuousStates(c, x.as_ptr(), nx);
            assert_eq!(linked::fmi2GetDerivatives(c, dx.as_mut_ptr(), nx), 0);
            assert_eq!(linked::fmi2GetEventIndicators(c, z.as_mut_ptr(), nz), 0);
            for (a, b) in x.iter_mut().zip(&dx) {
                *a += h * b;
            }
        }
        let after = ALLOCATIONS.load(Ordering::Relaxed);
        linked::fmi2FreeInstance(c);
        (after - before) as f64 / n as f64
    }
}

/// Allocations per fmi2GetDirectionalDerivative of every derivative along each state in
/// turn, Model Exchange, linked in-process, after the instance's first one (which finds the
/// variables' roles, once).
///
/// # Safety
/// The loaded library is an FMU whose functions have the standard's types, and the
/// instances passed in are live.
pub(crate) unsafe fn directional_allocations(guid: &CString) -> f64 {
    // SAFETY: directional_allocations's contract (its # Safety), which its caller keeps
    unsafe {
        let c = linked_instance(guid, 0);
        let mut info = fmi_glue::abi::fmi2::EventInfo::default();
        linked::fmi2NewDiscreteStates(c, &mut info);
        linked::fmi2EnterContinuousTimeMode(c);
        let pairs = states_and_derivatives(Robot::VARIABLES);
        let derivatives: Vec<u32> = pairs.iter().map(|(_, d)| *d).collect();
        let mut out = vec![0.0; derivatives.len()];
        let first = pairs[0].0;
        let seed = [1.0];
        let n = derivatives.len();
        linked::fmi2GetDirectionalDerivative(
            c,
            derivatives.as_ptr(),
            n,
            &first,
            1,
            seed.as_ptr(),
            out.as_mut_ptr(),
        );
        let n = 10_000;
        let before = ALLOCATIONS.load(Ordering::Relaxed);
        for k in 0..n {
            let known = pairs[k % pairs.len()].0;
            let status = linked::fmi2GetDirectionalDerivative(
                c,
                derivatives.as_ptr(),
                derivatives.len(),
                &known,
                1,
                [1.0].as_ptr(),
                out.as_mut_ptr(),
            );
            assert_eq!(status, 0);
        }
        let after = ALLOCATIONS.load(Ordering::Relaxed);
        linked::fmi2FreeInstance(c);
        (after - before) as f64 / n as f64
    }
}
