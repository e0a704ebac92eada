//! `documentation/index.html` of an FMU (FMI 2.0, section 2.4; FMI 3.0, section 2.5): an
//! introduction written for the model, then every variable with causality, type, unit, start
//! value and meaning in the standard's terms, taken from the same description the XML is
//! written from.

use crate::write3::{time_unit, time_value_reference, TIME_DESCRIPTION};
use crate::{Causality, Fmi, ModelDescription, Type, Variability};

fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

fn row(
    name: &str,
    vr: u32,
    causality: &str,
    ty: &str,
    unit: &str,
    start: &str,
    meaning: &str,
) -> String {
    format!(
        "<tr><td><code>{}</code></td><td>{vr}</td><td>{causality}</td><td>{ty}</td>\
         <td>{}</td><td>{}</td><td>{}</td></tr>\n",
        escape(name),
        escape(unit),
        escape(start),
        escape(meaning)
    )
}

/// A number as people write it: `1e-10`, `0.01`, `20`, `2.5e6`.
pub fn number(x: f64) -> String {
    if x != 0.0 && x.is_finite() && !(1e-3..1e6).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// The page of the `fmi` FMU; `intro` is trusted HTML (the model's own text); `icon`: the FMU
/// carries `model.png`, which the page shows.
pub fn to_html(md: &ModelDescription, intro: &str, fmi: Fmi, icon: bool) -> String {
    let mut rows = String::new();
    if fmi == Fmi::V3 {
        let vr = time_value_reference(md);
        let unit = time_unit(md).unwrap_or("");
        rows += &row("time", vr, "independent", "Float64", unit, "", TIME_DESCRIPTION);
    }
    for v in &md.variables {
        let (unit, start) = match v.ty {
            Type::Real { unit, start } => {
                (unit.unwrap_or(""), start.map(number).unwrap_or_default())
            }
            Type::Integer { start, min, max } => {
                let range = match (min, max) {
                    (Some(a), Some(b)) => format!(" in [{a}, {b}]"),
                    _ => String::new(),
                };
                ("", start.map(|s| format!("{s}{range}")).unwrap_or_default())
            }
            Type::Boolean { start } => ("", start.map(|s| s.to_string()).unwrap_or_default()),
            Type::String { start } => ("", start.map(|s| format!("{s:?}")).unwrap_or_default()),
        };
        let causality = match (v.causality, v.variability) {
            (Causality::Parameter, Variability::Tunable) => "tunable parameter",
            (Causality::Parameter, _) => "parameter",
            (Causality::CalculatedParameter, _) => "calculated parameter",
            (Causality::Input, _) => "input",
            (Causality::Output, _) => "output",
            (Causality::Local, _) => "local",
        };
        let ty = v.ty.name_in(fmi);
        rows += &row(v.name, v.value_reference, causality, ty, unit, &start, v.description);
    }
    let de = &md.default_experiment;
    let (standard, token) = match fmi {
        Fmi::V2 => ("FMI 2.0", "GUID"),
        Fmi::V3 => ("FMI 3.0", "instantiation token"),
    };
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head><meta charset=\"utf-8\">\
         <title>{name}</title>\n<style>body{{font-family:sans-serif;max-width:60em;margin:2em auto;\
         line-height:1.45}}table{{border-collapse:collapse}}td,th{{border:1px solid #ccc;\
         padding:2px 6px;text-align:left;vertical-align:top}}</style></head>\n<body>\n\
         <h1>{name}</h1>\n{icon}<p><i>{description}</i></p>\n{intro}\n\
         <h2>Variables</h2>\n<table>\n<tr><th>name</th><th>value reference</th><th>causality</th>\
         <th>type</th><th>unit</th><th>default</th><th>meaning</th></tr>\n{rows}</table>\n\
         <h2>Default experiment</h2>\n<p>From {} s to {} s, communication step {} s, tolerance {}.</p>\n\
         <p>{standard} {interfaces}, model identifier <code>{id}</code>, {token} <code>{guid}</code>, \
         version {version}.</p>\n</body>\n</html>\n",
        number(de.start_time),
        number(de.stop_time),
        number(de.step_size),
        number(de.tolerance),
        icon = if icon {
            "<p><img src=\"../model.png\" alt=\"icon\" style=\"height:6em\"></p>\n"
        } else {
            ""
        },
        interfaces = match md.model_exchange {
            Some(_) => format!(
                "Co-Simulation and Model Exchange (continuous states: {}, event indicators: {})",
                md.derivative_indices().len(),
                md.number_of_event_indicators()
            ),
            None => "Co-Simulation".to_string(),
        },
        name = escape(md.model_name),
        description = escape(md.description),
        id = escape(md.model_identifier),
        guid = escape(md.guid),
        version = escape(md.version),
    )
}

#[cfg(test)]
mod tests {
    #[test]
    fn text_from_the_description_is_escaped() {
        assert_eq!(super::escape("a<b & \"c\""), "a&lt;b &amp; &quot;c&quot;");
    }
}
