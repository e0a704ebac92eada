//! Benchmark of co-simulation stepping: `bench <DiffDriveRobot.so> <modelDescription.xml>`.
//!
//! Over the paper's 20 s scenario, for communication steps 1e-4, 1e-3, 1e-2 s:
//! - ns per fmi2DoStep + fmi2GetReal of every output, through the library loaded with dlopen;
//! - ns per step of the same closed loop through the model's own step function (no FMI
//!   layer), in the same run, interleaved, and the ratio of the two (of the fastest runs,
//!   and of the medians);
//! - heap allocations per fmi2DoStep, per fmi2GetReal, and per Model Exchange evaluation
//!   (fmi2SetTime, fmi2SetContinuousStates, fmi2GetDerivatives, fmi2GetEventIndicators), by
//!   a counting allocator around the same FMI functions linked into this process
//!   (`bench <so> <xml> alloc` prints only these);
//! - the cost of fmi2Instantiate..fmi2ExitInitializationMode and of FMU-state operations.
//!
//! Lines starting with `result` are machine-readable (examples/benchmark.py reads them).

use std::alloc::{GlobalAlloc, Layout, System};
use std::ffi::{c_char, c_int, c_void, CString};
use std::hint::black_box;
use std::ptr::{null, null_mut};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use diffdrive_fmu::fmi::variables::with_start_values;
use diffdrive_fmu::fmi::{Model, Phase};
use diffdrive_fmu::robot::Robot;
use diffdrive_robot::fmi2_exports as linked;
use fmu_importer::{scan_model_description, Callbacks, Component, Library, OK};

struct Counting;
static ALLOCATIONS: AtomicU64 = AtomicU64::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        System.alloc(layout)
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout)
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        System.realloc(ptr, layout, new_size)
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

extern "C" fn quiet(
    _: *mut c_void,
    _: *const c_char,
    _: c_int,
    _: *const c_char,
    _: *const c_char,
) {
}

const STOP: f64 = 20.0;

struct Bench {
    lib: Library,
    guid: CString,
    outputs: Vec<u32>,
    callbacks: Callbacks,
}

impl Bench {
    unsafe fn instantiate(&self) -> Component {
        let f = &self.lib.f;
        let name = c"bench".as_ptr();
        let c = (f.fmi2Instantiate)(name, 1, self.guid.as_ptr(), null(), &self.callbacks, 0, 0);
        assert!(!c.is_null());
        assert_eq!((f.fmi2SetupExperiment)(c, 0, 0.0, 0.0, 1, STOP), OK);
        assert_eq!((f.fmi2EnterInitializationMode)(c), OK);
        assert_eq!((f.fmi2ExitInitializationMode)(c), OK);
        c
    }

    /// Seconds for the whole scenario through the C ABI; the final e_y as a check.
    unsafe fn run_fmu(&self, h: f64) -> (f64, f64) {
        let f = &self.lib.f;
        let c = self.instantiate();
        let n = (STOP / h).round() as usize;
        let mut out = vec![0.0; self.outputs.len()];
        let start = Instant::now();
        let mut t = 0.0;
        for _ in 0..n {
            (f.fmi2DoStep)(c, t, h, 1);
            (f.fmi2GetReal)(c, self.outputs.as_ptr(), self.outputs.len(), out.as_mut_ptr());
            t += h;
        }
        let secs = start.elapsed().as_secs_f64();
        black_box(&out);
        (f.fmi2FreeInstance)(c);
        (secs, out[5])
    }
}

/// The same closed loop through the model's step function, outputs copied from the model.
fn run_direct(h: f64, outputs: &[u32]) -> (f64, f64) {
    let mut robot: Robot = with_start_values();
    robot.update(Phase::Start).unwrap();
    let first = outputs[0] as usize;
    let n = (STOP / h).round() as usize;
    let mut out = vec![0.0; outputs.len()];
    let start = Instant::now();
    for _ in 0..n {
        let _ = robot.step(h, 1e-9);
        out.copy_from_slice(&robot.values()[first..first + outputs.len()]);
    }
    let secs = start.elapsed().as_secs_f64();
    black_box(&out);
    (secs, out[5])
}

