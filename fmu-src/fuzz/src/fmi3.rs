//! The FMI 3.0 program: each operation through the FMU's FMI 3.0 functions. The first byte
//! also picks Co-Simulation or Model Exchange (bit 0), eventModeUsed (bit 2),
//! earlyReturnAllowed (bit 3) and loggingOn (bit 4).
#![allow(non_snake_case)]

use std::ffi::{c_void, CString};
use std::ptr::{null, null_mut};

use fmi_glue::fmi3_types as T;
use fmi_glue::variables::states_and_derivatives;
use fmi_glue::Model;
use model_description::Causality;

use crate::fmi2::Fmi2;
use crate::input::{check, Input};
use crate::op::Op;
use crate::session::{perturbed, FmuStates, Session};

/// The FMI 3.0 functions the program calls, by their C names, typed by the header.
pub struct Fmi3 {
    pub fmi3InstantiateCoSimulation: T::fmi3InstantiateCoSimulationTYPE,
    pub fmi3InstantiateModelExchange: T::fmi3InstantiateModelExchangeTYPE,
    pub fmi3FreeInstance: T::fmi3FreeInstanceTYPE,
    pub fmi3EnterInitializationMode: T::fmi3EnterInitializationModeTYPE,
    pub fmi3ExitInitializationMode: T::fmi3ExitInitializationModeTYPE,
    pub fmi3EnterStepMode: T::fmi3EnterStepModeTYPE,
    pub fmi3Terminate: T::fmi3TerminateTYPE,
    pub fmi3Reset: T::fmi3ResetTYPE,
    pub fmi3SetDebugLogging: T::fmi3SetDebugLoggingTYPE,
    pub fmi3GetFloat64: T::fmi3GetFloat64TYPE,
    pub fmi3SetFloat64: T::fmi3SetFloat64TYPE,
    pub fmi3SetInt32: T::fmi3SetInt32TYPE,
    pub fmi3SetBoolean: T::fmi3SetBooleanTYPE,
    pub fmi3GetBoolean: T::fmi3GetBooleanTYPE,
    pub fmi3GetUInt64: T::fmi3GetUInt64TYPE,
    pub fmi3GetString: T::fmi3GetStringTYPE,
    pub fmi3GetFMUState: T::fmi3GetFMUStateTYPE,
    pub fmi3SetFMUState: T::fmi3SetFMUStateTYPE,
    pub fmi3FreeFMUState: T::fmi3FreeFMUStateTYPE,
    pub fmi3SerializedFMUStateSize: T::fmi3SerializedFMUStateSizeTYPE,
    pub fmi3SerializeFMUState: T::fmi3SerializeFMUStateTYPE,
    pub fmi3DeserializeFMUState: T::fmi3DeserializeFMUStateTYPE,
    pub fmi3DoStep: T::fmi3DoStepTYPE,
    pub fmi3EnterEventMode: T::fmi3EnterEventModeTYPE,
    pub fmi3UpdateDiscreteStates: T::fmi3UpdateDiscreteStatesTYPE,
    pub fmi3EvaluateDiscreteStates: T::fmi3EvaluateDiscreteStatesTYPE,
    pub fmi3EnterContinuousTimeMode: T::fmi3EnterContinuousTimeModeTYPE,
    pub fmi3CompletedIntegratorStep: T::fmi3CompletedIntegratorStepTYPE,
    pub fmi3SetTime: T::fmi3SetTimeTYPE,
    pub fmi3SetContinuousStates: T::fmi3SetContinuousStatesTYPE,
    pub fmi3GetContinuousStates: T::fmi3GetContinuousStatesTYPE,
    pub fmi3GetContinuousStateDerivatives: T::fmi3GetContinuousStateDerivativesTYPE,
    pub fmi3GetEventIndicators: T::fmi3GetEventIndicatorsTYPE,
    pub fmi3GetNumberOfContinuousStates: T::fmi3GetNumberOfContinuousStatesTYPE,
    pub fmi3GetNominalsOfContinuousStates: T::fmi3GetNominalsOfContinuousStatesTYPE,
    pub fmi3GetOutputDerivatives: T::fmi3GetOutputDerivativesTYPE,
    pub fmi3ActivateModelPartition: T::fmi3ActivateModelPartitionTYPE,
}

