//! The tables the tests of the built FMUs and the book read: the calling sequence and every
//! variable.

use std::fs;
use std::path::Path;

use fmu_registry::FMUS;
use model_description::Causality;

use crate::Result;

/// The calling-sequence tables of the glue's masks: `calling-sequence.json` for the tests of
/// the built FMUs, `calling-sequence.md` for the book (`scripts/docs` includes it).
pub fn write_calling_sequence(out: &Path) -> Result<()> {
    use fmi_glue::state::{table_markdown, tables_json, Interface, Standard};
    let mut md = String::new();
    for (standard, title) in [(Standard::Fmi2, "FMI 2.0"), (Standard::Fmi3, "FMI 3.0")] {
        for (interface, name) in [
            (Interface::CoSimulation, "Co-Simulation"),
            (Interface::ModelExchange, "Model Exchange"),
        ] {
            md += &format!("### {title} {name}\n\n{}\n", table_markdown(interface, standard));
        }
    }
    for (file, text) in [("calling-sequence.json", tables_json()), ("calling-sequence.md", md)] {
        let path = out.join(file);
        fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))?;
    }
    Ok(())
}

/// `variables.md`, for the book (`scripts/docs` includes it): every shipped FMU's variables,
/// from the same descriptions the XML is written from.
pub fn write_variables(out: &Path) -> Result<()> {
    use model_description::{number, Type, Variability};
    let mut md = String::new();
    for fmu in FMUS {
        let description = (fmu.description)();
        md += &format!("### {}\n\n{}\n\n", description.model_name, description.description);
        md += "| name | causality | type | unit | default | meaning |\n|---|---|---|---|---|---|\n";
        for v in &description.variables {
            let causality = match (v.causality, v.variability) {
                (Causality::Parameter, Variability::Tunable) => "tunable parameter",
                (Causality::Parameter, _) => "parameter",
                (Causality::CalculatedParameter, _) => "calculated parameter",
                (Causality::Input, _) => "input",
                (Causality::Output, _) => "output",
                (Causality::Local, _) => "local",
            };
            let (unit, start) = match v.ty {
                Type::Real { unit, start } => (unit.unwrap_or(""), start.map(number)),
                Type::Integer { start, .. } => ("", start.map(|s| s.to_string())),
                Type::Boolean { start } => ("", start.map(|s| s.to_string())),
                Type::String { start } => ("", start.map(|s| format!("{s:?}"))),
            };
            md += &format!(
                "| `{}` | {causality} | {} | {unit} | {} | {} |\n",
                v.name,
                v.ty.xml_name(),
                start.unwrap_or_default(),
                v.description.replace('|', "\\|")
            );
        }
        md.push('\n');
    }
    let path = out.join("variables.md");
    fs::write(&path, md).map_err(|e| format!("{}: {e}", path.display()))
}
