//! What the three FMUs of this crate share: their unit definitions and the rules on the
//! internal step.

use model_description::{BaseUnit, DefaultExperiment, Unit};

use crate::fmi::StepFailure;

const fn u(name: &'static str, kg: i32, m: i32, s: i32, rad: i32) -> Unit {
    Unit { name, base: BaseUnit { kg, m, s, rad } }
}

/// Every unit a variable of these FMUs uses (`<UnitDefinitions>`).
pub const UNITS: &[Unit] = &[
    u("m", 0, 1, 0, 0),
    u("rad", 0, 0, 0, 1),
    u("s", 0, 0, 1, 0),
    u("1/s", 0, 0, -1, 0),
    u("kg", 1, 0, 0, 0),
    u("m/s", 0, 1, -1, 0),
    u("rad/s", 0, 0, -1, 1),
    u("N.m", 1, 2, -2, 0),
    u("kg.m2", 1, 2, 0, 0),
    u("1/(kg.m2)", -1, -2, 0, 0),
    u("kg.m2.s2", 1, 2, 2, 0),
];

/// The paper's Section 5 run: 0 to 20 s, communication step 0.01 s.
pub const PAPER_EXPERIMENT: DefaultExperiment =
    DefaultExperiment { start_time: 0.0, stop_time: 20.0, step_size: 0.01 };

/// The shortest internal step a user may ask for.
pub const MIN_STEP: f64 = 1e-9;

/// The most internal steps one fmi2DoStep may take (about 10 s of computing).
pub const MAX_SUBSTEPS: u64 = 10_000_000;

/// The rule on the parameter h_max.
pub fn check_internal_step(h_max: f64) -> Result<(), String> {
    if h_max.is_finite() && h_max >= MIN_STEP {
        Ok(())
    } else {
        Err(format!("h_max = {h_max:?} must be finite and >= {MIN_STEP:e} s"))
    }
}

/// A communication step that needs more than [`MAX_SUBSTEPS`] internal steps ends with
/// fmi2Discard at its start, so the importer can take shorter ones.
pub fn check_substeps(h: f64, h_max: f64) -> Result<(), StepFailure> {
    // one division on the hot path; the integrator counts its substeps itself
    if h / h_max > MAX_SUBSTEPS as f64 {
        let message = format!(
            "a step of {h} s needs {:e} internal steps of h_max = {h_max} s, more than \
             {MAX_SUBSTEPS}: take shorter communication steps",
            (h / h_max).ceil()
        );
        return Err(StepFailure { advanced: 0.0, message });
    }
    Ok(())
}
