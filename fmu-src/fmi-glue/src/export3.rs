//! [`export_fmi3!`](crate::export_fmi3): the 75 `extern "C"` functions of `fmi3Functions.h`
//! (FMI 3.0.2: all of them, Scheduled Execution's included, section 2.5.2), each a
//! trampoline into [`crate::abi`] and each assigned to its type of
//! [`crate::fmi3_types`], so that the compiler checks every signature against the header.

/// Exports the 75 FMI 3.0 functions (Model Exchange and Co-Simulation; the Scheduled
/// Execution, clock, configuration and derivative functions return fmi3Error with the
/// reason) for a [`Model`](crate::Model) type.
#[macro_export]
macro_rules! export_fmi3 {
    (@none [$($export:ident)?] $func:expr, $name:ident, $type_name:literal, $ptr:ty) => {
        $(#[$export])?
        pub unsafe extern "C" fn $name(
            c: Component,
            vr: Vr,
            nvr: usize,
            v: $ptr,
            _nv: usize,
        ) -> fmi3Status {
            fmi3::no_such_type::<M, _>(c, $func, $type_name, (vr, nvr), v as *const _)
        }
    };
    (@exports $model:ty, [$($export:ident)?]) => {
        /// The exported FMI 3.0 functions (also callable from Rust, e.g. by the fuzz target).
        pub mod fmi3_exports {
            #![allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]
            use std::ffi::c_char;
            use $crate::abi::fmi3::{self, DiscreteOut, StepOut};
            use $crate::abi::{common, instances, Component, RawFmuState};
            use $crate::fmi3_types::*;
            use $crate::state::{Func, Interface};
            type M = $model;
            type Vr = *const fmi3ValueReference;

            // Each export has the type of fmi3FunctionTypes.h: checked by the compiler.
            const _: fmi3GetVersionTYPE = fmi3GetVersion;
            const _: fmi3SetDebugLoggingTYPE = fmi3SetDebugLogging;
            const _: fmi3InstantiateModelExchangeTYPE = fmi3InstantiateModelExchange;
            const _: fmi3InstantiateCoSimulationTYPE = fmi3InstantiateCoSimulation;
            const _: fmi3InstantiateScheduledExecutionTYPE = fmi3InstantiateScheduledExecution;
            const _: fmi3FreeInstanceTYPE = fmi3FreeInstance;
            const _: fmi3EnterInitializationModeTYPE = fmi3EnterInitializationMode;
            const _: fmi3ExitInitializationModeTYPE = fmi3ExitInitializationMode;
            const _: fmi3EnterEventModeTYPE = fmi3EnterEventMode;
            const _: fmi3TerminateTYPE = fmi3Terminate;
            const _: fmi3ResetTYPE = fmi3Reset;
            const _: fmi3GetFloat32TYPE = fmi3GetFloat32;
            const _: fmi3GetFloat64TYPE = fmi3GetFloat64;
            const _: fmi3GetInt8TYPE = fmi3GetInt8;
            const _: fmi3GetUInt8TYPE = fmi3GetUInt8;
            const _: fmi3GetInt16TYPE = fmi3GetInt16;
            const _: fmi3GetUInt16TYPE = fmi3GetUInt16;
            const _: fmi3GetInt32TYPE = fmi3GetInt32;
            const _: fmi3GetUInt32TYPE = fmi3GetUInt32;
            const _: fmi3GetInt64TYPE = fmi3GetInt64;
            const _: fmi3GetUInt64TYPE = fmi3GetUInt64;
            const _: fmi3GetBooleanTYPE = fmi3GetBoolean;
            const _: fmi3GetStringTYPE = fmi3GetString;
            const _: fmi3GetBinaryTYPE = fmi3GetBinary;
            const _: fmi3GetClockTYPE = fmi3GetClock;
            const _: fmi3SetFloat32TYPE = fmi3SetFloat32;
            const _: fmi3SetFloat64TYPE = fmi3SetFloat64;
            const _: fmi3SetInt8TYPE = fmi3SetInt8;
            const _: fmi3SetUInt8TYPE = fmi3SetUInt8;
            const _: fmi3SetInt16TYPE = fmi3SetInt16;
            const _: fmi3SetUInt16TYPE = fmi3SetUInt16;
            const _: fmi3SetInt32TYPE = fmi3SetInt32;
            const _: fmi3SetUInt32TYPE = fmi3SetUInt32;
            const _: fmi3SetInt64TYPE = fmi3SetInt64;
            const _: fmi3SetUInt64TYPE = fmi3SetUInt64;
            const _: fmi3SetBooleanTYPE = fmi3SetBoolean;
            const _: fmi3SetStringTYPE = fmi3SetString;
            const _: fmi3SetBinaryTYPE = fmi3SetBinary;
            const _: fmi3SetClockTYPE = fmi3SetClock;
            const _: fmi3GetNumberOfVariableDependenciesTYPE = fmi3GetNumberOfVariableDependencies;
            const _: fmi3GetVariableDependenciesTYPE = fmi3GetVariableDependencies;
            const _: fmi3GetFMUStateTYPE = fmi3GetFMUState;
            const _: fmi3SetFMUStateTYPE = fmi3SetFMUState;
            const _: fmi3FreeFMUStateTYPE = fmi3FreeFMUState;
            const _: fmi3SerializedFMUStateSizeTYPE = fmi3SerializedFMUStateSize;
            const _: fmi3SerializeFMUStateTYPE = fmi3SerializeFMUState;
            const _: fmi3DeserializeFMUStateTYPE = fmi3DeserializeFMUState;
            const _: fmi3GetDirectionalDerivativeTYPE = fmi3GetDirectionalDerivative;
            const _: fmi3GetAdjointDerivativeTYPE = fmi3GetAdjointDerivative;
            const _: fmi3EnterConfigurationModeTYPE = fmi3EnterConfigurationMode;
            const _: fmi3ExitConfigurationModeTYPE = fmi3ExitConfigurationMode;
            const _: fmi3GetIntervalDecimalTYPE = fmi3GetIntervalDecimal;
            const _: fmi3GetIntervalFractionTYPE = fmi3GetIntervalFraction;
            const _: fmi3GetShiftDecimalTYPE = fmi3GetShiftDecimal;
            const _: fmi3GetShiftFractionTYPE = fmi3GetShiftFraction;
            const _: fmi3SetIntervalDecimalTYPE = fmi3SetIntervalDecimal;
            const _: fmi3SetIntervalFractionTYPE = fmi3SetIntervalFraction;
            const _: fmi3SetShiftDecimalTYPE = fmi3SetShiftDecimal;
            const _: fmi3SetShiftFractionTYPE = fmi3SetShiftFraction;
            const _: fmi3EvaluateDiscreteStatesTYPE = fmi3EvaluateDiscreteStates;
            const _: fmi3UpdateDiscreteStatesTYPE = fmi3UpdateDiscreteStates;
            const _: fmi3EnterContinuousTimeModeTYPE = fmi3EnterContinuousTimeMode;
            const _: fmi3CompletedIntegratorStepTYPE = fmi3CompletedIntegratorStep;
            const _: fmi3SetTimeTYPE = fmi3SetTime;
            const _: fmi3SetContinuousStatesTYPE = fmi3SetContinuousStates;
            const _: fmi3GetContinuousStateDerivativesTYPE = fmi3GetContinuousStateDerivatives;
            const _: fmi3GetEventIndicatorsTYPE = fmi3GetEventIndicators;
            const _: fmi3GetContinuousStatesTYPE = fmi3GetContinuousStates;
            const _: fmi3GetNominalsOfContinuousStatesTYPE = fmi3GetNominalsOfContinuousStates;
            const _: fmi3GetNumberOfEventIndicatorsTYPE = fmi3GetNumberOfEventIndicators;
            const _: fmi3GetNumberOfContinuousStatesTYPE = fmi3GetNumberOfContinuousStates;
            const _: fmi3EnterStepModeTYPE = fmi3EnterStepMode;
            const _: fmi3GetOutputDerivativesTYPE = fmi3GetOutputDerivatives;
            const _: fmi3DoStepTYPE = fmi3DoStep;
            const _: fmi3ActivateModelPartitionTYPE = fmi3ActivateModelPartition;

            $(#[$export])?
            pub extern "C" fn fmi3GetVersion() -> *const c_char {
                c"3.0".as_ptr()
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi3SetDebugLogging(
                c: Component,
                on: fmi3Boolean,
                n: usize,
                cats: *const fmi3String,
            ) -> fmi3Status {
                fmi3::set_debug_logging::<M>(c, on, n, cats)
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi3InstantiateModelExchange(
                name: fmi3String,
                token: fmi3String,
                resources: fmi3String,
                _visible: fmi3Boolean,
                logging_on: fmi3Boolean,
                env: fmi3InstanceEnvironment,
                log: fmi3LogMessageCallback,
            ) -> Component {
                let me = Interface::ModelExchange;
                let names = (name, token, resources);
                fmi3::instantiate::<M>(me, names, logging_on, (0, 0), env, log)
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
                name: fmi3String,
                token: fmi3String,
                resources: fmi3String,
                _visible: fmi3Boolean,
                logging_on: fmi3Boolean,
                event_mode_used: fmi3Boolean,
                early_return_allowed: fmi3Boolean,
                _required: Vr,
                _n_required: usize,
                env: fmi3InstanceEnvironment,
                log: fmi3LogMessageCallback,
                _intermediate_update: fmi3IntermediateUpdateCallback,
            ) -> Component {
                let options = (event_mode_used, early_return_allowed);
                let cs = Interface::CoSimulation;
                let names = (name, token, resources);
                fmi3::instantiate::<M>(cs, names, logging_on, options, env, log)
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
                _name: fmi3String,
                _token: fmi3String,
                _resources: fmi3String,
                _visible: fmi3Boolean,
                _logging_on: fmi3Boolean,
                env: fmi3InstanceEnvironment,
                log: fmi3LogMessageCallback,
                _clock_update: fmi3ClockUpdateCallback,
                _lock: fmi3LockPreemptionCallback,
                _unlock: fmi3UnlockPreemptionCallback,
            ) -> Component {
                fmi3::instantiate_scheduled_execution(env, log)
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi3FreeInstance(c: Component) {
                instances::free_instance::<M>(c)
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi3EnterInitializationMode(
                c: Component,
                tol_defined: fmi3Boolean,
                tol: f64,
                start: f64,
                stop_defined: fmi3Boolean,
                stop: f64,
            ) -> fmi3Status {
                fmi3::enter_initialization_mode::<M>(c, (tol_defined, tol), start, (stop_defined, stop))
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi3ExitInitializationMode(c: Component) -> fmi3Status {
                common::simple::<M>(c, Func::ExitInitializationMode, |i| i.exit_initialization_mode())
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi3EnterEventMode(c: Component) -> fmi3Status {
                common::simple::<M>(c, Func::EnterEventMode, |i| i.enter_event_mode())
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi3Terminate(c: Component) -> fmi3Status {
                common::simple::<M>(c, Func::Terminate, |i| i.terminate())
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi3Reset(c: Component) -> fmi3Status {
                common::simple::<M>(c, Func::Reset, |i| i.reset())
            }

            // the types of this FMU's variables: Float64, Int32, Boolean, String
            $(#[$export])?
            pub unsafe extern "C" fn fmi3GetFloat64(
                c: Component, vr: Vr, nvr: usize, v: *mut f64, nv: usize,
            ) -> fmi3Status {
                fmi3::get::<M, f64>(c, Func::GetReal, (vr, nvr), (v, nv), |i, r, v| i.get_real(r, v))
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi3SetFloat64(
                c: Component, vr: Vr, nvr: usize, v: *const f64, nv: usize,
            ) -> fmi3Status {
                fmi3::set::<M, f64>(c, Func::SetReal, (vr, nvr), (v, nv), |i, r, v| i.set_real(r, v))
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi3GetInt32(
                c: Component, vr: Vr, nvr: usize, v: *mut i32, nv: usize,
            ) -> fmi3Status {
                fmi3::get::<M, i32>(c, Func::GetInteger, (vr, nvr), (v, nv), |i, r, v| {
                    i.get_integer(r, v)
                })
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi3SetInt32(
                c: Component, vr: Vr, nvr: usize, v: *const i32, nv: usize,
            ) -> fmi3Status {
                fmi3::set::<M, i32>(c, Func::SetInteger, (vr, nvr), (v, nv), |i, r, v| {
                    i.set_integer(r, v)
                })
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi3GetBoolean(
                c: Component, vr: Vr, nvr: usize, v: *mut fmi3Boolean, nv: usize,
            ) -> fmi3Status {
                fmi3::get::<M, u8>(c, Func::GetBoolean, (vr, nvr), (v, nv), |i, r, v| {
                    i.get_boolean(r, v)
                })
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi3SetBoolean(
                c: Component, vr: Vr, nvr: usize, v: *const fmi3Boolean, nv: usize,
            ) -> fmi3Status {
                fmi3::set::<M, u8>(c, Func::SetBoolean, (vr, nvr), (v, nv), |i, r, v| {
                    i.set_boolean(r, v)
                })
            }

            $(#[$export])?
            pub unsafe extern "C" fn fmi3GetString(
                c: Component, vr: Vr, nvr: usize, v: *mut fmi3String, nv: usize,
            ) -> fmi3Status {
                fmi3::get::<M, fmi3String>(c, Func::GetString, (vr, nvr), (v, nv), |i, r, v| {
                    i.get_string_pointers(r, v)
                })
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi3SetString(
                c: Component, vr: Vr, nvr: usize, v: *const fmi3String, nv: usize,
            ) -> fmi3Status {
                fmi3::set_string::<M>(c, (vr, nvr), (v, nv))
            }

            // types this FMU has no variables of: any value reference is refused
            $crate::export_fmi3!(@none [$($export)?] Func::GetFloat32, fmi3GetFloat32, "Float32", *mut f32);
            $crate::export_fmi3!(@none [$($export)?] Func::GetInt8, fmi3GetInt8, "Int8", *mut i8);
            $crate::export_fmi3!(@none [$($export)?] Func::GetUInt8, fmi3GetUInt8, "UInt8", *mut u8);
            $crate::export_fmi3!(@none [$($export)?] Func::GetInt16, fmi3GetInt16, "Int16", *mut i16);
            $crate::export_fmi3!(@none [$($export)?] Func::GetUInt16, fmi3GetUInt16, "UInt16", *mut u16);
            $crate::export_fmi3!(@none [$($export)?] Func::GetUInt32, fmi3GetUInt32, "UInt32", *mut u32);
            $crate::export_fmi3!(@none [$($export)?] Func::GetInt64, fmi3GetInt64, "Int64", *mut i64);
            $crate::export_fmi3!(@none [$($export)?] Func::GetUInt64, fmi3GetUInt64, "UInt64", *mut u64);
            $crate::export_fmi3!(@none [$($export)?] Func::SetFloat32, fmi3SetFloat32, "Float32", *const f32);
            $crate::export_fmi3!(@none [$($export)?] Func::SetInt8, fmi3SetInt8, "Int8", *const i8);
            $crate::export_fmi3!(@none [$($export)?] Func::SetUInt8, fmi3SetUInt8, "UInt8", *const u8);
            $crate::export_fmi3!(@none [$($export)?] Func::SetInt16, fmi3SetInt16, "Int16", *const i16);
            $crate::export_fmi3!(@none [$($export)?] Func::SetUInt16, fmi3SetUInt16, "UInt16", *const u16);
            $crate::export_fmi3!(@none [$($export)?] Func::SetUInt32, fmi3SetUInt32, "UInt32", *const u32);
            $crate::export_fmi3!(@none [$($export)?] Func::SetInt64, fmi3SetInt64, "Int64", *const i64);
            $crate::export_fmi3!(@none [$($export)?] Func::SetUInt64, fmi3SetUInt64, "UInt64", *const u64);
            $(#[$export])?
            pub unsafe extern "C" fn fmi3GetBinary(
                c: Component, vr: Vr, nvr: usize, sizes: *mut usize, v: *mut fmi3Binary, _nv: usize,
            ) -> fmi3Status {
                let _ = sizes;
                fmi3::no_such_type::<M, fmi3Binary>(c, Func::GetBinary, "Binary", (vr, nvr), v)
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi3SetBinary(
                c: Component, vr: Vr, nvr: usize, sizes: *const usize, v: *const fmi3Binary,
                _nv: usize,
            ) -> fmi3Status {
                let _ = sizes;
                fmi3::no_such_type::<M, fmi3Binary>(c, Func::SetBinary, "Binary", (vr, nvr), v)
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi3GetClock(
                c: Component, vr: Vr, nvr: usize, v: *mut fmi3Clock,
            ) -> fmi3Status {
                fmi3::no_such_type::<M, fmi3Clock>(c, Func::GetClock, "Clock", (vr, nvr), v)
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi3SetClock(
                c: Component, vr: Vr, nvr: usize, v: *const fmi3Clock,
            ) -> fmi3Status {
                fmi3::no_such_type::<M, fmi3Clock>(c, Func::SetClock, "Clock", (vr, nvr), v)
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi3GetIntervalDecimal(
                c: Component, vr: Vr, nvr: usize, v: *mut f64, _q: *mut fmi3IntervalQualifier,
            ) -> fmi3Status {
                fmi3::no_such_type::<M, f64>(c, Func::GetIntervalDecimal, "Clock", (vr, nvr), v)
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi3GetIntervalFraction(
                c: Component, vr: Vr, nvr: usize, v: *mut u64, _r: *mut u64,
                _q: *mut fmi3IntervalQualifier,
            ) -> fmi3Status {
                fmi3::no_such_type::<M, u64>(c, Func::GetIntervalFraction, "Clock", (vr, nvr), v)
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi3GetShiftDecimal(
                c: Component, vr: Vr, nvr: usize, v: *mut f64,
            ) -> fmi3Status {
                fmi3::no_such_type::<M, f64>(c, Func::GetShiftDecimal, "Clock", (vr, nvr), v)
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi3GetShiftFraction(
                c: Component, vr: Vr, nvr: usize, v: *mut u64, _r: *mut u64,
            ) -> fmi3Status {
                fmi3::no_such_type::<M, u64>(c, Func::GetShiftFraction, "Clock", (vr, nvr), v)
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi3SetIntervalDecimal(
                c: Component, vr: Vr, nvr: usize, v: *const f64,
            ) -> fmi3Status {
                fmi3::no_such_type::<M, f64>(c, Func::SetIntervalDecimal, "Clock", (vr, nvr), v)
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi3SetIntervalFraction(
                c: Component, vr: Vr, nvr: usize, v: *const u64, _r: *const u64,
            ) -> fmi3Status {
                fmi3::no_such_type::<M, u64>(c, Func::SetIntervalFraction, "Clock", (vr, nvr), v)
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi3SetShiftDecimal(
                c: Component, vr: Vr, nvr: usize, v: *const f64,
            ) -> fmi3Status {
                fmi3::no_such_type::<M, f64>(c, Func::SetShiftDecimal, "Clock", (vr, nvr), v)
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi3SetShiftFraction(
                c: Component, vr: Vr, nvr: usize, v: *const u64, _r: *const u64,
            ) -> fmi3Status {
                fmi3::no_such_type::<M, u64>(c, Func::SetShiftFraction, "Clock", (vr, nvr), v)
            }

            // capabilities this FMU does not declare: fmi3Error with the reason
            $(#[$export])?
            pub unsafe extern "C" fn fmi3GetNumberOfVariableDependencies(
                c: Component, _vr: fmi3ValueReference, _n: *mut usize,
            ) -> fmi3Status {
                common::unsupported::<M>(c, Func::GetNumberOfVariableDependencies, NO_DEPENDENCIES)
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi3GetVariableDependencies(
                c: Component, _vr: fmi3ValueReference, _a: *mut usize,
                _b: *mut fmi3ValueReference, _e: *mut usize, _k: *mut fmi3DependencyKind,
                _n: usize,
            ) -> fmi3Status {
                common::unsupported::<M>(c, Func::GetVariableDependencies, NO_DEPENDENCIES)
            }
            const NO_DEPENDENCIES: &str =
                "providesPerElementDependencies is false (this FMU has no array variables)";
            $(#[$export])?
            pub unsafe extern "C" fn fmi3GetDirectionalDerivative(
                c: Component, u: Vr, nu: usize, k: Vr, nk: usize, s: *const f64,
                ns: usize, d: *mut f64, nd: usize,
            ) -> fmi3Status {
                // SAFETY: each array holds its count of elements (the function's contract)
                unsafe { common::partial_derivative::<M>(c, false, (u, nu), (k, nk), (s, ns), (d, nd)) }
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi3GetAdjointDerivative(
                c: Component, u: Vr, nu: usize, k: Vr, nk: usize, s: *const f64,
                ns: usize, d: *mut f64, nd: usize,
            ) -> fmi3Status {
                // SAFETY: each array holds its count of elements (the function's contract)
                unsafe { common::partial_derivative::<M>(c, true, (u, nu), (k, nk), (s, ns), (d, nd)) }
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi3EnterConfigurationMode(c: Component) -> fmi3Status {
                let why = "this FMU has no structural parameters";
                common::unsupported::<M>(c, Func::EnterConfigurationMode, why)
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi3ExitConfigurationMode(c: Component) -> fmi3Status {
                let why = "this FMU has no structural parameters";
                common::unsupported::<M>(c, Func::ExitConfigurationMode, why)
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi3EvaluateDiscreteStates(c: Component) -> fmi3Status {
                common::simple::<M>(c, Func::EvaluateDiscreteStates, |i| {
                    i.evaluate_discrete_states()
                })
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi3ActivateModelPartition(
                c: Component, _clock: fmi3ValueReference, _t: f64,
            ) -> fmi3Status {
                let why = "this FMU offers no Scheduled Execution";
                common::unsupported::<M>(c, Func::ActivateModelPartition, why)
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi3GetOutputDerivatives(
                c: Component, _vr: Vr, _nvr: usize, _orders: *const i32, _v: *mut f64,
                _nv: usize,
            ) -> fmi3Status {
                let why = "maxOutputDerivativeOrder is 0 (not every output has an exact \
                           time derivative)";
                common::unsupported::<M>(c, Func::GetRealOutputDerivatives, why)
            }

            // FMU state (section 2.2.6.4)
            $(#[$export])?
            pub unsafe extern "C" fn fmi3GetFMUState(c: Component, s: *mut RawFmuState) -> fmi3Status {
                common::get_fmu_state::<M>(c, s)
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi3SetFMUState(c: Component, s: RawFmuState) -> fmi3Status {
                common::set_fmu_state::<M>(c, s)
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi3FreeFMUState(c: Component, s: *mut RawFmuState) -> fmi3Status {
                common::free_fmu_state::<M>(c, s)
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
                c: Component, s: RawFmuState, size: *mut usize,
            ) -> fmi3Status {
                common::serialized_size::<M>(c, s, size)
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi3SerializeFMUState(
                c: Component, s: RawFmuState, bytes: *mut u8, size: usize,
            ) -> fmi3Status {
                common::serialize::<M>(c, s, bytes as *mut c_char, size)
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi3DeserializeFMUState(
                c: Component, bytes: *const u8, size: usize, s: *mut RawFmuState,
            ) -> fmi3Status {
                common::deserialize::<M>(c, bytes as *const c_char, size, s)
            }

            // Event Mode (section 2.3.5)
            $(#[$export])?
            pub unsafe extern "C" fn fmi3UpdateDiscreteStates(
                c: Component,
                need_update: *mut fmi3Boolean,
                terminate: *mut fmi3Boolean,
                nominals_changed: *mut fmi3Boolean,
                values_changed: *mut fmi3Boolean,
                next_defined: *mut fmi3Boolean,
                next: *mut f64,
            ) -> fmi3Status {
                let out = DiscreteOut {
                    need_update,
                    terminate_simulation: terminate,
                    nominals_changed,
                    values_changed,
                    next_event_time_defined: next_defined,
                    next_event_time: next,
                };
                fmi3::update_discrete_states::<M>(c, out)
            }

            // Model Exchange (section 3.2)
            $(#[$export])?
            pub unsafe extern "C" fn fmi3EnterContinuousTimeMode(c: Component) -> fmi3Status {
                common::simple::<M>(c, Func::EnterContinuousTimeMode, |i| {
                    i.enter_continuous_time_mode()
                })
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi3CompletedIntegratorStep(
                c: Component, _no_prior: fmi3Boolean, enter_event_mode: *mut fmi3Boolean,
                terminate: *mut fmi3Boolean,
            ) -> fmi3Status {
                fmi3::completed_integrator_step::<M>(c, enter_event_mode, terminate)
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi3SetTime(c: Component, t: f64) -> fmi3Status {
                common::set_time::<M>(c, t)
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi3SetContinuousStates(
                c: Component, x: *const f64, n: usize,
            ) -> fmi3Status {
                common::set_continuous_states::<M>(c, x, n)
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi3GetContinuousStateDerivatives(
                c: Component, dx: *mut f64, n: usize,
            ) -> fmi3Status {
                common::get_vector::<M>(c, Func::GetDerivatives, dx, n, |i, v| i.get_derivatives(v))
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi3GetEventIndicators(
                c: Component, z: *mut f64, n: usize,
            ) -> fmi3Status {
                common::get_vector::<M>(c, Func::GetEventIndicators, z, n, |i, v| {
                    i.get_event_indicators(v)
                })
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi3GetContinuousStates(
                c: Component, x: *mut f64, n: usize,
            ) -> fmi3Status {
                common::get_vector::<M>(c, Func::GetContinuousStates, x, n, |i, v| {
                    i.get_continuous_states(v)
                })
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi3GetNominalsOfContinuousStates(
                c: Component, x: *mut f64, n: usize,
            ) -> fmi3Status {
                common::get_vector::<M>(c, Func::GetNominalsOfContinuousStates, x, n, |i, v| {
                    i.get_nominals(v)
                })
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(
                c: Component, n: *mut usize,
            ) -> fmi3Status {
                fmi3::get_number::<M>(c, Func::GetNumberOfEventIndicators, n, |i| {
                    i.number_of_event_indicators()
                })
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(
                c: Component, n: *mut usize,
            ) -> fmi3Status {
                fmi3::get_number::<M>(c, Func::GetNumberOfContinuousStates, n, |i| {
                    i.number_of_continuous_states()
                })
            }

            // Co-Simulation (section 4.2)
            $(#[$export])?
            pub unsafe extern "C" fn fmi3EnterStepMode(c: Component) -> fmi3Status {
                common::simple::<M>(c, Func::EnterStepMode, |i| i.enter_step_mode())
            }
            $(#[$export])?
            pub unsafe extern "C" fn fmi3DoStep(
                c: Component,
                t: f64,
                h: f64,
                _no_prior: fmi3Boolean,
                event_handling_needed: *mut fmi3Boolean,
                terminate_simulation: *mut fmi3Boolean,
                early_return: *mut fmi3Boolean,
                last_successful_time: *mut f64,
            ) -> fmi3Status {
                let out = StepOut {
                    event_handling_needed,
                    terminate_simulation,
                    early_return,
                    last_successful_time,
                };
                fmi3::do_step::<M>(c, t, h, out)
            }
        }
    };
    // the FMU's library: the functions under their C names
    ($model:ty) => {
        $crate::export_fmi3!(@exports $model, [no_mangle]);
    };
    // the same functions as plain Rust items (see export_fmi2!)
    ($model:ty, unmangled) => {
        $crate::export_fmi3!(@exports $model, []);
    };
}
