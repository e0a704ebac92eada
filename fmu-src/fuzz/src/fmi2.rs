//! The FMI 2.0 program: each operation through the FMU's FMI 2.0 functions, Co-Simulation or
//! Model Exchange (bit 0 of the second byte).
#![allow(non_snake_case)]

use std::ffi::{c_char, c_int, c_void, CString};
use std::ptr::{null, null_mut};

use fmi_glue::abi::fmi2::{CallbackFunctions, EventInfo};
use fmi_glue::fmi2_types as T;
use fmi_glue::variables::states_and_derivatives;
use fmi_glue::Model;
use model_description::Causality;

use crate::fmi3::Fmi3;
use crate::input::{check, Input};
use crate::op::Op;
use crate::session::{perturbed, FmuStates, Session};

/// The FMI 2.0 functions the program calls, by their C names, typed by the header.
pub struct Fmi2 {
    pub fmi2Instantiate: T::fmi2InstantiateTYPE,
    pub fmi2FreeInstance: T::fmi2FreeInstanceTYPE,
    pub fmi2SetupExperiment: T::fmi2SetupExperimentTYPE,
    pub fmi2EnterInitializationMode: T::fmi2EnterInitializationModeTYPE,
    pub fmi2ExitInitializationMode: T::fmi2ExitInitializationModeTYPE,
    pub fmi2Terminate: T::fmi2TerminateTYPE,
    pub fmi2Reset: T::fmi2ResetTYPE,
    pub fmi2SetDebugLogging: T::fmi2SetDebugLoggingTYPE,
    pub fmi2GetReal: T::fmi2GetRealTYPE,
    pub fmi2SetReal: T::fmi2SetRealTYPE,
    pub fmi2SetInteger: T::fmi2SetIntegerTYPE,
    pub fmi2SetBoolean: T::fmi2SetBooleanTYPE,
    pub fmi2GetBoolean: T::fmi2GetBooleanTYPE,
    pub fmi2GetString: T::fmi2GetStringTYPE,
    pub fmi2GetFMUstate: T::fmi2GetFMUstateTYPE,
    pub fmi2SetFMUstate: T::fmi2SetFMUstateTYPE,
    pub fmi2FreeFMUstate: T::fmi2FreeFMUstateTYPE,
    pub fmi2SerializedFMUstateSize: T::fmi2SerializedFMUstateSizeTYPE,
    pub fmi2SerializeFMUstate: T::fmi2SerializeFMUstateTYPE,
    pub fmi2DeSerializeFMUstate: T::fmi2DeSerializeFMUstateTYPE,
    pub fmi2DoStep: T::fmi2DoStepTYPE,
    pub fmi2GetStatus: T::fmi2GetStatusTYPE,
    pub fmi2GetRealStatus: T::fmi2GetRealStatusTYPE,
    pub fmi2GetBooleanStatus: T::fmi2GetBooleanStatusTYPE,
    pub fmi2EnterEventMode: T::fmi2EnterEventModeTYPE,
    pub fmi2NewDiscreteStates: T::fmi2NewDiscreteStatesTYPE,
    pub fmi2EnterContinuousTimeMode: T::fmi2EnterContinuousTimeModeTYPE,
    pub fmi2CompletedIntegratorStep: T::fmi2CompletedIntegratorStepTYPE,
    pub fmi2SetTime: T::fmi2SetTimeTYPE,
    pub fmi2SetContinuousStates: T::fmi2SetContinuousStatesTYPE,
    pub fmi2GetDerivatives: T::fmi2GetDerivativesTYPE,
    pub fmi2GetEventIndicators: T::fmi2GetEventIndicatorsTYPE,
    pub fmi2GetContinuousStates: T::fmi2GetContinuousStatesTYPE,
    pub fmi2GetNominalsOfContinuousStates: T::fmi2GetNominalsOfContinuousStatesTYPE,
}

