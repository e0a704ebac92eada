//! The function types of the FMI 3.0 header `fmi3FunctionTypes.h` (FMI 3.0.2, sections 2.2,
//! 2.3, 3.2, 4.2 and 5.2), spelled as the standard spells them.
//! [`export_fmi3!`](crate::export_fmi3) assigns every exported function to its type, so the
//! compiler checks each signature.
//!
//! `fmi3Boolean` and `fmi3Clock` are C `bool`: one byte, 0 or 1 when the importer is right.
//! They are read as `u8` here, so that a forged byte (2, 255) in an importer's array is a
//! value the FMU refuses or takes as true, not undefined behaviour in Rust.
#![allow(non_camel_case_types)]

use std::ffi::{c_char, c_int, c_uint, c_void};

pub type fmi3Instance = *mut c_void;
pub type fmi3InstanceEnvironment = *mut c_void;
pub type fmi3FMUState = *mut c_void;
pub type fmi3ValueReference = c_uint;
pub type fmi3Float32 = f32;
pub type fmi3Float64 = f64;
pub type fmi3Int8 = i8;
pub type fmi3UInt8 = u8;
pub type fmi3Int16 = i16;
pub type fmi3UInt16 = u16;
pub type fmi3Int32 = i32;
pub type fmi3UInt32 = u32;
pub type fmi3Int64 = i64;
pub type fmi3UInt64 = u64;
/// C `bool`, read as its byte
pub type fmi3Boolean = u8;
pub type fmi3Char = c_char;
pub type fmi3String = *const fmi3Char;
pub type fmi3Byte = u8;
pub type fmi3Binary = *const fmi3Byte;
/// C `bool`, read as its byte
pub type fmi3Clock = u8;
/// fmi3OK .. fmi3Fatal, an enum of C int size
pub type fmi3Status = c_int;
/// fmi3Independent .. fmi3Dependent
pub type fmi3DependencyKind = c_int;
/// fmi3IntervalNotYetKnown .. fmi3IntervalChanged
pub type fmi3IntervalQualifier = c_int;

pub type fmi3LogMessageCallback =
    Option<unsafe extern "C" fn(fmi3InstanceEnvironment, fmi3Status, fmi3String, fmi3String)>;
pub type fmi3IntermediateUpdateCallback = Option<
    unsafe extern "C" fn(
        fmi3InstanceEnvironment,
        fmi3Float64,
        fmi3Boolean,
        fmi3Boolean,
        fmi3Boolean,
        fmi3Boolean,
        *mut fmi3Boolean,
        *mut fmi3Float64,
    ),
>;
pub type fmi3ClockUpdateCallback = Option<unsafe extern "C" fn(fmi3InstanceEnvironment)>;
pub type fmi3LockPreemptionCallback = Option<unsafe extern "C" fn()>;
pub type fmi3UnlockPreemptionCallback = Option<unsafe extern "C" fn()>;

type I = fmi3Instance;
type Vr = *const fmi3ValueReference;
type S = fmi3Status;

pub type fmi3GetVersionTYPE = unsafe extern "C" fn() -> *const c_char;
pub type fmi3SetDebugLoggingTYPE =
    unsafe extern "C" fn(I, fmi3Boolean, usize, *const fmi3String) -> S;
pub type fmi3InstantiateModelExchangeTYPE = unsafe extern "C" fn(
    fmi3String,
    fmi3String,
    fmi3String,
    fmi3Boolean,
    fmi3Boolean,
    fmi3InstanceEnvironment,
    fmi3LogMessageCallback,
) -> I;
pub type fmi3InstantiateCoSimulationTYPE = unsafe extern "C" fn(
    fmi3String,
    fmi3String,
    fmi3String,
    fmi3Boolean,
    fmi3Boolean,
    fmi3Boolean,
    fmi3Boolean,
    Vr,
    usize,
    fmi3InstanceEnvironment,
    fmi3LogMessageCallback,
    fmi3IntermediateUpdateCallback,
) -> I;
pub type fmi3InstantiateScheduledExecutionTYPE = unsafe extern "C" fn(
    fmi3String,
    fmi3String,
    fmi3String,
    fmi3Boolean,
    fmi3Boolean,
    fmi3InstanceEnvironment,
    fmi3LogMessageCallback,
    fmi3ClockUpdateCallback,
    fmi3LockPreemptionCallback,
    fmi3UnlockPreemptionCallback,
) -> I;
pub type fmi3FreeInstanceTYPE = unsafe extern "C" fn(I);
pub type fmi3EnterInitializationModeTYPE =
    unsafe extern "C" fn(I, fmi3Boolean, fmi3Float64, fmi3Float64, fmi3Boolean, fmi3Float64) -> S;
