//! Writes `modelDescription.xml` (FMI 2.0, section 2.2) with quick-xml.

use quick_xml::events::{BytesDecl, Event};
use quick_xml::Writer;
use std::io;

use crate::{Causality, Initial, ModelDescription, ScalarVariable, Type, Unit, Variability};

pub(crate) fn flag(b: bool) -> &'static str {
    if b {
        "true"
    } else {
        "false"
    }
}

/// Shortest text that reads back to the same f64.
pub(crate) fn real(x: f64) -> String {
    format!("{x:?}")
}

pub(crate) fn causality(c: Causality) -> &'static str {
    match c {
        Causality::Parameter => "parameter",
        Causality::CalculatedParameter => "calculatedParameter",
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Local => "local",
    }
}

pub(crate) fn variability(v: Variability) -> &'static str {
    match v {
        Variability::Constant => "constant",
        Variability::Fixed => "fixed",
        Variability::Tunable => "tunable",
        Variability::Discrete => "discrete",
        Variability::Continuous => "continuous",
    }
}

pub(crate) fn initial(i: Initial) -> &'static str {
    match i {
        Initial::Exact => "exact",
        Initial::Approx => "approx",
        Initial::Calculated => "calculated",
    }
}

fn write_variable(w: &mut Writer<Vec<u8>>, v: &ScalarVariable) -> io::Result<()> {
    let vr = v.value_reference.to_string();
    let mut el = w
        .create_element("ScalarVariable")
        .with_attribute(("name", v.name))
        .with_attribute(("valueReference", vr.as_str()))
        .with_attribute(("description", v.description))
        .with_attribute(("causality", causality(v.causality)))
        .with_attribute(("variability", variability(v.variability)));
    if let Some(i) = v.initial {
        el = el.with_attribute(("initial", initial(i)));
    }
    el.write_inner_content(|w| {
        let mut t = w.create_element(v.ty.xml_name());
        let text: Vec<(&str, String)> = match v.ty {
            Type::Real { unit, start } => unit
                .map(|u| ("unit", u.to_string()))
                .into_iter()
                .chain(start.map(|s| ("start", real(s))))
                .chain(v.derivative.map(|d| ("derivative", d.to_string())))
                .collect(),
            Type::Integer { start, min, max } => min
                .map(|m| ("min", m.to_string()))
                .into_iter()
                .chain(max.map(|m| ("max", m.to_string())))
                .chain(start.map(|s| ("start", s.to_string())))
                .collect(),
            Type::Boolean { start } => {
                start.map(|s| ("start", s.to_string())).into_iter().collect()
            }
        };
        for (k, val) in &text {
            t = t.with_attribute((*k, val.as_str()));
        }
        t.write_empty()?;
        Ok(())
    })?;
    Ok(())
}

fn index_list(w: &mut Writer<Vec<u8>>, tag: &str, indices: &[usize]) -> io::Result<()> {
    if indices.is_empty() {
        return Ok(());
    }
    w.create_element(tag).write_inner_content(|w| {
        for i in indices {
            w.create_element("Unknown")
                .with_attribute(("index", i.to_string().as_str()))
                .write_empty()?;
        }
        Ok(())
    })?;
    Ok(())
}

/// The model description as XML text.
pub fn to_xml(md: &ModelDescription) -> String {
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    write_all(&mut w, md).expect("writing to a Vec cannot fail");
    let mut xml = String::from_utf8(w.into_inner()).expect("quick-xml writes UTF-8");
    xml.push('\n');
    xml
}

