//! The fuzz program of every FMU of the registry: each input byte string is read as a
//! program of FMI calls on the FMU's exported functions, of either standard and interface
//! (its first byte picks FMI 2.0 or FMI 3.0 and Co-Simulation or Model Exchange), in any
//! order with any values: NULL pointers, wrong sizes, corrupted FMU-state buffers, forged
//! Boolean bytes, made-up instance and FMU-state handles. It fails if a call crashes, if a
//! call returns fmi2Fatal/fmi3Fatal (a caught panic: a bug), or if a successful step or
//! derivative evaluation leaves a value that is not finite.
//!
//! - [`input`]: the input as a source of bytes and numbers;
//! - [`op`]: the operations a program is made of, shared by both standards;
//! - [`fmi2`], [`fmi3`]: each standard's functions and how it performs each operation;
//! - [`session`]: the instance, its FMU states and its time, and the FMU-state operations
//!   both standards perform alike.
//!
//! [`ssp`] is the program of the second target, the SSP checker's; [`path_file`] that of
//! the third, the path-file parsers'.
//!
//! `FUZZ_FMU` names the FMU (its model identifier); the FMUs come from
//! [`fmu_registry::for_each_fmu!`], each with its functions exported unmangled into this
//! program.
// a program of FMI calls on the FMUs' C functions: unsafe is allowed, on the workspace's
// other rules
#![allow(unsafe_code)]

pub mod fmi2;
pub mod fmi3;
pub mod input;
pub mod op;
pub mod path_file;
pub mod session;
pub mod ssp;

use std::sync::OnceLock;

/// The shipped FMUs of the registry, each model's functions exported unmangled into its
/// module here (`fmu_registry::FMUS` lists the same crates).
macro_rules! fmus {
    ($($krate:ident),*) => {
        $(
            mod $krate {
                fmi_glue::export_fmi2!(fmu_registry::$krate::FmuModel, unmangled);
                fmi_glue::export_fmi3!(fmu_registry::$krate::FmuModel, unmangled);
            }
        )*

        /// The model identifiers of the FMUs this program can fuzz.
        fn names() -> Vec<&'static str> {
            vec![$(<fmu_registry::$krate::FmuModel as fmi_glue::Model>::INFO.model_identifier),*]
        }

        /// Runs the program `data` on the FMU `name`.
        fn run_on(name: &str, data: &[u8]) {
            $(if name == <fmu_registry::$krate::FmuModel as fmi_glue::Model>::INFO.model_identifier {
                let f2 = crate::fmi2_table!($krate::fmi2_exports);
                let f3 = crate::fmi3_table!($krate::fmi3_exports);
                return if data.first().is_some_and(|b| b & 2 != 0) {
                    fmi3::run::<fmu_registry::$krate::FmuModel>(&f2, &f3, data)
                } else {
                    fmi2::run::<fmu_registry::$krate::FmuModel>(&f2, &f3, data)
                };
            })*
            panic!("FUZZ_FMU={name:?} names no FMU; these are: {}", names().join(", "))
        }
    };
}

fmu_registry::for_each_fmu!(fmus);

/// Runs one input on the FMU named by `FUZZ_FMU`.
pub fn run(data: &[u8]) {
    static NAME: OnceLock<String> = OnceLock::new();
    let name = NAME.get_or_init(|| {
        std::env::var("FUZZ_FMU").unwrap_or_else(|_| {
            panic!("set FUZZ_FMU to the FMU to fuzz, one of: {}", names().join(", "))
        })
    });
    run_on(name, data)
}
