//! Model Exchange (FMI 2.0 section 3.2; FMI 3.0 section 3.2): event and continuous-time
//! modes, time, continuous states, derivatives and event indicators; fmi3EnterEventMode of
//! Co-Simulation too.

use super::{refused, Instance};
use crate::state::{Func, Interface, State};
use crate::status::Fault;
use crate::values::ValueStore;
use crate::Model;

/// fmi2EventInfo (section 3.2.2), as returned by fmi2NewDiscreteStates.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EventInfo {
    pub new_discrete_states_needed: bool,
    pub terminate_simulation: bool,
    pub nominals_of_continuous_states_changed: bool,
    pub values_of_continuous_states_changed: bool,
    pub next_event_time: Option<f64>,
}

impl<M: Model> Instance<M> {
    /// fmi2EnterEventMode and fmi3EnterEventMode (FMI 3.0 Co-Simulation: only with
    /// eventModeUsed, section 4.2.1).
    pub fn enter_event_mode(&mut self) -> Result<(), Fault> {
        self.require(Func::EnterEventMode)?;
        if self.fmu.interface == Interface::CoSimulation && !self.event_mode_used {
            return Err(refused("eventModeUsed was false at instantiation".into()));
        }
        self.fmu.state = State::EventMode;
        Ok(())
    }

    /// fmi3GetNumberOfContinuousStates (FMI 3.0 section 2.3.2).
    pub fn number_of_continuous_states(&self) -> Result<usize, Fault> {
        self.require(Func::GetNumberOfContinuousStates)?;
        Ok(self.derivatives.len())
    }

    /// fmi3GetNumberOfEventIndicators (FMI 3.0 section 2.3.2).
    pub fn number_of_event_indicators(&self) -> Result<usize, Fault> {
        self.require(Func::GetNumberOfEventIndicators)?;
        Ok(self.indicators.len())
    }

    /// fmi2NewDiscreteStates: this glue's models have no discrete states. An event is an
    /// indicator that reached 0 at the edge of the model's domain, where the simulation
    /// ends (terminateSimulation, with a warning naming the indicator), or a switch
    /// indicator's sign change, a joint the solver restarts at.
    pub fn new_discrete_states(&mut self, info: &mut EventInfo) -> Result<(), Fault> {
        self.require(Func::NewDiscreteStates)?;
        self.refresh()?;
        *info = EventInfo::default();
        let values = self.fmu.values.reals();
        let ended = self.edges.iter().find(|vr| values[**vr as usize] <= 0.0);
        if let Some(vr) = ended {
            let v = &M::VARIABLES[*vr as usize];
            let z = values[*vr as usize];
            info.terminate_simulation = true;
            self.fmu.wants_to_terminate = true;
            return Err(Fault::Warning(format!(
                "terminateSimulation at t = {}: {} = {z:.3e} <= 0 ({})",
                self.fmu.time, v.name, v.description
            )));
        }
        self.fmu.model.accept(&self.fmu.values);
        self.fmu.dirty = true;
        Ok(())
    }

    /// fmi3EvaluateDiscreteStates (FMI 3.0.2 section 2.3.5): with
    /// `providesEvaluateDiscreteStates` false, the function is ignored: fmi3OK, nothing
    /// changes (this glue's models have no discrete states to evaluate).
    pub fn evaluate_discrete_states(&mut self) -> Result<(), Fault> {
        self.require(Func::EvaluateDiscreteStates)
    }

    /// fmi2EnterContinuousTimeMode.
    pub fn enter_continuous_time_mode(&mut self) -> Result<(), Fault> {
        self.require(Func::EnterContinuousTimeMode)?;
        self.fmu.state = State::ContinuousTimeMode;
        Ok(())
    }

    /// fmi2CompletedIntegratorStep: the model accepts the state; no step events, no
    /// request to terminate.
    pub fn completed_integrator_step(&mut self) -> Result<(bool, bool), Fault> {
        self.require(Func::CompletedIntegratorStep)?;
        if M::NEEDS_COMPLETED_INTEGRATOR_STEP {
            self.refresh()?;
            self.fmu.model.accept(&self.fmu.values);
            self.fmu.dirty = true;
        }
        Ok((false, false))
    }

