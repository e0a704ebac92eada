//! Reads an SSP archive back and names every broken reference: a missing file, an unknown
//! connector, a unit that differs from the FMU's.

use std::collections::{HashMap, HashSet};
use std::io::{Cursor, Read};

use model_description::xml::{parse, Element};

use super::Result;

/// What a connector or parameter refers to in an FMU: causality, type, unit.
struct FmuVariable {
    causality: String,
    ty: String,
    unit: Option<String>,
}

fn fmu_variables(fmu: &[u8]) -> Result<HashMap<String, FmuVariable>> {
    let mut zip = zip::ZipArchive::new(Cursor::new(fmu)).map_err(|e| format!("not a zip: {e}"))?;
    let mut text = String::new();
    zip.by_name("modelDescription.xml")
        .map_err(|_| "no modelDescription.xml".to_string())?
        .read_to_string(&mut text)
        .map_err(|e| e.to_string())?;
    let md = parse(&text)?;
    let mut vars = HashMap::new();
    for v in md.all(&["ModelVariables", "ScalarVariable"]) {
        let Some(ty) = v.children.first() else { continue };
        let causality = v.attrs.get("causality").cloned().unwrap_or_else(|| "local".into());
        let unit = ty.attrs.get("unit").cloned();
        vars.insert(
            v.attr("name").to_string(),
            FmuVariable { causality, ty: ty.name.clone(), unit },
        );
    }
    Ok(vars)
}

/// A connector's or parameter's type (without its prefix) and unit.
type Typed = (String, Option<String>);

/// The type element of a connector or parameter.
fn typed(node: &Element) -> Option<Typed> {
    let ty =
        node.children.iter().find(|c| c.name.starts_with("ssc:") || c.name.starts_with("ssv:"))?;
    let name = ty.name.split_once(':').map_or(ty.name.as_str(), |(_, n)| n).to_string();
    Some((name, ty.attrs.get("unit").cloned()))
}

fn unit_text(u: &Option<String>) -> &str {
    u.as_deref().unwrap_or("none")
}

/// Every problem of the archive `bytes`, empty when each SSD's components, connectors,
/// connections and parameter sets refer to what the archive and its FMUs hold.
pub fn check(bytes: &[u8]) -> Vec<String> {
    match check_archive(bytes) {
        Ok(problems) => problems,
        Err(e) => vec![e],
    }
}

