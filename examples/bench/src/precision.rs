//! `bench SO XML precision LIMIT REFERENCE`: the work-precision table of the FMU, the
//! model's own step function and the C limit, interleaved.

use super::*;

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
    ///
    /// # Safety
    /// The loaded library is an FMU whose functions have the standard's types, and the
    /// instances passed in are live.
    unsafe fn run_config(&self, names: &Names, cfg: Config, out: &mut [f64]) -> f64 {
        // SAFETY: run_config's contract (its # Safety), which its caller keeps
        // SAFETY: rk4_ld writes 4 * POINTS values, the length of both buffers
        unsafe {
            let f = &self.lib.f;
            let n = POINTS - 1;
            match cfg {
                Config::Fmu { solver, setting } => {
                    let name = c"wp".as_ptr();
                    let c = (f.fmi2Instantiate)(
                        name,
                        1,
                        self.guid.as_ptr(),
                        null(),
                        &self.callbacks,
                        0,
                        0,
                    );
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
                        (f.fmi2GetReal)(
                            c,
                            self.outputs.as_ptr(),
                            self.outputs.len(),
                            o.as_mut_ptr(),
                        );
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
}

pub(crate) fn deviation(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

pub(crate) fn precision(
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
    // SAFETY: rk4_ld writes 4 * POINTS values, the length of both buffers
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
            // SAFETY: run_config makes, runs and frees its own instance of the loaded FMU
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
            // SAFETY: as above: one instance per run, out of the length run_config fills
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

pub(crate) fn model_description_causality_output() -> model_description::Causality {
    model_description::Causality::Output
}