/// The [`Fmi2`] of a module of FMI 2.0 exports.
#[macro_export]
macro_rules! fmi2_table {
    ($($m:ident)::+) => {
        $crate::fmi2::Fmi2 {
            fmi2Instantiate: $($m)::+::fmi2Instantiate,
            fmi2FreeInstance: $($m)::+::fmi2FreeInstance,
            fmi2SetupExperiment: $($m)::+::fmi2SetupExperiment,
            fmi2EnterInitializationMode: $($m)::+::fmi2EnterInitializationMode,
            fmi2ExitInitializationMode: $($m)::+::fmi2ExitInitializationMode,
            fmi2Terminate: $($m)::+::fmi2Terminate,
            fmi2Reset: $($m)::+::fmi2Reset,
            fmi2SetDebugLogging: $($m)::+::fmi2SetDebugLogging,
            fmi2GetReal: $($m)::+::fmi2GetReal,
            fmi2SetReal: $($m)::+::fmi2SetReal,
            fmi2SetInteger: $($m)::+::fmi2SetInteger,
            fmi2SetBoolean: $($m)::+::fmi2SetBoolean,
            fmi2GetBoolean: $($m)::+::fmi2GetBoolean,
            fmi2GetString: $($m)::+::fmi2GetString,
            fmi2GetFMUstate: $($m)::+::fmi2GetFMUstate,
            fmi2SetFMUstate: $($m)::+::fmi2SetFMUstate,
            fmi2FreeFMUstate: $($m)::+::fmi2FreeFMUstate,
            fmi2SerializedFMUstateSize: $($m)::+::fmi2SerializedFMUstateSize,
            fmi2SerializeFMUstate: $($m)::+::fmi2SerializeFMUstate,
            fmi2DeSerializeFMUstate: $($m)::+::fmi2DeSerializeFMUstate,
            fmi2DoStep: $($m)::+::fmi2DoStep,
            fmi2GetStatus: $($m)::+::fmi2GetStatus,
            fmi2GetRealStatus: $($m)::+::fmi2GetRealStatus,
            fmi2GetBooleanStatus: $($m)::+::fmi2GetBooleanStatus,
            fmi2EnterEventMode: $($m)::+::fmi2EnterEventMode,
            fmi2NewDiscreteStates: $($m)::+::fmi2NewDiscreteStates,
            fmi2EnterContinuousTimeMode: $($m)::+::fmi2EnterContinuousTimeMode,
            fmi2CompletedIntegratorStep: $($m)::+::fmi2CompletedIntegratorStep,
            fmi2SetTime: $($m)::+::fmi2SetTime,
            fmi2SetContinuousStates: $($m)::+::fmi2SetContinuousStates,
            fmi2GetDerivatives: $($m)::+::fmi2GetDerivatives,
            fmi2GetEventIndicators: $($m)::+::fmi2GetEventIndicators,
            fmi2GetContinuousStates: $($m)::+::fmi2GetContinuousStates,
            fmi2GetNominalsOfContinuousStates: $($m)::+::fmi2GetNominalsOfContinuousStates,
        }
    };
}

/// fmi2LastSuccessfulTime, the fmi2StatusKind of the time reached
const LAST_SUCCESSFUL_TIME: c_int = 2;

impl FmuStates for Fmi2 {
    unsafe fn get(&self, c: *mut c_void, s: *mut *mut c_void) -> i32 {
        // SAFETY: fmi2GetFMUstate itself, called on FmuStates' contract
        unsafe { (self.fmi2GetFMUstate)(c, s) }
    }
    unsafe fn set(&self, c: *mut c_void, s: *mut c_void) -> i32 {
        // SAFETY: fmi2SetFMUstate itself, called on FmuStates' contract
        unsafe { (self.fmi2SetFMUstate)(c, s) }
    }
    unsafe fn free(&self, c: *mut c_void, s: *mut *mut c_void) -> i32 {
        // SAFETY: fmi2FreeFMUstate itself, called on FmuStates' contract
        unsafe { (self.fmi2FreeFMUstate)(c, s) }
    }
    unsafe fn size(&self, c: *mut c_void, s: *mut c_void, size: *mut usize) -> i32 {
        // SAFETY: fmi2SerializedFMUstateSize itself, called on FmuStates' contract
        unsafe { (self.fmi2SerializedFMUstateSize)(c, s, size) }
    }
    unsafe fn serialize(&self, c: *mut c_void, s: *mut c_void, buf: *mut u8, n: usize) -> i32 {
        // SAFETY: fmi2SerializeFMUstate itself, called on FmuStates' contract
        unsafe { (self.fmi2SerializeFMUstate)(c, s, buf as *mut c_char, n) }
    }
    unsafe fn deserialize(
        &self,
        c: *mut c_void,
        buf: *const u8,
        n: usize,
        s: *mut *mut c_void,
    ) -> i32 {
        // SAFETY: fmi2DeSerializeFMUstate itself, called on FmuStates' contract
        unsafe { (self.fmi2DeSerializeFMUstate)(c, buf as *const c_char, n, s) }
    }
    unsafe fn time(&self, c: *mut c_void, _time_vr: u32) -> Option<f64> {
        let mut last = 0.0;
        // SAFETY: fmi2GetRealStatus itself, called on FmuStates' contract
        (unsafe { (self.fmi2GetRealStatus)(c, LAST_SUCCESSFUL_TIME, &mut last) } == 0)
            .then_some(last)
    }
}