fn check_archive(bytes: &[u8]) -> Result<Vec<String>> {
    let mut zip =
        zip::ZipArchive::new(Cursor::new(bytes)).map_err(|e| format!("not an SSP archive: {e}"))?;
    let names: Vec<String> = zip.file_names().filter_map(|n| n.ok().map(String::from)).collect();
    let mut read = |name: &str| -> Option<Vec<u8>> {
        let mut f = zip.by_name(name).ok()?;
        let mut b = Vec::new();
        f.read_to_end(&mut b).ok()?;
        Some(b)
    };
    let mut problems = Vec::new();
    if !names.iter().any(|n| n == "SystemStructure.ssd") {
        problems.push(
            "the archive has no SystemStructure.ssd, the default system of an SSP archive".into(),
        );
    }
    for ssd_name in names.iter().filter(|n| n.ends_with(".ssd") && !n.contains('/')) {
        let text = read(ssd_name).ok_or(format!("{ssd_name}: unreadable"))?;
        let root =
            parse(&String::from_utf8_lossy(&text)).map_err(|e| format!("{ssd_name}: {e}"))?;
        let mut problem = |p: String| problems.push(format!("{ssd_name}: {p}"));
        let units: HashSet<&str> =
            root.all(&["ssd:Units", "ssc:Unit"]).map(|u| u.attr("name")).collect();
        // per component: its connectors (name -> kind, type, unit)
        let mut connectors: HashMap<&str, HashMap<&str, (&str, Typed)>> = HashMap::new();
        for c in root.all(&["ssd:System", "ssd:Elements", "ssd:Component"]) {
            let (name, source) = (c.attr("name"), c.attr("source"));
            let fmu = match read(source) {
                Some(b) => match fmu_variables(&b) {
                    Ok(vars) => Some(vars),
                    Err(e) => {
                        problem(format!("component {name}: {source}: {e}"));
                        None
                    }
                },
                None => {
                    problem(format!("component {name}: its FMU {source} is not in the archive"));
                    None
                }
            };
            let own = connectors.entry(name).or_default();
            for k in c.all(&["ssd:Connectors", "ssd:Connector"]) {
                let (cname, kind) = (k.attr("name"), k.attr("kind"));
                let Some((ty, unit)) = typed(k) else {
                    problem(format!("connector {name}.{cname} has no type"));
                    continue;
                };
                if let Some(u) = &unit {
                    if !units.contains(u.as_str()) {
                        problem(format!("connector {name}.{cname}: unit {u} is not in ssd:Units"));
                    }
                }
                if let Some(vars) = &fmu {
                    match vars.get(cname) {
                        None => problem(format!(
                            "connector {name}.{cname} is not a variable of {source}"
                        )),
                        Some(v) => {
                            if v.causality != kind {
                                problem(format!(
                                    "connector {name}.{cname} is of kind {kind}, the variable's causality is {}",
                                    v.causality
                                ));
                            }
                            if v.ty != ty {
                                problem(format!(
                                    "connector {name}.{cname} is {ty}, the variable is {}",
                                    v.ty
                                ));
                            }
                            if v.unit != unit {
                                problem(format!(
                                    "connector {name}.{cname}: unit {} but the variable's is {}",
                                    unit_text(&unit),
                                    unit_text(&v.unit)
                                ));
                            }
                        }
                    }
                }
                own.insert(cname, (kind, (ty, unit)));
            }
            for b in c.all(&["ssd:ParameterBindings", "ssd:ParameterBinding"]) {
                let set = b.attr("source");
                let Some(text) = read(set) else {
                    problem(format!(
                        "component {name}: its parameter set {set} is not in the archive"
                    ));
                    continue;
                };
                let parsed = match parse(&String::from_utf8_lossy(&text)) {
                    Ok(p) => p,
                    Err(e) => {
                        problem(format!("{set}: {e}"));
                        continue;
                    }
                };
                let Some(vars) = &fmu else { continue };
                for p in parsed.all(&["ssv:Parameters", "ssv:Parameter"]) {
                    let pname = p.attr("name");
                    match (vars.get(pname), typed(p)) {
                        (None, _) => {
                            problem(format!("{set}: {pname} is not a variable of {source}"))
                        }
                        (Some(v), Some((ty, unit))) => {
                            if !matches!(v.causality.as_str(), "parameter" | "input") {
                                problem(format!(
                                    "{set}: {pname} is an {}, not a parameter",
                                    v.causality
                                ));
                            }
                            if v.ty != ty || (unit.is_some() && v.unit != unit) {
                                problem(format!(
                                    "{set}: {pname} is {ty} [{}], the variable {} [{}]",
                                    unit_text(&unit),
                                    v.ty,
                                    unit_text(&v.unit)
                                ));
                            }
                        }
                        (Some(_), None) => problem(format!("{set}: {pname} has no value")),
                    }
                }
            }
        }
        for k in root.all(&["ssd:System", "ssd:Connections", "ssd:Connection"]) {
            let ends = [
                (k.attr("startElement"), k.attr("startConnector"), "output"),
                (k.attr("endElement"), k.attr("endConnector"), "input"),
            ];
            let label =
                format!("connection {}.{} -> {}.{}", ends[0].0, ends[0].1, ends[1].0, ends[1].1);
            let mut found = Vec::new();
            for (element, connector, want) in ends {
                match connectors.get(element).map(|c| c.get(connector)) {
                    None => problem(format!("{label}: no component {element}")),
                    Some(None) => {
                        problem(format!("{label}: {element} has no connector {connector}"))
                    }
                    Some(Some((kind, typed))) => {
                        if *kind != want {
                            problem(format!(
                                "{label}: {element}.{connector} is an {kind}, not an {want}"
                            ));
                        }
                        found.push(typed.clone());
                    }
                }
            }
            if let [(a_ty, a_unit), (b_ty, b_unit)] = &found[..] {
                if a_ty != b_ty {
                    problem(format!("{label}: types differ ({a_ty} -> {b_ty})"));
                }
                if a_unit != b_unit {
                    problem(format!(
                        "{label}: units differ ({} -> {})",
                        unit_text(a_unit),
                        unit_text(b_unit)
                    ));
                }
            }
        }
    }
    Ok(problems)
}
