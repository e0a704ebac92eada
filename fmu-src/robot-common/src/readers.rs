//! What the robot FMUs read alike from their values: the gains, field by field.

use diffdrive_model::controller::Gains;
use fmi_glue::values::Real;
use fmi_glue::Variable;

/// The keys of [`Gains`]' fields in an FMU's table `table`, by name, found at compile time
/// (`const GAINS: [Option<Real>; Gains::N] = gain_keys(&VARIABLES)`).
pub const fn gain_keys(table: &[Variable]) -> [Option<Real>; Gains::N] {
    Real::named(table, Gains::NAMES)
}

/// The gains, each read by `read` at its key (`keys`, [`gain_keys`]) in scalars `T`; a
/// gain the FMU has no variable for keeps its paper value.
pub fn gains<T: From<f64>>(keys: &[Option<Real>; Gains::N], read: impl Fn(Real) -> T) -> Gains<T> {
    Gains::from_fn(|k, paper| keys[k].map_or_else(|| T::from(paper), &read))
}
