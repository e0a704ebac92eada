//! [`trampolines!`](crate::trampolines): the one generator of the exported functions. Each
//! row of a standard's table ([`export_fmi2!`](crate::export_fmi2),
//! [`export_fmi3!`](crate::export_fmi3)) names a function, its type in the standard's header
//! and its C arguments, and calls into [`crate::abi`]; from it come the `extern "C"`
//! function and the assignment to its header type, so that the compiler checks the
//! signature against the standard.

/// `trampolines!([no_mangle] T; name: nameTYPE(args) -> ret { body } ...)`, in a module that
/// has the header's types under `T`: each row becomes `pub unsafe extern "C" fn name`, under
/// its C name when `no_mangle` is given (an FMU's library), as a plain Rust item without it
/// (one program linking several FMUs' functions, as the fuzz target does).
#[doc(hidden)]
#[macro_export]
macro_rules! trampolines {
    // a function of an instance: its component becomes a `Live` for the body
    ([$($export:ident)?] $types:ident;
     $name:ident : $type:ident ($c:ident : Component $(, $arg:ident : $arg_type:ty)* $(,)?)
         -> $ret:ty $body:block
     $($rest:tt)*
    ) => {
        $crate::trampolines! {
            @one [$($export)?] $types; $name $type ($c: Component $(, $arg: $arg_type)*) -> $ret {
                let $c = $crate::abi::instances::Live::new($c);
                $body
            }
        }
        $crate::trampolines! { [$($export)?] $types; $($rest)* }
    };
    // a function without an instance
    ([$($export:ident)?] $types:ident;
     $name:ident : $type:ident ($($arg:ident : $arg_type:ty),* $(,)?) -> $ret:ty $body:block
     $($rest:tt)*
    ) => {
        $crate::trampolines! {
            @one [$($export)?] $types; $name $type ($($arg: $arg_type),*) -> $ret $body
        }
        $crate::trampolines! { [$($export)?] $types; $($rest)* }
    };
    ([$($export:ident)?] $types:ident;) => {};
    (@one [$($export:ident)?] $types:ident;
     $name:ident $type:ident ($($arg:ident : $arg_type:ty),*) -> $ret:ty $body:block
    ) => {
        const _: $types::$type = $name;
        $(#[$export])?
        #[allow(unused_unsafe)]
        pub unsafe extern "C" fn $name($($arg: $arg_type),*) -> $ret {
            // SAFETY: the caller keeps this FMI function's contract (FMI 2.0 section 2.1,
            // FMI 3.0 section 2.2), which is that of `Live::new` and of every abi function
            // (abi/mod.rs, # Safety)
            unsafe { $body }
        }
    };
}
