//! The robot model (crate `diffdrive-model`, no FMI) bound to the FMI 2.0 glue (crate
//! `fmi-glue`, no robot); each FMU is a tiny crate in `fmus/` whose library is one
//! `export_fmi2!` line over its binding here.
//!
//! - [`fmi`]: the generic glue, re-exported; its `abi` holds every `unsafe`.
//! - [`robot`], [`plant`], [`adaptive_controller`]: the three FMUs, each a variable table
//!   binding the model to the glue (the closed loop, the plant alone, the controller alone);
//!   [`catalogue`]: the variable rows they share, and start values computed from the
//!   robot's initial state; [`shared`]: their units and internal-step rules.
#![deny(unsafe_code)]

pub mod adaptive_controller;
pub mod catalogue;
pub mod plant;
pub mod robot;
pub mod shared;

/// The generic FMI 2.0 glue, re-exported: `crate::fmi::Model` and friends.
pub use fmi_glue as fmi;
