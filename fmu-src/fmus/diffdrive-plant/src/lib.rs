//! The DiffDrivePlant FMU: the robot's dynamics alone, wheel torques in.

mod binding;

pub use binding::DiffDrivePlant;

/// The model this folder's FMU exports (`src/fmu.rs`); the registry reads it here.
pub type FmuModel = DiffDrivePlant;