/// Runs the program `data` through FMI 2.0 on the FMU of model `M` whose functions `f` and
/// (for [`Op::OtherStandard`]) `f3` hold.
pub fn run<M: Model>(f: &Fmi2, f3: &Fmi3, data: &[u8]) {
    let mut input = Input(data);
    input.byte(); // the standard's byte
    let guid = CString::new(fmi_glue::token::token::<M>()).unwrap();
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
        .filter(|vr| M::VARIABLES[*vr as usize].causality == Causality::Output)
        .collect();
    let nx = states_and_derivatives(M::VARIABLES).len();
    let kind = (input.byte() % 2) as c_int; // 0 Model Exchange, 1 Co-Simulation
                                            // SAFETY: every call passes valid pointers of the sizes its contract names, except
                                            // the NULLs, wrong sizes and made-up handles the FMU must refuse
    unsafe {
        let instantiate =
            || (f.fmi2Instantiate)(name.as_ptr(), kind, guid.as_ptr(), null(), &cb, 0, 0);
        let mut s = Session { c: instantiate(), states: Vec::new(), t: 0.0, time_vr: n_vars };
        assert!(!s.c.is_null());
        for _ in 0..64 {
            if input.is_empty() {
                break;
            }
            let op = Op::from_byte(input.byte());
            if s.fmu_state_op(f, op, &mut input) {
                continue;
            }
            let c = s.c;
            match op {
                Op::Experiment => {
                    let (tol, start) = (input.byte() as c_int & 1, input.f64());
                    let stop = (input.f64(), input.byte() as c_int & 1, input.f64());
                    check((f.fmi2SetupExperiment)(c, tol, start, stop.0, stop.1, stop.2))
                }
                Op::EnterInitialization => check((f.fmi2EnterInitializationMode)(c)),
                Op::ExitInitialization => check((f.fmi2ExitInitializationMode)(c)),
                Op::EnterStepMode => {
                    let mut status = 0;
                    for kind in 0..5 {
                        check((f.fmi2GetStatus)(c, kind, &mut status));
                    }
                }
                Op::Step => {
                    let h = input.f64();
                    let at = if input.byte().is_multiple_of(4) { input.f64() } else { s.t };
                    let status = (f.fmi2DoStep)(c, at, h, 1);
                    check(status);
                    if status == 0 {
                        s.t = at + h;
                        let mut v = vec![0.0; outputs.len()];
                        check((f.fmi2GetReal)(c, outputs.as_ptr(), outputs.len(), v.as_mut_ptr()));
                        assert!(v.iter().all(|x| x.is_finite()), "non-finite after a step: {v:?}");
                    }
                }
                Op::SetReal => {
                    let (vr, x) = (input.vr(n_vars), input.f64());
                    check((f.fmi2SetReal)(c, &vr, 1, &x));
                }
                Op::GetReal => {
                    let (vr, mut x) = (input.vr(n_vars), 0.0);
                    check((f.fmi2GetReal)(c, &vr, 1, &mut x));
                }
                Op::OtherType => {
                    let vr = input.vr(n_vars);
                    let mut k = input.byte() as c_int - 128;
                    match input.byte() % 4 {
                        0 => check((f.fmi2SetInteger)(c, &vr, 1, &k)),
                        1 => check((f.fmi2SetBoolean)(c, &vr, 1, &k)),
                        2 => check((f.fmi2GetBoolean)(c, &vr, 1, &mut k)),
                        _ => {
                            let mut text = null();
                            check((f.fmi2GetString)(c, &vr, 1, &mut text));
                        }
                    }
                }
                Op::Terminate => check((f.fmi2Terminate)(c)),
                Op::Reset => {
                    check((f.fmi2Reset)(c));
                    s.t = 0.0;
                }
                Op::Statuses => {
                    let mut x = 0.0;
                    check((f.fmi2GetRealStatus)(c, input.byte() as c_int % 5, &mut x));
                    let mut b = 0;
                    check((f.fmi2GetBooleanStatus)(c, input.byte() as c_int % 5, &mut b));
                }
                Op::SetDebugLogging => {
                    let cats = [c"logEvents".as_ptr(), c"bogus".as_ptr(), null()];
                    let n = input.byte() as usize % 4;
                    check((f.fmi2SetDebugLogging)(c, 1, n, cats.as_ptr()));
                }
                Op::NullArrays => {
                    check((f.fmi2GetReal)(c, null(), 3, null_mut()));
                    check((f.fmi2SetReal)(c, null(), 2, null()));
                    check((f.fmi2GetFMUstate)(c, null_mut()));
                    check((f.fmi2GetDerivatives)(c, null_mut(), nx));
                    check((f.fmi2NewDiscreteStates)(c, null_mut()));
                }
                Op::EnterEventMode => check((f.fmi2EnterEventMode)(c)),
                Op::NewDiscreteStates => {
                    let mut info = EventInfo::default();
                    check((f.fmi2NewDiscreteStates)(c, &mut info));
                }
                Op::EnterContinuousTimeMode => check((f.fmi2EnterContinuousTimeMode)(c)),
                Op::SetTime => check((f.fmi2SetTime)(c, input.f64())),
                Op::SetContinuousStates => {
                    let mut x = vec![0.0; nx + 1];
                    let _ = (f.fmi2GetContinuousStates)(c, x.as_mut_ptr(), nx);
                    let n = perturbed(&mut x, nx, &mut input);
                    check((f.fmi2SetContinuousStates)(c, x.as_ptr(), n));
                }
                Op::GetDerivatives => {
                    let mut dx = vec![0.0; nx];
                    let status = (f.fmi2GetDerivatives)(c, dx.as_mut_ptr(), nx);
                    check(status);
                    if status == 0 {
                        assert!(dx.iter().all(|d| d.is_finite()), "non-finite derivative: {dx:?}");
                    }
                }
                Op::EventIndicators => {
                    let mut z = [0.0; 2];
                    check((f.fmi2GetEventIndicators)(c, z.as_mut_ptr(), input.byte() as usize % 3));
                    let mut n = vec![0.0; nx];
                    check((f.fmi2GetNominalsOfContinuousStates)(c, n.as_mut_ptr(), nx));
                }
                Op::CompletedIntegratorStep => {
                    let (mut event, mut stop) = (0, 0);
                    check((f.fmi2CompletedIntegratorStep)(c, 1, &mut event, &mut stop));
                }
                Op::MadeUpInstance => {
                    let other = input.u64() as usize as *mut c_void;
                    if other != c {
                        check((f.fmi2DoStep)(other, 0.0, 0.1, 1));
                        let mut x = 0.0;
                        check((f.fmi2GetReal)(other, &0, 1, &mut x));
                        (f.fmi2FreeInstance)(other);
                    }
                }
                Op::OtherStandard => {
                    // the same library's FMI 3.0 functions on this FMI 2.0 instance: the
                    // handle is valid; those of FMI 3.0 alone (fmi3DoStep) are refused
                    let mut x = 0.0;
                    check((f3.fmi3GetFloat64)(c, &0, 1, &mut x, 1));
                    let (mut a, mut b, mut e, mut last) = (0, 0, 0, 0.0);
                    check((f3.fmi3DoStep)(c, s.t, 0.01, 1, &mut a, &mut b, &mut e, &mut last));
                }
                Op::Reinstantiate => {
                    (f.fmi2FreeInstance)(c);
                    s.c = instantiate();
                    s.t = 0.0;
                }
                Op::GetState
                | Op::SetState
                | Op::FreeState
                | Op::SerializeState
                | Op::MadeUpState => unreachable!("an FMU-state operation"),
            }
        }
        s.free_states(f);
        (f.fmi2FreeInstance)(s.c);
    }
}
