//! The differential-drive robot and its adaptive path-following controller, from the paper
//! (`shared/seed/adaptive-path-control-paper.md`). Knows nothing of FMI: errors name the
//! paper's quantities ([`Invalid`]), and the FMU bindings name the variables.
//!
//! - [`dynamics`]: the robot, eq. (5), (12)-(16) with the corrected H.
//! - [`path`]: reference paths and the error posture, eq. (17), (20).
//! - [`controller`]: the kinematic loop (22), the adaptive inner loop (32), (33).
//! - [`closed_loop`]: all of it as one ODE.
//! - [`integrator`]: RK4 and Dormand-Prince 5(4), steps that end on the communication points.
//! - [`paper`]: the Section 5 scenario's numbers, written once.
//! - [`scalar`]: the equations' scalar, `f64` or a [`Dual`] number for exact derivatives.
#![forbid(unsafe_code)]

pub mod closed_loop;
pub mod controller;
pub mod dynamics;
pub mod integrator;
mod invalid;
pub mod paper;
mod parameters;
pub mod path;
pub mod scalar;

pub use invalid::{Invalid, Num, Quantity, Rule};
pub use scalar::{Dual, Real};