pub type fmi3ExitInitializationModeTYPE = unsafe extern "C" fn(I) -> S;
pub type fmi3EnterEventModeTYPE = unsafe extern "C" fn(I) -> S;
pub type fmi3TerminateTYPE = unsafe extern "C" fn(I) -> S;
pub type fmi3ResetTYPE = unsafe extern "C" fn(I) -> S;

/// fmi3Get{Type}TYPE and fmi3Set{Type}TYPE of the scalar types.
pub type Getter<T> = unsafe extern "C" fn(I, Vr, usize, *mut T, usize) -> S;
pub type Setter<T> = unsafe extern "C" fn(I, Vr, usize, *const T, usize) -> S;
pub type fmi3GetFloat32TYPE = Getter<fmi3Float32>;
pub type fmi3GetFloat64TYPE = Getter<fmi3Float64>;
pub type fmi3GetInt8TYPE = Getter<fmi3Int8>;
pub type fmi3GetUInt8TYPE = Getter<fmi3UInt8>;
pub type fmi3GetInt16TYPE = Getter<fmi3Int16>;
pub type fmi3GetUInt16TYPE = Getter<fmi3UInt16>;
pub type fmi3GetInt32TYPE = Getter<fmi3Int32>;
pub type fmi3GetUInt32TYPE = Getter<fmi3UInt32>;
pub type fmi3GetInt64TYPE = Getter<fmi3Int64>;
pub type fmi3GetUInt64TYPE = Getter<fmi3UInt64>;
pub type fmi3GetBooleanTYPE = Getter<fmi3Boolean>;
pub type fmi3GetStringTYPE = Getter<fmi3String>;
pub type fmi3GetBinaryTYPE =
    unsafe extern "C" fn(I, Vr, usize, *mut usize, *mut fmi3Binary, usize) -> S;
pub type fmi3GetClockTYPE = unsafe extern "C" fn(I, Vr, usize, *mut fmi3Clock) -> S;
pub type fmi3SetFloat32TYPE = Setter<fmi3Float32>;
pub type fmi3SetFloat64TYPE = Setter<fmi3Float64>;
pub type fmi3SetInt8TYPE = Setter<fmi3Int8>;
pub type fmi3SetUInt8TYPE = Setter<fmi3UInt8>;
pub type fmi3SetInt16TYPE = Setter<fmi3Int16>;
pub type fmi3SetUInt16TYPE = Setter<fmi3UInt16>;
pub type fmi3SetInt32TYPE = Setter<fmi3Int32>;
pub type fmi3SetUInt32TYPE = Setter<fmi3UInt32>;
pub type fmi3SetInt64TYPE = Setter<fmi3Int64>;
pub type fmi3SetUInt64TYPE = Setter<fmi3UInt64>;
pub type fmi3SetBooleanTYPE = Setter<fmi3Boolean>;
pub type fmi3SetStringTYPE = Setter<fmi3String>;
pub type fmi3SetBinaryTYPE =
    unsafe extern "C" fn(I, Vr, usize, *const usize, *const fmi3Binary, usize) -> S;
pub type fmi3SetClockTYPE = unsafe extern "C" fn(I, Vr, usize, *const fmi3Clock) -> S;

pub type fmi3GetNumberOfVariableDependenciesTYPE =
    unsafe extern "C" fn(I, fmi3ValueReference, *mut usize) -> S;
pub type fmi3GetVariableDependenciesTYPE = unsafe extern "C" fn(
    I,
    fmi3ValueReference,
    *mut usize,
    *mut fmi3ValueReference,
    *mut usize,
    *mut fmi3DependencyKind,
    usize,
) -> S;

pub type fmi3GetFMUStateTYPE = unsafe extern "C" fn(I, *mut fmi3FMUState) -> S;
pub type fmi3SetFMUStateTYPE = unsafe extern "C" fn(I, fmi3FMUState) -> S;
pub type fmi3FreeFMUStateTYPE = unsafe extern "C" fn(I, *mut fmi3FMUState) -> S;
pub type fmi3SerializedFMUStateSizeTYPE = unsafe extern "C" fn(I, fmi3FMUState, *mut usize) -> S;
pub type fmi3SerializeFMUStateTYPE =
    unsafe extern "C" fn(I, fmi3FMUState, *mut fmi3Byte, usize) -> S;
pub type fmi3DeserializeFMUStateTYPE =
    unsafe extern "C" fn(I, *const fmi3Byte, usize, *mut fmi3FMUState) -> S;

