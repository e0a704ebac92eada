//! `fmu-run [--fmi3] [--path-file NAME] <library> <modelDescription.xml>`: loads an FMU's
//! library as an importer does and runs its DefaultExperiment (the paper's Section 5
//! scenario), with the start values, at the experiment's step, through the FMI 2.0 functions
//! (or with `--fmi3` the FMI 3.0 ones and an FMI 3.0 description). With `--path-file` (FMI
//! 2.0) it sets path_type 5 and path_file NAME, and gives fmi2Instantiate the `resources`
//! folder beside the description as a `file:` URI. Prints one line per communication point: the bits of
//! t and of every Real (Float64) variable as 16 hex digits each, so that runs on different
//! platforms, and of the two standards, compare bit for bit. The platform tests run it
//! natively and, cross-built, under wine and qemu.
// a program that loads FMUs and calls them through C: unsafe is allowed, on the workspace's
// other rules
#![allow(unsafe_code)]

use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::fmt::Write as _;
use std::io::Write as _;
use std::ptr::null;

use fmu_importer::{default_experiment, scan_fmi3, scan_model_description, scan_variables};
use fmu_importer::{Callbacks, Library, OK};

extern "C" fn to_stderr3(
    _: *mut c_void,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    to_stderr(std::ptr::null_mut(), null(), status, category, message)
}

/// One output line: the bits of t and of each value.
fn line(out: &mut impl std::io::Write, t: f64, values: &[f64]) {
    let mut line = String::new();
    let _ = write!(line, "{:016x}", t.to_bits());
    for v in values {
        let _ = write!(line, " {:016x}", v.to_bits());
    }
    let _ = writeln!(out, "{line}");
}

/// The same run through the FMI 3.0 Co-Simulation functions.
fn run_fmi3(lib: &Library, xml: &str, (start, stop, step): (f64, f64, f64)) -> usize {
    let f = lib.fmi3().unwrap_or_else(|e| fail(&e));
    let (token, floats) = scan_fmi3(xml);
    let steps = ((stop - start) / step).round() as usize;
    let name = CString::new("fmu-run").unwrap();
    let token = CString::new(token).unwrap();
    let mut values = vec![0.0f64; floats.len()];
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    let expect = |status: c_int, call: &str| {
        if status != OK {
            fail(&format!("{call} returned {status}"));
        }
    };
    // SAFETY: the FMI 3.0 calling sequence with valid arguments; the instance is freed last.
    unsafe {
        let c = f.co_simulation(&name, &token, Some(to_stderr3));
        if c.is_null() {
            fail("fmi3InstantiateCoSimulation returned NULL");
        }
        let init = (f.fmi3EnterInitializationMode)(c, false, 0.0, start, true, stop);
        expect(init, "fmi3EnterInitializationMode");
        expect((f.fmi3ExitInitializationMode)(c), "fmi3ExitInitializationMode");
        let (mut event, mut terminate, mut early, mut last) = (false, false, false, 0.0);
        for k in 0..=steps {
            let t = start + k as f64 * step;
            if k > 0 {
                let t0 = start + (k - 1) as f64 * step;
                let status = (f.fmi3DoStep)(
                    c,
                    t0,
                    t - t0,
                    true,
                    &mut event,
                    &mut terminate,
                    &mut early,
                    &mut last,
                );
                expect(status, "fmi3DoStep");
                if event || terminate || early || last != t {
                    fail(&format!("fmi3DoStep to {t}: {event} {terminate} {early} {last}"));
                }
            }
            let n = floats.len();
            let status = (f.fmi3GetFloat64)(c, floats.as_ptr(), n, values.as_mut_ptr(), n);
            expect(status, "fmi3GetFloat64");
            line(&mut out, t, &values);
        }
        expect((f.fmi3Terminate)(c), "fmi3Terminate");
        (f.fmi3FreeInstance)(c);
    }
    let _ = out.flush();
    steps
}

