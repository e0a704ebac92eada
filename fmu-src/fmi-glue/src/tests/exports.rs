//! The generated functions, expanded inside this crate so that its lints (each unsafe
//! operation in a block with its SAFETY line) check the code the FMU crates get.
#![allow(unsafe_code)]

use std::ffi::CStr;
use std::ptr::null_mut;

crate::export_fmi2!(crate::tests::Dahlquist, unmangled);
crate::export_fmi3!(crate::tests::Dahlquist, unmangled);

use crate::Status;

/// A generated function answers as its row says: the versions, and a call on a component
/// that is no instance refused with fmi2Error / fmi3Error.
#[test]
fn the_generated_functions_answer_and_refuse_a_forged_component() {
    // SAFETY: the versions take no arguments; a forged component is a handle, never read
    unsafe {
        assert_eq!(CStr::from_ptr(fmi2_exports::fmi2GetVersion()).to_str(), Ok("2.0"));
        assert_eq!(CStr::from_ptr(fmi3_exports::fmi3GetVersion()).to_str(), Ok("3.0"));
        let forged = std::ptr::without_provenance_mut(0xC0DE_0001);
        assert_eq!(fmi2_exports::fmi2DoStep(forged, 0.0, 0.1, 1), Status::Error as i32);
        assert_eq!(fmi2_exports::fmi2Terminate(null_mut()), Status::Error as i32);
        assert_eq!(fmi3_exports::fmi3Terminate(forged), Status::Error as i32);
    }
}
