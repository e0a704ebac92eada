//! Drives an FMU's library through a full co-simulation, a Model Exchange run and the
//! hostile calls of the Python suite, natively, so that valgrind memcheck can watch every
//! byte: `memcheck <library> <modelDescription.xml>`, for any of the three FMUs (the robot's
//! own scenarios only where its variables exist); `memcheck --fmi3 <library> <FMI 3.0
//! modelDescription.xml>` the same through the FMI 3.0 functions. Exits non-zero on a wrong
//! status.
// a program that loads FMUs and calls them through C: unsafe is allowed, on the workspace's
// other rules
#![allow(unsafe_code)]

use std::ffi::{c_char, c_int, c_void, CString};
use std::ptr::{null, null_mut};
use std::sync::atomic::{AtomicUsize, Ordering};

use fmu_importer::{
    model_exchange_sizes, scan_fmi3, scan_variables, Callbacks, Component, EventInfo, Library,
    Scanned, DISCARD, ERROR, OK,
};

static MESSAGES: AtomicUsize = AtomicUsize::new(0);

extern "C" fn logger(
    _: *mut c_void,
    _: *const c_char,
    _: c_int,
    _: *const c_char,
    _: *const c_char,
) {
    MESSAGES.fetch_add(1, Ordering::Relaxed);
}

macro_rules! expect {
    ($status:expr, $want:expr) => {{
        let got = $status;
        if got != $want {
            eprintln!(
                "{}:{}: {} returned {got}, expected {}",
                file!(),
                line!(),
                stringify!($status),
                $want
            );
            std::process::exit(1);
        }
    }};
}

const MODEL_EXCHANGE: c_int = 0;
const CO_SIMULATION: c_int = 1;

struct Run<'a> {
    lib: &'a Library,
    guid: CString,
    variables: Vec<Scanned>,
    /// continuous states and event indicators (Model Exchange)
    nx: usize,
    nz: usize,
    callbacks: Callbacks,
}

