//! The function types of the FMI 2.0 header `fmi2FunctionTypes.h` (FMI 2.0.5, sections 2.1.2
//! to 2.1.9, 3.2 and 4.2), spelled as the standard spells them. [`export_fmi2!`](crate::export_fmi2)
//! assigns every exported function to its type, so the compiler checks each signature.
#![allow(non_camel_case_types)]

use std::ffi::{c_char, c_int, c_uint, c_void};

use crate::abi::fmi2::{CallbackFunctions, EventInfo};

pub type fmi2Component = *mut c_void;
pub type fmi2FMUstate = *mut c_void;
pub type fmi2ValueReference = c_uint;
pub type fmi2Real = f64;
pub type fmi2Integer = c_int;
pub type fmi2Boolean = c_int;
pub type fmi2Char = c_char;
pub type fmi2String = *const fmi2Char;
pub type fmi2Byte = c_char;
/// fmi2OK .. fmi2Pending, an enum of C int size
pub type fmi2Status = c_int;
/// fmi2DoStepStatus .. fmi2Terminated
pub type fmi2StatusKind = c_int;
/// fmi2ModelExchange or fmi2CoSimulation
pub type fmi2Type = c_int;
pub type fmi2EventInfo = EventInfo;

type C = fmi2Component;
type Vr = *const fmi2ValueReference;

pub type fmi2GetTypesPlatformTYPE = unsafe extern "C" fn() -> *const c_char;
pub type fmi2GetVersionTYPE = unsafe extern "C" fn() -> *const c_char;
pub type fmi2SetDebugLoggingTYPE =
    unsafe extern "C" fn(C, fmi2Boolean, usize, *const fmi2String) -> fmi2Status;
pub type fmi2InstantiateTYPE = unsafe extern "C" fn(
    fmi2String,
    fmi2Type,
    fmi2String,
    fmi2String,
    *const CallbackFunctions,
    fmi2Boolean,
    fmi2Boolean,
) -> fmi2Component;
pub type fmi2FreeInstanceTYPE = unsafe extern "C" fn(C);
pub type fmi2SetupExperimentTYPE =
    unsafe extern "C" fn(C, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real) -> fmi2Status;
pub type fmi2EnterInitializationModeTYPE = unsafe extern "C" fn(C) -> fmi2Status;
pub type fmi2ExitInitializationModeTYPE = unsafe extern "C" fn(C) -> fmi2Status;
pub type fmi2TerminateTYPE = unsafe extern "C" fn(C) -> fmi2Status;
pub type fmi2ResetTYPE = unsafe extern "C" fn(C) -> fmi2Status;
pub type fmi2GetRealTYPE = unsafe extern "C" fn(C, Vr, usize, *mut fmi2Real) -> fmi2Status;
pub type fmi2GetIntegerTYPE = unsafe extern "C" fn(C, Vr, usize, *mut fmi2Integer) -> fmi2Status;
pub type fmi2GetBooleanTYPE = unsafe extern "C" fn(C, Vr, usize, *mut fmi2Boolean) -> fmi2Status;
pub type fmi2GetStringTYPE = unsafe extern "C" fn(C, Vr, usize, *mut fmi2String) -> fmi2Status;
pub type fmi2SetRealTYPE = unsafe extern "C" fn(C, Vr, usize, *const fmi2Real) -> fmi2Status;
pub type fmi2SetIntegerTYPE = unsafe extern "C" fn(C, Vr, usize, *const fmi2Integer) -> fmi2Status;
pub type fmi2SetBooleanTYPE = unsafe extern "C" fn(C, Vr, usize, *const fmi2Boolean) -> fmi2Status;
pub type fmi2SetStringTYPE = unsafe extern "C" fn(C, Vr, usize, *const fmi2String) -> fmi2Status;
pub type fmi2GetFMUstateTYPE = unsafe extern "C" fn(C, *mut fmi2FMUstate) -> fmi2Status;
pub type fmi2SetFMUstateTYPE = unsafe extern "C" fn(C, fmi2FMUstate) -> fmi2Status;
pub type fmi2FreeFMUstateTYPE = unsafe extern "C" fn(C, *mut fmi2FMUstate) -> fmi2Status;
pub type fmi2SerializedFMUstateSizeTYPE =
    unsafe extern "C" fn(C, fmi2FMUstate, *mut usize) -> fmi2Status;
