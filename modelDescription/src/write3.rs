//! Writes the FMI 3.0 `modelDescription.xml` (FMI 3.0.2, section 2.4) from the same
//! [`ModelDescription`] as the FMI 2.0 one: the same variables, names and value references,
//! typed elements (`Float64`, `Int32`, `Boolean`), the independent variable `time` after the
//! model's variables, display units derived from the units, and a `<ModelStructure>` of
//! value references.

use quick_xml::Writer;
use std::io;

use crate::write::{
    empty, flags, interface_attributes, real, type_attributes, variable_attributes,
};
use crate::{Causality, Fmi, ModelDescription, ScalarVariable, Type, Unit};

/// The value reference of the independent variable `time` (section 2.4.7.4): the first
/// after the model's.
pub fn time_value_reference(md: &ModelDescription) -> u32 {
    md.variables.len() as u32
}

pub(crate) const TIME_DESCRIPTION: &str = "Simulation time";

/// The unit of `time`: seconds when the description defines them.
pub(crate) fn time_unit(md: &ModelDescription) -> Option<&'static str> {
    md.units.iter().any(|u| u.name == "s").then_some("s")
}

impl Unit {
    /// Display units (section 2.4.3): an angle, or an angle per power of a second, also
    /// in degrees (factor 180/pi).
    pub fn display_units(&self) -> Vec<(String, f64)> {
        let b = &self.base;
        if b.rad == 1 && b.kg == 0 && b.m == 0 && self.name.starts_with("rad") {
            vec![(self.name.replacen("rad", "deg", 1), 180.0 / std::f64::consts::PI)]
        } else {
            vec![]
        }
    }
}

fn write_variable(
    w: &mut Writer<Vec<u8>>,
    md: &ModelDescription,
    v: &ScalarVariable,
) -> io::Result<()> {
    let tag = v.ty.name_in(Fmi::V3);
    let state = v.derivative.map(|d| md.variables[d - 1].value_reference.to_string());
    let mut attributes = variable_attributes(v);
    attributes.extend(type_attributes(v, state));
    // a String's start is a child element (section 2.4.7.5: <Start value=".."/>)
    let Some(at) = attributes.iter().position(|(k, _)| *k == "start") else {
        return empty(w, tag, &attributes);
    };
    if !matches!(v.ty, Type::String { .. }) {
        return empty(w, tag, &attributes);
    }
    let (_, start) = attributes.remove(at);
    let mut el = w.create_element(tag);
    for (k, val) in &attributes {
        el = el.with_attribute((*k, val.as_str()));
    }
    el.write_inner_content(|w| empty(w, "Start", &vec![("value", start)]))?;
    Ok(())
}

/// Elements `tag` of `<ModelStructure>` (section 2.4.8), one per value reference, with the
/// `dependencies` (value references) and `dependenciesKind` of an unknown when `known`
/// says whether the list is the initial one (event indicators have none).
fn references(
    w: &mut Writer<Vec<u8>>,
    md: &ModelDescription,
    tag: &str,
    refs: &[u32],
    initial: Option<bool>,
) -> io::Result<()> {
    for &vr in refs {
        let mut attributes = vec![("valueReference", vr.to_string())];
        if let Some((deps, initial)) =
            initial.and_then(|initial| md.dependencies.of(vr, initial).map(|d| (d, initial)))
        {
            // after Initialization Mode a fixed parameter is no known: it cannot change
            // (FMI 3.0.2 section 2.2.11, "which can be changed by the importer")
            let listed = |d: &&crate::Dependency| {
                let v = &md.variables[d.known as usize];
                initial
                    || !(v.causality == Causality::Parameter
                        && v.variability == crate::Variability::Fixed)
            };
            let deps: Vec<_> = deps.iter().filter(listed).collect();
            let known = deps.iter().map(|d| d.known.to_string()).collect::<Vec<_>>();
            attributes.push(("dependencies", known.join(" ")));
            if !deps.is_empty() {
                let kinds = deps.iter().map(|d| d.kind.xml_name()).collect::<Vec<_>>();
                attributes.push(("dependenciesKind", kinds.join(" ")));
            }
        }
        let attributes: Vec<(&str, &str)> =
            attributes.iter().map(|(k, v)| (*k, v.as_str())).collect();
        w.create_element(tag).with_attributes(attributes).write_empty()?;
    }
    Ok(())
}

/// The FMI 3.0 model description as XML text.
pub fn to_xml3(md: &ModelDescription) -> String {
    crate::write::document(md, write_all)
}

