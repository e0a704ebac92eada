//! Differential-drive robot with adaptive path control (paper in `shared/seed`), exported as
//! FMI 2.0 co-simulation FMUs.
//!
//! - [`model`]: dynamics, path geometry, controller, closed loop (no FMI).
//! - [`integrator`]: RK4 with steps ending on communication points.
//! - [`fmi`]: generic FMI 2.0 glue (no robot); [`fmi::abi`] holds every `unsafe`.
//! - [`robot`], [`plant`], [`adaptive_controller`]: the three FMUs, each a variable table
//!   binding the model to the glue (the closed loop, the plant alone, the controller alone);
//!   [`shared`]: their units and internal-step rules.
pub mod adaptive_controller;
pub mod fmi;
pub mod integrator;
pub mod model;
pub mod plant;
pub mod robot;
pub mod shared;

// One FMU per build of the library: DiffDriveRobot by default, the others by feature.
#[cfg(not(any(feature = "plant", feature = "controller")))]
export_fmi2!(crate::robot::Robot);
#[cfg(feature = "plant")]
export_fmi2!(crate::plant::DiffDrivePlant);
#[cfg(all(feature = "controller", not(feature = "plant")))]
export_fmi2!(crate::adaptive_controller::AdaptivePathController);