/// fmi3GetDirectionalDerivativeTYPE and fmi3GetAdjointDerivativeTYPE
pub type DerivativeTYPE =
    unsafe extern "C" fn(I, Vr, usize, Vr, usize, *const f64, usize, *mut f64, usize) -> S;
pub type fmi3GetDirectionalDerivativeTYPE = DerivativeTYPE;
pub type fmi3GetAdjointDerivativeTYPE = DerivativeTYPE;

pub type fmi3EnterConfigurationModeTYPE = unsafe extern "C" fn(I) -> S;
pub type fmi3ExitConfigurationModeTYPE = unsafe extern "C" fn(I) -> S;

pub type fmi3GetIntervalDecimalTYPE =
    unsafe extern "C" fn(I, Vr, usize, *mut f64, *mut fmi3IntervalQualifier) -> S;
pub type fmi3GetIntervalFractionTYPE =
    unsafe extern "C" fn(I, Vr, usize, *mut u64, *mut u64, *mut fmi3IntervalQualifier) -> S;
pub type fmi3GetShiftDecimalTYPE = unsafe extern "C" fn(I, Vr, usize, *mut f64) -> S;
pub type fmi3GetShiftFractionTYPE = unsafe extern "C" fn(I, Vr, usize, *mut u64, *mut u64) -> S;
pub type fmi3SetIntervalDecimalTYPE = unsafe extern "C" fn(I, Vr, usize, *const f64) -> S;
pub type fmi3SetIntervalFractionTYPE =
    unsafe extern "C" fn(I, Vr, usize, *const u64, *const u64) -> S;
pub type fmi3SetShiftDecimalTYPE = unsafe extern "C" fn(I, Vr, usize, *const f64) -> S;
pub type fmi3SetShiftFractionTYPE = unsafe extern "C" fn(I, Vr, usize, *const u64, *const u64) -> S;
pub type fmi3EvaluateDiscreteStatesTYPE = unsafe extern "C" fn(I) -> S;
pub type fmi3UpdateDiscreteStatesTYPE = unsafe extern "C" fn(
    I,
    *mut fmi3Boolean,
    *mut fmi3Boolean,
    *mut fmi3Boolean,
    *mut fmi3Boolean,
    *mut fmi3Boolean,
    *mut fmi3Float64,
) -> S;

// Model Exchange (section 3.2)
pub type fmi3EnterContinuousTimeModeTYPE = unsafe extern "C" fn(I) -> S;
pub type fmi3CompletedIntegratorStepTYPE =
    unsafe extern "C" fn(I, fmi3Boolean, *mut fmi3Boolean, *mut fmi3Boolean) -> S;
pub type fmi3SetTimeTYPE = unsafe extern "C" fn(I, fmi3Float64) -> S;
pub type fmi3SetContinuousStatesTYPE = unsafe extern "C" fn(I, *const fmi3Float64, usize) -> S;
pub type fmi3GetContinuousStateDerivativesTYPE =
    unsafe extern "C" fn(I, *mut fmi3Float64, usize) -> S;
pub type fmi3GetEventIndicatorsTYPE = unsafe extern "C" fn(I, *mut fmi3Float64, usize) -> S;
pub type fmi3GetContinuousStatesTYPE = unsafe extern "C" fn(I, *mut fmi3Float64, usize) -> S;
pub type fmi3GetNominalsOfContinuousStatesTYPE =
    unsafe extern "C" fn(I, *mut fmi3Float64, usize) -> S;
pub type fmi3GetNumberOfEventIndicatorsTYPE = unsafe extern "C" fn(I, *mut usize) -> S;
pub type fmi3GetNumberOfContinuousStatesTYPE = unsafe extern "C" fn(I, *mut usize) -> S;

// Co-Simulation (section 4.2)
pub type fmi3EnterStepModeTYPE = unsafe extern "C" fn(I) -> S;
pub type fmi3GetOutputDerivativesTYPE =
    unsafe extern "C" fn(I, Vr, usize, *const fmi3Int32, *mut fmi3Float64, usize) -> S;
pub type fmi3DoStepTYPE = unsafe extern "C" fn(
    I,
    fmi3Float64,
    fmi3Float64,
    fmi3Boolean,
    *mut fmi3Boolean,
    *mut fmi3Boolean,
    *mut fmi3Boolean,
    *mut fmi3Float64,
) -> S;

// Scheduled Execution (section 5.2)
pub type fmi3ActivateModelPartitionTYPE =
    unsafe extern "C" fn(I, fmi3ValueReference, fmi3Float64) -> S;