extern "C" fn to_stderr(
    _: *mut c_void,
    name: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    let text = |p: *const c_char| {
        // SAFETY: the FMU passes NUL-terminated strings (or NULL) that outlive the call.
        (!p.is_null()).then(|| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
    };
    eprintln!(
        "[{}] status {status} {}: {}",
        text(name).unwrap_or_default(),
        text(category).unwrap_or_default(),
        text(message).unwrap_or_default()
    );
}

fn fail(what: &str) -> ! {
    eprintln!("fmu-run: {what}");
    std::process::exit(1)
}

fn main() {
    let mut args: Vec<String> = std::env::args().collect();
    let fmi3 = args.get(1).is_some_and(|a| a == "--fmi3");
    if fmi3 {
        args.remove(1);
    }
    let path_file = if args.get(1).is_some_and(|a| a == "--path-file") && args.len() > 2 {
        args.remove(1);
        Some(CString::new(args.remove(1)).unwrap_or_else(|e| fail(&e.to_string())))
    } else {
        None
    };
    if args.len() != 3 || (fmi3 && path_file.is_some()) {
        eprintln!("usage: fmu-run [--fmi3] [--path-file NAME] <library> <modelDescription.xml>");
        std::process::exit(2);
    }
    let lib = Library::open(&args[1]).unwrap_or_else(|e| fail(&e));
    let xml = std::fs::read_to_string(&args[2]).unwrap_or_else(|e| fail(&e.to_string()));
    if fmi3 {
        let experiment = default_experiment(&xml).unwrap_or_else(|| fail("no DefaultExperiment"));
        let steps = run_fmi3(&lib, &xml, experiment);
        eprintln!("fmu-run: {steps} FMI 3.0 steps");
        return;
    }
    let (guid, _) = scan_model_description(&xml);
    let variables = scan_variables(&xml);
    let reals: Vec<u32> = variables.iter().filter(|v| v.kind == "Real").map(|v| v.vr).collect();
    let vr_of = |name: &str| {
        variables.iter().find(|v| v.name == name).map(|v| v.vr).unwrap_or_else(|| fail(name))
    };
    let resources = path_file.as_ref().map(|_| {
        let uri = fmu_importer::resources_uri(&args[2]).unwrap_or_else(|e| fail(&e));
        CString::new(uri).unwrap()
    });
    let (start, stop, step) =
        default_experiment(&xml).unwrap_or_else(|| fail("no DefaultExperiment"));
    let steps = ((stop - start) / step).round() as usize;
    let callbacks = Callbacks {
        logger: Some(to_stderr),
        allocate_memory: std::ptr::null_mut(),
        free_memory: std::ptr::null_mut(),
        step_finished: std::ptr::null_mut(),
        component_environment: std::ptr::null_mut(),
    };
    let name = CString::new("fmu-run").unwrap();
    let guid = CString::new(guid).unwrap();
    let f = &lib.f;
    let mut values = vec![0.0f64; reals.len()];
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    // SAFETY: the FMI 2.0 calling sequence with valid arguments; the instance is freed last.
    unsafe {
        let location = resources.as_ref().map_or(null(), |r| r.as_ptr());
        let c = (f.fmi2Instantiate)(name.as_ptr(), 1, guid.as_ptr(), location, &callbacks, 0, 0);
        if c.is_null() {
            fail("fmi2Instantiate returned NULL");
        }
        let expect = |status: c_int, call: &str| {
            if status != OK {
                fail(&format!("{call} returned {status}"));
            }
        };
        if let Some(file) = &path_file {
            let (kind, name) = ([5], [file.as_ptr()]);
            expect((f.fmi2SetInteger)(c, &vr_of("path_type"), 1, kind.as_ptr()), "fmi2SetInteger");
            expect((f.fmi2SetString)(c, &vr_of("path_file"), 1, name.as_ptr()), "fmi2SetString");
        }
        expect((f.fmi2SetupExperiment)(c, 0, 0.0, start, 1, stop), "fmi2SetupExperiment");
        expect((f.fmi2EnterInitializationMode)(c), "fmi2EnterInitializationMode");
        expect((f.fmi2ExitInitializationMode)(c), "fmi2ExitInitializationMode");
        for k in 0..=steps {
            let t = start + k as f64 * step;
            if k > 0 {
                let t0 = start + (k - 1) as f64 * step;
                expect((f.fmi2DoStep)(c, t0, t - t0, 1), "fmi2DoStep");
            }
            let n = reals.len();
            expect((f.fmi2GetReal)(c, reals.as_ptr(), n, values.as_mut_ptr()), "fmi2GetReal");
            line(&mut out, t, &values);
        }
        expect((f.fmi2Terminate)(c), "fmi2Terminate");
        (f.fmi2FreeInstance)(c);
    }
    let _ = out.flush();
    eprintln!("fmu-run: {} steps, {} Real variables", steps, reals.len());
}