/// An instance of the linked-in FMU (fmuType 0 ME, 1 CS), initialized, without a logger.
unsafe fn linked_instance(guid: &CString, kind: c_int) -> Component {
    // the FMU copies what it keeps of the callbacks (fmi2Instantiate)
    let cb = diffdrive_fmu::fmi::abi::CallbackFunctions {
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

/// Allocations per call of fmi2DoStep and of fmi2GetReal (all outputs), linked in-process.
unsafe fn allocations(guid: &CString, outputs: &[u32]) -> (f64, f64) {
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

/// Allocations per Model Exchange evaluation as a solver makes it (SetTime,
/// SetContinuousStates, GetDerivatives, GetEventIndicators), linked in-process.
unsafe fn model_exchange_allocations(guid: &CString) -> f64 {
    let c = linked_instance(guid, 0);
    let mut info = diffdrive_fmu::fmi::abi::EventInfo::default();
    linked::fmi2NewDiscreteStates(c, &mut info);
    linked::fmi2EnterContinuousTimeMode(c);
    let nx = 9;
    let (mut x, mut dx, mut z) = (vec![0.0; nx], vec![0.0; nx], [0.0]);
    linked::fmi2GetContinuousStates(c, x.as_mut_ptr(), nx);
    let n = 10_000;
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    for k in 0..n {
        let h = 1e-3;
        linked::fmi2SetTime(c, k as f64 * h);
        linked::fmi2SetContinuousStates(c, x.as_ptr(), nx);
        assert_eq!(linked::fmi2GetDerivatives(c, dx.as_mut_ptr(), nx), 0);
        linked::fmi2GetEventIndicators(c, z.as_mut_ptr(), 1);
        for (a, b) in x.iter_mut().zip(&dx) {
            *a += h * b;
        }
    }
    let after = ALLOCATIONS.load(Ordering::Relaxed);
    linked::fmi2FreeInstance(c);
    (after - before) as f64 / n as f64
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if !(3..=5).contains(&args.len()) {
        eprintln!(
            "usage: bench <DiffDriveRobot.so> <modelDescription.xml> [fmu|direct STEP | alloc]"
        );
        std::process::exit(2);
    }
    let xml = std::fs::read_to_string(&args[2]).expect("modelDescription.xml");
    let (guid, vars) = scan_model_description(&xml);
    let outputs: Vec<u32> = Robot::VARIABLES
        .iter()
        .filter(|v| v.causality == model_description_causality_output())
        .map(|v| vars.iter().find(|(n, _)| n == v.name).expect("in the XML").1)
        .collect();
    assert!(outputs.windows(2).all(|w| w[1] == w[0] + 1), "outputs are contiguous");
    let bench = Bench {
        lib: Library::open(&args[1]).unwrap_or_else(|e| panic!("{e}")),
        guid: CString::new(guid).unwrap(),
        outputs,
        callbacks: Callbacks {
            logger: Some(quiet),
            allocate_memory: null_mut(),
            free_memory: null_mut(),
            step_finished: null_mut(),
            component_environment: null_mut(),
        },
    };
    if args.len() == 4 && args[3] == "alloc" {
        let (per_step, per_get) = unsafe { allocations(&bench.guid, &bench.outputs) };
        let per_me = unsafe { model_exchange_allocations(&bench.guid) };
        println!("result alloc_per_step={per_step} alloc_per_get={per_get} alloc_per_me={per_me}");
        return;
    }
    if args.len() == 5 {
        // one run of one path, for instruction counting under callgrind
        let h: f64 = args[4].parse().expect("STEP");
        let (_, e_y) = match args[3].as_str() {
            "fmu" => unsafe { bench.run_fmu(h) },
            _ => run_direct(h, &bench.outputs),
        };
        println!("{} {h}: final e_y {e_y:e}", args[3]);
        return;
    }
    println!("DiffDriveRobot benchmark: paper scenario 0..20 s, every output read at every step");
    println!(
        "{:>8} {:>8} {:>14} {:>14} {:>10} {:>14}",
        "step", "steps", "FMU ns/step", "direct ns/step", "FMU/direct", "(of medians)"
    );
    for h in [1e-4, 1e-3, 1e-2] {
        let n = (STOP / h).round();
        let reps = if h < 1e-3 { 9 } else { 41 };
        let (mut fmu, mut direct) = (Vec::new(), Vec::new());
        for _ in 0..reps {
            // interleaved, so that machine noise hits both alike
            let (a, e_fmu) = unsafe { bench.run_fmu(h) };
            let (b, e_direct) = run_direct(h, &bench.outputs);
            assert_eq!(e_fmu, e_direct, "FMU and direct runs must compute the same numbers");
            fmu.push(a / n * 1e9);
            direct.push(b / n * 1e9);
        }
        // the fastest of many interleaved runs estimates the cost without the machine's noise
        let min = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
        let (fm, dm) = (min(&fmu), min(&direct));
        let ratio_median = median(fmu) / median(direct);
        println!("{h:>8} {n:>8} {fm:>14.1} {dm:>14.1} {:>10.3} {ratio_median:>14.3}", fm / dm);
        println!(
            "result step={h} fmu_ns={fm:.2} direct_ns={dm:.2} ratio={:.4} ratio_median={ratio_median:.4}",
            fm / dm
        );
    }

    let f = &bench.lib.f;
    let reps = 2000;
    let start = Instant::now();
    for _ in 0..reps {
        unsafe { (f.fmi2FreeInstance)(bench.instantiate()) };
    }
    let init_us = start.elapsed().as_secs_f64() / reps as f64 * 1e6;
    let c = unsafe { bench.instantiate() };
    let mut state = null_mut();
    let start = Instant::now();
    for _ in 0..reps {
        unsafe {
            (f.fmi2GetFMUstate)(c, &mut state);
            (f.fmi2SetFMUstate)(c, state);
        }
    }
    let state_ns = start.elapsed().as_secs_f64() / reps as f64 * 1e9;
    let mut size = 0;
    unsafe { (f.fmi2SerializedFMUstateSize)(c, state, &mut size) };
    let mut buf = vec![0 as c_char; size];
    let start = Instant::now();
    for _ in 0..reps {
        unsafe {
            (f.fmi2SerializeFMUstate)(c, state, buf.as_mut_ptr(), size);
            (f.fmi2DeSerializeFMUstate)(c, buf.as_ptr(), size, &mut state);
        }
    }
    let ser_ns = start.elapsed().as_secs_f64() / reps as f64 * 1e9;
    unsafe {
        (f.fmi2FreeFMUstate)(c, &mut state);
        (f.fmi2FreeInstance)(c);
    }
    println!("fmi2Instantiate .. fmi2ExitInitializationMode (and free): {init_us:.2} us");
    println!("fmi2GetFMUstate (overwriting) + fmi2SetFMUstate: {state_ns:.0} ns");
    println!("fmi2SerializeFMUstate + fmi2DeSerializeFMUstate ({size} bytes): {ser_ns:.0} ns");
    println!("result init_us={init_us:.3} state_ns={state_ns:.1} serialize_ns={ser_ns:.1} state_bytes={size}");

    let (per_step, per_get) = unsafe { allocations(&bench.guid, &bench.outputs) };
    let per_me = unsafe { model_exchange_allocations(&bench.guid) };
    println!(
        "heap allocations per fmi2DoStep: {per_step}, per fmi2GetReal of all outputs: \
         {per_get}, per Model Exchange evaluation: {per_me}"
    );
    println!("result alloc_per_step={per_step} alloc_per_get={per_get} alloc_per_me={per_me}");
}

fn model_description_causality_output() -> model_description::Causality {
    model_description::Causality::Output
}
