//! The robot model (crate `diffdrive-model`, no FMI) bound to the FMI 2.0 and 3.0 glue (crate
//! `fmi-glue`, no robot); each FMU is a tiny crate in `fmus/` whose library is an
//! `export_fmi2!` and an `export_fmi3!` line over its binding here.
//!
//! - [`robot`], [`plant`], [`adaptive_controller`]: the three FMUs, each a variable table
//!   binding the model to the glue (the closed loop, the plant alone, the controller alone);
//!   [`catalogue`]: the variable rows they share, and start values computed from the
//!   robot's initial state; [`shared`]: their units and internal-step rules;
//! - [`registry`]: the one list of the FMUs.
#![deny(unsafe_code)]

pub mod adaptive_controller;
pub mod catalogue;
pub mod plant;
pub mod registry;
pub mod robot;
pub mod shared;
