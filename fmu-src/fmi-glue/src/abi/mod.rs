//! The C ABI: the only code with `unsafe` and raw pointers. The `export_fmi2!` and
//! `export_fmi3!` macros emit one `extern "C"` trampoline per FMI function, each delegating
//! to a function here that checks its pointers, catches panics, and hands safe Rust types
//! to [`Instance`](crate::Instance).
//!
//! - [`pointers`]: C strings and arrays to Rust slices, NULL and alignment checked;
//! - [`logger`]: the importer's logger of either standard;
//! - [`instances`]: the handle table of instances, the call guard (no overlapping calls, no
//!   panic across the boundary) and instantiation;
//! - [`common`]: the functions both standards share, with the same C arguments;
//! - [`fmi2`], [`fmi3`]: those of one standard, with its C types.
//!
//! # Safety
//! Every `pub unsafe fn` here has the contract of the FMI function it implements (FMI 2.0
//! section 2.1, FMI 3.0 sections 2.2-2.3): non-NULL arrays hold at least their stated number
//! of elements, and non-NULL strings are NUL-terminated. NULL is always checked. An
//! fmi2Component / fmi3Instance and an FMU state are handles, never dereferenced: any value
//! is safe (a freed, forged or another FMU's one is refused).
// every function's safety contract is the one above, the FMI function's
#![allow(clippy::missing_safety_doc)]

pub mod common;
pub mod fmi2;
pub mod fmi3;
pub mod instances;
pub mod logger;
pub mod pointers;

pub use instances::Component;
pub use pointers::RawFmuState;
