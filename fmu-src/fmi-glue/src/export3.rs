//! [`export_fmi3!`](crate::export_fmi3): the table of the 75 functions of `fmi3Functions.h`
//! (FMI 3.0.2: all of them, Scheduled Execution's included, section 2.5.2), one row each:
//! its name, its type in [`crate::fmi3_types`] and the call into [`crate::abi`];
//! [`trampolines!`](crate::trampolines) makes the functions.

/// Exports the 75 FMI 3.0 functions (Model Exchange and Co-Simulation; the Scheduled
/// Execution, clock, configuration and derivative functions return fmi3Error with the
/// reason) for a [`Model`](crate::Model) type.
#[macro_export]
macro_rules! export_fmi3 {
    // the types this FMU has no variables of: any value reference is refused
    (@none [$($export:ident)?] $($func:ident $name:ident $type:ident $what:literal $ptr:ty;)*) => {
        $crate::trampolines! { [$($export)?] T; $(
            $name: $type(c: Component, vr: Vr, nvr: usize, v: $ptr, _nv: usize) -> fmi3Status {
                fmi3::no_such_type::<M, _>(c, Func::$func, $what, (vr, nvr), v as *const _)
            }
        )* }
    };
    (@exports $model:ty, [$($export:ident)?]) => {
        /// The exported FMI 3.0 functions (also callable from Rust, e.g. by the fuzz target).
        pub mod fmi3_exports {
            #![allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]
            use std::ffi::c_char;
            use $crate::abi::fmi3::{self, DiscreteOut, StepOut};
            use $crate::abi::instances::free_instance;
            use $crate::abi::{common, Component, RawFmuState};
            use $crate::fmi3_types::{self as T, *};
            use $crate::state::{Func, Interface};
            use $crate::Instance as I;
            type M = $model;
            type Vr = *const fmi3ValueReference;

            const NO_DEPENDENCIES: &str =
                "providesPerElementDependencies is false (this FMU has no array variables)";

            $crate::trampolines! { [$($export)?] T;
            fmi3GetVersion: fmi3GetVersionTYPE() -> *const c_char { c"3.0".as_ptr() }
            fmi3SetDebugLogging: fmi3SetDebugLoggingTYPE(
                c: Component, on: fmi3Boolean, n: usize, cats: *const fmi3String,
            ) -> fmi3Status {
                fmi3::set_debug_logging::<M>(c, on, n, cats)
            }
            fmi3InstantiateModelExchange: fmi3InstantiateModelExchangeTYPE(
                name: fmi3String, token: fmi3String, resources: fmi3String, _visible: fmi3Boolean,
                logging_on: fmi3Boolean, env: fmi3InstanceEnvironment, log: fmi3LogMessageCallback,
            ) -> Component {
                let me = Interface::ModelExchange;
                let names = (name, token, resources);
                fmi3::instantiate::<M>(me, names, logging_on, (0, 0), env, log)
            }
            fmi3InstantiateCoSimulation: fmi3InstantiateCoSimulationTYPE(
                name: fmi3String, token: fmi3String, resources: fmi3String, _visible: fmi3Boolean,
                logging_on: fmi3Boolean, event_mode_used: fmi3Boolean,
                early_return_allowed: fmi3Boolean, _required: Vr, _n_required: usize,
                env: fmi3InstanceEnvironment, log: fmi3LogMessageCallback,
                _intermediate_update: fmi3IntermediateUpdateCallback,
            ) -> Component {
                let options = (event_mode_used, early_return_allowed);
                let cs = Interface::CoSimulation;
                let names = (name, token, resources);
                fmi3::instantiate::<M>(cs, names, logging_on, options, env, log)
            }
            fmi3InstantiateScheduledExecution: fmi3InstantiateScheduledExecutionTYPE(
                _name: fmi3String, _token: fmi3String, _resources: fmi3String,
                _visible: fmi3Boolean, _logging_on: fmi3Boolean, env: fmi3InstanceEnvironment,
                log: fmi3LogMessageCallback, _clock_update: fmi3ClockUpdateCallback,
                _lock: fmi3LockPreemptionCallback, _unlock: fmi3UnlockPreemptionCallback,
            ) -> Component {
                fmi3::instantiate_scheduled_execution(env, log)
            }
            fmi3FreeInstance: fmi3FreeInstanceTYPE(c: Component) -> () {
                free_instance::<M>(c)
            }
            fmi3EnterInitializationMode: fmi3EnterInitializationModeTYPE(
                c: Component, tol_defined: fmi3Boolean, tol: f64, start: f64,
                stop_defined: fmi3Boolean, stop: f64,
            ) -> fmi3Status {
                let (tol, stop) = ((tol_defined, tol), (stop_defined, stop));
                fmi3::enter_initialization_mode::<M>(c, tol, start, stop)
            }
            fmi3ExitInitializationMode: fmi3ExitInitializationModeTYPE(c: Component) -> fmi3Status {
                common::simple::<M>(c, Func::ExitInitializationMode, |i| {
                    i.exit_initialization_mode()
                })
            }
            fmi3EnterEventMode: fmi3EnterEventModeTYPE(c: Component) -> fmi3Status {
                common::simple::<M>(c, Func::EnterEventMode, |i| i.enter_event_mode())
            }
            fmi3Terminate: fmi3TerminateTYPE(c: Component) -> fmi3Status {
                common::simple::<M>(c, Func::Terminate, |i| i.terminate())
            }
            fmi3Reset: fmi3ResetTYPE(c: Component) -> fmi3Status {
                common::simple::<M>(c, Func::Reset, |i| i.reset())
            }

            // the types of this FMU's variables: Float64, Int32, Boolean, String
            fmi3GetFloat64: fmi3GetFloat64TYPE(
                c: Component, vr: Vr, nvr: usize, v: *mut f64, nv: usize,
            ) -> fmi3Status {
                fmi3::get::<M, f64>(c, Func::GetReal, (vr, nvr), (v, nv), I::get_real)
            }
            fmi3SetFloat64: fmi3SetFloat64TYPE(
                c: Component, vr: Vr, nvr: usize, v: *const f64, nv: usize,
            ) -> fmi3Status {
                fmi3::set::<M, f64>(c, Func::SetReal, (vr, nvr), (v, nv), I::set_real)
            }
            fmi3GetInt32: fmi3GetInt32TYPE(
                c: Component, vr: Vr, nvr: usize, v: *mut i32, nv: usize,
            ) -> fmi3Status {
                fmi3::get::<M, i32>(c, Func::GetInteger, (vr, nvr), (v, nv), |i, r, v| {
                    i.get_integer(r, v)
                })
            }
            fmi3SetInt32: fmi3SetInt32TYPE(
                c: Component, vr: Vr, nvr: usize, v: *const i32, nv: usize,
            ) -> fmi3Status {
                fmi3::set::<M, i32>(c, Func::SetInteger, (vr, nvr), (v, nv), |i, r, v| {
                    i.set_integer(r, v)
                })
            }
            fmi3GetBoolean: fmi3GetBooleanTYPE(
                c: Component, vr: Vr, nvr: usize, v: *mut fmi3Boolean, nv: usize,
            ) -> fmi3Status {
                fmi3::get::<M, u8>(c, Func::GetBoolean, (vr, nvr), (v, nv), |i, r, v| {
                    i.get_boolean(r, v)
                })
            }
            fmi3SetBoolean: fmi3SetBooleanTYPE(
                c: Component, vr: Vr, nvr: usize, v: *const fmi3Boolean, nv: usize,
            ) -> fmi3Status {
                fmi3::set::<M, u8>(c, Func::SetBoolean, (vr, nvr), (v, nv), |i, r, v| {
                    i.set_boolean(r, v)
                })
            }

            fmi3GetString: fmi3GetStringTYPE(
                c: Component, vr: Vr, nvr: usize, v: *mut fmi3String, nv: usize,
            ) -> fmi3Status {
                fmi3::get::<M, fmi3String>(c, Func::GetString, (vr, nvr), (v, nv), |i, r, v| {
                    i.get_string_pointers(r, v)
                })
            }
            fmi3SetString: fmi3SetStringTYPE(
                c: Component, vr: Vr, nvr: usize, v: *const fmi3String, nv: usize,
            ) -> fmi3Status {
                fmi3::set_string::<M>(c, (vr, nvr), (v, nv))
            }

            fmi3GetBinary: fmi3GetBinaryTYPE(
                c: Component, vr: Vr, nvr: usize, sizes: *mut usize, v: *mut fmi3Binary,
                _nv: usize,
            ) -> fmi3Status {
                let _ = sizes;
                fmi3::no_such_type::<M, fmi3Binary>(c, Func::GetBinary, "Binary", (vr, nvr), v)
            }
            fmi3SetBinary: fmi3SetBinaryTYPE(
                c: Component, vr: Vr, nvr: usize, sizes: *const usize, v: *const fmi3Binary,
                _nv: usize,
            ) -> fmi3Status {
                let _ = sizes;
                fmi3::no_such_type::<M, fmi3Binary>(c, Func::SetBinary, "Binary", (vr, nvr), v)
            }
            fmi3GetClock: fmi3GetClockTYPE(
                c: Component, vr: Vr, nvr: usize, v: *mut fmi3Clock,
            ) -> fmi3Status {
                fmi3::no_such_type::<M, fmi3Clock>(c, Func::GetClock, "Clock", (vr, nvr), v)
            }
            fmi3SetClock: fmi3SetClockTYPE(
                c: Component, vr: Vr, nvr: usize, v: *const fmi3Clock,
            ) -> fmi3Status {
                fmi3::no_such_type::<M, fmi3Clock>(c, Func::SetClock, "Clock", (vr, nvr), v)
            }
            fmi3GetIntervalDecimal: fmi3GetIntervalDecimalTYPE(
                c: Component, vr: Vr, nvr: usize, v: *mut f64, _q: *mut fmi3IntervalQualifier,
            ) -> fmi3Status {
                fmi3::no_such_type::<M, f64>(c, Func::GetIntervalDecimal, "Clock", (vr, nvr), v)
            }
            fmi3GetIntervalFraction: fmi3GetIntervalFractionTYPE(
                c: Component, vr: Vr, nvr: usize, v: *mut u64, _r: *mut u64,
                _q: *mut fmi3IntervalQualifier,
            ) -> fmi3Status {
                fmi3::no_such_type::<M, u64>(c, Func::GetIntervalFraction, "Clock", (vr, nvr), v)
            }
            fmi3GetShiftDecimal: fmi3GetShiftDecimalTYPE(
                c: Component, vr: Vr, nvr: usize, v: *mut f64,
            ) -> fmi3Status {
                fmi3::no_such_type::<M, f64>(c, Func::GetShiftDecimal, "Clock", (vr, nvr), v)
            }
            fmi3GetShiftFraction: fmi3GetShiftFractionTYPE(
                c: Component, vr: Vr, nvr: usize, v: *mut u64, _r: *mut u64,
            ) -> fmi3Status {
                fmi3::no_such_type::<M, u64>(c, Func::GetShiftFraction, "Clock", (vr, nvr), v)
            }
            fmi3SetIntervalDecimal: fmi3SetIntervalDecimalTYPE(
                c: Component, vr: Vr, nvr: usize, v: *const f64,
            ) -> fmi3Status {
                fmi3::no_such_type::<M, f64>(c, Func::SetIntervalDecimal, "Clock", (vr, nvr), v)
            }
            fmi3SetIntervalFraction: fmi3SetIntervalFractionTYPE(
                c: Component, vr: Vr, nvr: usize, v: *const u64, _r: *const u64,
            ) -> fmi3Status {
                fmi3::no_such_type::<M, u64>(c, Func::SetIntervalFraction, "Clock", (vr, nvr), v)
            }
            fmi3SetShiftDecimal: fmi3SetShiftDecimalTYPE(
                c: Component, vr: Vr, nvr: usize, v: *const f64,
            ) -> fmi3Status {
                fmi3::no_such_type::<M, f64>(c, Func::SetShiftDecimal, "Clock", (vr, nvr), v)
            }
            fmi3SetShiftFraction: fmi3SetShiftFractionTYPE(
                c: Component, vr: Vr, nvr: usize, v: *const u64, _r: *const u64,
            ) -> fmi3Status {
                fmi3::no_such_type::<M, u64>(c, Func::SetShiftFraction, "Clock", (vr, nvr), v)
            }

            // capabilities this FMU does not declare: fmi3Error with the reason
            fmi3GetNumberOfVariableDependencies: fmi3GetNumberOfVariableDependenciesTYPE(
                c: Component, _vr: fmi3ValueReference, _n: *mut usize,
            ) -> fmi3Status {
                common::unsupported::<M>(c, Func::GetNumberOfVariableDependencies, NO_DEPENDENCIES)
            }
            fmi3GetVariableDependencies: fmi3GetVariableDependenciesTYPE(
                c: Component, _vr: fmi3ValueReference, _a: *mut usize, _b: *mut fmi3ValueReference,
                _e: *mut usize, _k: *mut fmi3DependencyKind, _n: usize,
            ) -> fmi3Status {
                common::unsupported::<M>(c, Func::GetVariableDependencies, NO_DEPENDENCIES)
            }
            fmi3GetDirectionalDerivative: fmi3GetDirectionalDerivativeTYPE(
                c: Component, u: Vr, nu: usize, k: Vr, nk: usize, s: *const f64, ns: usize,
                d: *mut f64, nd: usize,
            ) -> fmi3Status {
                common::partial_derivative::<M>(c, false, (u, nu), (k, nk), (s, ns), (d, nd))
            }
            fmi3GetAdjointDerivative: fmi3GetAdjointDerivativeTYPE(
                c: Component, u: Vr, nu: usize, k: Vr, nk: usize, s: *const f64, ns: usize,
                d: *mut f64, nd: usize,
            ) -> fmi3Status {
                common::partial_derivative::<M>(c, true, (u, nu), (k, nk), (s, ns), (d, nd))
            }
            fmi3EnterConfigurationMode: fmi3EnterConfigurationModeTYPE(c: Component) -> fmi3Status {
                let why = "this FMU has no structural parameters";
                common::unsupported::<M>(c, Func::EnterConfigurationMode, why)
            }
            fmi3ExitConfigurationMode: fmi3ExitConfigurationModeTYPE(c: Component) -> fmi3Status {
                let why = "this FMU has no structural parameters";
                common::unsupported::<M>(c, Func::ExitConfigurationMode, why)
            }
            fmi3EvaluateDiscreteStates: fmi3EvaluateDiscreteStatesTYPE(c: Component) -> fmi3Status {
                common::simple::<M>(c, Func::EvaluateDiscreteStates, |i| {
                    i.evaluate_discrete_states()
                })
            }
            fmi3ActivateModelPartition: fmi3ActivateModelPartitionTYPE(
                c: Component, _clock: fmi3ValueReference, _t: f64,
            ) -> fmi3Status {
                let why = "this FMU offers no Scheduled Execution";
                common::unsupported::<M>(c, Func::ActivateModelPartition, why)
            }
            fmi3GetOutputDerivatives: fmi3GetOutputDerivativesTYPE(
                c: Component, _vr: Vr, _nvr: usize, _orders: *const i32, _v: *mut f64, _nv: usize,
            ) -> fmi3Status {
                let why = "maxOutputDerivativeOrder is 0 (not every output has an exact \
                           time derivative)";
                common::unsupported::<M>(c, Func::GetRealOutputDerivatives, why)
            }

            // FMU state (section 2.2.6.4)
            fmi3GetFMUState: fmi3GetFMUStateTYPE(c: Component, s: *mut RawFmuState) -> fmi3Status {
                common::get_fmu_state::<M>(c, s)
            }
            fmi3SetFMUState: fmi3SetFMUStateTYPE(c: Component, s: RawFmuState) -> fmi3Status {
                common::set_fmu_state::<M>(c, s)
            }
            fmi3FreeFMUState: fmi3FreeFMUStateTYPE(
                c: Component, s: *mut RawFmuState,
            ) -> fmi3Status {
                common::free_fmu_state::<M>(c, s)
            }
            fmi3SerializedFMUStateSize: fmi3SerializedFMUStateSizeTYPE(
                c: Component, s: RawFmuState, size: *mut usize,
            ) -> fmi3Status {
                common::serialized_size::<M>(c, s, size)
            }
            fmi3SerializeFMUState: fmi3SerializeFMUStateTYPE(
                c: Component, s: RawFmuState, bytes: *mut u8, size: usize,
            ) -> fmi3Status {
                common::serialize::<M>(c, s, bytes as *mut c_char, size)
            }
            fmi3DeserializeFMUState: fmi3DeserializeFMUStateTYPE(
                c: Component, bytes: *const u8, size: usize, s: *mut RawFmuState,
            ) -> fmi3Status {
                common::deserialize::<M>(c, bytes as *const c_char, size, s)
            }

            // Event Mode (section 2.3.5)
            fmi3UpdateDiscreteStates: fmi3UpdateDiscreteStatesTYPE(
                c: Component, need_update: *mut fmi3Boolean, terminate: *mut fmi3Boolean,
                nominals_changed: *mut fmi3Boolean, values_changed: *mut fmi3Boolean,
                next_defined: *mut fmi3Boolean, next: *mut f64,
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
            fmi3EnterContinuousTimeMode: fmi3EnterContinuousTimeModeTYPE(
                c: Component,
            ) -> fmi3Status {
                common::simple::<M>(c, Func::EnterContinuousTimeMode, |i| {
                    i.enter_continuous_time_mode()
                })
            }
            fmi3CompletedIntegratorStep: fmi3CompletedIntegratorStepTYPE(
                c: Component, _no_prior: fmi3Boolean, enter_event_mode: *mut fmi3Boolean,
                terminate: *mut fmi3Boolean,
            ) -> fmi3Status {
                fmi3::completed_integrator_step::<M>(c, enter_event_mode, terminate)
            }
            fmi3SetTime: fmi3SetTimeTYPE(c: Component, t: f64) -> fmi3Status {
                common::set_time::<M>(c, t)
            }
            fmi3SetContinuousStates: fmi3SetContinuousStatesTYPE(
                c: Component, x: *const f64, n: usize,
            ) -> fmi3Status {
                common::set_continuous_states::<M>(c, x, n)
            }
            fmi3GetContinuousStateDerivatives: fmi3GetContinuousStateDerivativesTYPE(
                c: Component, dx: *mut f64, n: usize,
            ) -> fmi3Status {
                common::get_vector::<M>(c, Func::GetDerivatives, dx, n, |i, v| i.get_derivatives(v))
            }
            fmi3GetEventIndicators: fmi3GetEventIndicatorsTYPE(
                c: Component, z: *mut f64, n: usize,
            ) -> fmi3Status {
                common::get_vector::<M>(c, Func::GetEventIndicators, z, n, |i, v| {
                    i.get_event_indicators(v)
                })
            }
            fmi3GetContinuousStates: fmi3GetContinuousStatesTYPE(
                c: Component, x: *mut f64, n: usize,
            ) -> fmi3Status {
                common::get_vector::<M>(c, Func::GetContinuousStates, x, n, |i, v| {
                    i.get_continuous_states(v)
                })
            }
            fmi3GetNominalsOfContinuousStates: fmi3GetNominalsOfContinuousStatesTYPE(
                c: Component, x: *mut f64, n: usize,
            ) -> fmi3Status {
                common::get_vector::<M>(c, Func::GetNominalsOfContinuousStates, x, n, |i, v| {
                    i.get_nominals(v)
                })
            }
            fmi3GetNumberOfEventIndicators: fmi3GetNumberOfEventIndicatorsTYPE(
                c: Component, n: *mut usize,
            ) -> fmi3Status {
                fmi3::get_number::<M>(c, Func::GetNumberOfEventIndicators, n, |i| {
                    i.number_of_event_indicators()
                })
            }
            fmi3GetNumberOfContinuousStates: fmi3GetNumberOfContinuousStatesTYPE(
                c: Component, n: *mut usize,
            ) -> fmi3Status {
                fmi3::get_number::<M>(c, Func::GetNumberOfContinuousStates, n, |i| {
                    i.number_of_continuous_states()
                })
            }

            // Co-Simulation (section 4.2)
            fmi3EnterStepMode: fmi3EnterStepModeTYPE(c: Component) -> fmi3Status {
                common::simple::<M>(c, Func::EnterStepMode, |i| i.enter_step_mode())
            }
            fmi3DoStep: fmi3DoStepTYPE(
                c: Component, t: f64, h: f64, _no_prior: fmi3Boolean,
                event_handling_needed: *mut fmi3Boolean, terminate_simulation: *mut fmi3Boolean,
                early_return: *mut fmi3Boolean, last_successful_time: *mut f64,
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
            $crate::export_fmi3! { @none [$($export)?]
                GetFloat32 fmi3GetFloat32 fmi3GetFloat32TYPE "Float32" *mut f32;
                GetInt8 fmi3GetInt8 fmi3GetInt8TYPE "Int8" *mut i8;
                GetUInt8 fmi3GetUInt8 fmi3GetUInt8TYPE "UInt8" *mut u8;
                GetInt16 fmi3GetInt16 fmi3GetInt16TYPE "Int16" *mut i16;
                GetUInt16 fmi3GetUInt16 fmi3GetUInt16TYPE "UInt16" *mut u16;
                GetUInt32 fmi3GetUInt32 fmi3GetUInt32TYPE "UInt32" *mut u32;
                GetInt64 fmi3GetInt64 fmi3GetInt64TYPE "Int64" *mut i64;
                GetUInt64 fmi3GetUInt64 fmi3GetUInt64TYPE "UInt64" *mut u64;
                SetFloat32 fmi3SetFloat32 fmi3SetFloat32TYPE "Float32" *const f32;
                SetInt8 fmi3SetInt8 fmi3SetInt8TYPE "Int8" *const i8;
                SetUInt8 fmi3SetUInt8 fmi3SetUInt8TYPE "UInt8" *const u8;
                SetInt16 fmi3SetInt16 fmi3SetInt16TYPE "Int16" *const i16;
                SetUInt16 fmi3SetUInt16 fmi3SetUInt16TYPE "UInt16" *const u16;
                SetUInt32 fmi3SetUInt32 fmi3SetUInt32TYPE "UInt32" *const u32;
                SetInt64 fmi3SetInt64 fmi3SetInt64TYPE "Int64" *const i64;
                SetUInt64 fmi3SetUInt64 fmi3SetUInt64TYPE "UInt64" *const u64;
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
