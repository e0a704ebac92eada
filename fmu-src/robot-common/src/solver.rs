//! The integrator the parameters `solver` and `h_max` choose, and the rules on the internal
//! steps of a communication step.

use diffdrive_model::integrator::Solver;
use diffdrive_model::Num;
use fmi_glue::StepFailure;

/// The shortest internal step a user may ask for.
pub const MIN_STEP: f64 = 1e-9;

/// RK4's step when `h_max` = 0 (automatic).
pub const RK4_STEP: f64 = 1e-3;

/// The tightest tolerance the adaptive solver works to (scipy's limit, 100 eps): a tighter
/// one is raised to it.
pub const MIN_TOLERANCE: f64 = 100.0 * f64::EPSILON;

/// The integrator the parameters `solver` (0 RK4, 1 Dormand-Prince 5(4)) and `h_max` (0:
/// automatic) choose, with the experiment's `tolerance` and the step size `carried` from
/// the previous communication step (0: none).
pub fn integrator(solver: i32, h_max: f64, tolerance: f64, carried: f64) -> Solver {
    let cap = |automatic| if h_max == 0.0 { automatic } else { h_max };
    if solver == 0 {
        Solver::Rk4 { max_step: cap(RK4_STEP) }
    } else {
        Solver::Dp5 {
            tolerance: tolerance.max(MIN_TOLERANCE),
            max_step: cap(f64::INFINITY),
            first_step: (carried > 0.0).then_some(carried),
        }
    }
}

/// The most internal steps one fmi2DoStep may take (about 10 s of computing).
pub const MAX_SUBSTEPS: u64 = 10_000_000;

/// The rule on the parameter h_max.
pub fn check_internal_step(h_max: f64) -> Result<(), String> {
    if h_max == 0.0 || (h_max.is_finite() && h_max >= MIN_STEP) {
        Ok(())
    } else {
        Err(format!("h_max = {h_max:?} must be 0 (automatic) or finite and >= {MIN_STEP:e} s"))
    }
}

/// A communication step that needs more than [`MAX_SUBSTEPS`] internal steps of h_max ends
/// with fmi2Discard at its start, fmi2Terminated false: the importer can take shorter ones.
pub fn check_substeps(h: f64, solver: &Solver) -> Result<(), StepFailure> {
    let (&Solver::Rk4 { max_step: h_max } | &Solver::Dp5 { max_step: h_max, .. }) = solver;
    // one division on the hot path; the integrator counts its substeps itself
    if h / h_max > MAX_SUBSTEPS as f64 {
        let message = format!(
            "a step of {} s needs {:e} internal steps of h_max = {} s, more than \
             {MAX_SUBSTEPS}: take shorter communication steps",
            Num(h),
            (h / h_max).ceil(),
            Num(h_max)
        );
        return Err(StepFailure { advanced: 0.0, message, retry: true });
    }
    Ok(())
}