impl Run<'_> {
    fn vr(&self, name: &str) -> u32 {
        self.variables.iter().find(|v| v.name == name).map(|v| v.vr).expect("variable")
    }

    fn has(&self, name: &str) -> bool {
        self.variables.iter().any(|v| v.name == name)
    }

    /// The first variable of a causality.
    fn first(&self, causality: &str) -> u32 {
        self.variables.iter().find(|v| v.causality == causality).map(|v| v.vr).expect(causality)
    }

    fn reals(&self) -> Vec<u32> {
        self.variables.iter().filter(|v| v.kind == "Real").map(|v| v.vr).collect()
    }

    /// # Safety
    /// The loaded library is an FMU whose functions have the standard's types, and the
    /// instances passed in are live.
    unsafe fn instantiate(&self, name: &str) -> Component {
        // SAFETY: instantiate's contract (its # Safety), which its caller keeps
        unsafe { self.instantiate_as(name, CO_SIMULATION) }
    }

    /// # Safety
    /// The loaded library is an FMU whose functions have the standard's types, and the
    /// instances passed in are live.
    unsafe fn instantiate_as(&self, name: &str, kind: c_int) -> Component {
        // SAFETY: instantiate_as's contract (its # Safety), which its caller keeps
        unsafe {
            let name = CString::new(name).unwrap();
            let c = (self.lib.f.fmi2Instantiate)(
                name.as_ptr(),
                kind,
                self.guid.as_ptr(),
                null(),
                &self.callbacks,
                0,
                0,
            );
            assert!(!c.is_null());
            c
        }
    }

    /// # Safety
    /// The loaded library is an FMU whose functions have the standard's types, and the
    /// instances passed in are live.
    unsafe fn set(&self, c: Component, name: &str, value: f64) -> c_int {
        // SAFETY: set's contract (its # Safety), which its caller keeps
        unsafe { (self.lib.f.fmi2SetReal)(c, &self.vr(name), 1, &value) }
    }

    /// # Safety
    /// The loaded library is an FMU whose functions have the standard's types, and the
    /// instances passed in are live.
    unsafe fn initialize(&self, c: Component, values: &[(&str, f64)]) -> c_int {
        // SAFETY: initialize's contract (its # Safety), which its caller keeps
        unsafe {
            let f = &self.lib.f;
            expect!((f.fmi2SetupExperiment)(c, 0, 0.0, 0.0, 1, 20.0), OK);
            for (n, v) in values {
                expect!(self.set(c, n, *v), OK);
            }
            expect!((f.fmi2EnterInitializationMode)(c), OK);
            (f.fmi2ExitInitializationMode)(c)
        }
    }

    /// A path file (path_type 5) of the FMU's resources, found through the
    /// fmuResourceLocation URI: run, Strings set, read and refused, FMU states with the
    /// String, a refused file and a reset, a megabyte String.
    ///
    /// # Safety
    /// The loaded library is an FMU whose functions have the standard's types, and the
    /// instances passed in are live.
    unsafe fn path_files(&self, xml: &str) {
        // SAFETY: path_files's contract (its # Safety), which its caller keeps
        unsafe {
            let f = &self.lib.f;
            let uri =
                CString::new(fmu_importer::resources_uri(xml).expect("a resources URI")).unwrap();
            let name = CString::new("paths").unwrap();
            let c = (f.fmi2Instantiate)(
                name.as_ptr(),
                1,
                self.guid.as_ptr(),
                uri.as_ptr(),
                &self.callbacks,
                0,
                0,
            );
            assert!(!c.is_null());
            let (kind, file) = (self.vr("path_type"), self.vr("path_file"));
            let set_file = |text: &[u8]| {
                let text = CString::new(text).unwrap();
                (f.fmi2SetString)(c, &file, 1, &text.as_ptr())
            };
            expect!((f.fmi2SetupExperiment)(c, 0, 0.0, 0.0, 1, 20.0), OK);
            expect!((f.fmi2SetInteger)(c, &kind, 1, &5), OK);
            expect!(set_file(b"no-such-file.xodr"), OK);
            expect!((f.fmi2SetString)(c, &file, 1, &null()), ERROR);
            expect!(set_file(b"\xff\xfe.xodr"), ERROR);
            expect!((f.fmi2EnterInitializationMode)(c), OK);
            expect!((f.fmi2ExitInitializationMode)(c), ERROR);
            expect!((f.fmi2Reset)(c), OK);
            expect!((f.fmi2SetupExperiment)(c, 0, 0.0, 0.0, 1, 20.0), OK);
            expect!((f.fmi2SetInteger)(c, &kind, 1, &5), OK);
            let big = vec![b'd'; 1 << 20];
            expect!(set_file(&big), OK);
            expect!(set_file(b"s-bend.xodr"), OK);
            expect!((f.fmi2EnterInitializationMode)(c), OK);
            let mut got: *const c_char = null();
            expect!((f.fmi2GetString)(c, &file, 1, &mut got), OK);
            assert_eq!(std::ffi::CStr::from_ptr(got).to_bytes(), b"s-bend.xodr");
            expect!((f.fmi2ExitInitializationMode)(c), OK);
            let mut state = null_mut();
            let (mut t, mut saved_at) = (0.0, 0.0);
            for k in 0..2000 {
                expect!((f.fmi2DoStep)(c, t, 1e-2, 1), OK);
                t += 1e-2;
                if k == 500 {
                    expect!((f.fmi2GetFMUstate)(c, &mut state), OK);
                    saved_at = t;
                }
            }
            expect!((f.fmi2SetFMUstate)(c, state), OK);
            let mut size = 0;
            expect!((f.fmi2SerializedFMUstateSize)(c, state, &mut size), OK);
            let mut bytes = vec![0 as c_char; size];
            expect!((f.fmi2SerializeFMUstate)(c, state, bytes.as_mut_ptr(), size), OK);
            let mut copy = null_mut();
            expect!((f.fmi2DeSerializeFMUstate)(c, bytes.as_ptr(), size, &mut copy), OK);
            expect!((f.fmi2SetFMUstate)(c, copy), OK);
            expect!((f.fmi2DoStep)(c, saved_at, 1e-2, 1), OK);
            expect!((f.fmi2FreeFMUstate)(c, &mut state), OK);
            expect!((f.fmi2Terminate)(c), OK);
            (f.fmi2FreeInstance)(c);
        }
    }

    /// The default experiment at 1 ms, reading every Real variable at every step.
    ///
    /// # Safety
    /// The loaded library is an FMU whose functions have the standard's types, and the
    /// instances passed in are live.
    unsafe fn full_simulation(&self) {
        // SAFETY: full_simulation's contract (its # Safety), which its caller keeps
        unsafe {
            let f = &self.lib.f;
            let c = self.instantiate("full");
            expect!(self.initialize(c, &[]), OK);
            let all = self.reals();
            let mut out = vec![0.0; all.len()];
            let mut t = 0.0;
            for _ in 0..20_000 {
                expect!((f.fmi2DoStep)(c, t, 1e-3, 1), OK);
                expect!((f.fmi2GetReal)(c, all.as_ptr(), all.len(), out.as_mut_ptr()), OK);
                t += 1e-3;
            }
            assert!(out.iter().all(|v| v.is_finite()));
            if self.has("e_y_0") {
                let e_y = all.iter().position(|v| *v == self.vr("e_y")).unwrap();
                assert!(out[e_y].abs() < 1e-3);
            }
            expect!((f.fmi2Terminate)(c), OK);
            (f.fmi2FreeInstance)(c);
        }
    }

    /// Model Exchange: event mode, continuous-time mode with explicit Euler steps through
    /// every ME function, FMU states, and the refusals of bad sizes, NULL and NaN.
    ///
    /// # Safety
    /// The loaded library is an FMU whose functions have the standard's types, and the
    /// instances passed in are live.
    unsafe fn model_exchange(&self) {
        // SAFETY: model_exchange's contract (its # Safety), which its caller keeps
        unsafe {
            let f = &self.lib.f;
            let (nx, nz) = (self.nx, self.nz);
            let c = self.instantiate_as("me", MODEL_EXCHANGE);
            let mut nominals = vec![0.0; nx];
            expect!((f.fmi2GetNominalsOfContinuousStates)(c, nominals.as_mut_ptr(), nx), OK);
            expect!((f.fmi2DoStep)(c, 0.0, 0.1, 1), ERROR);
            expect!(self.initialize(c, &[]), OK);
            let mut info = EventInfo::default();
            expect!((f.fmi2NewDiscreteStates)(c, null_mut()), ERROR);
            expect!((f.fmi2NewDiscreteStates)(c, &mut info), OK);
            expect!((f.fmi2EnterContinuousTimeMode)(c), OK);
            let (mut x, mut dx, mut z) = (vec![0.0; nx], vec![0.0; nx], vec![0.0; nz + 1]);
            expect!((f.fmi2GetContinuousStates)(c, x.as_mut_ptr(), nx), OK);
            let (mut event, mut stop) = (0, 0);
            let h = 1e-3;
            for k in 1..=2000 {
                expect!((f.fmi2GetDerivatives)(c, dx.as_mut_ptr(), nx), OK);
                for (a, b) in x.iter_mut().zip(&dx) {
                    *a += h * b;
                }
                expect!((f.fmi2SetTime)(c, k as f64 * h), OK);
                expect!((f.fmi2SetContinuousStates)(c, x.as_ptr(), nx), OK);
                expect!((f.fmi2GetEventIndicators)(c, z.as_mut_ptr(), nz), OK);
                expect!((f.fmi2CompletedIntegratorStep)(c, 1, &mut event, &mut stop), OK);
                assert!(event == 0 && stop == 0 && z[..nz].iter().all(|v| *v > 0.0));
            }
            // refusals that change nothing
            expect!((f.fmi2GetDerivatives)(c, dx.as_mut_ptr(), nx + 1), ERROR);
            expect!((f.fmi2GetDerivatives)(c, null_mut(), nx), ERROR);
            expect!((f.fmi2SetContinuousStates)(c, null(), nx), ERROR);
            expect!((f.fmi2GetEventIndicators)(c, z.as_mut_ptr(), nz + 1), ERROR);
            expect!((f.fmi2CompletedIntegratorStep)(c, 1, null_mut(), null_mut()), ERROR);
            let nan = vec![f64::NAN; nx];
            expect!((f.fmi2SetContinuousStates)(c, nan.as_ptr(), nx), ERROR);
            expect!((f.fmi2SetTime)(c, f64::INFINITY), ERROR);
            // an FMU state taken in continuous-time mode, serialized and restored
            let mut state: *mut c_void = null_mut();
            expect!((f.fmi2GetFMUstate)(c, &mut state), OK);
            let mut size = 0usize;
            expect!((f.fmi2SerializedFMUstateSize)(c, state, &mut size), OK);
            let mut bytes = vec![0 as c_char; size];
            expect!((f.fmi2SerializeFMUstate)(c, state, bytes.as_mut_ptr(), size), OK);
            let mut copy: *mut c_void = null_mut();
            expect!((f.fmi2DeSerializeFMUstate)(c, bytes.as_ptr(), size, &mut copy), OK);
            expect!((f.fmi2SetFMUstate)(c, copy), OK);
            let mut back = vec![0.0; nx];
            expect!((f.fmi2GetContinuousStates)(c, back.as_mut_ptr(), nx), OK);
            assert!(back == x, "the restored state is the state");
            // a Co-Simulation instance refuses the Model Exchange state
            let cs = self.instantiate("cs");
            expect!((f.fmi2SetFMUstate)(cs, copy), ERROR);
            expect!((f.fmi2SetTime)(cs, 0.0), ERROR);
            (f.fmi2FreeInstance)(cs);
            expect!((f.fmi2FreeFMUstate)(c, &mut state), OK);
            expect!((f.fmi2FreeFMUstate)(c, &mut copy), OK);
            expect!((f.fmi2EnterEventMode)(c), OK);
            expect!((f.fmi2NewDiscreteStates)(c, &mut info), OK);
            expect!((f.fmi2Terminate)(c), OK);
            (f.fmi2FreeInstance)(c);
        }
    }

    /// # Safety
    /// The loaded library is an FMU whose functions have the standard's types, and the
    /// instances passed in are live.
    unsafe fn hostile(&self) {
        // SAFETY: hostile's contract (its # Safety), which its caller keeps
        unsafe {
            let f = &self.lib.f;
            // NULL instance everywhere
            expect!((f.fmi2DoStep)(null_mut(), 0.0, 0.1, 1), ERROR);
            expect!((f.fmi2GetReal)(null_mut(), null(), 3, null_mut()), ERROR);
            expect!((f.fmi2SetFMUstate)(null_mut(), null_mut()), ERROR);
            expect!((f.fmi2Reset)(null_mut()), ERROR);
            (f.fmi2FreeInstance)(null_mut());
            // instantiation refusals
            let name = CString::new("r").unwrap();
            let bad = CString::new("{bad}").unwrap();
            assert!((f.fmi2Instantiate)(
                null(),
                1,
                self.guid.as_ptr(),
                null(),
                &self.callbacks,
                0,
                0
            )
            .is_null());
            assert!((f.fmi2Instantiate)(
                name.as_ptr(),
                1,
                bad.as_ptr(),
                null(),
                &self.callbacks,
                0,
                0
            )
            .is_null());
            assert!((f.fmi2Instantiate)(
                name.as_ptr(),
                7,
                self.guid.as_ptr(),
                null(),
                &self.callbacks,
                0,
                0
            )
            .is_null());
            assert!((f.fmi2Instantiate)(
                name.as_ptr(),
                1,
                self.guid.as_ptr(),
                null(),
                null(),
                0,
                0
            )
            .is_null());

            let c = self.instantiate("hostile");
            let (parameter, output) = (self.first("parameter"), self.first("output"));
            expect!((f.fmi2DoStep)(c, 0.0, 0.1, 1), ERROR);
            expect!((f.fmi2SetReal)(c, &parameter, 1, &f64::NAN), ERROR);
            expect!((f.fmi2SetReal)(c, &output, 1, &1.0), ERROR);
            let unknown = 10_000u32;
            let mut v = 0.0;
            expect!((f.fmi2SetReal)(c, &unknown, 1, &v), ERROR);
            let cats = [CString::new("nope").unwrap()];
            let cat_ptrs: Vec<*const c_char> = cats.iter().map(|c| c.as_ptr()).collect();
            expect!((f.fmi2SetDebugLogging)(c, 1, 1, cat_ptrs.as_ptr()), ERROR);
            if self.has("J") {
                expect!(self.initialize(c, &[("J", -1.0)]), ERROR);
                expect!((f.fmi2GetReal)(c, &self.vr("J"), 1, &mut v), OK);
            }
            expect!((f.fmi2Reset)(c), OK);
            expect!(self.initialize(c, &[]), OK);
            expect!((f.fmi2GetReal)(c, &unknown, 1, &mut v), ERROR);
            expect!((f.fmi2GetReal)(c, null(), 1, &mut v), ERROR);
            let mut i: c_int = 0;
            expect!((f.fmi2GetInteger)(c, &output, 1, &mut i), ERROR);
            expect!((f.fmi2GetBoolean)(c, &0, 1, &mut i), ERROR);
            let mut s: *const c_char = null();
            expect!((f.fmi2GetString)(c, &0, 1, &mut s), ERROR);
            expect!((f.fmi2DoStep)(c, 0.0, f64::NAN, 1), ERROR);
            expect!((f.fmi2DoStep)(c, 1.0, 0.1, 1), ERROR);
            // partial derivatives: nothing asked is fine; every output along the first input
            // (all three FMUs have one), then NULL arrays and a fixed parameter as a known
            expect!(
                (f.fmi2GetDirectionalDerivative)(c, null(), 0, null(), 0, null(), null_mut()),
                OK
            );
            let outputs: Vec<u32> = self
                .variables
                .iter()
                .filter(|v| v.causality == "output" && v.kind == "Real")
                .map(|v| v.vr)
                .collect();
            let (input, seed) = (self.first("input"), [1.0]);
            let mut sensitivity = vec![f64::NAN; outputs.len()];
            let (n, out) = (outputs.len(), sensitivity.as_mut_ptr());
            expect!(
                (f.fmi2GetDirectionalDerivative)(
                    c,
                    outputs.as_ptr(),
                    n,
                    &input,
                    1,
                    seed.as_ptr(),
                    out
                ),
                OK
            );
            assert!(sensitivity.iter().all(|x| x.is_finite()), "finite derivatives");
            expect!(
                (f.fmi2GetDirectionalDerivative)(c, null(), n, &input, 1, seed.as_ptr(), out),
                ERROR
            );
            expect!(
                (f.fmi2GetDirectionalDerivative)(c, outputs.as_ptr(), n, &input, 1, null(), out),
                ERROR
            );
            // m is a fixed parameter of all three: no known after initialization
            let fixed = self.vr("m");
            expect!(
                (f.fmi2GetDirectionalDerivative)(
                    c,
                    outputs.as_ptr(),
                    n,
                    &fixed,
                    1,
                    seed.as_ptr(),
                    out
                ),
                ERROR
            );

            // FMU states: get, serialize, refuse bad buffers, restore
            let mut state: *mut c_void = null_mut();
            expect!((f.fmi2DoStep)(c, 0.0, 0.5, 1), OK);
            expect!((f.fmi2GetFMUstate)(c, &mut state), OK);
            expect!((f.fmi2GetFMUstate)(c, &mut state), OK); // overwrite in place
            let mut size = 0usize;
            expect!((f.fmi2SerializedFMUstateSize)(c, state, &mut size), OK);
            let mut bytes = vec![0 as c_char; size];
            expect!((f.fmi2SerializeFMUstate)(c, state, bytes.as_mut_ptr(), size - 1), ERROR);
            expect!((f.fmi2SerializeFMUstate)(c, state, bytes.as_mut_ptr(), size), OK);
            let mut other: *mut c_void = null_mut();
            for n in [0, 1, 27, size / 2, size - 1] {
                expect!((f.fmi2DeSerializeFMUstate)(c, bytes.as_ptr(), n, &mut other), ERROR);
            }
            let mut corrupt = bytes.clone();
            corrupt[size / 2] ^= 1;
            expect!((f.fmi2DeSerializeFMUstate)(c, corrupt.as_ptr(), size, &mut other), ERROR);
            assert!(other.is_null());
            expect!((f.fmi2DeSerializeFMUstate)(c, bytes.as_ptr(), size, &mut other), OK);
            expect!((f.fmi2DoStep)(c, 0.5, 0.5, 1), OK);
            expect!((f.fmi2SetFMUstate)(c, other), OK);
            expect!((f.fmi2DoStep)(c, 0.5, 0.5, 1), OK);
            expect!((f.fmi2SetFMUstate)(c, null_mut()), ERROR);
            let freed = state;
            expect!((f.fmi2FreeFMUstate)(c, &mut state), OK);
            expect!((f.fmi2FreeFMUstate)(c, &mut other), OK);
            expect!((f.fmi2FreeFMUstate)(c, &mut other), OK); // NULL again: no-op

            // a freed state, and made-up ones: looked up, never read
            let mut again = freed;
            expect!((f.fmi2FreeFMUstate)(c, &mut again), ERROR);
            expect!((f.fmi2SetFMUstate)(c, freed), ERROR);
            expect!((f.fmi2SetFMUstate)(c, bytes.as_mut_ptr() as *mut c_void), ERROR);
            expect!((f.fmi2SetFMUstate)(c, 8 as *mut c_void), ERROR);
            // states the importer never frees are freed with the instance (section 2.1.5)
            for _ in 0..3 {
                let mut kept: *mut c_void = null_mut();
                expect!((f.fmi2GetFMUstate)(c, &mut kept), OK);
                expect!((f.fmi2DeSerializeFMUstate)(c, bytes.as_ptr(), size, &mut null_mut()), OK);
            }
            (f.fmi2FreeInstance)(c);
            if self.has("e_y_0") {
                self.robot_singularity();
            }
        }
    }

    /// The robot aimed at the centre of its circle: a co-simulation step ends with Discard
    /// and a valid state; a Model Exchange run ends at the event with terminateSimulation.
    ///
    /// # Safety
    /// The loaded library is an FMU whose functions have the standard's types, and the
    /// instances passed in are live.
    unsafe fn robot_singularity(&self) {
        // SAFETY: robot_singularity's contract (its # Safety), which its caller keeps
        unsafe {
            let f = &self.lib.f;
            let mut v = 0.0;
            let c = self.instantiate("discard");
            let aim = [
                ("J", 1e6),
                ("k1", 1e-9),
                ("e_y_0", 1.5),
                ("e_theta_0", std::f64::consts::FRAC_PI_2),
                ("e_omega_0", 1.5),
            ];
            expect!(self.initialize(c, &aim), OK);
            expect!((f.fmi2DoStep)(c, 0.0, 1.0, 1), DISCARD);
            let mut last = 0.0;
            expect!((f.fmi2GetRealStatus)(c, 2, &mut last), OK);
            assert!(last > 0.45 && last <= 0.5);
            expect!((f.fmi2GetReal)(c, &self.vr("tau1"), 1, &mut v), OK);
            assert!(v.is_finite());
            expect!((f.fmi2DoStep)(c, last, 0.1, 1), ERROR);
            expect!((f.fmi2Terminate)(c), OK);
            expect!((f.fmi2Reset)(c), OK);
            (f.fmi2FreeInstance)(c);

            let c = self.instantiate_as("event", MODEL_EXCHANGE);
            expect!(self.initialize(c, &aim), OK);
            let mut info = EventInfo::default();
            expect!((f.fmi2NewDiscreteStates)(c, &mut info), OK);
            expect!((f.fmi2EnterContinuousTimeMode)(c), OK);
            let mut x = vec![0.0; self.nx];
            expect!((f.fmi2GetContinuousStates)(c, x.as_mut_ptr(), self.nx), OK);
            (x[0], x[1]) = (-1e-3, 0.0); // just past the centre
            expect!((f.fmi2SetContinuousStates)(c, x.as_ptr(), self.nx), OK);
            expect!((f.fmi2EnterEventMode)(c), OK);
            expect!((f.fmi2NewDiscreteStates)(c, &mut info), 1); // fmi2Warning
            assert!(info.terminate_simulation == 1);
            expect!((f.fmi2Terminate)(c), OK);
            (f.fmi2FreeInstance)(c);
        }
    }

    /// Several instances stepped in turn must give the same numbers as one alone.
    ///
    /// # Safety
    /// The loaded library is an FMU whose functions have the standard's types, and the
    /// instances passed in are live.
    unsafe fn many_instances(&self) {
        // SAFETY: many_instances's contract (its # Safety), which its caller keeps
        unsafe {
            let f = &self.lib.f;
            let x = self.first("output");
            let cs: Vec<Component> =
                (0..4).map(|k| self.instantiate(&format!("robot{k}"))).collect();
            for c in &cs {
                expect!(self.initialize(*c, &[]), OK);
            }
            let mut t = 0.0;
            for _ in 0..1000 {
                for c in &cs {
                    expect!((f.fmi2DoStep)(*c, t, 1e-3, 1), OK);
                }
                t += 1e-3;
            }
            let xs: Vec<f64> = cs
                .iter()
                .map(|c| {
                    let mut v = 0.0;
                    expect!((f.fmi2GetReal)(*c, &x, 1, &mut v), OK);
                    v
                })
                .collect();
            assert!(xs.iter().all(|v| *v == xs[0]));
            for c in cs {
                (f.fmi2FreeInstance)(c);
            }
        }
    }
}

