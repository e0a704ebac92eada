// The program of every fuzz target, included by each FMU's target after it named the FMU's
// FMI 2.0 exports `fmi`, its FMI 3.0 exports `fmi3` and its model `M`. Random call sequences
// and values on the FMU's C ABI: each input byte string is read as a program of FMI calls of
// both interfaces (any order, any value, NULL pointers, wrong sizes, corrupted FMU-state
// buffers, made-up fmi2FMUstate values); its first byte picks FMI 2.0 or FMI 3.0 (bit 1,
// program3.rs) and Co-Simulation or Model Exchange (bit 0). It fails if a call crashes,
// if any call returns fmi2Fatal (a caught panic: a bug), or if a successful step or
// GetDerivatives leaves a value that is not finite.

use std::ffi::{c_char, c_int, c_void, CString};
use std::ptr::{null, null_mut};

use fmi_glue::abi::fmi2::{CallbackFunctions, EventInfo};
use fmi_glue::variables::states_and_derivatives;
use fmi_glue::Model;
use libfuzzer_sys::fuzz_target;

struct Input<'a>(&'a [u8]);

impl Input<'_> {
    fn byte(&mut self) -> u8 {
        match self.0.split_first() {
            Some((b, rest)) => {
                self.0 = rest;
                *b
            }
            None => 0,
        }
    }
    fn f64(&mut self) -> f64 {
        // mostly meaningful values, sometimes raw bits (NaN, inf, denormals)
        match self.byte() % 8 {
            0 => f64::from_bits(u64::from_le_bytes(std::array::from_fn(|_| self.byte()))),
            1 => -(self.byte() as f64) / 16.0,
            2 => 0.0,
            _ => self.byte() as f64 / 32.0,
        }
    }
}

/// Cuts a serialized state at a random length and sometimes flips a byte: the length to
/// hand to the deserializer.
fn mangle(input: &mut Input, buf: &mut [u8]) -> usize {
    let size = buf.len();
    let cut = if input.byte() & 1 == 0 { size } else { input.byte() as usize % (size + 1) };
    if cut > 0 && input.byte() & 1 == 0 {
        let at = input.byte() as usize % cut;
        buf[at] ^= input.byte();
    }
    cut
}

fn check(status: c_int) {
    assert!((0..=3).contains(&status), "status {status}: fatal or out of range");
}

fuzz_target!(|data: &[u8]| {
    match data.first() {
        Some(b) if b & 2 != 0 => fmi3_program(data),
        _ => fmi2_program(data),
    }
});

