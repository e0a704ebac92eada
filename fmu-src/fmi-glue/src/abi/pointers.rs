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
///
/// # Safety
/// `p` is NULL or a NUL-terminated string that outlives `'a`.
#[inline]
pub unsafe fn str_arg<'a>(p: *const c_char) -> Option<&'a str> {
    if p.is_null() {
        None
    } else {
        // SAFETY: not NULL, so NUL-terminated and alive (the caller's contract)
        unsafe { CStr::from_ptr(p) }.to_str().ok()
    }
}

/// The strings of a C array of strings (the array argument `what`), borrowed; an element
/// that is NULL or not UTF-8 is refused by its index.
///
/// # Safety
/// Each element is NULL or a NUL-terminated string that outlives `'a`.
pub unsafe fn str_elements<'a>(p: &[*const c_char], what: &str) -> Result<Vec<&'a str>, Fault> {
    let mut out = Vec::with_capacity(p.len());
    for (i, &s) in p.iter().enumerate() {
        if s.is_null() {
            return Err(Fault::Refused(format!("{what}[{i}] is NULL")));
        }
        // SAFETY: not NULL, so NUL-terminated and alive (the caller's contract)
        let text = unsafe { CStr::from_ptr(s) }.to_str();
        out.push(text.map_err(|e| Fault::Refused(format!("{what}[{i}] is not UTF-8: {e}")))?);
    }
    Ok(out)
}

/// Whether `n` elements at `p` can be a slice at all: not NULL, aligned, and not more
/// bytes than a slice may span; anything then may be read (the caller's contract).
#[inline]
fn readable<T>(p: *const T, n: usize) -> bool {
    !p.is_null() && p.is_aligned() && n <= isize::MAX as usize / size_of::<T>().max(1)
}

/// The `n` elements at `p` (the array argument `what`); refused when NULL, misaligned or
/// too long for n > 0.
///
/// # Safety
/// `p` is NULL or holds `n` initialized elements, not written during `'a`.
#[inline]
pub unsafe fn array<'a, T>(p: *const T, n: usize, what: &str) -> Result<&'a [T], Fault> {
    if n == 0 {
        Ok(&[])
    } else if readable(p, n) {
        // SAFETY: checked above; n elements are there (the caller's contract)
        Ok(unsafe { std::slice::from_raw_parts(p, n) })
    } else {
        Err(null(what))
    }
}

/// The `n` writable elements at `p` (the array argument `what`), as [`array()`].
///
/// # Safety
/// `p` is NULL or holds `n` elements that nothing else reads or writes during `'a`.
#[inline]
pub unsafe fn array_mut<'a, T>(p: *mut T, n: usize, what: &str) -> Result<&'a mut [T], Fault> {
    if n == 0 {
        Ok(&mut [])
    } else if readable(p, n) {
        // SAFETY: checked above; n elements are there, ours alone (the caller's contract)
        Ok(unsafe { std::slice::from_raw_parts_mut(p, n) })
    } else {
        Err(null(what))
    }
}

/// The out-argument `what` at `p`; refused when NULL or misaligned.
///
/// # Safety
/// `p` is NULL or points to a value that nothing else reads or writes during `'a`.
#[inline]
pub unsafe fn out_arg<'a, T>(p: *mut T, what: &str) -> Result<&'a mut T, Fault> {
    if p.is_aligned() {
        // SAFETY: aligned, and NULL or a valid value (the caller's contract); as_mut
        // checks NULL
        unsafe { p.as_mut() }.ok_or_else(|| null(what))
    } else {
        Err(null(what))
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