extern "C" fn logger3(_: *mut c_void, _: c_int, _: *const c_char, _: *const c_char) {
    MESSAGES.fetch_add(1, Ordering::Relaxed);
}

/// The FMI 3.0 interface (`memcheck --fmi3 <library> <FMI 3.0 modelDescription.xml>`): a
/// co-simulation reading every Float64 at each step, FMU states taken, serialized, restored
/// into a fresh instance and freed (some left to fmi3FreeInstance), a Model Exchange run,
/// and refused calls: NULL arrays, wrong counts, an unknown value reference, NaN, a corrupted
/// serialized state and a made-up FMU state, each followed by fmi3Reset.
///
/// # Safety
/// The loaded library is an FMU whose functions have the standard's types, and the
/// instances passed in are live.
unsafe fn fmi3(lib: &Library, xml: &str) {
    // SAFETY: fmi3's contract (its # Safety), which its caller keeps
    unsafe {
        let f = lib.fmi3().unwrap_or_else(|e| {
            eprintln!("{e}");
            std::process::exit(2)
        });
        let (token, floats) = scan_fmi3(xml);
        let token = CString::new(token).unwrap();
        let name = CString::new("memcheck3").unwrap();
        let cs = || {
            let c = f.co_simulation(&name, &token, Some(logger3));
            assert!(!c.is_null());
            c
        };
        let me_instance = || {
            let c = f.model_exchange(&name, &token, Some(logger3));
            assert!(!c.is_null());
            c
        };
        let init = |c: Component| {
            expect!((f.fmi3EnterInitializationMode)(c, false, 0.0, 0.0, true, 20.0), OK);
            expect!((f.fmi3ExitInitializationMode)(c), OK);
        };
        let (mut event, mut stop, mut early, mut last) = (false, false, false, 0.0);
        let mut step = |c: Component, t: f64, h: f64| {
            (f.fmi3DoStep)(c, t, h, true, &mut event, &mut stop, &mut early, &mut last)
        };
        // co-simulation with FMU states
        let c = cs();
        init(c);
        let mut out = vec![0.0; floats.len()];
        let mut kept: Vec<*mut c_void> = Vec::new();
        let mut t = 0.0;
        for k in 0..5000 {
            expect!(step(c, t, 1e-3), OK);
            t += 1e-3;
            expect!(
                (f.fmi3GetFloat64)(c, floats.as_ptr(), floats.len(), out.as_mut_ptr(), out.len()),
                OK
            );
            if k % 1000 == 0 {
                let mut s = null_mut();
                expect!((f.fmi3GetFMUState)(c, &mut s), OK);
                kept.push(s);
            }
        }
        assert!(out.iter().all(|v| v.is_finite()));
        let mut size = 0usize;
        expect!((f.fmi3SerializedFMUStateSize)(c, kept[2], &mut size), OK);
        let mut bytes = vec![0u8; size];
        expect!((f.fmi3SerializeFMUState)(c, kept[2], bytes.as_mut_ptr(), size), OK);
        let fresh = cs();
        let mut restored = null_mut();
        expect!((f.fmi3DeserializeFMUState)(fresh, bytes.as_ptr(), size, &mut restored), OK);
        expect!((f.fmi3SetFMUState)(fresh, restored), OK);
        expect!(step(fresh, 2.001, 1e-3), OK);
        bytes[size / 2] ^= 0x55;
        let mut rejected = null_mut();
        expect!((f.fmi3DeserializeFMUState)(fresh, bytes.as_ptr(), size, &mut rejected), ERROR);
        expect!((f.fmi3Reset)(fresh), OK);
        expect!((f.fmi3SetFMUState)(fresh, 0xFA5E_0000_1234usize as *mut c_void), ERROR);
        expect!((f.fmi3Reset)(fresh), OK);
        (f.fmi3FreeInstance)(fresh);
        let mut first = kept.remove(0);
        expect!((f.fmi3FreeFMUState)(c, &mut first), OK);
        // refused calls, each leaving Terminated, then fmi3Reset
        let x = floats[0];
        let nan = f64::NAN;
        expect!((f.fmi3GetFloat64)(c, null(), 2, null_mut(), 2), ERROR);
        expect!((f.fmi3Reset)(c), OK);
        expect!((f.fmi3GetFloat64)(c, &x, 1, out.as_mut_ptr(), 2), ERROR);
        expect!((f.fmi3Reset)(c), OK);
        expect!((f.fmi3GetFloat64)(c, &999_999, 1, out.as_mut_ptr(), 1), ERROR);
        expect!((f.fmi3Reset)(c), OK);
        // a settable variable (a parameter or an input, in Instantiated), then NaN for it
        let settable = floats.iter().copied().find(|vr| {
            expect!((f.fmi3Reset)(c), OK);
            (f.fmi3SetFloat64)(c, vr, 1, &1.0, 1) == OK
        });
        expect!((f.fmi3Reset)(c), OK);
        if let Some(vr) = settable {
            expect!((f.fmi3SetFloat64)(c, &vr, 1, &nan, 1), ERROR);
        }
        expect!((f.fmi3Reset)(c), OK);
        init(c);
        expect!(step(c, 0.0, 1e-3), OK);
        (f.fmi3FreeInstance)(c); // frees the FMU states still kept
                                 // Model Exchange
        let me = me_instance();
        init(me);
        let mut flags = [false; 5];
        let mut next = 0.0;
        let [a, b, d, e, g] = &mut flags;
        expect!((f.fmi3UpdateDiscreteStates)(me, a, b, d, e, g, &mut next), OK);
        expect!((f.fmi3EnterContinuousTimeMode)(me), OK);
        let mut n = 0usize;
        expect!((f.fmi3GetNumberOfContinuousStates)(me, &mut n), ERROR); // not in this state
        expect!((f.fmi3Reset)(me), OK);
        (f.fmi3FreeInstance)(me);
        let me = me_instance();
        expect!((f.fmi3GetNumberOfContinuousStates)(me, &mut n), OK);
        init(me);
        let [a, b, d, e, g] = &mut flags;
        expect!((f.fmi3UpdateDiscreteStates)(me, a, b, d, e, g, &mut next), OK);
        expect!((f.fmi3EnterContinuousTimeMode)(me), OK);
        let mut x = vec![0.0; n];
        let mut dx = vec![0.0; n];
        let mut t = 0.0;
        for _ in 0..2000 {
            expect!((f.fmi3GetContinuousStates)(me, x.as_mut_ptr(), n), OK);
            expect!((f.fmi3GetContinuousStateDerivatives)(me, dx.as_mut_ptr(), n), OK);
            for (xi, di) in x.iter_mut().zip(&dx) {
                *xi += 1e-3 * di;
            }
            t += 1e-3;
            expect!((f.fmi3SetTime)(me, t), OK);
            expect!((f.fmi3SetContinuousStates)(me, x.as_ptr(), n), OK);
        }
        assert!(x.iter().all(|v| v.is_finite()));
        expect!((f.fmi3Terminate)(me), OK);
        // partial derivatives, allowed in Terminated: nothing asked is fine, a NULL seed not
        let (none, sens) = (null(), null_mut());
        expect!((f.fmi3GetDirectionalDerivative)(me, none, 0, none, 0, null(), 0, sens, 0), OK);
        expect!((f.fmi3GetAdjointDerivative)(me, none, 0, none, 0, null(), 0, sens, 0), OK);
        let one = [floats[0]];
        let mut out = [0.0];
        let p = out.as_mut_ptr();
        expect!(
            (f.fmi3GetAdjointDerivative)(me, one.as_ptr(), 1, one.as_ptr(), 1, null(), 1, p, 1),
            ERROR
        );
        (f.fmi3FreeInstance)(me);
    }
}

