//! C strings, arrays and handles to safe Rust values: NULL, misaligned and oversized
//! arrays are refused, never read.

use std::ffi::{c_char, c_void, CStr, CString};

use crate::state_store::Handle;
use crate::status::Fault;

/// fmi2FMUstate / fmi3FMUState: a handle value ([`Handle`]), never an address.
pub type RawFmuState = *mut c_void;

pub fn c_string(s: &str) -> CString {
    CString::new(s.replace('\0', " ")).unwrap_or_default()
}

/// A borrowed C string; `None` for NULL or invalid UTF-8.
pub unsafe fn str_arg<'a>(p: *const c_char) -> Option<&'a str> {
    if p.is_null() {
        None
    } else {
        CStr::from_ptr(p).to_str().ok()
    }
}

/// `n` elements at `p`; `None` for a NULL or misaligned pointer with n > 0.
pub unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if p.is_null() || !p.is_aligned() || n > isize::MAX as usize / size_of::<T>() {
        None
    } else {
        Some(std::slice::from_raw_parts(p, n))
    }
}

pub unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if p.is_null() || !p.is_aligned() || n > isize::MAX as usize / size_of::<T>() {
        None
    } else {
        Some(std::slice::from_raw_parts_mut(p, n))
    }
}

#[cold]
pub fn null(what: &str) -> Fault {
    Fault::Refused(format!("{what} is NULL, misaligned or too long"))
}

/// The handle an fmi2FMUstate stands for. It is never dereferenced: a foreign, freed or
/// forged value is looked up in the instance's table and refused there.
pub fn handle(state: RawFmuState) -> Option<Handle> {
    Handle::from_address(state.addr())
}

pub fn state_value(h: Handle) -> RawFmuState {
    std::ptr::without_provenance_mut(h.address())
}
