//! The build side of the FMI glue: the model description of a [`Model`] (FMI 2.0.5 section
//! 2.2, FMI 3.0.2 section 2.4), written from its table and [`fmi_glue::ModelInfo`], with the
//! dependencies of `<ModelStructure>` found by running its equations ([`structure`]).
//! build-fmu writes the XML from it; no FMU links it, so that their libraries carry
//! neither.

use fmi_glue::Model;
use model_description::{CoSimulationCapabilities, ModelDescription, ModelExchangeCapabilities};

pub mod structure;
#[cfg(test)]
mod tests;

/// The `<ModelExchange>` flags of a model (section 3.3.1): those it shares with its
/// Co-Simulation flags, and whether it needs fmi2CompletedIntegratorStep
/// ([`Model::NEEDS_COMPLETED_INTEGRATOR_STEP`]).
pub const fn model_exchange_capabilities(
    cs: &CoSimulationCapabilities,
    needs_completed_integrator_step: bool,
) -> ModelExchangeCapabilities {
    ModelExchangeCapabilities {
        completed_integrator_step_not_needed: !needs_completed_integrator_step,
        can_be_instantiated_only_once_per_process: cs.can_be_instantiated_only_once_per_process,
        can_not_use_memory_management_functions: cs.can_not_use_memory_management_functions,
        can_get_and_set_fmu_state: cs.can_get_and_set_fmu_state,
        can_serialize_fmu_state: cs.can_serialize_fmu_state,
        provides_directional_derivative: cs.provides_directional_derivative,
    }
}

/// The model description of `M`, ready for [`model_description::to_xml`]. It offers Model
/// Exchange when the model has continuous states (derivative variables). Its dependencies
/// come from running the model ([`structure`]), its files looked up in `resources`.
pub fn description<M: Model>(resources: Option<&std::path::Path>) -> ModelDescription {
    let mut md = bare_description::<M>();
    md.dependencies = structure::dependencies::<M>(&md, resources);
    md
}

fn bare_description<M: Model>() -> ModelDescription {
    let info = &M::INFO;
    ModelDescription {
        model_name: info.model_name,
        model_identifier: info.model_identifier,
        guid: fmi_glue::token::token::<M>(),
        description: info.description,
        author: info.author,
        version: info.version,
        generation_tool: info.generation_tool,
        capabilities: info.capabilities,
        model_exchange: (!fmi_glue::variables::states_and_derivatives(M::VARIABLES).is_empty())
            .then_some(model_exchange_capabilities(
                &info.capabilities,
                M::NEEDS_COMPLETED_INTEGRATOR_STEP,
            )),
        event_indicators: fmi_glue::variables::event_indicators(M::VARIABLES),
        units: fmi_glue::variables::units_used(info.units, M::VARIABLES),
        log_categories: fmi_glue::LOG_CATEGORIES.to_vec(),
        default_experiment: info.default_experiment,
        variables: M::VARIABLES
            .iter()
            .enumerate()
            .map(|(i, v)| v.scalar_variable(i as u32, M::VARIABLES))
            .collect(),
        dependencies: Default::default(),
    }
}