fn main() {
    let mut args: Vec<String> = std::env::args().collect();
    let fmi3_run = args.get(1).is_some_and(|a| a == "--fmi3");
    if fmi3_run {
        args.remove(1);
    }
    if args.len() != 3 {
        eprintln!("usage: memcheck [--fmi3] <library> <modelDescription.xml>");
        std::process::exit(2);
    }
    let lib = Library::open(&args[1]).unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(2)
    });
    let xml = std::fs::read_to_string(&args[2]).expect("modelDescription.xml");
    if fmi3_run {
        // SAFETY: the library implements the FMI 3.0 signatures the importer declares.
        unsafe { fmi3(&lib, &xml) };
        drop(lib);
        println!(
            "memcheck driver: all calls answered as expected ({} log messages)",
            MESSAGES.load(Ordering::Relaxed)
        );
        return;
    }
    let (guid, _) = fmu_importer::scan_model_description(&xml);
    let (nx, nz) = model_exchange_sizes(&xml);
    let run = Run {
        lib: &lib,
        guid: CString::new(guid).unwrap(),
        variables: scan_variables(&xml),
        nx,
        nz,
        callbacks: Callbacks {
            logger: Some(logger),
            allocate_memory: null_mut(),
            free_memory: null_mut(),
            step_finished: null_mut(),
            component_environment: null_mut(),
        },
    };
    // SAFETY: the library implements the FMI 2.0 signatures the harness declares.
    unsafe {
        run.full_simulation();
        if run.has("path_file") {
            run.path_files(&args[2]);
        }
        run.model_exchange();
        run.hostile();
        run.many_instances();
    }
    drop(run);
    drop(lib);
    println!(
        "memcheck driver: all calls answered as expected ({} log messages)",
        MESSAGES.load(Ordering::Relaxed)
    );
}