pub type fmi2SerializeFMUstateTYPE =
    unsafe extern "C" fn(C, fmi2FMUstate, *mut fmi2Byte, usize) -> fmi2Status;
pub type fmi2DeSerializeFMUstateTYPE =
    unsafe extern "C" fn(C, *const fmi2Byte, usize, *mut fmi2FMUstate) -> fmi2Status;
pub type fmi2GetDirectionalDerivativeTYPE =
    unsafe extern "C" fn(C, Vr, usize, Vr, usize, *const fmi2Real, *mut fmi2Real) -> fmi2Status;
pub type fmi2SetRealInputDerivativesTYPE =
    unsafe extern "C" fn(C, Vr, usize, *const fmi2Integer, *const fmi2Real) -> fmi2Status;
pub type fmi2GetRealOutputDerivativesTYPE =
    unsafe extern "C" fn(C, Vr, usize, *const fmi2Integer, *mut fmi2Real) -> fmi2Status;
pub type fmi2DoStepTYPE = unsafe extern "C" fn(C, fmi2Real, fmi2Real, fmi2Boolean) -> fmi2Status;
pub type fmi2CancelStepTYPE = unsafe extern "C" fn(C) -> fmi2Status;
pub type fmi2GetStatusTYPE = unsafe extern "C" fn(C, fmi2StatusKind, *mut fmi2Status) -> fmi2Status;
pub type fmi2GetRealStatusTYPE =
    unsafe extern "C" fn(C, fmi2StatusKind, *mut fmi2Real) -> fmi2Status;
pub type fmi2GetIntegerStatusTYPE =
    unsafe extern "C" fn(C, fmi2StatusKind, *mut fmi2Integer) -> fmi2Status;
pub type fmi2GetBooleanStatusTYPE =
    unsafe extern "C" fn(C, fmi2StatusKind, *mut fmi2Boolean) -> fmi2Status;
pub type fmi2GetStringStatusTYPE =
    unsafe extern "C" fn(C, fmi2StatusKind, *mut fmi2String) -> fmi2Status;

// Model Exchange (section 3.2)
pub type fmi2EnterEventModeTYPE = unsafe extern "C" fn(C) -> fmi2Status;
pub type fmi2NewDiscreteStatesTYPE = unsafe extern "C" fn(C, *mut fmi2EventInfo) -> fmi2Status;
pub type fmi2EnterContinuousTimeModeTYPE = unsafe extern "C" fn(C) -> fmi2Status;
pub type fmi2CompletedIntegratorStepTYPE =
    unsafe extern "C" fn(C, fmi2Boolean, *mut fmi2Boolean, *mut fmi2Boolean) -> fmi2Status;
pub type fmi2SetTimeTYPE = unsafe extern "C" fn(C, fmi2Real) -> fmi2Status;
pub type fmi2SetContinuousStatesTYPE =
    unsafe extern "C" fn(C, *const fmi2Real, usize) -> fmi2Status;
pub type fmi2GetDerivativesTYPE = unsafe extern "C" fn(C, *mut fmi2Real, usize) -> fmi2Status;
pub type fmi2GetEventIndicatorsTYPE = unsafe extern "C" fn(C, *mut fmi2Real, usize) -> fmi2Status;
pub type fmi2GetContinuousStatesTYPE = unsafe extern "C" fn(C, *mut fmi2Real, usize) -> fmi2Status;
pub type fmi2GetNominalsOfContinuousStatesTYPE =
    unsafe extern "C" fn(C, *mut fmi2Real, usize) -> fmi2Status;
