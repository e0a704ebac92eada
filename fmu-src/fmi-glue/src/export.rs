//! [`export_fmi2!`](crate::export_fmi2): the table of the 44 FMI 2.0 functions of an FMU,
//! one row each: its name, its type in [`crate::fmi2_types`] and the call into
//! [`crate::abi`]; [`trampolines!`](crate::trampolines) makes the functions.

/// Exports the 44 FMI 2.0 functions (Co-Simulation and Model Exchange, unprefixed) for a
/// [`Model`](crate::Model) type.
#[macro_export]
macro_rules! export_fmi2 {
    (@exports $model:ty, [$($export:ident)?]) => {
        /// The exported FMI functions (also callable from Rust, e.g. by the fuzz target).
        pub mod fmi2_exports {
            #![allow(non_snake_case, clippy::missing_safety_doc)]
            use std::ffi::{c_char, c_int, c_void};
            use $crate::abi::fmi2::{self, CallbackFunctions};
            use $crate::abi::instances::{call, free_instance};
            use $crate::abi::{common, Component, RawFmuState};
            use $crate::fmi2_types as T;
            use $crate::state::Func;
            use $crate::Instance as I;
            type M = $model;

            $crate::trampolines! { [$($export)?] T;

            fmi2GetTypesPlatform: fmi2GetTypesPlatformTYPE() -> *const c_char {
                c"default".as_ptr()
            }
            fmi2GetVersion: fmi2GetVersionTYPE() -> *const c_char { c"2.0".as_ptr() }
            fmi2SetDebugLogging: fmi2SetDebugLoggingTYPE(
                c: Component, on: c_int, n: usize, cats: *const *const c_char,
            ) -> c_int {
                fmi2::set_debug_logging::<M>(c, on, n, cats)
            }
            fmi2Instantiate: fmi2InstantiateTYPE(
                name: *const c_char, fmu_type: c_int, guid: *const c_char,
                resources: *const c_char, cb: *const CallbackFunctions, _visible: c_int,
                logging_on: c_int,
            ) -> Component {
                fmi2::instantiate::<M>(name, fmu_type, guid, resources, cb, logging_on)
            }
            fmi2FreeInstance: fmi2FreeInstanceTYPE(c: Component) -> () {
                free_instance::<M>(c)
            }
            fmi2SetupExperiment: fmi2SetupExperimentTYPE(
                c: Component, tol_defined: c_int, tol: f64, start: f64, stop_defined: c_int,
                stop: f64,
            ) -> c_int {
                fmi2::setup_experiment::<M>(c, (tol_defined, tol), start, (stop_defined, stop))
            }
            fmi2EnterInitializationMode: fmi2EnterInitializationModeTYPE(c: Component) -> c_int {
                common::simple::<M>(c, Func::EnterInitializationMode, |i| {
                    i.enter_initialization_mode()
                })
            }
            fmi2ExitInitializationMode: fmi2ExitInitializationModeTYPE(c: Component) -> c_int {
                common::simple::<M>(c, Func::ExitInitializationMode, |i| {
                    i.exit_initialization_mode()
                })
            }
            fmi2Terminate: fmi2TerminateTYPE(c: Component) -> c_int {
                common::simple::<M>(c, Func::Terminate, |i| i.terminate())
            }
            fmi2Reset: fmi2ResetTYPE(c: Component) -> c_int {
                common::simple::<M>(c, Func::Reset, |i| i.reset())
            }
            fmi2GetReal: fmi2GetRealTYPE(
                c: Component, vr: *const u32, n: usize, v: *mut f64,
            ) -> c_int {
                fmi2::get::<M, _>(c, Func::GetReal, (vr, n), v, I::get_real)
            }
            fmi2GetInteger: fmi2GetIntegerTYPE(
                c: Component, vr: *const u32, n: usize, v: *mut c_int,
            ) -> c_int {
                fmi2::get::<M, _>(c, Func::GetInteger, (vr, n), v, I::get_integer)
            }
            fmi2GetBoolean: fmi2GetBooleanTYPE(
                c: Component, vr: *const u32, n: usize, v: *mut c_int,
            ) -> c_int {
                fmi2::get::<M, _>(c, Func::GetBoolean, (vr, n), v, I::get_boolean)
            }
            fmi2GetString: fmi2GetStringTYPE(
                c: Component, vr: *const u32, n: usize, v: *mut *const c_char,
            ) -> c_int {
                fmi2::get_string::<M>(c, vr, n, v)
            }
            fmi2SetReal: fmi2SetRealTYPE(
                c: Component, vr: *const u32, n: usize, v: *const f64,
            ) -> c_int {
                fmi2::set::<M, _>(c, Func::SetReal, (vr, n), v, I::set_real)
            }
            fmi2SetInteger: fmi2SetIntegerTYPE(
                c: Component, vr: *const u32, n: usize, v: *const c_int,
            ) -> c_int {
                fmi2::set::<M, _>(c, Func::SetInteger, (vr, n), v, I::set_integer)
            }
            fmi2SetBoolean: fmi2SetBooleanTYPE(
                c: Component, vr: *const u32, n: usize, v: *const c_int,
            ) -> c_int {
                fmi2::set::<M, _>(c, Func::SetBoolean, (vr, n), v, I::set_boolean)
            }
            fmi2SetString: fmi2SetStringTYPE(
                c: Component, vr: *const u32, n: usize, v: *const *const c_char,
            ) -> c_int {
                fmi2::set_string::<M>(c, vr, n, v)
            }
            fmi2GetFMUstate: fmi2GetFMUstateTYPE(c: Component, s: *mut RawFmuState) -> c_int {
                common::get_fmu_state::<M>(c, s)
            }
            fmi2SetFMUstate: fmi2SetFMUstateTYPE(c: Component, s: RawFmuState) -> c_int {
                common::set_fmu_state::<M>(c, s)
            }
            fmi2FreeFMUstate: fmi2FreeFMUstateTYPE(c: Component, s: *mut RawFmuState) -> c_int {
                common::free_fmu_state::<M>(c, s)
            }
            fmi2SerializedFMUstateSize: fmi2SerializedFMUstateSizeTYPE(
                c: Component, s: RawFmuState, size: *mut usize,
            ) -> c_int {
                common::serialized_size::<M>(c, s, size)
            }
            fmi2SerializeFMUstate: fmi2SerializeFMUstateTYPE(
                c: Component, s: RawFmuState, bytes: *mut c_char, size: usize,
            ) -> c_int {
                common::serialize::<M>(c, s, bytes, size)
            }
            fmi2DeSerializeFMUstate: fmi2DeSerializeFMUstateTYPE(
                c: Component, bytes: *const c_char, size: usize, s: *mut RawFmuState,
            ) -> c_int {
                common::deserialize::<M>(c, bytes, size, s)
            }
            fmi2GetDirectionalDerivative: fmi2GetDirectionalDerivativeTYPE(
                c: Component, u: *const u32, nu: usize, k: *const u32, nk: usize, dk: *const f64,
                du: *mut f64,
            ) -> c_int {
                common::partial_derivative::<M>(c, false, (u, nu), (k, nk), (dk, nk), (du, nu))
            }
            fmi2SetRealInputDerivatives: fmi2SetRealInputDerivativesTYPE(
                c: Component, _vr: *const u32, _n: usize, _order: *const c_int, _v: *const f64,
            ) -> c_int {
                common::unsupported::<M>(
                    c,
                    Func::SetRealInputDerivatives,
                    "canInterpolateInputs is false",
                )
            }
            fmi2GetRealOutputDerivatives: fmi2GetRealOutputDerivativesTYPE(
                c: Component, _vr: *const u32, _n: usize, _order: *const c_int, _v: *mut f64,
            ) -> c_int {
                common::unsupported::<M>(
                    c,
                    Func::GetRealOutputDerivatives,
                    "maxOutputDerivativeOrder is 0",
                )
            }
            fmi2DoStep: fmi2DoStepTYPE(c: Component, t: f64, h: f64, _no_prior: c_int) -> c_int {
                call::<M>(c, Func::Fmi2DoStep, |i| i.do_step(t, h))
            }
            fmi2CancelStep: fmi2CancelStepTYPE(c: Component) -> c_int {
                common::unsupported::<M>(
                    c,
                    Func::CancelStep,
                    "fmi2DoStep never returns fmi2Pending",
                )
            }
            fmi2GetStatus: fmi2GetStatusTYPE(c: Component, kind: c_int, v: *mut c_int) -> c_int {
                fmi2::get_status::<M>(c, Func::GetStatus, kind, v as *mut c_void)
            }
            fmi2GetRealStatus: fmi2GetRealStatusTYPE(
                c: Component, kind: c_int, v: *mut f64,
            ) -> c_int {
                fmi2::get_real_status::<M>(c, kind, v)
            }
            fmi2GetIntegerStatus: fmi2GetIntegerStatusTYPE(
                c: Component, kind: c_int, v: *mut c_int,
            ) -> c_int {
                fmi2::get_status::<M>(c, Func::GetIntegerStatus, kind, v as *mut c_void)
            }
            fmi2GetBooleanStatus: fmi2GetBooleanStatusTYPE(
                c: Component, kind: c_int, v: *mut c_int,
            ) -> c_int {
                fmi2::get_boolean_status::<M>(c, kind, v)
            }
            fmi2GetStringStatus: fmi2GetStringStatusTYPE(
                c: Component, kind: c_int, v: *mut *const c_char,
            ) -> c_int {
                fmi2::get_status::<M>(c, Func::GetStringStatus, kind, v as *mut c_void)
            }

            // Model Exchange (section 3.2)
            fmi2EnterEventMode: fmi2EnterEventModeTYPE(c: Component) -> c_int {
                common::simple::<M>(c, Func::EnterEventMode, |i| i.enter_event_mode())
            }
            fmi2NewDiscreteStates: fmi2NewDiscreteStatesTYPE(
                c: Component, info: *mut fmi2::EventInfo,
            ) -> c_int {
                fmi2::new_discrete_states::<M>(c, info)
            }
            fmi2EnterContinuousTimeMode: fmi2EnterContinuousTimeModeTYPE(c: Component) -> c_int {
                common::simple::<M>(c, Func::EnterContinuousTimeMode, |i| {
                    i.enter_continuous_time_mode()
                })
            }
            fmi2CompletedIntegratorStep: fmi2CompletedIntegratorStepTYPE(
                c: Component, _no_prior: c_int, enter_event_mode: *mut c_int,
                terminate: *mut c_int,
            ) -> c_int {
                fmi2::completed_integrator_step::<M>(c, enter_event_mode, terminate)
            }
            fmi2SetTime: fmi2SetTimeTYPE(c: Component, t: f64) -> c_int {
                common::set_time::<M>(c, t)
            }
            fmi2SetContinuousStates: fmi2SetContinuousStatesTYPE(
                c: Component, x: *const f64, n: usize,
            ) -> c_int {
                common::set_continuous_states::<M>(c, x, n)
            }
            fmi2GetDerivatives: fmi2GetDerivativesTYPE(
                c: Component, dx: *mut f64, n: usize,
            ) -> c_int {
                common::get_vector::<M>(c, Func::GetDerivatives, dx, n, |i, v| i.get_derivatives(v))
            }
            fmi2GetEventIndicators: fmi2GetEventIndicatorsTYPE(
                c: Component, z: *mut f64, n: usize,
            ) -> c_int {
                common::get_vector::<M>(c, Func::GetEventIndicators, z, n, |i, v| {
                    i.get_event_indicators(v)
                })
            }
            fmi2GetContinuousStates: fmi2GetContinuousStatesTYPE(
                c: Component, x: *mut f64, n: usize,
            ) -> c_int {
                common::get_vector::<M>(c, Func::GetContinuousStates, x, n, |i, v| {
                    i.get_continuous_states(v)
                })
            }
            fmi2GetNominalsOfContinuousStates: fmi2GetNominalsOfContinuousStatesTYPE(
                c: Component, x: *mut f64, n: usize,
            ) -> c_int {
                common::get_vector::<M>(c, Func::GetNominalsOfContinuousStates, x, n, |i, v| {
                    i.get_nominals(v)
                })
            }
            }
        }
    };
    // the FMU's library: the functions under their C names
    ($model:ty) => {
        $crate::export_fmi2!(@exports $model, [no_mangle]);
    };
    // the same functions as plain Rust items, so that one program (the fuzz target) can link
    // several FMUs' functions
    ($model:ty, unmangled) => {
        $crate::export_fmi2!(@exports $model, []);
    };
}
