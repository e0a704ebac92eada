//! The glue's own tests, on the [`Dahlquist`] fixture: one file per behaviour they prove;
//! here the helpers they share.

mod calling_sequence;
mod co_simulation;
mod derivatives;
mod exports;
mod fmi3;
mod fmu_states;
mod model_exchange;
mod without_states;

pub use crate::fixtures::{vr, Dahlquist, BUDGET, LONGEST, VARIABLES};

use crate::instance::{EventInfo, StepEnd, LAST_SUCCESSFUL_TIME};
use crate::state::{Func, Interface, State};
use crate::state_store::Handle;
use crate::status::Silent;
use crate::{Fault, Instance};

pub fn instance(interface: Interface) -> Instance<Dahlquist> {
    let guid = Some(crate::token::token::<Dahlquist>());
    Instance::new(Box::new(Silent), interface as i32, guid, false).ok().unwrap()
}

pub fn initialized(interface: Interface) -> Instance<Dahlquist> {
    let mut i = instance(interface);
    i.setup_experiment(None, 0.0, Some(1.0)).unwrap();
    i.enter_initialization_mode().unwrap();
    i.exit_initialization_mode().unwrap();
    i
}

pub fn real(i: &mut Instance<Dahlquist>, name: &str) -> f64 {
    let mut x = [0.0];
    i.get_real(&[vr(name)], &mut x).unwrap();
    x[0]
}

/// The bytes of fmi2SerializeFMUstate for `h`.
pub fn serialized(i: &Instance<Dahlquist>, h: Handle) -> Vec<u8> {
    let mut bytes = vec![0; i.serialized_size(h).unwrap()];
    i.serialize(h, &mut bytes).unwrap();
    bytes
}

pub fn instance3(interface: Interface, options: (bool, bool)) -> Instance<Dahlquist> {
    let token = Some(crate::token::token::<Dahlquist>());
    Instance::new_fmi3(Box::new(Silent), interface, token, false, options).ok().unwrap()
}

pub fn initialized3(interface: Interface, options: (bool, bool)) -> Instance<Dahlquist> {
    let mut i = instance3(interface, options);
    i.enter_initialization_mode_with(None, 0.0, Some(1000.0)).unwrap();
    i.exit_initialization_mode().unwrap();
    i
}
