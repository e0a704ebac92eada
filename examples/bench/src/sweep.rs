//! `bench SO XML sweep STEP STOP NAME,NAME,...` with the runs on stdin, one per line
//! `NAME=VALUE ...` (Real parameters; `adapt_coupling=0|1`): the FMU's own time per run of
//! a sweep (examples/robustness_sweep.py writes its runs), through the C ABI with exactly
//! the sweep's calls: fmi2Reset, fmi2SetupExperiment, the Sets, initialization, then a
//! fmi2DoStep of STEP and a fmi2GetReal of the named outputs per step up to STOP. The
//! fastest of three passes over all runs.

use std::io::Read;
use std::ptr::null;
use std::time::Instant;

use fmu_importer::OK;

pub fn report(bench: &crate::Bench, vars: &[(String, u32)], args: &[String]) {
    let vr =
        |name: &str| vars.iter().find(|(n, _)| n == name).unwrap_or_else(|| panic!("{name}")).1;
    let step: f64 = args[0].parse().expect("STEP");
    let stop: f64 = args[1].parse().expect("STOP");
    let outputs: Vec<u32> = args[2].split(',').map(vr).collect();
    let mut text = String::new();
    std::io::stdin().read_to_string(&mut text).expect("the runs on stdin");
    let runs: Vec<Vec<(u32, f64)>> = text
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            l.split_whitespace()
                .map(|kv| {
                    let (k, v) = kv.split_once('=').expect("NAME=VALUE");
                    (vr(k), v.parse().expect("a number"))
                })
                .collect()
        })
        .collect();
    let coupling = vr("adapt_coupling");
    let n = (stop / step).round() as usize;
    let f = &bench.lib.f;
    // SAFETY: the library's FMI 2.0 functions, in their calling sequence, on one live instance
    let best = unsafe {
        let c = (f.fmi2Instantiate)(
            c"sweep".as_ptr(),
            1,
            bench.guid.as_ptr(),
            null(),
            &bench.callbacks,
            0,
            0,
        );
        assert!(!c.is_null());
        let mut out = vec![0.0; outputs.len()];
        let mut best = f64::INFINITY;
        for _ in 0..3 {
            let start = Instant::now();
            for run in &runs {
                (f.fmi2Reset)(c);
                (f.fmi2SetupExperiment)(c, 0, 0.0, 0.0, 1, stop);
                for &(k, x) in run {
                    if k == coupling {
                        (f.fmi2SetBoolean)(c, &k, 1, &(x as i32));
                    } else {
                        (f.fmi2SetReal)(c, &k, 1, &x);
                    }
                }
                assert_eq!((f.fmi2EnterInitializationMode)(c), OK);
                assert_eq!((f.fmi2ExitInitializationMode)(c), OK);
                (f.fmi2GetReal)(c, outputs.as_ptr(), outputs.len(), out.as_mut_ptr());
                for k in 0..n {
                    if (f.fmi2DoStep)(c, k as f64 * step, step, 1) > 1 {
                        break;
                    }
                    (f.fmi2GetReal)(c, outputs.as_ptr(), outputs.len(), out.as_mut_ptr());
                }
                std::hint::black_box(&out);
            }
            best = best.min(start.elapsed().as_secs_f64() / runs.len() as f64);
        }
        (f.fmi2FreeInstance)(c);
        best
    };
    println!("result sweep runs={} fmu_us_per_run={:.2}", runs.len(), best * 1e6);
}
