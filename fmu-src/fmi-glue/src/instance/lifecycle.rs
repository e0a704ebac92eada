//! Logging, the experiment, initialization, termination and reset (FMI 2.0 sections 2.1.5,
//! 2.1.6; FMI 3.0 section 2.3).

use super::{refused, FmuState, Instance, ALL_CATEGORIES};
use crate::state::{Func, Interface, State};
use crate::status::Fault;
use crate::{Model, LOG_CATEGORIES};

impl<M: Model> Instance<M> {
    pub fn set_debug_logging(
        &mut self,
        on: bool,
        categories: &[Option<&str>],
    ) -> Result<(), Fault> {
        self.require(Func::SetDebugLogging)?;
        let mut bits = 0u8;
        for c in categories {
            let name = c.ok_or_else(|| refused("a category name is NULL".into()))?;
            let i = LOG_CATEGORIES.iter().position(|(n, _)| *n == name).ok_or_else(|| {
                let known: Vec<&str> = LOG_CATEGORIES.iter().map(|c| c.0).collect();
                refused(format!("unknown log category {name:?}; known: {}", known.join(", ")))
            })?;
            bits |= 1 << i;
        }
        if categories.is_empty() {
            bits = ALL_CATEGORIES;
        }
        if on {
            self.categories |= bits;
        } else {
            self.categories &= !bits;
        }
        Ok(())
    }

    /// fmi2SetupExperiment (section 2.1.6): a defined tolerance is what [`Model::step`]
    /// works to, instead of the default experiment's.
    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<(), Fault> {
        self.require(Func::SetupExperiment)?;
        self.experiment(tolerance, start, stop)
    }

    /// The experiment's tolerance, start and stop (fmi2SetupExperiment; the arguments of
    /// fmi3EnterInitializationMode).
    fn experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<(), Fault> {
        if let Some(tol) = tolerance {
            if !(tol.is_finite() && tol > 0.0) {
                return Err(refused(format!("tolerance = {tol} must be finite and > 0")));
            }
        }
        if !start.is_finite() {
            return Err(refused(format!("startTime = {start} must be finite")));
        }
        if let Some(stop) = stop {
            if stop.is_nan() || stop < start {
                return Err(refused(format!(
                    "stopTime = {stop} must not be before startTime = {start}"
                )));
            }
        }
        self.fmu.time = start;
        self.fmu.start_time = start;
        self.fmu.stop_time = stop;
        self.fmu.tolerance = tolerance;
        Ok(())
    }

    /// fmi3EnterInitializationMode (FMI 3.0 section 2.3.2): the experiment, then
    /// Initialization Mode.
    pub fn enter_initialization_mode_with(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<(), Fault> {
        self.require(Func::EnterInitializationMode)?;
        self.experiment(tolerance, start, stop)?;
        self.enter_initialization_mode()
    }

    pub fn enter_initialization_mode(&mut self) -> Result<(), Fault> {
        self.require(Func::EnterInitializationMode)?;
        self.fmu.state = State::InitializationMode;
        self.event(|| format!("initialization mode at t = {}", self.fmu.time));
        Ok(())
    }

    pub fn exit_initialization_mode(&mut self) -> Result<(), Fault> {
        self.require(Func::ExitInitializationMode)?;
        self.fmu.dirty = true;
        self.refresh()?;
        self.fmu.state = match self.fmu.interface {
            Interface::CoSimulation if self.event_mode_used => State::EventMode,
            Interface::CoSimulation => State::StepComplete,
            Interface::ModelExchange => State::EventMode,
        };
        self.fmu.initialized = true;
        self.event(|| "initialization done".into());
        self.warn(Func::ExitInitializationMode)
    }

    /// The model's warnings ([`Model::take_warnings`]): each logged but the last, which is
    /// the call's fmi2Warning.
    fn warn(&mut self, func: Func) -> Result<(), Fault> {
        let mut warnings = self.fmu.model.take_warnings();
        let Some(last) = warnings.pop() else { return Ok(()) };
        for w in &warnings {
            self.warning(func, w);
        }
        Err(Fault::Warning(last))
    }

    pub fn terminate(&mut self) -> Result<(), Fault> {
        self.require(Func::Terminate)?;
        self.fmu.state = State::Terminated;
        self.event(|| format!("terminated at t = {}", self.fmu.time));
        Ok(())
    }

    /// fmi2Reset: every start value again, back to the instantiated state.
    pub fn reset(&mut self) -> Result<(), Fault> {
        self.require(Func::Reset)?;
        self.fmu = FmuState::fresh(self.fmu.interface, self.fmu.standard);
        self.give_resources();
        self.event(|| "reset to start values".into());
        Ok(())
    }
}
