//! FMU states: get, set, free, serialize and deserialize (FMI 2.0 section 2.1.8; FMI 3.0
//! section 2.2.6.4). The states live in the instance's [`StateStore`](crate::state_store).

use super::{refused, FmuState, Instance};
use crate::state::{Func, Interface, State};
use crate::state_store::Handle;
use crate::status::Fault;
use crate::Model;

impl<M: Model> Instance<M> {
    /// How many FMU states this instance holds (handed out and not freed).
    pub fn saved_states(&self) -> usize {
        self.states.len()
    }

    /// Stores `state` in the state `into` names (a live state of this instance), or under a
    /// new handle (section 2.1.8: a non-NULL *FMUstate is overwritten).
    fn keep(&mut self, state: FmuState<M>, into: Option<Handle>) -> Result<Handle, Fault> {
        match into {
            Some(h) => {
                *self.states.get_mut(h).map_err(refused)? = state;
                Ok(h)
            }
            None => self.states.insert(state).map_err(refused),
        }
    }

    /// fmi2GetFMUstate: a copy of everything but the logger.
    pub fn get_fmu_state(&mut self, into: Option<Handle>) -> Result<Handle, Fault> {
        self.require(Func::GetFMUstate)?;
        let handle = self.keep(self.fmu.clone(), into)?;
        self.event(|| format!("FMU state saved at t = {}", self.fmu.time));
        Ok(handle)
    }

    /// fmi2SetFMUstate: also leaves the error state (section 2.1.3).
    pub fn set_fmu_state(&mut self, handle: Handle) -> Result<(), Fault> {
        self.require(Func::SetFMUstate)?;
        let saved = self.states.get(handle).map_err(refused)?;
        if saved.interface != self.fmu.interface {
            return Err(refused(format!(
                "the FMU state was taken from a {:?} instance, this one is {:?}",
                saved.interface, self.fmu.interface
            )));
        }
        if saved.standard != self.fmu.standard {
            return Err(refused(format!(
                "the FMU state was taken through {:?}, this instance is {:?}",
                saved.standard, self.fmu.standard
            )));
        }
        // FMI 3.0 section 4.2.1: Co-Simulation has an Event Mode only with eventModeUsed
        let co_simulation = self.fmu.interface == Interface::CoSimulation;
        if saved.state == State::EventMode && co_simulation && !self.event_mode_used {
            return Err(refused(
                "the FMU state was taken in Event Mode, which this instance never enters \
                 (eventModeUsed was false at instantiation)"
                    .into(),
            ));
        }
        self.fmu = saved.clone();
        self.give_resources();
        self.event(|| format!("FMU state restored to t = {}", self.fmu.time));
        Ok(())
    }

    /// fmi2FreeFMUstate.
    pub fn free_fmu_state(&mut self, handle: Handle) -> Result<(), Fault> {
        self.require(Func::FreeFMUstate)?;
        self.states.remove(handle).map(drop).map_err(refused)
    }

    /// fmi2SerializedFMUstateSize.
    pub fn serialized_size(&self, handle: Handle) -> Result<usize, Fault> {
        self.require(Func::SerializedFMUstateSize)?;
        Ok(self.states.get(handle).map_err(refused)?.to_bytes().len())
    }

    /// fmi2SerializeFMUstate into a buffer of at least the serialized size.
    pub fn serialize(&self, handle: Handle, out: &mut [u8]) -> Result<(), Fault> {
        self.require(Func::SerializeFMUstate)?;
        let bytes = self.states.get(handle).map_err(refused)?.to_bytes();
        if out.len() < bytes.len() {
            let msg = format!("buffer of {} bytes, the state needs {}", out.len(), bytes.len());
            return Err(refused(msg));
        }
        out[..bytes.len()].copy_from_slice(&bytes);
        Ok(())
    }

    /// fmi2DeSerializeFMUstate: refuses truncated, corrupted, foreign or invalid buffers
    /// (the values obey the rules of fmi2SetReal and initialization, see
    /// [`FmuState::from_bytes`]).
    pub fn deserialize(&mut self, bytes: &[u8], into: Option<Handle>) -> Result<Handle, Fault> {
        self.require(Func::DeSerializeFMUstate)?;
        let state = FmuState::from_bytes(bytes, self.resources.as_deref()).map_err(refused)?;
        if state.standard != self.fmu.standard {
            return Err(refused(format!(
                "the state was serialized through {:?}, this instance is {:?}",
                state.standard, self.fmu.standard
            )));
        }
        self.keep(state, into)
    }
}