fn write_all(w: &mut Writer<Vec<u8>>, md: &ModelDescription) -> io::Result<()> {
    w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))?;
    let caps = &md.capabilities;
    let max_order = caps.max_output_derivative_order.to_string();
    let event_indicators = md.number_of_event_indicators().to_string();
    w.create_element("fmiModelDescription")
        .with_attribute(("fmiVersion", "2.0"))
        .with_attribute(("modelName", md.model_name))
        .with_attribute(("guid", md.guid))
        .with_attribute(("description", md.description))
        .with_attribute(("author", md.author))
        .with_attribute(("version", md.version))
        .with_attribute(("generationTool", md.generation_tool))
        .with_attribute(("variableNamingConvention", "flat"))
        .with_attribute(("numberOfEventIndicators", event_indicators.as_str()))
        .write_inner_content(|w| {
            if let Some(me) = &md.model_exchange {
                w.create_element("ModelExchange")
                    .with_attribute(("modelIdentifier", md.model_identifier))
                    .with_attribute(("needsExecutionTool", "false"))
                    .with_attribute((
                        "completedIntegratorStepNotNeeded",
                        flag(me.completed_integrator_step_not_needed),
                    ))
                    .with_attribute((
                        "canBeInstantiatedOnlyOncePerProcess",
                        flag(me.can_be_instantiated_only_once_per_process),
                    ))
                    .with_attribute((
                        "canNotUseMemoryManagementFunctions",
                        flag(me.can_not_use_memory_management_functions),
                    ))
                    .with_attribute(("canGetAndSetFMUstate", flag(me.can_get_and_set_fmu_state)))
                    .with_attribute(("canSerializeFMUstate", flag(me.can_serialize_fmu_state)))
                    .with_attribute((
                        "providesDirectionalDerivative",
                        flag(me.provides_directional_derivative),
                    ))
                    .write_empty()?;
            }
            w.create_element("CoSimulation")
                .with_attribute(("modelIdentifier", md.model_identifier))
                .with_attribute(("needsExecutionTool", "false"))
                .with_attribute((
                    "canHandleVariableCommunicationStepSize",
                    flag(caps.can_handle_variable_communication_step_size),
                ))
                .with_attribute(("canInterpolateInputs", flag(caps.can_interpolate_inputs)))
                .with_attribute(("maxOutputDerivativeOrder", max_order.as_str()))
                .with_attribute(("canRunAsynchronuously", flag(caps.can_run_asynchronuously)))
                .with_attribute((
                    "canBeInstantiatedOnlyOncePerProcess",
                    flag(caps.can_be_instantiated_only_once_per_process),
                ))
                .with_attribute((
                    "canNotUseMemoryManagementFunctions",
                    flag(caps.can_not_use_memory_management_functions),
                ))
                .with_attribute(("canGetAndSetFMUstate", flag(caps.can_get_and_set_fmu_state)))
                .with_attribute(("canSerializeFMUstate", flag(caps.can_serialize_fmu_state)))
                .with_attribute((
                    "providesDirectionalDerivative",
                    flag(caps.provides_directional_derivative),
                ))
                .write_empty()?;
            w.create_element("UnitDefinitions").write_inner_content(|w| {
                for u in &md.units {
                    w.create_element("Unit")
                        .with_attribute(("name", u.name))
                        .write_inner_content(|w| base_unit(w, u))?;
                }
                Ok(())
            })?;
            log_categories(w, md)?;
            default_experiment(w, md)?;
            w.create_element("ModelVariables").write_inner_content(|w| {
                for v in &md.variables {
                    write_variable(w, v)?;
                }
                Ok(())
            })?;
            w.create_element("ModelStructure").write_inner_content(|w| {
                index_list(w, "Outputs", &md.output_indices())?;
                index_list(w, "Derivatives", &md.derivative_indices())?;
                index_list(w, "InitialUnknowns", &md.initial_unknown_indices())?;
                Ok(())
            })?;
            Ok(())
        })?;
    Ok(())
}

/// `<BaseUnit>` with the unit's nonzero exponents (FMI 2.0 section 2.2.2, FMI 3.0 2.4.3).
pub(crate) fn base_unit(w: &mut Writer<Vec<u8>>, u: &Unit) -> io::Result<()> {
    let mut b = w.create_element("BaseUnit");
    let exps = [("kg", u.base.kg), ("m", u.base.m), ("s", u.base.s), ("rad", u.base.rad)];
    let text: Vec<(&str, String)> =
        exps.into_iter().filter(|(_, e)| *e != 0).map(|(k, e)| (k, e.to_string())).collect();
    for (k, e) in &text {
        b = b.with_attribute((*k, e.as_str()));
    }
    b.write_empty()?;
    Ok(())
}

pub(crate) fn log_categories(w: &mut Writer<Vec<u8>>, md: &ModelDescription) -> io::Result<()> {
    w.create_element("LogCategories").write_inner_content(|w| {
        for (name, desc) in &md.log_categories {
            w.create_element("Category")
                .with_attribute(("name", *name))
                .with_attribute(("description", *desc))
                .write_empty()?;
        }
        Ok(())
    })?;
    Ok(())
}

pub(crate) fn default_experiment(w: &mut Writer<Vec<u8>>, md: &ModelDescription) -> io::Result<()> {
    let de = &md.default_experiment;
    w.create_element("DefaultExperiment")
        .with_attribute(("startTime", real(de.start_time).as_str()))
        .with_attribute(("stopTime", real(de.stop_time).as_str()))
        .with_attribute(("tolerance", real(de.tolerance).as_str()))
        .with_attribute(("stepSize", real(de.step_size).as_str()))
        .write_empty()?;
    Ok(())
}
