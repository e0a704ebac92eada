//! Differential-drive robot with adaptive path control (paper in `shared/seed`), bound to the
//! FMI 2.0 glue; each FMU is a tiny crate in `fmus/` whose library is one `export_fmi2!` line.
//!
//! - [`model`]: dynamics, path geometry, controller, closed loop (no FMI).
//! - [`integrator`]: RK4 with steps ending on communication points.
//! - [`fmi`]: the generic FMI 2.0 glue (crate `fmi-glue`, no robot); its `abi` holds every
//!   `unsafe`.
//! - [`robot`], [`plant`], [`adaptive_controller`]: the three FMUs, each a variable table
//!   binding the model to the glue (the closed loop, the plant alone, the controller alone);
//!   [`shared`]: their units and internal-step rules.
pub mod adaptive_controller;
pub mod integrator;
pub mod model;
pub mod plant;
pub mod robot;
pub mod shared;

/// The generic FMI 2.0 glue, re-exported: `crate::fmi::Model` and friends.
pub use fmi_glue as fmi;
