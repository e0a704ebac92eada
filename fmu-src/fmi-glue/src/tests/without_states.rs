//! A model without continuous states: fmi2Instantiate for Model Exchange refuses it.

use super::*;
use crate::fixtures::Constant;

/// A model without continuous states offers Co-Simulation only (its description has no
/// `<ModelExchange>`, `fmi-describe`'s tests): fmi2Instantiate for Model Exchange refuses it.
#[test]
fn a_model_without_states_is_refused_for_model_exchange() {
    let guid = Some(crate::token::token::<Constant>());
    let me = Instance::<Constant>::new(Box::new(Silent), 0, guid, false);
    assert!(me.err().unwrap().1.contains("offers Co-Simulation only"));
    assert!(Instance::<Constant>::new(Box::new(Silent), 1, guid, false).is_ok());
}