fn fmi2_program(data: &[u8]) {
    let mut input = Input(data);
    let guid = CString::new(M::INFO.guid).unwrap();
    let name = CString::new("fuzz").unwrap();
    let cb = CallbackFunctions {
        logger: None,
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: null_mut(),
    };
    let n_vars = M::VARIABLES.len() as u32;
    let outputs: Vec<u32> = (0..n_vars)
        .filter(|vr| M::VARIABLES[*vr as usize].causality == model_description::Causality::Output)
        .collect();
    let nx = states_and_derivatives(M::VARIABLES).len();
    let kind = (input.byte() % 2) as c_int; // 0 Model Exchange, 1 Co-Simulation
    unsafe {
        let mut c = fmi::fmi2Instantiate(name.as_ptr(), kind, guid.as_ptr(), null(), &cb, 0, 0);
        assert!(!c.is_null());
        let mut states: Vec<*mut c_void> = Vec::new();
        let mut t = 0.0;
        for _ in 0..64 {
            if input.0.is_empty() {
                break;
            }
            match input.byte() % 31 {
                0 => check(fmi::fmi2SetupExperiment(c, input.byte() as c_int & 1, input.f64(), input.f64(), input.byte() as c_int & 1, input.f64())),
                1 => check(fmi::fmi2EnterInitializationMode(c)),
                2 => check(fmi::fmi2ExitInitializationMode(c)),
                3..=5 => {
                    let h = input.f64();
                    let at = if input.byte() % 4 == 0 { input.f64() } else { t };
                    let status = fmi::fmi2DoStep(c, at, h, 1);
                    check(status);
                    if status == 0 {
                        t = at + h;
                        let mut v = vec![0.0; outputs.len()];
                        check(fmi::fmi2GetReal(c, outputs.as_ptr(), outputs.len(), v.as_mut_ptr()));
                        assert!(v.iter().all(|x| x.is_finite()), "a non-finite output after a step: {v:?}");
                    }
                }
                6 | 7 => {
                    let vr = input.byte() as u32 % (n_vars + 2);
                    let x = input.f64();
                    check(fmi::fmi2SetReal(c, &vr, 1, &x));
                }
                8 => {
                    let vr = input.byte() as u32 % (n_vars + 2);
                    let mut x = 0.0;
                    check(fmi::fmi2GetReal(c, &vr, 1, &mut x));
                }
                9 => {
                    // Integer and Boolean, on any variable
                    let vr = input.byte() as u32 % (n_vars + 2);
                    let mut k = input.byte() as c_int - 128;
                    match input.byte() % 3 {
                        0 => check(fmi::fmi2SetInteger(c, &vr, 1, &k)),
                        1 => check(fmi::fmi2SetBoolean(c, &vr, 1, &k)),
                        _ => check(fmi::fmi2GetBoolean(c, &vr, 1, &mut k)),
                    }
                }
                10 => check(fmi::fmi2Terminate(c)),
                11 => {
                    check(fmi::fmi2Reset(c));
                    t = 0.0;
                }
                12 => {
                    let mut s = null_mut();
                    check(fmi::fmi2GetFMUstate(c, &mut s));
                    if !s.is_null() {
                        states.push(s);
                    }
                }
                13 => {
                    if let Some(s) = states.get(input.byte() as usize % (states.len() + 1)) {
                        check(fmi::fmi2SetFMUstate(c, *s));
                        let mut last = 0.0;
                        if fmi::fmi2GetRealStatus(c, 2, &mut last) == 0 {
                            t = last;
                        }
                    } else {
                        check(fmi::fmi2SetFMUstate(c, null_mut()));
                    }
                }
                14 => {
                    if let Some(mut s) = states.pop() {
                        check(fmi::fmi2FreeFMUstate(c, &mut s));
                    }
                }
                15 => {
                    // serialize, corrupt or truncate, deserialize
                    if let Some(s) = states.last() {
                        let mut size = 0usize;
                        check(fmi::fmi2SerializedFMUstateSize(c, *s, &mut size));
                        let mut buf = vec![0u8; size];
                        check(fmi::fmi2SerializeFMUstate(c, *s, buf.as_mut_ptr() as *mut c_char, size));
                        let cut = mangle(&mut input, &mut buf);
                        let mut out = null_mut();
                        check(fmi::fmi2DeSerializeFMUstate(c, buf.as_ptr() as *const c_char, cut, &mut out));
                        if !out.is_null() {
                            states.push(out);
                        }
                    }
                }
                16 => {
                    let mut x = 0.0;
                    check(fmi::fmi2GetRealStatus(c, input.byte() as c_int % 5, &mut x));
                    let mut b = 0;
                    check(fmi::fmi2GetBooleanStatus(c, input.byte() as c_int % 5, &mut b));
                }
                17 => {
                    let cats = [c"logEvents".as_ptr(), c"bogus".as_ptr(), null()];
                    let n = input.byte() as usize % 4;
                    check(fmi::fmi2SetDebugLogging(c, 1, n, cats.as_ptr()));
                }
                18 => {
                    // NULL arrays with a non-zero length
                    check(fmi::fmi2GetReal(c, null(), 3, null_mut()));
                    check(fmi::fmi2SetReal(c, null(), 2, null()));
                    check(fmi::fmi2GetFMUstate(c, null_mut()));
                }
                19 => {
                    // a made-up fmi2FMUstate: never dereferenced, refused
                    let bits = u64::from_le_bytes(std::array::from_fn(|_| input.byte()));
                    let mut made_up = bits as usize as *mut c_void;
                    check(fmi::fmi2SetFMUstate(c, made_up));
                    let mut size = 0usize;
                    check(fmi::fmi2SerializedFMUstateSize(c, made_up, &mut size));
                    check(fmi::fmi2GetFMUstate(c, &mut made_up));
                    check(fmi::fmi2FreeFMUstate(c, &mut made_up));
                }
                // Model Exchange (refused with fmi2Error on a Co-Simulation instance)
                20 => check(fmi::fmi2EnterEventMode(c)),
                21 => {
                    let mut info = EventInfo::default();
                    check(fmi::fmi2NewDiscreteStates(c, &mut info));
                }
                22 => check(fmi::fmi2EnterContinuousTimeMode(c)),
                23 => check(fmi::fmi2SetTime(c, input.f64())),
                24 | 25 => {
                    // the current state, perturbed, sometimes with a wrong length
                    let mut x = vec![0.0; nx + 1];
                    let _ = fmi::fmi2GetContinuousStates(c, x.as_mut_ptr(), nx);
                    let k = input.byte() as usize % (nx + 1);
                    x[k.min(nx - 1)] += input.f64();
                    let n = if input.byte() % 8 == 0 { k } else { nx };
                    check(fmi::fmi2SetContinuousStates(c, x.as_ptr(), n));
                }
                26 => {
                    let mut dx = vec![0.0; nx];
                    let status = fmi::fmi2GetDerivatives(c, dx.as_mut_ptr(), nx);
                    check(status);
                    if status == 0 {
                        assert!(dx.iter().all(|d| d.is_finite()), "a non-finite derivative: {dx:?}");
                    }
                }
                27 => {
                    let mut z = [0.0; 2];
                    check(fmi::fmi2GetEventIndicators(c, z.as_mut_ptr(), input.byte() as usize % 3));
                    let mut n = vec![0.0; nx];
                    check(fmi::fmi2GetNominalsOfContinuousStates(c, n.as_mut_ptr(), nx));
                }
                28 => {
                    let (mut event, mut stop) = (0, 0);
                    check(fmi::fmi2CompletedIntegratorStep(c, 1, &mut event, &mut stop));
                    check(fmi::fmi2GetDerivatives(c, null_mut(), nx));
                    check(fmi::fmi2NewDiscreteStates(c, null_mut()));
                }
                29 => {
                    // a made-up fmi2Component: a handle, never read, refused
                    let bits = u64::from_le_bytes(std::array::from_fn(|_| input.byte()));
                    let other = bits as usize as *mut c_void;
                    if other != c {
                        check(fmi::fmi2DoStep(other, 0.0, 0.1, 1));
                        let mut x = 0.0;
                        check(fmi::fmi2GetReal(other, &0, 1, &mut x));
                        fmi::fmi2FreeInstance(other);
                    }
                }
                _ => {
                    fmi::fmi2FreeInstance(c);
                    c = fmi::fmi2Instantiate(name.as_ptr(), kind, guid.as_ptr(), null(), &cb, 0, 0);
                    // the old instance's states died with it: the new one refuses them
                    t = 0.0;
                }
            }
        }
        for mut s in states {
            check(fmi::fmi2FreeFMUstate(c, &mut s));
        }
        fmi::fmi2FreeInstance(c);
    }
}
