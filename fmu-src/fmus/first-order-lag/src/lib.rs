//! The FirstOrderLag example FMU (the book's "Adding an FMU").

mod binding;

pub use binding::FirstOrderLag;

/// The model this folder's FMU exports (`src/fmu.rs`); the registry reads it here.
pub type FmuModel = FirstOrderLag;