/// The [`Fmi3`] of a module of FMI 3.0 exports.
#[macro_export]
macro_rules! fmi3_table {
    ($($m:ident)::+) => {
        $crate::fmi3::Fmi3 {
            fmi3InstantiateCoSimulation: $($m)::+::fmi3InstantiateCoSimulation,
            fmi3InstantiateModelExchange: $($m)::+::fmi3InstantiateModelExchange,
            fmi3FreeInstance: $($m)::+::fmi3FreeInstance,
            fmi3EnterInitializationMode: $($m)::+::fmi3EnterInitializationMode,
            fmi3ExitInitializationMode: $($m)::+::fmi3ExitInitializationMode,
            fmi3EnterStepMode: $($m)::+::fmi3EnterStepMode,
            fmi3Terminate: $($m)::+::fmi3Terminate,
            fmi3Reset: $($m)::+::fmi3Reset,
            fmi3SetDebugLogging: $($m)::+::fmi3SetDebugLogging,
            fmi3GetFloat64: $($m)::+::fmi3GetFloat64,
            fmi3SetFloat64: $($m)::+::fmi3SetFloat64,
            fmi3SetInt32: $($m)::+::fmi3SetInt32,
            fmi3SetBoolean: $($m)::+::fmi3SetBoolean,
            fmi3GetBoolean: $($m)::+::fmi3GetBoolean,
            fmi3GetUInt64: $($m)::+::fmi3GetUInt64,
            fmi3GetString: $($m)::+::fmi3GetString,
            fmi3GetFMUState: $($m)::+::fmi3GetFMUState,
            fmi3SetFMUState: $($m)::+::fmi3SetFMUState,
            fmi3FreeFMUState: $($m)::+::fmi3FreeFMUState,
            fmi3SerializedFMUStateSize: $($m)::+::fmi3SerializedFMUStateSize,
            fmi3SerializeFMUState: $($m)::+::fmi3SerializeFMUState,
            fmi3DeserializeFMUState: $($m)::+::fmi3DeserializeFMUState,
            fmi3DoStep: $($m)::+::fmi3DoStep,
            fmi3EnterEventMode: $($m)::+::fmi3EnterEventMode,
            fmi3UpdateDiscreteStates: $($m)::+::fmi3UpdateDiscreteStates,
            fmi3EvaluateDiscreteStates: $($m)::+::fmi3EvaluateDiscreteStates,
            fmi3EnterContinuousTimeMode: $($m)::+::fmi3EnterContinuousTimeMode,
            fmi3CompletedIntegratorStep: $($m)::+::fmi3CompletedIntegratorStep,
            fmi3SetTime: $($m)::+::fmi3SetTime,
            fmi3SetContinuousStates: $($m)::+::fmi3SetContinuousStates,
            fmi3GetContinuousStates: $($m)::+::fmi3GetContinuousStates,
            fmi3GetContinuousStateDerivatives: $($m)::+::fmi3GetContinuousStateDerivatives,
            fmi3GetEventIndicators: $($m)::+::fmi3GetEventIndicators,
            fmi3GetNumberOfContinuousStates: $($m)::+::fmi3GetNumberOfContinuousStates,
            fmi3GetNominalsOfContinuousStates: $($m)::+::fmi3GetNominalsOfContinuousStates,
            fmi3GetOutputDerivatives: $($m)::+::fmi3GetOutputDerivatives,
            fmi3ActivateModelPartition: $($m)::+::fmi3ActivateModelPartition,
        }
    };
}

impl FmuStates for Fmi3 {
    unsafe fn get(&self, c: *mut c_void, s: *mut *mut c_void) -> i32 {
        // SAFETY: fmi3GetFMUState itself, called on FmuStates' contract
        unsafe { (self.fmi3GetFMUState)(c, s) }
    }
    unsafe fn set(&self, c: *mut c_void, s: *mut c_void) -> i32 {
        // SAFETY: fmi3SetFMUState itself, called on FmuStates' contract
        unsafe { (self.fmi3SetFMUState)(c, s) }
    }
    unsafe fn free(&self, c: *mut c_void, s: *mut *mut c_void) -> i32 {
        // SAFETY: fmi3FreeFMUState itself, called on FmuStates' contract
        unsafe { (self.fmi3FreeFMUState)(c, s) }
    }
    unsafe fn size(&self, c: *mut c_void, s: *mut c_void, size: *mut usize) -> i32 {
        // SAFETY: fmi3SerializedFMUStateSize itself, called on FmuStates' contract
        unsafe { (self.fmi3SerializedFMUStateSize)(c, s, size) }
    }
    unsafe fn serialize(&self, c: *mut c_void, s: *mut c_void, buf: *mut u8, n: usize) -> i32 {
        // SAFETY: fmi3SerializeFMUState itself, called on FmuStates' contract
        unsafe { (self.fmi3SerializeFMUState)(c, s, buf, n) }
    }
    unsafe fn deserialize(
        &self,
        c: *mut c_void,
        buf: *const u8,
        n: usize,
        s: *mut *mut c_void,
    ) -> i32 {
        // SAFETY: fmi3DeserializeFMUState itself, called on FmuStates' contract
        unsafe { (self.fmi3DeserializeFMUState)(c, buf, n, s) }
    }
    unsafe fn time(&self, c: *mut c_void, time_vr: u32) -> Option<f64> {
        let mut now = 0.0;
        // SAFETY: fmi3GetFloat64 itself, called on FmuStates' contract
        (unsafe { (self.fmi3GetFloat64)(c, &time_vr, 1, &mut now, 1) } == 0).then_some(now)
    }
}

