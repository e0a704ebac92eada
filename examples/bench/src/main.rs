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

use std::alloc::{GlobalAlloc, Layout, System};
use std::ffi::{c_char, c_int, c_void, CString};
use std::hint::black_box;
use std::ptr::{null, null_mut};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

mod dual;
mod libm;
mod paths;
mod sweep;

use diffdrive_robot::Robot;
use linked_fmu::fmi2_exports as linked;

/// DiffDriveRobot's FMI 2.0 functions, linked into this process (the FMU's library has the
/// same ones; the model's crate exports none).
mod linked_fmu {
    fmi_glue::export_fmi2!(diffdrive_robot::FmuModel, unmangled);
}
use fmi_glue::variables::{start_values, states_and_derivatives};
use fmi_glue::ValueStore;
use fmi_glue::{Model, Phase};
use fmu_importer::{scan_model_description, Callbacks, Component, Library, Plain, OK};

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

pub struct Bench {
    lib: Library,
    guid: CString,
    outputs: Vec<u32>,
    /// the value reference of `solver` (an FMU of an older release has none: RK4 only)
    solver: Option<u32>,
    callbacks: Callbacks,
}

impl Bench {
    unsafe fn instantiate(&self) -> Component {
        self.instantiate_with(None)
    }

    /// An initialized instance, with `solver` set if given.
    unsafe fn instantiate_with(&self, solver: Option<i32>) -> Component {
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

    /// Seconds for the whole scenario through the C ABI at the FMU's defaults (or with
    /// `solver` set); the final e_y as a check.
    unsafe fn run_fmu(&self, h: f64) -> (f64, f64) {
        self.run_fmu_with(h, None)
    }

    unsafe fn run_fmu_with(&self, h: f64, solver: Option<i32>) -> (f64, f64) {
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

impl Bench {
    /// Seconds for the whole scenario through the FMI 3.0 functions of the same library.
    unsafe fn run_fmi3(&self, h: f64) -> (f64, f64) {
        let f = self.lib.fmi3().unwrap_or_else(|e| panic!("{e}"));
        let c = f.co_simulation(c"bench", &self.guid, None);
        assert!(!c.is_null());
        assert_eq!((f.fmi3EnterInitializationMode)(c, false, 0.0, 0.0, true, STOP), OK);
        assert_eq!((f.fmi3ExitInitializationMode)(c), OK);
        let n = (STOP / h).round() as usize;
        let mut out = vec![0.0; self.outputs.len()];
        let (mut event, mut stop, mut early, mut last) = (false, false, false, 0.0);
        let start = Instant::now();
        let mut t = 0.0;
        for _ in 0..n {
            (f.fmi3DoStep)(c, t, h, true, &mut event, &mut stop, &mut early, &mut last);
            let k = self.outputs.len();
            (f.fmi3GetFloat64)(c, self.outputs.as_ptr(), k, out.as_mut_ptr(), k);
            t += h;
        }
        let secs = start.elapsed().as_secs_f64();
        black_box(&out);
        (f.fmi3FreeInstance)(c);
        (secs, out[5])
    }
}

/// `bench SO XML fmi3`: FMI 3.0 against FMI 2.0 stepping, interleaved.
fn fmi3_against_fmi2(bench: &Bench) {
    println!("{:>8} {:>14} {:>14} {:>10}", "step", "FMI 2 ns/step", "FMI 3 ns/step", "3/2");
    for h in [1e-4, 1e-3, 1e-2] {
        let n = (STOP / h).round();
        let reps = if h < 1e-3 { 9 } else { 41 };
        let (mut two, mut three) = (Vec::new(), Vec::new());
        for _ in 0..reps {
            let (a, e2) = unsafe { bench.run_fmu(h) };
            let (b, e3) = unsafe { bench.run_fmi3(h) };
            assert_eq!(e2, e3, "both standards compute the same numbers");
            two.push(a / n * 1e9);
            three.push(b / n * 1e9);
        }
        let min = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
        let (a, b) = (min(&two), min(&three));
        let ratio_median = median(three) / median(two);
        println!("{h:>8} {a:>14.1} {b:>14.1} {:>10.3}", b / a);
        println!(
            "result fmi3 step={h} fmi2_ns={a:.2} fmi3_ns={b:.2} ratio={:.4} ratio_median={ratio_median:.4}",
            b / a
        );
    }
}

/// The cost of exact derivatives through the C ABI, Model Exchange at the paper's start, in
/// rounds interleaved: one evaluation (fmi2SetContinuousStates, fmi2GetDerivatives and
/// fmi2GetReal of every output) against one directional derivative (fmi2GetDirectionalDerivative
/// of every derivative and output along one known), and the whole Jacobian on the states and
/// v_ref: one directional derivative per known against the known count + 1 evaluations of
/// forward differences.
unsafe fn jacobian_cost(bench: &Bench, vars: &[(String, u32)]) {
    let f = &bench.lib.f;
    let c = (f.fmi2Instantiate)(
        c"jacobian".as_ptr(),
        0,
        bench.guid.as_ptr(),
        null(),
        &bench.callbacks,
        0,
        0,
    );
    assert!(!c.is_null());
    (f.fmi2SetupExperiment)(c, 0, 0.0, 0.0, 0, 0.0);
    (f.fmi2EnterInitializationMode)(c);
    (f.fmi2ExitInitializationMode)(c);
    let mut info = fmu_importer::EventInfo::default();
    (f.fmi2NewDiscreteStates)(c, &mut info);
    (f.fmi2EnterContinuousTimeMode)(c);
    let pairs = states_and_derivatives(Robot::VARIABLES);
    let nx = pairs.len();
    let v_ref = vars.iter().find(|(n, _)| n == "v_ref").expect("v_ref").1;
    let knowns: Vec<u32> = pairs.iter().map(|(x, _)| *x).chain([v_ref]).collect();
    let unknowns: Vec<u32> =
        pairs.iter().map(|(_, d)| *d).chain(bench.outputs.iter().copied()).collect();
    let mut x = vec![0.0; nx];
    (f.fmi2GetContinuousStates)(c, x.as_mut_ptr(), nx);
    let (mut dx, mut out) = (vec![0.0; nx], vec![0.0; bench.outputs.len()]);
    let mut sens = vec![0.0; unknowns.len()];
    let evaluate = |x: &[f64], dx: &mut [f64], out: &mut [f64]| {
        (f.fmi2SetContinuousStates)(c, x.as_ptr(), nx);
        assert_eq!((f.fmi2GetDerivatives)(c, dx.as_mut_ptr(), nx), OK);
        (f.fmi2GetReal)(c, bench.outputs.as_ptr(), bench.outputs.len(), out.as_mut_ptr());
    };
    let n = 4000;
    let (mut eval, mut dir, mut ad, mut fd) = (vec![], vec![], vec![], vec![]);
    for _ in 0..31 {
        let t = Instant::now();
        for _ in 0..n {
            evaluate(black_box(&x), &mut dx, &mut out);
        }
        eval.push(t.elapsed().as_secs_f64() / n as f64 * 1e9);
        let t = Instant::now();
        for k in 0..n {
            let known = &knowns[k % knowns.len()..][..1];
            let status = (f.fmi2GetDirectionalDerivative)(
                c,
                unknowns.as_ptr(),
                unknowns.len(),
                known.as_ptr(),
                1,
                [1.0].as_ptr(),
                sens.as_mut_ptr(),
            );
            assert_eq!(status, OK);
        }
        dir.push(t.elapsed().as_secs_f64() / n as f64 * 1e9);
        let jacobians = n / knowns.len();
        let t = Instant::now();
        for _ in 0..jacobians {
            for known in &knowns {
                (f.fmi2GetDirectionalDerivative)(
                    c,
                    unknowns.as_ptr(),
                    unknowns.len(),
                    known,
                    1,
                    [1.0].as_ptr(),
                    sens.as_mut_ptr(),
                );
                black_box(&sens);
            }
        }
        ad.push(t.elapsed().as_secs_f64() / jacobians as f64 * 1e9);
        let t = Instant::now();
        for _ in 0..jacobians {
            evaluate(&x, &mut dx, &mut out);
            for k in 0..nx {
                let mut moved = x.clone();
                moved[k] += 1e-7 * (1.0 + x[k].abs());
                evaluate(&moved, &mut dx, &mut out);
                black_box(&dx);
            }
            (f.fmi2SetReal)(c, &v_ref, 1, [1.0 + 1e-7].as_ptr());
            evaluate(&x, &mut dx, &mut out);
            (f.fmi2SetReal)(c, &v_ref, 1, [1.0].as_ptr());
        }
        fd.push(t.elapsed().as_secs_f64() / jacobians as f64 * 1e9);
    }
    (f.fmi2FreeInstance)(c);
    // FMI 3.0: one adjoint product J^T w (all unknowns, all knowns) against one direction
    let f3 = bench.lib.fmi3().expect("the FMI 3.0 functions");
    let c = f3.model_exchange(c"adjoint", &bench.guid, None);
    assert!(!c.is_null());
    (f3.fmi3EnterInitializationMode)(c, false, 0.0, 0.0, false, 0.0);
    (f3.fmi3ExitInitializationMode)(c);
    (f3.fmi3EnterContinuousTimeMode)(c);
    let w = vec![1.0; unknowns.len()];
    let mut jtw = vec![0.0; knowns.len()];
    let (mut dir3, mut adj) = (vec![], vec![]);
    for _ in 0..31 {
        let t = Instant::now();
        for k in 0..n {
            let known = &knowns[k % knowns.len()..][..1];
            let status = (f3.fmi3GetDirectionalDerivative)(
                c,
                unknowns.as_ptr(),
                unknowns.len(),
                known.as_ptr(),
                1,
                [1.0].as_ptr(),
                1,
                sens.as_mut_ptr(),
                sens.len(),
            );
            assert_eq!(status, OK);
        }
        dir3.push(t.elapsed().as_secs_f64() / n as f64 * 1e9);
        let products = n / knowns.len();
        let t = Instant::now();
        for _ in 0..products {
            let status = (f3.fmi3GetAdjointDerivative)(
                c,
                unknowns.as_ptr(),
                unknowns.len(),
                knowns.as_ptr(),
                knowns.len(),
                w.as_ptr(),
                w.len(),
                jtw.as_mut_ptr(),
                jtw.len(),
            );
            assert_eq!(status, OK);
            black_box(&jtw);
        }
        adj.push(t.elapsed().as_secs_f64() / products as f64 * 1e9);
    }
    (f3.fmi3FreeInstance)(c);
    let min = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
    let ratio = |a: &[f64], b: &[f64]| median(a.iter().zip(b).map(|(a, b)| a / b).collect());
    let (d3, aj) = (min(&dir3), min(&adj));
    let (e, d, a, fdm) = (min(&eval), min(&dir), min(&ad), min(&fd));
    println!(
        "derivatives (Model Exchange at the start, {} unknowns, {} knowns; fastest of 31 rounds, \
         ratios the median of the rounds'):",
        unknowns.len(),
        knowns.len()
    );
    println!(
        "  one evaluation {e:.0} ns, one directional derivative {d:.0} ns: {:.2}x",
        ratio(&dir, &eval)
    );
    println!(
        "  the Jacobian: {} directional derivatives {a:.0} ns, {} evaluations (forward \
         differences) {fdm:.0} ns: {:.2}x",
        knowns.len(),
        knowns.len() + 1,
        ratio(&ad, &fd)
    );
    println!(
        "  FMI 3.0: one directional derivative {d3:.0} ns, one adjoint product J^T w over the {} \
         knowns {aj:.0} ns: {:.2}x (a forward pass per known)",
        knowns.len(),
        ratio(&adj, &dir3)
    );
    println!(
        "result derivatives eval_ns={e:.1} directional_ns={d:.1} ratio={:.3} jacobian_ad_ns={a:.1} \
         jacobian_fd_ns={fdm:.1} jacobian_ratio={:.3} fmi3_directional_ns={d3:.1} \
         adjoint_ns={aj:.1} adjoint_ratio={:.3}",
        ratio(&dir, &eval),
        ratio(&ad, &fd),
        ratio(&adj, &dir3)
    );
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

/// An instance of the linked-in FMU (fmuType 0 ME, 1 CS), initialized, without a logger.
unsafe fn linked_instance(guid: &CString, kind: c_int) -> Component {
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

/// Allocations per fmi2GetDirectionalDerivative of every derivative along each state in
/// turn, Model Exchange, linked in-process, after the instance's first one (which finds the
/// variables' roles, once).
unsafe fn directional_allocations(guid: &CString) -> f64 {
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

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if !(3..=8).contains(&args.len()) {
        eprintln!(
            "usage: bench <DiffDriveRobot.so> <modelDescription.xml> [fmu|direct STEP | alloc | fmi3 | paths | jacobian | dual | sweep STEP STOP OUTPUTS | precision LIMIT.so REFERENCE.csv [KIND SETTING]]"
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
    if args.len() == 4 && args[3] == "fmi3" {
        fmi3_against_fmi2(&bench);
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
        unsafe { jacobian_cost(&bench, &vars) };
        return;
    }
    if args.len() == 4 && args[3] == "alloc" {
        let (per_step, per_get) = unsafe { allocations(&bench.guid, &bench.outputs) };
        let per_me = unsafe { model_exchange_allocations(&bench.guid) };
        let per_dd = unsafe { directional_allocations(&bench.guid) };
        println!(
            "result alloc_per_step={per_step} alloc_per_get={per_get} alloc_per_me={per_me} \
             alloc_per_directional={per_dd}"
        );
        return;
    }
    if args.len() == 6 && args[3] == "precision" {
        precision(&bench, &vars, &args[4], &args[5], None);
        return;
    }
    if args.len() == 8 && args[3] == "precision" {
        // bench SO XML precision LIMIT REFERENCE KIND SETTING: one run of one configuration
        let setting: f64 = args[7].parse().expect("SETTING");
        precision(&bench, &vars, &args[4], &args[5], Some((args[6].as_str(), setting)));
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
            let (a, e_fmu) = unsafe { bench.run_fmu(h) };
            let (b, e_direct) = run_direct(h, &bench.outputs);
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

const COMM: f64 = 0.01;
const POINTS: usize = 2001;
/// the errors of the work-precision table, in the order the C limit writes them
const ERRORS: [&str; 4] = ["e_y", "e_theta", "e_omega", "rho_hat"];

type LimitRun = unsafe extern "C" fn(f64, f64, *mut f64) -> std::ffi::c_long;

#[derive(Clone, Copy)]
enum Config {
    /// through the C ABI: `solver` 0 with h_max = setting, 1 with tolerance = setting
    Fmu { solver: i32, setting: f64 },
    /// the model's own step function, like `Fmu`
    Direct { solver: i32, setting: f64 },
    /// the C limit
    C { run: LimitRun, dp5: bool, setting: f64 },
}

impl Config {
    fn label(&self) -> (&'static str, f64) {
        match *self {
            Config::Fmu { solver: 0, setting } => ("fmu-rk4", setting),
            Config::Fmu { setting, .. } => ("fmu-dp5", setting),
            Config::Direct { solver: 0, setting } => ("direct-rk4", setting),
            Config::Direct { setting, .. } => ("direct-dp5", setting),
            Config::C { dp5: false, setting, .. } => ("c-rk4", setting),
            Config::C { setting, .. } => ("c-dp5", setting),
        }
    }
}

/// Value references of the work-precision run, looked up by name.
struct Names {
    solver: Option<u32>,
    h_max: u32,
    /// positions of [`ERRORS`] among the outputs
    read: [usize; 4],
}

impl Bench {
    /// Seconds for 0..20 s at 10 ms, the four errors at every point written to `out`.
    unsafe fn run_config(&self, names: &Names, cfg: Config, out: &mut [f64]) -> f64 {
        let f = &self.lib.f;
        let n = POINTS - 1;
        match cfg {
            Config::Fmu { solver, setting } => {
                let name = c"wp".as_ptr();
                let c =
                    (f.fmi2Instantiate)(name, 1, self.guid.as_ptr(), null(), &self.callbacks, 0, 0);
                if let Some(vr) = names.solver {
                    assert_eq!((f.fmi2SetInteger)(c, &vr, 1, &solver), OK);
                }
                let tol = if solver == 0 {
                    assert_eq!((f.fmi2SetReal)(c, &names.h_max, 1, &setting), OK);
                    (0, 0.0)
                } else {
                    (1, setting)
                };
                assert_eq!((f.fmi2SetupExperiment)(c, tol.0, tol.1, 0.0, 1, STOP), OK);
                assert_eq!((f.fmi2EnterInitializationMode)(c), OK);
                assert_eq!((f.fmi2ExitInitializationMode)(c), OK);
                let mut o = vec![0.0; self.outputs.len()];
                let copy = |o: &[f64], at: &mut [f64]| {
                    for (k, &i) in names.read.iter().enumerate() {
                        at[k] = o[i];
                    }
                };
                (f.fmi2GetReal)(c, self.outputs.as_ptr(), self.outputs.len(), o.as_mut_ptr());
                copy(&o, &mut out[..4]);
                let start = Instant::now();
                for i in 0..n {
                    (f.fmi2DoStep)(c, i as f64 * COMM, COMM, 1);
                    (f.fmi2GetReal)(c, self.outputs.as_ptr(), self.outputs.len(), o.as_mut_ptr());
                    copy(&o, &mut out[4 * (i + 1)..4 * (i + 2)]);
                }
                let secs = start.elapsed().as_secs_f64();
                (f.fmi2FreeInstance)(c);
                secs
            }
            Config::Direct { solver, setting } => {
                let (mut robot, mut values) = (Robot::default(), start_values::<Robot>());
                let vr = names.solver.expect("this release's model has a solver");
                values.integers_mut()[vr as usize] = solver;
                if solver == 0 {
                    values.reals_mut()[names.h_max as usize] = setting;
                }
                robot.update(&mut values, Phase::Start).unwrap();
                let first = self.outputs[0] as usize;
                let copy = |values: &<Robot as Model>::Values, at: &mut [f64]| {
                    let o = &values.reals()[first..first + self.outputs.len()];
                    for (k, &j) in names.read.iter().enumerate() {
                        at[k] = o[j];
                    }
                };
                copy(&values, &mut out[..4]);
                let start = Instant::now();
                for i in 0..n {
                    let _ = robot.step(&mut values, COMM, setting);
                    copy(&values, &mut out[4 * (i + 1)..4 * (i + 2)]);
                }
                start.elapsed().as_secs_f64()
            }
            Config::C { run, setting, .. } => {
                let start = Instant::now();
                let evals = run(COMM, setting, out.as_mut_ptr());
                let secs = start.elapsed().as_secs_f64();
                assert!(evals > 0, "the C limit failed");
                secs
            }
        }
    }
}

fn deviation(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

fn precision(
    bench: &Bench,
    vars: &[(String, u32)],
    limit: &str,
    reference_csv: &str,
    only: Option<(&str, f64)>,
) {
    let lib = Plain::open(limit).unwrap_or_else(|e| panic!("{limit}: {e}"));
    let sym = |name: &std::ffi::CStr| {
        let p = lib.symbol(name);
        assert!(!p.is_null(), "{name:?} missing in {limit}");
        // SAFETY: limit.c defines these with the LimitRun signature.
        unsafe { std::mem::transmute::<*mut c_void, LimitRun>(p) }
    };
    let (rk4, dp5, rk4_ld) =
        (sym(c"limit_rk4_double"), sym(c"limit_dp5_double"), sym(c"limit_rk4_long_double"));
    let vr = |name: &str| vars.iter().find(|(n, _)| n == name).expect("in the XML").1;
    let read = ERRORS.map(|name| {
        let v = vr(name);
        bench.outputs.iter().position(|&o| o == v).expect("an output")
    });
    let solver = vars.iter().find(|(n, _)| n == "solver").map(|v| v.1);
    let names = Names { solver, h_max: vr("h_max"), read };

    let mut reference = vec![0.0; 4 * POINTS];
    let mut coarser = vec![0.0; 4 * POINTS];
    let fine = if only.is_some() { 1e-3 } else { 1e-5 };
    unsafe {
        assert!(rk4_ld(COMM, fine, reference.as_mut_ptr()) > 0);
        assert!(rk4_ld(COMM, 2.0 * fine, coarser.as_mut_ptr()) > 0);
    }
    println!(
        "reference: long-double RK4 of the C limit at {} us; its distance to the one at {} us: {:.1e}",
        fine * 1e6,
        2.0 * fine * 1e6,
        deviation(&reference, &coarser)
    );
    println!("result reference_change={:e}", deviation(&reference, &coarser));
    let mut csv = String::from("time,e_y,e_theta,e_omega,rho_hat\n");
    for i in 0..POINTS {
        let row = &reference[4 * i..4 * i + 4];
        csv +=
            &format!("{:?},{:?},{:?},{:?},{:?}\n", i as f64 * COMM, row[0], row[1], row[2], row[3]);
    }
    std::fs::write(reference_csv, csv).expect("reference.csv");

    let mut configs = Vec::new();
    for h in [1e-3, 2e-3, 5e-3, 1e-2] {
        configs.push(Config::Fmu { solver: 0, setting: h });
        configs.push(Config::C { run: rk4, dp5: false, setting: h });
    }
    configs.push(Config::Direct { solver: 0, setting: 1e-3 });
    configs.push(Config::Direct { solver: 1, setting: 1e-8 });
    for tol in [1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12] {
        configs.push(Config::Fmu { solver: 1, setting: tol });
        configs.push(Config::C { run: dp5, dp5: true, setting: tol });
    }
    if let Some(pick) = only {
        // one run of one configuration, for callgrind or perf
        let cfg = configs.iter().find(|c| c.label() == pick).expect("a configuration");
        let mut out = vec![0.0; 4 * POINTS];
        // BENCH_REPEAT runs (default 1; more for perf), the fastest printed
        let repeat = std::env::var("BENCH_REPEAT").ok().and_then(|r| r.parse().ok()).unwrap_or(1);
        let secs = (0..repeat.max(1))
            .map(|_| unsafe { bench.run_config(&names, *cfg, &mut out) })
            .fold(f64::INFINITY, f64::min);
        println!("{pick:?}: {:.1} us, error {:.2e}", secs * 1e6, deviation(&out, &reference));
        return;
    }
    let mut times = vec![Vec::new(); configs.len()];
    let mut errors = vec![0.0; configs.len()];
    let mut out = vec![0.0; 4 * POINTS];
    for _ in 0..31 {
        // round-robin: machine noise hits every configuration alike
        for (k, cfg) in configs.iter().enumerate() {
            times[k].push(unsafe { bench.run_config(&names, *cfg, &mut out) });
            errors[k] = deviation(&out, &reference);
        }
    }
    println!(
        "work-precision, 0..20 s at 10 ms communication steps (fastest of 31 interleaved runs):"
    );
    println!("{:>12} {:>10} {:>14} {:>10}", "integrator", "setting", "us per run", "max error");
    for (k, cfg) in configs.iter().enumerate() {
        let ns = times[k].iter().copied().fold(f64::INFINITY, f64::min) * 1e9;
        let (kind, setting) = cfg.label();
        println!("{kind:>12} {setting:>10.0e} {:>14.1} {:>10.2e}", ns / 1e3, errors[k]);
        println!("wp kind={kind} setting={setting:e} ns={ns:.0} error={:e}", errors[k]);
    }
}

fn model_description_causality_output() -> model_description::Causality {
    model_description::Causality::Output
}