fn write_all(w: &mut Writer<Vec<u8>>, md: &ModelDescription) -> io::Result<()> {
    let caps = &md.capabilities;
    let vr_of = |indices: Vec<usize>| -> Vec<u32> {
        indices.iter().map(|i| md.variables[i - 1].value_reference).collect()
    };
    w.create_element("fmiModelDescription")
        .with_attribute(("fmiVersion", "3.0"))
        .with_attribute(("modelName", md.model_name))
        .with_attribute(("instantiationToken", md.guid))
        .with_attribute(("description", md.description))
        .with_attribute(("author", md.author))
        .with_attribute(("version", md.version))
        .with_attribute(("generationTool", md.generation_tool))
        .with_attribute(("variableNamingConvention", "flat"))
        .write_inner_content(|w| {
            // flags both interfaces have (FMI 3.0 sections 3.4 and 4.4)
            let common = |once, get_set, serialize, directional| {
                [
                    ("canBeInstantiatedOnlyOncePerProcess", once),
                    ("canGetAndSetFMUState", get_set),
                    ("canSerializeFMUState", serialize),
                    ("providesDirectionalDerivatives", directional),
                    ("providesAdjointDerivatives", directional),
                    ("providesPerElementDependencies", false),
                ]
            };
            if let Some(me) = &md.model_exchange {
                let mut list = common(
                    me.can_be_instantiated_only_once_per_process,
                    me.can_get_and_set_fmu_state,
                    me.can_serialize_fmu_state,
                    me.provides_directional_derivative,
                )
                .to_vec();
                list.push((
                    "needsCompletedIntegratorStep",
                    !me.completed_integrator_step_not_needed,
                ));
                list.push(("providesEvaluateDiscreteStates", false));
                empty(w, "ModelExchange", &interface_attributes(md, &list))?;
            }
            let mut list = common(
                caps.can_be_instantiated_only_once_per_process,
                caps.can_get_and_set_fmu_state,
                caps.can_serialize_fmu_state,
                caps.provides_directional_derivative,
            )
            .to_vec();
            list.push((
                "canHandleVariableCommunicationStepSize",
                caps.can_handle_variable_communication_step_size,
            ));
            let mut cs = interface_attributes(md, &list);
            cs.push(("maxOutputDerivativeOrder", caps.max_output_derivative_order.to_string()));
            cs.extend(flags(&[
                ("providesIntermediateUpdate", false),
                ("mightReturnEarlyFromDoStep", true),
                ("canReturnEarlyAfterIntermediateUpdate", false),
                ("hasEventMode", true),
                ("providesEvaluateDiscreteStates", false),
            ]));
            empty(w, "CoSimulation", &cs)?;
            w.create_element("UnitDefinitions").write_inner_content(|w| {
                for u in &md.units {
                    w.create_element("Unit").with_attribute(("name", u.name)).write_inner_content(
                        |w| {
                            crate::write::base_unit(w, u)?;
                            for (name, factor) in u.display_units() {
                                w.create_element("DisplayUnit")
                                    .with_attribute(("name", name.as_str()))
                                    .with_attribute(("factor", real(factor).as_str()))
                                    .write_empty()?;
                            }
                            Ok(())
                        },
                    )?;
                }
                Ok(())
            })?;
            crate::write::log_categories(w, md)?;
            crate::write::default_experiment(w, md)?;
            w.create_element("ModelVariables").write_inner_content(|w| {
                let vr = time_value_reference(md).to_string();
                let time = w
                    .create_element("Float64")
                    .with_attribute(("name", "time"))
                    .with_attribute(("valueReference", vr.as_str()))
                    .with_attribute(("description", TIME_DESCRIPTION))
                    .with_attribute(("causality", "independent"))
                    .with_attribute(("variability", "continuous"));
                let time = match time_unit(md) {
                    Some(unit) => time.with_attribute(("unit", unit)),
                    None => time,
                };
                time.write_empty()?;
                for v in &md.variables {
                    write_variable(w, md, v)?;
                }
                Ok(())
            })?;
            w.create_element("ModelStructure").write_inner_content(|w| {
                references(w, md, "Output", &vr_of(md.output_indices()), Some(false))?;
                if md.model_exchange.is_some() {
                    let derivatives = vr_of(md.derivative_indices());
                    references(w, md, "ContinuousStateDerivative", &derivatives, Some(false))?;
                }
                let initial = vr_of(md.initial_unknown_indices());
                references(w, md, "InitialUnknown", &initial, Some(true))?;
                if md.model_exchange.is_some() {
                    references(w, md, "EventIndicator", &md.event_indicators, None)?;
                }
                Ok(())
            })?;
            Ok(())
        })?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use crate::{BaseUnit, Unit};

    #[test]
    fn angles_and_angular_rates_are_also_shown_in_degrees() {
        let rate = Unit { name: "rad/s", base: BaseUnit { s: -1, rad: 1, ..Default::default() } };
        let [(name, factor)] = &rate.display_units()[..] else { panic!("one display unit") };
        assert_eq!(name, "deg/s");
        assert!((factor * std::f64::consts::PI - 180.0).abs() < 1e-12);
        let length = Unit { name: "m", base: BaseUnit { m: 1, ..Default::default() } };
        assert!(length.display_units().is_empty());
    }
}
