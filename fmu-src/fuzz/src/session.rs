//! What a program works on: one instance, the FMU states it handed out, and the time the
//! program believes the FMU is at; and the FMU-state operations, which both standards
//! perform alike through [`FmuStates`].
// every function's contract is its FMI function's, as the trait's # Safety says
#![allow(clippy::missing_safety_doc)]

use std::ffi::c_void;
use std::ptr::null_mut;

use crate::input::{check, Input};
use crate::op::Op;

/// An instance under test.
pub struct Session {
    pub c: *mut c_void,
    pub states: Vec<*mut c_void>,
    pub t: f64,
    /// the value reference of `time` (FMI 3.0), after the model's variables
    pub time_vr: u32,
}

/// The FMU-state functions of one standard, and how it reads the FMU's time back.
///
/// # Safety
/// Each is the FMU's exported function of that name; the arguments follow its C contract
/// except where the program tests the FMU's refusals (NULL, made-up handles, cut buffers).
pub trait FmuStates {
    unsafe fn get(&self, c: *mut c_void, s: *mut *mut c_void) -> i32;
    unsafe fn set(&self, c: *mut c_void, s: *mut c_void) -> i32;
    unsafe fn free(&self, c: *mut c_void, s: *mut *mut c_void) -> i32;
    unsafe fn size(&self, c: *mut c_void, s: *mut c_void, size: *mut usize) -> i32;
    unsafe fn serialize(&self, c: *mut c_void, s: *mut c_void, buf: *mut u8, n: usize) -> i32;
    unsafe fn deserialize(
        &self,
        c: *mut c_void,
        buf: *const u8,
        n: usize,
        s: *mut *mut c_void,
    ) -> i32;
    /// The FMU's time after a restore, if it tells (FMI 3.0 through `time`'s value
    /// reference `time_vr`).
    unsafe fn time(&self, c: *mut c_void, time_vr: u32) -> Option<f64>;
}

impl Session {
    /// Performs an FMU-state operation; false for any other operation.
    ///
    /// # Safety
    /// `api` holds the FMU's functions of the instance's standard.
    pub unsafe fn fmu_state_op(&mut self, api: &impl FmuStates, op: Op, input: &mut Input) -> bool {
        let c = self.c;
        // SAFETY: api is the FMU's (this function's contract); the handles are the program's,
        // forged ones included, which the FMU must refuse
        unsafe {
            match op {
                Op::GetState => {
                    let mut s = null_mut();
                    check(api.get(c, &mut s));
                    if !s.is_null() {
                        self.states.push(s);
                    }
                }
                Op::SetState => {
                    if let Some(s) =
                        self.states.get(input.byte() as usize % (self.states.len() + 1))
                    {
                        check(api.set(c, *s));
                        if let Some(t) = api.time(c, self.time_vr) {
                            self.t = t;
                        }
                    } else {
                        check(api.set(c, null_mut()));
                    }
                }
                Op::FreeState => {
                    if let Some(mut s) = self.states.pop() {
                        check(api.free(c, &mut s));
                    }
                }
                Op::SerializeState => {
                    if let Some(s) = self.states.last() {
                        let mut size = 0usize;
                        check(api.size(c, *s, &mut size));
                        let mut buf = vec![0u8; size];
                        check(api.serialize(c, *s, buf.as_mut_ptr(), size));
                        let cut = input.mangle(&mut buf);
                        let mut out = null_mut();
                        check(api.deserialize(c, buf.as_ptr(), cut, &mut out));
                        if !out.is_null() {
                            self.states.push(out);
                        }
                    }
                }
                Op::MadeUpState => {
                    let mut made_up = input.u64() as usize as *mut c_void;
                    check(api.set(c, made_up));
                    let mut size = 0usize;
                    check(api.size(c, made_up, &mut size));
                    check(api.get(c, &mut made_up));
                    check(api.free(c, &mut made_up));
                }
                _ => return false,
            }
        }
        true
    }

    /// Frees the FMU states still held (the instance frees them too; this checks the call).
    ///
    /// # Safety
    /// As [`Session::fmu_state_op`].
    pub unsafe fn free_states(&mut self, api: &impl FmuStates) {
        for mut s in std::mem::take(&mut self.states) {
            // SAFETY: a state this session got from the FMU, on fmu_state_op's contract
            check(unsafe { api.free(self.c, &mut s) });
        }
    }
}

/// The current state vector perturbed in one component by the input, and the length to
/// hand over: sometimes a wrong one.
pub fn perturbed(x: &mut [f64], nx: usize, input: &mut Input) -> usize {
    let k = input.byte() as usize % (nx + 1);
    if nx > 0 {
        x[k.min(nx - 1)] += input.f64();
    }
    if input.byte().is_multiple_of(8) {
        k
    } else {
        nx
    }
}
