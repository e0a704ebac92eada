//! The co-simulation step and its status (FMI 2.0 sections 4.2.2-4.2.3; FMI 3.0 section
//! 4.2.1).

use super::{all_finite, refused, Instance};
use crate::state::{Func, State};
use crate::status::Fault;
use crate::{Model, StepFailure};

/// fmi2StatusKind (section 4.2.3).
pub const DO_STEP_STATUS: i32 = 0;
pub const PENDING_STATUS: i32 = 1;
pub const LAST_SUCCESSFUL_TIME: i32 = 2;
pub const TERMINATED: i32 = 3;

/// How an FMI 3.0 Co-Simulation step ended (the out-arguments of fmi3DoStep, section
/// 4.2.1; eventHandlingNeeded is always false: no events).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepEnd {
    pub terminate_simulation: bool,
    pub early_return: bool,
    pub last_successful_time: f64,
}

impl<M: Model> Instance<M> {
    /// valid at fmi2LastSuccessfulTime.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), Fault> {
        self.require(Func::Fmi2DoStep)?;
        let Some(failure) = self.advance(t, h)? else { return Ok(()) };
        self.fmu.state = State::StepFailed;
        self.fmu.wants_to_terminate = !failure.retry;
        Err(Fault::Discard(format!(
            "{}; the state at t = {} is valid (fmi2LastSuccessfulTime)",
            failure.message, self.fmu.time
        )))
    }

    /// fmi3DoStep (FMI 3.0 section 4.2.1), its out-arguments in `end` (written also when it
    /// warns). fmi3Discard means the FMU is as before the call, so a step that ends short
    /// is: an end of the model's domain, terminateSimulation with the time reached (and
    /// earlyReturn when allowed); a step shorter ones would pass, fmi3Discard if nothing
    /// moved, else an early return when allowed, else fmi3Error (the FMU is not where the
    /// importer thinks). This FMU has no events: eventHandlingNeeded stays false.
    pub fn do_step_fmi3(&mut self, t: f64, h: f64, end: &mut StepEnd) -> Result<(), Fault> {
        self.require(Func::Fmi3DoStep)?;
        let failure = self.advance(t, h)?;
        let reached = self.fmu.time;
        *end = StepEnd { last_successful_time: reached, ..StepEnd::default() };
        let Some(f) = failure else { return Ok(()) };
        if f.retry && f.advanced == 0.0 {
            return Err(Fault::Discard(format!(
                "{}; the FMU is still at t = {reached}",
                f.message
            )));
        }
        if f.retry && !self.early_return_allowed {
            return Err(Fault::Error(format!(
                "{}; the step stopped at t = {reached}, and earlyReturnAllowed is false: \
                 restore an FMU state (fmi3SetFMUState) or reset",
                f.message
            )));
        }
        end.terminate_simulation = !f.retry;
        end.early_return = self.early_return_allowed && reached < t + h;
        self.fmu.wants_to_terminate = !f.retry;
        let what = if f.retry { "returned early" } else { "terminateSimulation" };
        Err(Fault::Warning(format!("{}; {what} at t = {reached} (lastSuccessfulTime)", f.message)))
    }

    /// The checks and the model's step of fmi2DoStep and fmi3DoStep: `Some` failure when
    /// the step ended short, the instance's time then where the model's state is valid.
    #[inline(always)]
    fn advance(&mut self, t: f64, h: f64) -> Result<Option<StepFailure>, Fault> {
        if !(h.is_finite() && h > 0.0) {
            return Err(refused(format!("communicationStepSize = {h} must be finite and > 0")));
        }
        // importers accumulate t += h: compare relative to the step, not with ==
        let tol = 1e-6 * h + 8.0 * f64::EPSILON * t.abs();
        let offset = (t - self.fmu.time).abs();
        if offset.is_nan() || offset > tol {
            return Err(refused(format!(
                "currentCommunicationPoint = {t} but the FMU is at t = {}",
                self.fmu.time
            )));
        }
        if let Some(stop) = self.fmu.stop_time {
            if t + h > stop + tol {
                return Err(refused(format!(
                    "a step from {t} by {h} passes the stop time {stop} of the experiment"
                )));
            }
        }
        self.refresh()?;
        let tolerance = self.fmu.tolerance.unwrap_or(M::INFO.default_experiment.tolerance);
        let result = self.fmu.model.step(&mut self.fmu.values, h, tolerance);
        if let Err(e) = all_finite::<M>(&self.fmu.values) {
            // a model bug: its claim of a valid state is false, nothing can be trusted
            return Err(Fault::Error(format!("{e} after a step from t = {t}")));
        }
        match result {
            Ok(()) => {
                self.fmu.time = t + h;
                Ok(None)
            }
            Err(failure) => {
                self.fmu.time = t + failure.advanced;
                Ok(Some(failure))
            }
        }
    }

    /// fmi2GetStatus and friends: only the kinds this FMU can answer (section 4.2.3).
    pub fn status_kind_unavailable(&self, func: Func, kind: i32) -> Result<(), Fault> {
        self.require(func)?;
        let why = match kind {
            DO_STEP_STATUS | PENDING_STATUS => "fmi2DoStep never returns fmi2Pending here",
            LAST_SUCCESSFUL_TIME => "fmi2LastSuccessfulTime is a Real status",
            TERMINATED => "fmi2Terminated is a Boolean status",
            _ => "unknown fmi2StatusKind",
        };
        Err(Fault::Discard(format!("status kind {kind} not available: {why}")))
    }

    pub fn real_status(&self, kind: i32) -> Result<f64, Fault> {
        match kind {
            LAST_SUCCESSFUL_TIME => self.require(Func::GetRealStatus).map(|_| self.fmu.time),
            k => self.status_kind_unavailable(Func::GetRealStatus, k).map(|_| 0.0),
        }
    }

    pub fn boolean_status(&self, kind: i32) -> Result<bool, Fault> {
        match kind {
            TERMINATED => self.require(Func::GetBooleanStatus).map(|_| self.fmu.wants_to_terminate),
            k => self.status_kind_unavailable(Func::GetBooleanStatus, k).map(|_| false),
        }
    }

    /// fmi3EnterStepMode: from Event Mode to Step Mode (FMI 3.0 section 2.3.5).
    pub fn enter_step_mode(&mut self) -> Result<(), Fault> {
        self.require(Func::EnterStepMode)?;
        self.fmu.state = State::StepComplete;
        Ok(())
    }
}
