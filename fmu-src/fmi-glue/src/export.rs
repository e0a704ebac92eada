//! [`export_fmi2!`](crate::export_fmi2): the 44 `extern "C"` functions of an FMU, each a
//! trampoline into [`crate::abi`] and each assigned to its type of [`crate::fmi2_types`],
//! so that the compiler checks every signature against the standard's header.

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
            use $crate::abi::{common, instances, Component, RawFmuState};
            use $crate::state::Func;
            type M = $model;

            // Each export has the type of fmi2FunctionTypes.h: checked by the compiler.
            use $crate::fmi2_types as T;
            const _: T::fmi2GetTypesPlatformTYPE = fmi2GetTypesPlatform;
            const _: T::fmi2GetVersionTYPE = fmi2GetVersion;
            const _: T::fmi2SetDebugLoggingTYPE = fmi2SetDebugLogging;
            const _: T::fmi2InstantiateTYPE = fmi2Instantiate;
            const _: T::fmi2FreeInstanceTYPE = fmi2FreeInstance;
            const _: T::fmi2SetupExperimentTYPE = fmi2SetupExperiment;
            const _: T::fmi2EnterInitializationModeTYPE = fmi2EnterInitializationMode;
            const _: T::fmi2ExitInitializationModeTYPE = fmi2ExitInitializationMode;
            const _: T::fmi2TerminateTYPE = fmi2Terminate;
            const _: T::fmi2ResetTYPE = fmi2Reset;
            const _: T::fmi2GetRealTYPE = fmi2GetReal;
            const _: T::fmi2GetIntegerTYPE = fmi2GetInteger;
            const _: T::fmi2GetBooleanTYPE = fmi2GetBoolean;
            const _: T::fmi2GetStringTYPE = fmi2GetString;
            const _: T::fmi2SetRealTYPE = fmi2SetReal;
            const _: T::fmi2SetIntegerTYPE = fmi2SetInteger;
            const _: T::fmi2SetBooleanTYPE = fmi2SetBoolean;
            const _: T::fmi2SetStringTYPE = fmi2SetString;
            const _: T::fmi2GetFMUstateTYPE = fmi2GetFMUstate;
            const _: T::fmi2SetFMUstateTYPE = fmi2SetFMUstate;
            const _: T::fmi2FreeFMUstateTYPE = fmi2FreeFMUstate;
            const _: T::fmi2SerializedFMUstateSizeTYPE = fmi2SerializedFMUstateSize;
            const _: T::fmi2SerializeFMUstateTYPE = fmi2SerializeFMUstate;
            const _: T::fmi2DeSerializeFMUstateTYPE = fmi2DeSerializeFMUstate;
            const _: T::fmi2GetDirectionalDerivativeTYPE = fmi2GetDirectionalDerivative;
            const _: T::fmi2SetRealInputDerivativesTYPE = fmi2SetRealInputDerivatives;
            const _: T::fmi2GetRealOutputDerivativesTYPE = fmi2GetRealOutputDerivatives;
            const _: T::fmi2DoStepTYPE = fmi2DoStep;
            const _: T::fmi2CancelStepTYPE = fmi2CancelStep;
            const _: T::fmi2GetStatusTYPE = fmi2GetStatus;
            const _: T::fmi2GetRealStatusTYPE = fmi2GetRealStatus;
            const _: T::fmi2GetIntegerStatusTYPE = fmi2GetIntegerStatus;
            const _: T::fmi2GetBooleanStatusTYPE = fmi2GetBooleanStatus;
            const _: T::fmi2GetStringStatusTYPE = fmi2GetStringStatus;
            const _: T::fmi2EnterEventModeTYPE = fmi2EnterEventMode;
            const _: T::fmi2NewDiscreteStatesTYPE = fmi2NewDiscreteStates;
            const _: T::fmi2EnterContinuousTimeModeTYPE = fmi2EnterContinuousTimeMode;
            const _: T::fmi2CompletedIntegratorStepTYPE = fmi2CompletedIntegratorStep;
            const _: T::fmi2SetTimeTYPE = fmi2SetTime;
            const _: T::fmi2SetContinuousStatesTYPE = fmi2SetContinuousStates;
            const _: T::fmi2GetDerivativesTYPE = fmi2GetDerivatives;
            const _: T::fmi2GetEventIndicatorsTYPE = fmi2GetEventIndicators;
            const _: T::fmi2GetContinuousStatesTYPE = fmi2GetContinuousStates;
            const _: T::fmi2GetNominalsOfContinuousStatesTYPE = fmi2GetNominalsOfContinuousStates;

            $(#[$export])?
            pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
                c"default".as_ptr()
            }
            $(#[$export])?
            pub extern "C" fn fmi2GetVersion() -> *const c_char {
                c"2.0".as_ptr()
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi2SetDebugLogging(
                c: Component,
                on: c_int,
                n: usize,
                cats: *const *const c_char,
            ) -> c_int {
                fmi2::set_debug_logging::<M>(c, on, n, cats)
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi2Instantiate(
                name: *const c_char,
                fmu_type: c_int,
                guid: *const c_char,
                resources: *const c_char,
                cb: *const CallbackFunctions,
                _visible: c_int,
                logging_on: c_int,
            ) -> Component {
                fmi2::instantiate::<M>(name, fmu_type, guid, resources, cb, logging_on)
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi2FreeInstance(c: Component) {
                instances::free_instance::<M>(c)
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi2SetupExperiment(
                c: Component,
                tol_defined: c_int,
                tol: f64,
                start: f64,
                stop_defined: c_int,
                stop: f64,
            ) -> c_int {
                fmi2::setup_experiment::<M>(c, (tol_defined, tol), start, (stop_defined, stop))
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi2EnterInitializationMode(c: Component) -> c_int {
                common::simple::<M>(c, Func::EnterInitializationMode, |i| {
                    i.enter_initialization_mode()
                })
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi2ExitInitializationMode(c: Component) -> c_int {
                common::simple::<M>(c, Func::ExitInitializationMode, |i| {
                    i.exit_initialization_mode()
                })
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi2Terminate(c: Component) -> c_int {
                common::simple::<M>(c, Func::Terminate, |i| i.terminate())
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi2Reset(c: Component) -> c_int {
                common::simple::<M>(c, Func::Reset, |i| i.reset())
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi2GetReal(
                c: Component,
                vr: *const u32,
                n: usize,
                v: *mut f64,
            ) -> c_int {
                fmi2::get::<M, _>(c, Func::GetReal, (vr, n), v, $crate::Instance::get_real)
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi2GetInteger(
                c: Component,
                vr: *const u32,
                n: usize,
                v: *mut c_int,
            ) -> c_int {
                fmi2::get::<M, _>(c, Func::GetInteger, (vr, n), v, $crate::Instance::get_integer)
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi2GetBoolean(
                c: Component,
                vr: *const u32,
                n: usize,
                v: *mut c_int,
            ) -> c_int {
                fmi2::get::<M, _>(c, Func::GetBoolean, (vr, n), v, $crate::Instance::get_boolean)
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi2GetString(
                c: Component,
                vr: *const u32,
                n: usize,
                v: *mut *const c_char,
            ) -> c_int {
                fmi2::get_string::<M>(c, vr, n, v)
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi2SetReal(
                c: Component,
                vr: *const u32,
                n: usize,
                v: *const f64,
            ) -> c_int {
                fmi2::set::<M, _>(c, Func::SetReal, (vr, n), v, $crate::Instance::set_real)
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi2SetInteger(
                c: Component,
                vr: *const u32,
                n: usize,
                v: *const c_int,
            ) -> c_int {
                fmi2::set::<M, _>(c, Func::SetInteger, (vr, n), v, $crate::Instance::set_integer)
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi2SetBoolean(
                c: Component,
                vr: *const u32,
                n: usize,
                v: *const c_int,
            ) -> c_int {
                fmi2::set::<M, _>(c, Func::SetBoolean, (vr, n), v, $crate::Instance::set_boolean)
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi2SetString(
                c: Component,
                vr: *const u32,
                n: usize,
                v: *const *const c_char,
            ) -> c_int {
                fmi2::set_string::<M>(c, vr, n, v)
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi2GetFMUstate(c: Component, s: *mut RawFmuState) -> c_int {
                common::get_fmu_state::<M>(c, s)
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi2SetFMUstate(c: Component, s: RawFmuState) -> c_int {
                common::set_fmu_state::<M>(c, s)
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi2FreeFMUstate(c: Component, s: *mut RawFmuState) -> c_int {
                common::free_fmu_state::<M>(c, s)
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
                c: Component,
                s: RawFmuState,
                size: *mut usize,
            ) -> c_int {
                common::serialized_size::<M>(c, s, size)
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi2SerializeFMUstate(
                c: Component,
                s: RawFmuState,
                bytes: *mut c_char,
                size: usize,
            ) -> c_int {
                common::serialize::<M>(c, s, bytes, size)
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
                c: Component,
                bytes: *const c_char,
                size: usize,
                s: *mut RawFmuState,
            ) -> c_int {
                common::deserialize::<M>(c, bytes, size, s)
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
                c: Component,
                u: *const u32,
                nu: usize,
                k: *const u32,
                nk: usize,
                dk: *const f64,
                du: *mut f64,
            ) -> c_int {
                // SAFETY: the arrays hold nUnknown and nKnown elements (the function's contract)
                unsafe { common::partial_derivative::<M>(c, false, (u, nu), (k, nk), (dk, nk), (du, nu)) }
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
                c: Component,
                _vr: *const u32,
                _n: usize,
                _order: *const c_int,
                _v: *const f64,
            ) -> c_int {
                common::unsupported::<M>(
                    c,
                    Func::SetRealInputDerivatives,
                    "canInterpolateInputs is false",
                )
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
                c: Component,
                _vr: *const u32,
                _n: usize,
                _order: *const c_int,
                _v: *mut f64,
            ) -> c_int {
                common::unsupported::<M>(
                    c,
                    Func::GetRealOutputDerivatives,
                    "maxOutputDerivativeOrder is 0",
                )
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi2DoStep(
                c: Component,
                t: f64,
                h: f64,
                _no_prior: c_int,
            ) -> c_int {
                fmi2::do_step::<M>(c, t, h)
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi2CancelStep(c: Component) -> c_int {
                common::unsupported::<M>(
                    c,
                    Func::CancelStep,
                    "fmi2DoStep never returns fmi2Pending",
                )
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi2GetStatus(
                c: Component,
                kind: c_int,
                v: *mut c_int,
            ) -> c_int {
                fmi2::get_status::<M>(c, Func::GetStatus, kind, v as *mut c_void)
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi2GetRealStatus(
                c: Component,
                kind: c_int,
                v: *mut f64,
            ) -> c_int {
                fmi2::get_real_status::<M>(c, kind, v)
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi2GetIntegerStatus(
                c: Component,
                kind: c_int,
                v: *mut c_int,
            ) -> c_int {
                fmi2::get_status::<M>(c, Func::GetIntegerStatus, kind, v as *mut c_void)
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi2GetBooleanStatus(
                c: Component,
                kind: c_int,
                v: *mut c_int,
            ) -> c_int {
                fmi2::get_boolean_status::<M>(c, kind, v)
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi2GetStringStatus(
                c: Component,
                kind: c_int,
                v: *mut *const c_char,
            ) -> c_int {
                fmi2::get_status::<M>(c, Func::GetStringStatus, kind, v as *mut c_void)
            }

            // Model Exchange (section 3.2)
            $(#[$export])?
            pub unsafe extern "C" fn fmi2EnterEventMode(c: Component) -> c_int {
                common::simple::<M>(c, Func::EnterEventMode, |i| i.enter_event_mode())
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi2NewDiscreteStates(
                c: Component,
                info: *mut fmi2::EventInfo,
            ) -> c_int {
                fmi2::new_discrete_states::<M>(c, info)
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(c: Component) -> c_int {
                common::simple::<M>(c, Func::EnterContinuousTimeMode, |i| {
                    i.enter_continuous_time_mode()
                })
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
                c: Component,
                _no_prior: c_int,
                enter_event_mode: *mut c_int,
                terminate: *mut c_int,
            ) -> c_int {
                fmi2::completed_integrator_step::<M>(c, enter_event_mode, terminate)
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi2SetTime(c: Component, t: f64) -> c_int {
                common::set_time::<M>(c, t)
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi2SetContinuousStates(
                c: Component,
                x: *const f64,
                n: usize,
            ) -> c_int {
                common::set_continuous_states::<M>(c, x, n)
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi2GetDerivatives(
                c: Component,
                dx: *mut f64,
                n: usize,
            ) -> c_int {
                common::get_vector::<M>(c, Func::GetDerivatives, dx, n, |i, v| i.get_derivatives(v))
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi2GetEventIndicators(
                c: Component,
                z: *mut f64,
                n: usize,
            ) -> c_int {
                common::get_vector::<M>(c, Func::GetEventIndicators, z, n, |i, v| {
                    i.get_event_indicators(v)
                })
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi2GetContinuousStates(
                c: Component,
                x: *mut f64,
                n: usize,
            ) -> c_int {
                common::get_vector::<M>(c, Func::GetContinuousStates, x, n, |i, v| {
                    i.get_continuous_states(v)
                })
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(
                c: Component,
                x: *mut f64,
                n: usize,
            ) -> c_int {
                common::get_vector::<M>(c, Func::GetNominalsOfContinuousStates, x, n, |i, v| {
                    i.get_nominals(v)
                })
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
