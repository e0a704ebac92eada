//! The DiffDriveRobot FMU: the closed loop (plant, path, adaptive controller) in one FMU.

mod binding;

pub use binding::Robot;

/// The model this folder's FMU exports (`src/fmu.rs`); the registry reads it here.
pub type FmuModel = Robot;
