//! The functions both standards share, with the same C arguments: the plain calls, FMU
//! states, and Model Exchange's time and state vectors.

use std::ffi::{c_char, c_int};

use super::instances::{call, Component};
use super::pointers::{handle, null, slice, slice_mut, state_value, RawFmuState};
use crate::state::Func;
use crate::status::Fault;
use crate::{Instance, Model};

pub unsafe fn simple<M: Model>(
    c: Component,
    func: Func,
    f: fn(&mut Instance<M>) -> Result<(), Fault>,
) -> c_int {
    call::<M>(c, func, f)
}

pub unsafe fn unsupported<M: Model>(c: Component, func: Func, why: &'static str) -> c_int {
    call::<M>(c, func, |inst| inst.unsupported(func, why))
}

pub unsafe fn get_fmu_state<M: Model>(c: Component, state: *mut RawFmuState) -> c_int {
    call::<M>(c, Func::GetFMUstate, |inst| {
        inst.require(Func::GetFMUstate)?;
        let slot = state.as_mut().ok_or_else(|| null("FMUstate*"))?;
        *slot = state_value(inst.get_fmu_state(handle(*slot))?);
        Ok(())
    })
}

pub unsafe fn set_fmu_state<M: Model>(c: Component, state: RawFmuState) -> c_int {
    call::<M>(c, Func::SetFMUstate, |inst| {
        inst.require(Func::SetFMUstate)?;
        inst.set_fmu_state(handle(state).ok_or_else(|| null("FMUstate"))?)
    })
}

pub unsafe fn free_fmu_state<M: Model>(c: Component, state: *mut RawFmuState) -> c_int {
    call::<M>(c, Func::FreeFMUstate, |inst| {
        inst.require(Func::FreeFMUstate)?;
        let slot = state.as_mut().ok_or_else(|| null("FMUstate*"))?;
        if let Some(h) = handle(*slot) {
            inst.free_fmu_state(h)?;
            *slot = std::ptr::null_mut();
        }
        Ok(())
    })
}

pub unsafe fn serialized_size<M: Model>(
    c: Component,
    state: RawFmuState,
    size: *mut usize,
) -> c_int {
    call::<M>(c, Func::SerializedFMUstateSize, |inst| {
        inst.require(Func::SerializedFMUstateSize)?;
        let h = handle(state).ok_or_else(|| null("FMUstate"))?;
        let out = size.as_mut().ok_or_else(|| null("size"))?;
        *out = inst.serialized_size(h)?;
        Ok(())
    })
}

pub unsafe fn serialize<M: Model>(
    c: Component,
    state: RawFmuState,
    bytes: *mut c_char,
    size: usize,
) -> c_int {
    call::<M>(c, Func::SerializeFMUstate, |inst| {
        inst.require(Func::SerializeFMUstate)?;
        let h = handle(state).ok_or_else(|| null("FMUstate"))?;
        let out = slice_mut(bytes as *mut u8, size).ok_or_else(|| null("serializedState"))?;
        inst.serialize(h, out)
    })
}

pub unsafe fn deserialize<M: Model>(
    c: Component,
    bytes: *const c_char,
    size: usize,
    state: *mut RawFmuState,
) -> c_int {
    call::<M>(c, Func::DeSerializeFMUstate, |inst| {
        inst.require(Func::DeSerializeFMUstate)?;
        let bytes = slice(bytes as *const u8, size).ok_or_else(|| null("serializedState"))?;
        let slot = state.as_mut().ok_or_else(|| null("FMUstate*"))?;
        *slot = state_value(inst.deserialize(bytes, handle(*slot))?);
        Ok(())
    })
}

pub unsafe fn set_time<M: Model>(c: Component, t: f64) -> c_int {
    call::<M>(c, Func::SetTime, |inst| inst.set_time(t))
}

pub unsafe fn set_continuous_states<M: Model>(c: Component, x: *const f64, n: usize) -> c_int {
    call::<M>(c, Func::SetContinuousStates, |inst| {
        inst.set_continuous_states(slice(x, n).ok_or_else(|| null("x[]"))?)
    })
}

/// The four ME getters of a vector: `f` fills `n` values at `out`.
pub unsafe fn get_vector<M: Model>(
    c: Component,
    func: Func,
    out: *mut f64,
    n: usize,
    f: fn(&mut Instance<M>, &mut [f64]) -> Result<(), Fault>,
) -> c_int {
    call::<M>(c, func, |inst| {
        inst.require(func)?;
        f(inst, slice_mut(out, n).ok_or_else(|| null("the output array"))?)
    })
}
