//! The model description written from a table: both interfaces, no problems.

use super::*;

#[test]
fn model_description_offers_both_interfaces_and_has_no_problems() {
    let md = description::<Dahlquist>();
    let xml = model_description::to_xml(&md);
    assert_eq!(model_description::check(&xml, &md), Vec::<String>::new());
    assert!(md.model_exchange.is_some());
    assert_eq!(md.number_of_event_indicators(), 2);
    assert_eq!(md.state_indices(), [vr("x") as usize + 1]);
    assert_eq!(md.derivative_indices(), [vr("der(x)") as usize + 1]);
}

/// A model without continuous states has no `<ModelExchange>` in its description, and
/// fmi2Instantiate for Model Exchange refuses it.
#[test]
fn a_model_without_states_offers_co_simulation_only() {
    #[derive(Clone, Default)]
    struct Constant;
    impl Model for Constant {
        const INFO: ModelInfo = Dahlquist::INFO;
        const VARIABLES: &'static [Variable] = &[Variable::output("y", None, "always 0")];
        type Values = crate::Values<1>;
        fn update(&mut self, _: &mut Self::Values, _: Phase) -> Result<(), String> {
            Ok(())
        }
        fn step(&mut self, _: &mut Self::Values, _: f64, _: f64) -> Result<(), StepFailure> {
            Ok(())
        }
        fn continuous_state(&self) -> &[f64] {
            &[]
        }
        fn set_continuous_state(&mut self, _: &[f64]) -> Result<(), String> {
            Ok(())
        }
    }
    assert!(description::<Constant>().model_exchange.is_none());
    let guid = Some(crate::token::token::<Constant>());
    let me = Instance::<Constant>::new(Box::new(Silent), 0, guid, false);
    assert!(me.err().unwrap().1.contains("offers Co-Simulation only"));
    assert!(Instance::<Constant>::new(Box::new(Silent), 1, guid, false).is_ok());
}
