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
//! - `bench <so> <xml> precision <liblimit.so> <reference.csv>`: the work-precision table
//!   (error against ns per 20 s run at a 10 ms communication step of the FMU
//!   with RK4 at several h_max and adaptive at several tolerances, of the model's own step
//!   function, and of the C limit (`examples/bench/c/limit.c`) with RK4 and DP5), all
//!   interleaved. The error is the largest deviation of e_y, e_theta, e_omega, rho_hat over
//!   the 2001 points from the C limit's long-double RK4 at 10 us, which is written to
//!   `reference.csv` (its distance to the one at 20 us is printed: the reference's error).
//!
//! - `bench <so> <xml> jacobian`: one directional derivative against one evaluation, and the
//!   whole Jacobian against forward differences (Model Exchange); `bench <so> <xml> dual`: the
//!   model's dual numbers against num-dual's on the closed loop's right-hand side.
//!
//! - `bench <so> <xml> fmi3`: ns per step of the same scenario through fmi3DoStep +
//!   fmi3GetFloat64 of every output against fmi2DoStep + fmi2GetReal, the same library,
//!   interleaved.
//!
//! Lines starting with `result` (and `wp`) are machine-readable (examples/benchmark.py reads them).
// a program that loads FMUs and calls them through C: unsafe is allowed, on the workspace's
// other rules
#![allow(unsafe_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::ffi::{c_char, c_int, c_void, CString};
use std::hint::black_box;
use std::ptr::{null, null_mut};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

mod allocations;
mod dual;
mod fmi3;
mod jacobian;
mod libm;
mod paths;
mod precision;
mod sweep;

use diffdrive_robot::Robot;

use fmi_glue::variables::{start_values, states_and_derivatives};
use fmi_glue::ValueStore;
use fmi_glue::{Model, Phase};
use fmu_importer::{scan_model_description, Callbacks, Component, Library, Plain, OK};

extern "C" fn quiet(
    _: *mut c_void,
    _: *const c_char,
    _: c_int,
    _: *const c_char,
    _: *const c_char,
) {
}

const STOP: f64 = 20.0;

pub struct Bench {
    lib: Library,
    guid: CString,
    outputs: Vec<u32>,
    /// the value reference of `solver` (an FMU of an older release has none: RK4 only)
    solver: Option<u32>,
    callbacks: Callbacks,
}

impl Bench {
    /// # Safety
    /// The loaded library is an FMU whose functions have the standard's types, and the
    /// instances passed in are live.
    unsafe fn instantiate(&self) -> Component {
        // SAFETY: instantiate's contract (its # Safety), which its caller keeps
        unsafe { self.instantiate_with(None) }
    }

    /// An initialized instance, with `solver` set if given.
    ///
    /// # Safety
    /// The loaded library is an FMU whose functions have the standard's types, and the
    /// instances passed in are live.
    unsafe fn instantiate_with(&self, solver: Option<i32>) -> Component {
        // SAFETY: instantiate_with's contract (its # Safety), which its caller keeps
        unsafe {
            let f = &self.lib.f;
            let name = c"bench".as_ptr();
            let c = (f.fmi2Instantiate)(name, 1, self.guid.as_ptr(), null(), &self.callbacks, 0, 0);
            assert!(!c.is_null());
            if let (Some(k), Some(vr)) = (solver, self.solver) {
                assert_eq!((f.fmi2SetInteger)(c, &vr, 1, &k), OK);
            }
            assert_eq!((f.fmi2SetupExperiment)(c, 0, 0.0, 0.0, 1, STOP), OK);
            assert_eq!((f.fmi2EnterInitializationMode)(c), OK);
            assert_eq!((f.fmi2ExitInitializationMode)(c), OK);
            c
        }
    }

    /// Seconds for the whole scenario through the C ABI at the FMU's defaults (or with
    /// `solver` set); the final e_y as a check.
    ///
    /// # Safety
    /// The loaded library is an FMU whose functions have the standard's types, and the
    /// instances passed in are live.
    unsafe fn run_fmu(&self, h: f64) -> (f64, f64) {
        // SAFETY: run_fmu's contract (its # Safety), which its caller keeps
        unsafe { self.run_fmu_with(h, None) }
    }