    /// fmi2SetTime, fmi3SetTime. The models are autonomous: time is kept for the messages
    /// and the FMU state. Past a defined stop time the FMU refuses to compute (FMI 2.0.5
    /// section 2.1.6, FMI 3.0.2 section 2.3.2), beyond a solver's look-ahead
    /// ([`look_ahead`]).
    pub fn set_time(&mut self, t: f64) -> Result<(), Fault> {
        self.require(Func::SetTime)?;
        if !t.is_finite() {
            return Err(refused(format!("time = {t} must be finite")));
        }
        if let Some(stop) = self.fmu.stop_time {
            let ahead = look_ahead(self.fmu.start_time, stop);
            if t > stop + ahead {
                return Err(refused(format!(
                    "time = {t} is past the stop time {stop} of the experiment by more than a \
                     solver's look-ahead ({ahead:e} s): the FMU computes nothing past the stop \
                     time; the time stays {}",
                    self.fmu.time
                )));
            }
        }
        self.fmu.time = t;
        Ok(())
    }

    fn check_nx(&self, n: usize) -> Result<(), Fault> {
        let nx = self.derivatives.len();
        if n == nx {
            Ok(())
        } else {
            Err(refused(format!("nx = {n}, this FMU has {nx} continuous states")))
        }
    }

    /// fmi2SetContinuousStates: all finite and exactly nx of them, else nothing changes.
    /// The model's memory beyond the state vector is kept.
    pub fn set_continuous_states(&mut self, x: &[f64]) -> Result<(), Fault> {
        self.require(Func::SetContinuousStates)?;
        self.check_nx(x.len())?;
        if let Some(k) = x.iter().position(|v| !v.is_finite()) {
            return Err(refused(format!("x[{k}] = {} is not a finite number", x[k])));
        }
        self.fmu.model.set_continuous_state(x).map_err(refused)?;
        self.fmu.dirty = true;
        Ok(())
    }

    /// fmi2GetContinuousStates: the first nx values of the model's state.
    pub fn get_continuous_states(&mut self, x: &mut [f64]) -> Result<(), Fault> {
        self.require(Func::GetContinuousStates)?;
        self.check_nx(x.len())?;
        self.refresh()?;
        let state = self.fmu.model.continuous_state();
        let head = state.get(..x.len()).ok_or_else(|| {
            Fault::Fatal(format!("the model has {} state values, fewer than nx", state.len()))
        })?;
        x.copy_from_slice(head);
        Ok(())
    }

    /// fmi2GetDerivatives: the derivative variables, in state order.
    pub fn get_derivatives(&mut self, dx: &mut [f64]) -> Result<(), Fault> {
        self.require(Func::GetDerivatives)?;
        self.check_nx(dx.len())?;
        self.refresh()?;
        let values = self.fmu.values.reals();
        for (out, vr) in dx.iter_mut().zip(&self.derivatives) {
            *out = values[*vr as usize];
        }
        Ok(())
    }

    /// fmi2GetEventIndicators.
    pub fn get_event_indicators(&mut self, z: &mut [f64]) -> Result<(), Fault> {
        self.require(Func::GetEventIndicators)?;
        let nz = self.indicators.len();
        if z.len() != nz {
            return Err(refused(format!("ni = {}, this FMU has {nz} event indicators", z.len())));
        }
        self.refresh()?;
        let values = self.fmu.values.reals();
        for (out, vr) in z.iter_mut().zip(&self.indicators) {
            *out = values[*vr as usize];
        }
        Ok(())
    }

    /// fmi2GetNominalsOfContinuousStates: 1.0 each (section 3.2.2: "1.0 when unknown").
    pub fn get_nominals(&self, nominals: &mut [f64]) -> Result<(), Fault> {
        self.require(Func::GetNominalsOfContinuousStates)?;
        self.check_nx(nominals.len())?;
        nominals.fill(1.0);
        Ok(())
    }
}

/// How far past the stop time a Model Exchange solver may set time: 1/50 of the run, and the
/// rounding of the times at the end. fmpy's CVode (the importer here that gives Model
/// Exchange FMUs the stop time; fmuCheck and fmusim leave it undefined) limits its internal
/// steps to (stop - start)/50 and evaluates up to one step ahead of its output point, so its
/// last evaluations come at most that far past the stop (measured: 20.0057 for a stop of 20);
/// no result is computed there, only trial derivatives that the solver interpolates back.
pub fn look_ahead(start: f64, stop: f64) -> f64 {
    (stop - start) / 50.0 + 16.0 * f64::EPSILON * stop.abs().max(start.abs())
}
