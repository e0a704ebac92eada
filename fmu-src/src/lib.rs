//! Differential-drive robot with adaptive path control (paper in `shared/seed`), exported as
//! an FMI 2.0 co-simulation FMU.
//!
//! - [`model`]: dynamics, path geometry, controller, closed loop (no FMI).
//! - [`integrator`]: RK4 with steps ending on communication points.
//! - [`fmi`]: generic FMI 2.0 glue (no robot); [`fmi::abi`] holds every `unsafe`.
//! - [`robot`]: the variable table binding the model to the glue.
pub mod fmi;
pub mod integrator;
pub mod model;
pub mod robot;
