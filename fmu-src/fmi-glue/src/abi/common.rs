//! The functions both standards share, with the same C arguments: the plain calls, FMU
//! states, and Model Exchange's time and state vectors.

use std::ffi::{c_char, c_int};

use super::instances::{call, Live};
use super::pointers::{array, array_mut, handle, null, out_arg, state_value, RawFmuState};
use crate::state::Func;
use crate::status::Fault;
use crate::{Instance, Model};

pub fn simple<M: Model>(
    c: Live,
    func: Func,
    f: fn(&mut Instance<M>) -> Result<(), Fault>,
) -> c_int {
    call::<M>(c, func, f)
}

pub fn unsupported<M: Model>(c: Live, func: Func, why: &'static str) -> c_int {
    call::<M>(c, func, |inst| inst.unsupported(func, why))
}

pub unsafe fn get_fmu_state<M: Model>(c: Live, state: *mut RawFmuState) -> c_int {
    let f = |inst: &mut Instance<M>| {
        inst.require(Func::GetFMUstate)?;
        // SAFETY: FMUstate* is NULL or a value of ours to write (the function's contract)
        let slot = unsafe { out_arg(state, "FMUstate*") }?;
        *slot = state_value(inst.get_fmu_state(handle(*slot))?);
        Ok(())
    };
    call::<M>(c, Func::GetFMUstate, f)
}

pub fn set_fmu_state<M: Model>(c: Live, state: RawFmuState) -> c_int {
    let f = |inst: &mut Instance<M>| {
        inst.require(Func::SetFMUstate)?;
        inst.set_fmu_state(handle(state).ok_or_else(|| null("FMUstate"))?)
    };
    call::<M>(c, Func::SetFMUstate, f)
}

pub unsafe fn free_fmu_state<M: Model>(c: Live, state: *mut RawFmuState) -> c_int {
    let f = |inst: &mut Instance<M>| {
        inst.require(Func::FreeFMUstate)?;
        // SAFETY: FMUstate* is NULL or a value of ours to write (the function's contract)
        let slot = unsafe { out_arg(state, "FMUstate*") }?;
        if let Some(h) = handle(*slot) {
            inst.free_fmu_state(h)?;
            *slot = std::ptr::null_mut();
        }
        Ok(())
    };
    call::<M>(c, Func::FreeFMUstate, f)
}

pub unsafe fn serialized_size<M: Model>(c: Live, state: RawFmuState, size: *mut usize) -> c_int {
    let f = |inst: &mut Instance<M>| {
        inst.require(Func::SerializedFMUstateSize)?;
        let h = handle(state).ok_or_else(|| null("FMUstate"))?;
        // SAFETY: size is NULL or a value of ours to write (the function's contract)
        let out = unsafe { out_arg(size, "size") }?;
        *out = inst.serialized_size(h)?;
        Ok(())
    };
    call::<M>(c, Func::SerializedFMUstateSize, f)
}

pub unsafe fn serialize<M: Model>(
    c: Live,
    state: RawFmuState,
    bytes: *mut c_char,
    size: usize,
) -> c_int {
    let f = |inst: &mut Instance<M>| {
        inst.require(Func::SerializeFMUstate)?;
        let h = handle(state).ok_or_else(|| null("FMUstate"))?;
        // SAFETY: serializedState holds size elements of ours to write, or is NULL (the function's contract)
        let out = unsafe { array_mut(bytes as *mut u8, size, "serializedState") }?;
        inst.serialize(h, out)
    };
    call::<M>(c, Func::SerializeFMUstate, f)
}

pub unsafe fn deserialize<M: Model>(
    c: Live,
    bytes: *const c_char,
    size: usize,
    state: *mut RawFmuState,
) -> c_int {
    let f = |inst: &mut Instance<M>| {
        inst.require(Func::DeSerializeFMUstate)?;
        // SAFETY: serializedState holds size elements, or is NULL (the function's contract)
        let bytes = unsafe { array(bytes as *const u8, size, "serializedState") }?;
        // SAFETY: FMUstate* is NULL or a value of ours to write (the function's contract)
        let slot = unsafe { out_arg(state, "FMUstate*") }?;
        *slot = state_value(inst.deserialize(bytes, handle(*slot))?);
        Ok(())
    };
    call::<M>(c, Func::DeSerializeFMUstate, f)
}

pub fn set_time<M: Model>(c: Live, t: f64) -> c_int {
    call::<M>(c, Func::SetTime, |inst| inst.set_time(t))
}

pub unsafe fn set_continuous_states<M: Model>(c: Live, x: *const f64, n: usize) -> c_int {
    // SAFETY: x[] holds n elements, or is NULL (the function's contract)
    let f = |inst: &mut Instance<M>| inst.set_continuous_states(unsafe { array(x, n, "x[]") }?);
    call::<M>(c, Func::SetContinuousStates, f)
}

/// The four ME getters of a vector: `f` fills `n` values at `out`.
pub unsafe fn get_vector<M: Model>(
    c: Live,
    func: Func,
    out: *mut f64,
    n: usize,
    f: fn(&mut Instance<M>, &mut [f64]) -> Result<(), Fault>,
) -> c_int {
    let f = |inst: &mut Instance<M>| {
        inst.require(func)?;
        // SAFETY: the output array holds n elements of ours to write, or is NULL (the function's contract)
        f(inst, unsafe { array_mut(out, n, "the output array") }?)
    };
    call::<M>(c, func, f)
}

/// fmi2GetDirectionalDerivative, fmi3GetDirectionalDerivative and (`adjoint`)
/// fmi3GetAdjointDerivative: the arrays as slices, refused when NULL with a length > 0.
#[allow(clippy::too_many_arguments)]
pub unsafe fn partial_derivative<M: Model>(
    c: Live,
    adjoint: bool,
    (unknowns, n_unknowns): (*const u32, usize),
    (knowns, n_knowns): (*const u32, usize),
    (seed, n_seed): (*const f64, usize),
    (sensitivity, n_sensitivity): (*mut f64, usize),
) -> c_int {
    let func = if adjoint { Func::GetAdjointDerivative } else { Func::GetDirectionalDerivative };
    let f = |inst: &mut Instance<M>| {
        inst.require(func)?;
        // SAFETY: unknowns[] holds n_unknowns elements or is NULL (the function's contract)
        let unknowns = unsafe { array(unknowns, n_unknowns, "unknowns") }?;
        // SAFETY: knowns[] holds n_knowns elements or is NULL (the function's contract)
        let knowns = unsafe { array(knowns, n_knowns, "knowns") }?;
        // SAFETY: seed[] holds n_seed elements or is NULL (the function's contract)
        let seed = unsafe { array(seed, n_seed, "seed") }?;
        // SAFETY: sensitivity[] holds n_sensitivity elements, ours to write, or is NULL
        let out = unsafe { array_mut(sensitivity, n_sensitivity, "sensitivity") }?;
        if adjoint {
            inst.adjoint_derivative(unknowns, knowns, seed, out)
        } else {
            inst.directional_derivative(unknowns, knowns, seed, out)
        }
    };
    call::<M>(c, func, f)
}

/// The safe Get of a type (both standards): the value references, then the values to fill.
pub type SafeGet<M, T> = fn(&mut Instance<M>, &[u32], &mut [T]) -> Result<(), Fault>;
/// The safe Set of a type (both standards).
pub type SafeSet<M, T> = fn(&mut Instance<M>, &[u32], &[T]) -> Result<(), Fault>;