/// Runs the program `data` through FMI 3.0 on the FMU of model `M` whose functions `f` and
/// (for [`Op::OtherStandard`]) `f2` hold.
pub fn run<M: Model>(f2: &Fmi2, f: &Fmi3, data: &[u8]) {
    let mut input = Input(data);
    let token = CString::new(fmi_glue::token::token::<M>()).unwrap();
    let name = CString::new("fuzz3").unwrap();
    let n_vars = M::VARIABLES.len() as u32;
    let outputs: Vec<u32> = (0..n_vars)
        .filter(|vr| M::VARIABLES[*vr as usize].causality == Causality::Output)
        .collect();
    let nx = states_and_derivatives(M::VARIABLES).len();
    let first = input.byte();
    let cs = first & 1 == 1;
    let (event_mode, early) = (first & 4 != 0, first & 8 != 0);
    // SAFETY: every call passes valid pointers of the sizes its contract names, except
    // the NULLs, wrong counts, forged bytes and made-up handles the FMU must refuse
    unsafe {
        let instantiate = |logging: u8| {
            let (n, t) = (name.as_ptr(), token.as_ptr());
            if cs {
                let (e, r) = (event_mode as u8, early as u8);
                (f.fmi3InstantiateCoSimulation)(
                    n,
                    t,
                    null(),
                    0,
                    logging,
                    e,
                    r,
                    null(),
                    0,
                    null_mut(),
                    None,
                    None,
                )
            } else {
                (f.fmi3InstantiateModelExchange)(n, t, null(), 0, logging, null_mut(), None)
            }
        };
        let mut s =
            Session { c: instantiate(first >> 4 & 1), states: Vec::new(), t: 0.0, time_vr: n_vars };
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
                Op::Experiment | Op::EnterInitialization => {
                    let (tol, tolerance, start) = (input.byte() & 1, input.f64(), input.f64());
                    let (stop, stop_time) = (input.byte() & 1, input.f64());
                    check((f.fmi3EnterInitializationMode)(
                        c, tol, tolerance, start, stop, stop_time,
                    ))
                }
                Op::ExitInitialization => check((f.fmi3ExitInitializationMode)(c)),
                Op::EnterStepMode => check((f.fmi3EnterStepMode)(c)),
                Op::Step => {
                    let h = input.f64();
                    let at = if input.byte().is_multiple_of(4) { input.f64() } else { s.t };
                    let (mut event, mut stop, mut early_return, mut last) = (9, 9, 9, f64::NAN);
                    let status = (f.fmi3DoStep)(
                        c,
                        at,
                        h,
                        1,
                        &mut event,
                        &mut stop,
                        &mut early_return,
                        &mut last,
                    );
                    check(status);
                    if status <= 2 {
                        assert!(
                            event <= 1 && stop <= 1 && early_return <= 1,
                            "flags {event} {stop} {early_return}"
                        );
                        assert!(last.is_finite(), "lastSuccessfulTime {last}");
                        assert!(early_return == 0 || early, "an early return that was not allowed");
                        s.t = last;
                    }
                    if status == 0 {
                        let mut v = vec![0.0; outputs.len()];
                        check((f.fmi3GetFloat64)(
                            c,
                            outputs.as_ptr(),
                            outputs.len(),
                            v.as_mut_ptr(),
                            v.len(),
                        ));
                        assert!(v.iter().all(|x| x.is_finite()), "non-finite after a step: {v:?}");
                    }
                }
                Op::SetReal => {
                    let (vr, x) = (input.vr(n_vars), input.f64());
                    let n_values = if input.byte().is_multiple_of(8) { 2 } else { 1 };
                    check((f.fmi3SetFloat64)(c, &vr, 1, &x, n_values));
                }
                Op::GetReal => {
                    let (vr, mut x) = (input.vr(n_vars), [0.0; 2]);
                    let n_values = 1 + (input.byte() % 2) as usize;
                    check((f.fmi3GetFloat64)(c, &vr, 1, x.as_mut_ptr(), n_values));
                }
                Op::OtherType => {
                    let vr = input.vr(n_vars);
                    let (k, b) = (input.byte() as i32 - 128, input.byte());
                    match input.byte() % 5 {
                        0 => check((f.fmi3SetInt32)(c, &vr, 1, &k, 1)),
                        1 => check((f.fmi3SetBoolean)(c, &vr, 1, &b, 1)),
                        2 => {
                            let mut out = 7u8;
                            check((f.fmi3GetBoolean)(c, &vr, 1, &mut out, 1));
                            assert!(out <= 1 || out == 7, "a Boolean byte {out}");
                        }
                        3 => {
                            let mut text = null();
                            check((f.fmi3GetString)(c, &vr, 1, &mut text, 1));
                        }
                        _ => {
                            let mut x = 0u64;
                            check((f.fmi3GetUInt64)(c, &vr, 1, &mut x, 1));
                        }
                    }
                }
                Op::Terminate => check((f.fmi3Terminate)(c)),
                Op::Reset => {
                    check((f.fmi3Reset)(c));
                    s.t = 0.0;
                }
                Op::Statuses => check((f.fmi3EvaluateDiscreteStates)(c)),
                Op::SetDebugLogging => {
                    let cats = [c"logEvents".as_ptr(), c"bogus".as_ptr(), null()];
                    let n = input.byte() as usize % 4;
                    check((f.fmi3SetDebugLogging)(c, input.byte() & 1, n, cats.as_ptr()));
                }
                Op::NullArrays => {
                    check((f.fmi3GetFloat64)(c, null(), 3, null_mut(), 3));
                    check((f.fmi3SetFloat64)(c, null(), 2, null(), 2));
                    check((f.fmi3GetFMUState)(c, null_mut()));
                    check((f.fmi3DoStep)(
                        c,
                        s.t,
                        0.01,
                        1,
                        null_mut(),
                        null_mut(),
                        null_mut(),
                        null_mut(),
                    ));
                }
                Op::EnterEventMode => check((f.fmi3EnterEventMode)(c)),
                Op::NewDiscreteStates => {
                    let mut flags = [9u8; 5];
                    let mut next = 0.0;
                    let [a, b, d, e, g] = &mut flags;
                    check((f.fmi3UpdateDiscreteStates)(c, a, b, d, e, g, &mut next));
                }
                Op::EnterContinuousTimeMode => check((f.fmi3EnterContinuousTimeMode)(c)),
                Op::SetTime => check((f.fmi3SetTime)(c, input.f64())),
                Op::SetContinuousStates => {
                    let mut x = vec![0.0; nx + 1];
                    let _ = (f.fmi3GetContinuousStates)(c, x.as_mut_ptr(), nx);
                    let n = perturbed(&mut x, nx, &mut input);
                    check((f.fmi3SetContinuousStates)(c, x.as_ptr(), n));
                }
                Op::GetDerivatives => {
                    let mut dx = vec![0.0; nx];
                    let status = (f.fmi3GetContinuousStateDerivatives)(c, dx.as_mut_ptr(), nx);
                    check(status);
                    if status == 0 {
                        assert!(dx.iter().all(|d| d.is_finite()), "non-finite derivative: {dx:?}");
                    }
                }
                Op::EventIndicators => {
                    let mut z = [0.0; 2];
                    check((f.fmi3GetEventIndicators)(c, z.as_mut_ptr(), input.byte() as usize % 3));
                    let mut n = 0usize;
                    check((f.fmi3GetNumberOfContinuousStates)(c, &mut n));
                    let mut nominals = vec![0.0; nx];
                    check((f.fmi3GetNominalsOfContinuousStates)(c, nominals.as_mut_ptr(), nx));
                }
                Op::CompletedIntegratorStep => {
                    let (mut event, mut stop) = (0u8, 0u8);
                    check((f.fmi3CompletedIntegratorStep)(c, 1, &mut event, &mut stop));
                    check((f.fmi3GetOutputDerivatives)(c, &0, 1, &1, null_mut(), 1));
                    check((f.fmi3ActivateModelPartition)(c, 0, s.t));
                }
                Op::MadeUpInstance => {
                    let other = input.u64() as usize as *mut c_void;
                    if other != c {
                        let mut x = 0.0;
                        check((f.fmi3GetFloat64)(other, &0, 1, &mut x, 1));
                        (f.fmi3FreeInstance)(other);
                    }
                }
                Op::OtherStandard => {
                    // the same library's FMI 2.0 functions on this FMI 3.0 instance: the
                    // handle is valid; those FMI 3.0 lacks (fmi2DoStep) are refused
                    let mut x = 0.0;
                    check((f2.fmi2GetReal)(c, &0, 1, &mut x));
                    check((f2.fmi2DoStep)(c, s.t, 0.01, 1));
                }
                Op::Reinstantiate => {
                    (f.fmi3FreeInstance)(c);
                    s.c = instantiate(input.byte() & 1);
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
        (f.fmi3FreeInstance)(s.c);
    }
}