    /// # Safety
    /// The loaded library is an FMU whose functions have the standard's types, and the
    /// instances passed in are live.
    unsafe fn run_fmu_with(&self, h: f64, solver: Option<i32>) -> (f64, f64) {
        // SAFETY: run_fmu_with's contract (its # Safety), which its caller keeps
        unsafe {
            let f = &self.lib.f;
            let c = self.instantiate_with(solver);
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
}

/// The same closed loop through the model's step function, outputs copied from the model.
fn run_direct(h: f64, outputs: &[u32]) -> (f64, f64) {
    let (mut robot, mut values) = (Robot::default(), start_values::<Robot>());
    robot.update(&mut values, Phase::Start).unwrap();
    let n = (STOP / h).round() as usize;
    let mut out = vec![0.0; outputs.len()];
    let start = Instant::now();
    for _ in 0..n {
        let _ = robot.step(&mut values, h, Robot::INFO.default_experiment.tolerance);
        let reals = values.reals();
        out.iter_mut().zip(outputs).for_each(|(o, vr)| *o = reals[*vr as usize]);
    }
    let secs = start.elapsed().as_secs_f64();
    black_box(&out);
    (secs, out[5])
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if !(3..=8).contains(&args.len()) {
        eprintln!(
            "usage: bench <DiffDriveRobot.so> <modelDescription.xml> [fmu|direct STEP | alloc | fmi3 | paths | roads FILE.xodr | jacobian | dual | sweep STEP STOP OUTPUTS | precision LIMIT.so REFERENCE.csv [KIND SETTING]]"
        );
        std::process::exit(2);
    }
    let xml = std::fs::read_to_string(&args[2]).expect("modelDescription.xml");
    let (guid, vars) = scan_model_description(&xml);
    let outputs: Vec<u32> = Robot::VARIABLES
        .iter()
        .filter(|v| v.causality == precision::model_description_causality_output())
        .map(|v| vars.iter().find(|(n, _)| n == v.name).expect("in the XML").1)
        .collect();
    let bench = Bench {
        lib: Library::open(&args[1]).unwrap_or_else(|e| panic!("{e}")),
        guid: CString::new(guid).unwrap(),
        outputs,
        solver: vars.iter().find(|(n, _)| n == "solver").map(|v| v.1),
        callbacks: Callbacks {
            logger: Some(quiet),
            allocate_memory: null_mut(),
            free_memory: null_mut(),
            step_finished: null_mut(),
            component_environment: null_mut(),
        },
    };
    if args.len() == 4 && args[3] == "paths" {
        paths::report();
        return;
    }
    if args.len() == 5 && args[3] == "roads" {
        paths::load_report(&args[4]);
        return;
    }
    if args.len() == 4 && args[3] == "fmi3" {
        fmi3::fmi3_against_fmi2(&bench);
        return;
    }
    if args.len() == 7 && args[3] == "sweep" {
        sweep::report(&bench, &vars, &args[4..]);
        return;
    }
    if args.len() == 4 && args[3] == "dual" {
        dual::report();
        return;
    }
    if args.len() == 4 && args[3] == "libm" {
        libm::report();
        return;
    }
    if args.len() == 4 && args[3] == "jacobian" {
        // SAFETY: the library is the FMU just loaded, its functions of the FMI 2.0 types
        unsafe { jacobian::jacobian_cost(&bench, &vars) };
        return;
    }
    if args.len() == 4 && args[3] == "alloc" {
        // SAFETY: the linked FMU is called with its own GUID, one instance at a time
        let (per_step, per_get) = unsafe { allocations::allocations(&bench.guid, &bench.outputs) };
        // SAFETY: as for allocations: the linked FMU, its own GUID
        let per_me = unsafe { allocations::model_exchange_allocations(&bench.guid) };
        // SAFETY: as for allocations: one linked instance, freed inside
        let per_dd = unsafe { allocations::directional_allocations(&bench.guid) };
        println!(
            "result alloc_per_step={per_step} alloc_per_get={per_get} alloc_per_me={per_me} \
             alloc_per_directional={per_dd}"
        );
        return;
    }
    if args.len() == 6 && args[3] == "precision" {
        precision::precision(&bench, &vars, &args[4], &args[5], None);
        return;
    }
    if args.len() == 8 && args[3] == "precision" {
        // bench SO XML precision LIMIT REFERENCE KIND SETTING: one run of one configuration
        let setting: f64 = args[7].parse().expect("SETTING");
        precision::precision(&bench, &vars, &args[4], &args[5], Some((args[6].as_str(), setting)));
        return;
    }
    if args.len() == 5 {
        // one run of one path, for instruction counting under callgrind
        let h: f64 = args[4].parse().expect("STEP");
        let (_, e_y) = match args[3].as_str() {
            // SAFETY: run_fmu instantiates, runs and frees its own instance of the loaded FMU
            "fmu" => unsafe { bench.run_fmu(h) },
            _ => run_direct(h, &bench.outputs),
        };
        println!("{} {h}: final e_y {e_y:e}", args[3]);
        return;
    }
    println!(
        "DiffDriveRobot benchmark: paper scenario 0..20 s, every output read at every step \
         (the default adaptive solver; RK4 = solver 0 at h_max 1 ms)"
    );
    println!(
        "{:>8} {:>8} {:>14} {:>14} {:>10} {:>14} {:>14}",
        "step",
        "steps",
        "FMU ns/step",
        "direct ns/step",
        "FMU/direct",
        "(of medians)",
        "RK4 ns/step"
    );
    for h in [1e-4, 1e-3, 1e-2] {
        let n = (STOP / h).round();
        let reps = if h < 1e-3 { 9 } else { 41 };
        let (mut fmu, mut direct, mut rk4) = (Vec::new(), Vec::new(), Vec::new());
        for _ in 0..reps {
            // interleaved, so that machine noise hits all alike
            // SAFETY: one instance of the loaded FMU, made and freed inside run_fmu
            let (a, e_fmu) = unsafe { bench.run_fmu(h) };
            let (b, e_direct) = run_direct(h, &bench.outputs);
            // SAFETY: as run_fmu, with the solver parameter set before initialization
            let (c, _) = unsafe { bench.run_fmu_with(h, Some(0)) };
            assert_eq!(e_fmu, e_direct, "FMU and direct runs must compute the same numbers");
            fmu.push(a / n * 1e9);
            direct.push(b / n * 1e9);
            rk4.push(c / n * 1e9);
        }
        // the fastest of many interleaved runs estimates the cost without the machine's noise
        let min = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
        let (fm, dm, rm) = (min(&fmu), min(&direct), min(&rk4));
        let ratio_median = median(fmu) / median(direct);
        println!(
            "{h:>8} {n:>8} {fm:>14.1} {dm:>14.1} {:>10.3} {ratio_median:>14.3} {rm:>14.1}",
            fm / dm
        );
        println!(
            "result step={h} fmu_ns={fm:.2} direct_ns={dm:.2} ratio={:.4} ratio_median={ratio_median:.4} rk4_ns={rm:.2}",
            fm / dm
        );
    }

    let f = &bench.lib.f;
    let reps = 2000;
    let start = Instant::now();
    for _ in 0..reps {
        // SAFETY: a fresh instance, freed at once and never used again
        unsafe { (f.fmi2FreeInstance)(bench.instantiate()) };
    }
    let init_us = start.elapsed().as_secs_f64() / reps as f64 * 1e6;
    // SAFETY: instantiate returns a live instance or panics; freed at the end of main
    let c = unsafe { bench.instantiate() };
    let mut state = null_mut();
    let start = Instant::now();
    for _ in 0..reps {
        // SAFETY: c is live; state is NULL, then its own state, overwritten in place
        unsafe {
            (f.fmi2GetFMUstate)(c, &mut state);
            (f.fmi2SetFMUstate)(c, state);
        }
    }
    let state_ns = start.elapsed().as_secs_f64() / reps as f64 * 1e9;
    let mut size = 0;
    // SAFETY: state is the live FMU state of c written by fmi2GetFMUstate above
    unsafe { (f.fmi2SerializedFMUstateSize)(c, state, &mut size) };
    let mut buf = vec![0 as c_char; size];
    let start = Instant::now();
    for _ in 0..reps {
        // SAFETY: buf holds size bytes, the serialized size of the live state
        unsafe {
            (f.fmi2SerializeFMUstate)(c, state, buf.as_mut_ptr(), size);
            (f.fmi2DeSerializeFMUstate)(c, buf.as_ptr(), size, &mut state);
        }
    }
    let ser_ns = start.elapsed().as_secs_f64() / reps as f64 * 1e9;
    // SAFETY: the last use of state and of c, both live
    unsafe {
        (f.fmi2FreeFMUstate)(c, &mut state);
        (f.fmi2FreeInstance)(c);
    }
    println!("fmi2Instantiate .. fmi2ExitInitializationMode (and free): {init_us:.2} us");
    println!("fmi2GetFMUstate (overwriting) + fmi2SetFMUstate: {state_ns:.0} ns");
    println!("fmi2SerializeFMUstate + fmi2DeSerializeFMUstate ({size} bytes): {ser_ns:.0} ns");
    println!("result init_us={init_us:.3} state_ns={state_ns:.1} serialize_ns={ser_ns:.1} state_bytes={size}");

    // SAFETY: the linked FMU is called with its own GUID, one instance at a time
    let (per_step, per_get) = unsafe { allocations::allocations(&bench.guid, &bench.outputs) };
    // SAFETY: as for allocations: the linked FMU, its own GUID
    let per_me = unsafe { allocations::model_exchange_allocations(&bench.guid) };
    println!(
        "heap allocations per fmi2DoStep: {per_step}, per fmi2GetReal of all outputs: \
         {per_get}, per Model Exchange evaluation: {per_me}"
    );
    println!("result alloc_per_step={per_step} alloc_per_get={per_get} alloc_per_me={per_me}");
}
