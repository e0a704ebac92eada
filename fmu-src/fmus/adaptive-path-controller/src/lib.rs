//! The AdaptivePathController FMU: the controller alone, measurements in, torques out.

mod binding;

pub use binding::AdaptivePathController;

/// The model this folder's FMU exports (`src/fmu.rs`); the registry reads it here.
pub type FmuModel = AdaptivePathController;
