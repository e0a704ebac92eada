//! A co-simulation system as an SSP 1.0 archive (System Structure and Parameterization,
//! Modelica Association): `SystemStructure.ssd` with the FMUs as components (their files
//! under `resources/`), one connector per input and output, typed and with its unit, a
//! connection from every output of a component to each same-named input of another (the
//! plant + controller wiring of the co-simulation examples), the units and the default
//! experiment (with libcosim's fixed-step annotation); per component a parameter set `.ssv`
//! of its parameters at their start values; each variant another `.ssd` whose sets override
//! some of them. Written from the model descriptions of the FMU registry, the same way as
//! `modelDescription.xml`; [`check`] reads an archive back and names every broken
//! reference (a missing file, an unknown connector, a unit that differs from the FMU's).

use std::collections::{HashMap, HashSet};
use std::io::{Cursor, Read, Write};

use model_description::{Causality, ModelDescription, Type, Unit};
use quick_xml::events::{BytesDecl, BytesStart, Event};
use quick_xml::{Reader, Writer};
use zip::write::SimpleFileOptions;

const SSD: &str = "http://ssp-standard.org/SSP1/SystemStructureDescription";
const SSC: &str = "http://ssp-standard.org/SSP1/SystemStructureCommon";
const SSV: &str = "http://ssp-standard.org/SSP1/SystemStructureParameterValues";
const OSP: &str = "http://opensimulationplatform.com/SSP/OSPAnnotations";

/// A component: its name in the system and the model description of its FMU.
pub struct Component<'a> {
    pub name: &'static str,
    pub md: &'a ModelDescription,
}

/// A system description: its file in the archive, and per component the parameter set it
/// binds (its name) with start values overridden.
pub struct Variant {
    pub file: &'static str,
    pub set: &'static str,
    pub description: &'static str,
    pub overrides: &'static [(&'static str, &'static str, f64)],
}

/// The system: components, communication step, variants (the first is
/// `SystemStructure.ssd`).
pub struct System<'a> {
    pub name: &'static str,
    pub description: &'static str,
    pub components: Vec<Component<'a>>,
    pub step_size: f64,
    pub variants: &'a [Variant],
}

type Result<T> = std::result::Result<T, String>;

fn fmu_file(md: &ModelDescription) -> String {
    format!("resources/{}.fmu", md.model_identifier)
}

fn ssv_file(component: &str, set: &str) -> String {
    format!("resources/{component}-{set}.ssv")
}

fn real(x: f64) -> String {
    format!("{x:?}")
}

fn kind(c: Causality) -> Option<&'static str> {
    match c {
        Causality::Input => Some("input"),
        Causality::Output => Some("output"),
        _ => None,
    }
}

fn xml(write: impl FnOnce(&mut Writer<Vec<u8>>) -> std::io::Result<()>) -> Result<String> {
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))
        .and_then(|_| write(&mut w))
        .map_err(|e| e.to_string())?;
    String::from_utf8(w.into_inner()).map_err(|e| e.to_string())
}

/// The connections: every output to each same-named input of another component.
fn connections<'a>(components: &'a [Component]) -> Vec<(&'a str, &'a str, &'a str)> {
    let mut out = Vec::new();
    for from in components {
        for v in from.md.variables.iter().filter(|v| v.causality == Causality::Output) {
            for to in components.iter().filter(|c| c.name != from.name) {
                let input = |w: &model_description::ScalarVariable| {
                    w.name == v.name && w.causality == Causality::Input
                };
                if to.md.variables.iter().any(input) {
                    out.push((from.name, v.name, to.name));
                }
            }
        }
    }
    out
}

/// `SystemStructure.ssd` (or a variant's `.ssd`).
pub fn ssd(system: &System, variant: &Variant) -> Result<String> {
    xml(|w| {
        w.create_element("ssd:SystemStructureDescription")
            .with_attribute(("xmlns:ssd", SSD))
            .with_attribute(("xmlns:ssc", SSC))
            .with_attribute(("xmlns:ssv", SSV))
            .with_attribute(("xmlns:osp", OSP))
            .with_attribute(("version", "1.0"))
            .with_attribute(("name", system.name))
            .write_inner_content(|w| {
                let description = format!("{} ({})", system.description, variant.description);
                w.create_element("ssd:System")
                    .with_attribute(("name", system.name))
                    .with_attribute(("description", description.as_str()))
                    .write_inner_content(|w| {
                        w.create_element("ssd:Elements").write_inner_content(|w| {
                            for c in &system.components {
                                component(w, system, c, variant)?;
                            }
                            Ok(())
                        })?;
                        w.create_element("ssd:Connections").write_inner_content(|w| {
                            for (from, name, to) in connections(&system.components) {
                                w.create_element("ssd:Connection")
                                    .with_attribute(("startElement", from))
                                    .with_attribute(("startConnector", name))
                                    .with_attribute(("endElement", to))
                                    .with_attribute(("endConnector", name))
                                    .write_empty()?;
                            }
                            Ok(())
                        })?;
                        Ok(())
                    })?;
                units(w, system)?;
                let de = &system.components[0].md.default_experiment;
                let (start, stop) = (real(de.start_time), real(de.stop_time));
                w.create_element("ssd:DefaultExperiment")
                    .with_attribute(("startTime", start.as_str()))
                    .with_attribute(("stopTime", stop.as_str()))
                    .write_inner_content(|w| {
                        let step = real(system.step_size);
                        annotation(w, |w| {
                            w.create_element("osp:Algorithm").write_inner_content(|w| {
                                w.create_element("osp:FixedStepAlgorithm")
                                    .with_attribute(("baseStepSize", step.as_str()))
                                    .write_empty()?;
                                Ok(())
                            })?;
                            Ok(())
                        })
                    })?;
                Ok(())
            })?;
        Ok(())
    })
}

/// `<ssd:Annotations>` with one `com.opensimulationplatform` annotation (what libcosim
/// reads for its master algorithm; a tool ignores the annotation types it does not know).
fn annotation(
    w: &mut Writer<Vec<u8>>,
    inner: impl FnOnce(&mut Writer<Vec<u8>>) -> std::io::Result<()>,
) -> std::io::Result<()> {
    w.create_element("ssd:Annotations").write_inner_content(|w| {
        w.create_element("ssc:Annotation")
            .with_attribute(("type", "com.opensimulationplatform"))
            .write_inner_content(inner)?;
        Ok(())
    })?;
    Ok(())
}

fn component(
    w: &mut Writer<Vec<u8>>,
    system: &System,
    c: &Component,
    variant: &Variant,
) -> std::io::Result<()> {
    let source = fmu_file(c.md);
    w.create_element("ssd:Component")
        .with_attribute(("name", c.name))
        .with_attribute(("type", "application/x-fmu-sharedlibrary"))
        .with_attribute(("source", source.as_str()))
        .write_inner_content(|w| {
            w.create_element("ssd:Connectors").write_inner_content(|w| {
                for v in &c.md.variables {
                    let Some(kind) = kind(v.causality) else { continue };
                    w.create_element("ssd:Connector")
                        .with_attribute(("name", v.name))
                        .with_attribute(("kind", kind))
                        .with_attribute(("description", v.description))
                        .write_inner_content(|w| type_element(w, "ssc", &v.ty, None))?;
                }
                Ok(())
            })?;
            let set = ssv_file(c.name, system.set_of(c, variant));
            w.create_element("ssd:ParameterBindings").write_inner_content(|w| {
                w.create_element("ssd:ParameterBinding")
                    .with_attribute(("type", "application/x-ssp-parameter-set"))
                    .with_attribute(("source", set.as_str()))
                    .write_empty()?;
                Ok(())
            })?;
            Ok(())
        })?;
    Ok(())
}

impl System<'_> {
    /// The set a component binds in `variant`: the variant's own where it overrides one of
    /// the component's values, else the first variant's.
    fn set_of<'s>(&'s self, c: &Component, variant: &'s Variant) -> &'s str {
        if variant.overrides.iter().any(|(name, _, _)| *name == c.name) {
            variant.set
        } else {
            self.variants[0].set
        }
    }
}

/// `<prefix:Real unit start?>` etc.; `value` for a parameter value (ssv).
fn type_element(
    w: &mut Writer<Vec<u8>>,
    prefix: &str,
    ty: &Type,
    value: Option<f64>,
) -> std::io::Result<()> {
    let (name, unit, text) = match *ty {
        Type::Real { unit, start } => ("Real", unit, value.or(start).map(real)),
        Type::Integer { start, .. } => {
            ("Integer", None, value.map(|x| x as i32).or(start).map(|x| x.to_string()))
        }
        Type::Boolean { start } => {
            ("Boolean", None, value.map(|x| x != 0.0).or(start).map(|b| b.to_string()))
        }
        // a String parameter keeps its start value (the variants set numbers only)
        Type::String { start } => ("String", None, start.map(str::to_string)),
    };
    let tag = format!("{prefix}:{name}");
    let mut el = w.create_element(tag.as_str());
    if prefix == "ssv" {
        el = el.with_attribute(("value", text.unwrap_or_default().as_str()));
    }
    if let Some(u) = unit {
        el = el.with_attribute(("unit", u));
    }
    el.write_empty()?;
    Ok(())
}

fn units(w: &mut Writer<Vec<u8>>, system: &System) -> std::io::Result<()> {
    let mut seen = HashSet::new();
    let all = system.components.iter().flat_map(|c| c.md.units.iter());
    let units: Vec<&Unit> = all.filter(|u| seen.insert(u.name)).collect();
    w.create_element("ssd:Units").write_inner_content(|w| unit_list(w, &units))?;
    Ok(())
}

/// `<ssc:Unit>` elements with their `<ssc:BaseUnit>` exponents (as FMI 2.0's).
fn unit_list(w: &mut Writer<Vec<u8>>, units: &[&Unit]) -> std::io::Result<()> {
    for unit in units {
        let b = unit.base;
        let exponents =
            [("kg", b.kg), ("m", b.m), ("s", b.s), ("rad", b.rad)].map(|(k, e)| (k, e.to_string()));
        w.create_element("ssc:Unit").with_attribute(("name", unit.name)).write_inner_content(
            |w| {
                let mut el = w.create_element("ssc:BaseUnit");
                for (k, v) in exponents.iter().filter(|(_, v)| v != "0") {
                    el = el.with_attribute((*k, v.as_str()));
                }
                el.write_empty()?;
                Ok(())
            },
        )?;
    }
    Ok(())
}

/// The parameter set `set` of component `c`: every parameter at its start value, with the
/// overrides of `variant` that name `c`, and the units they use.
pub fn ssv(c: &Component, set: &str, variant: &Variant) -> Result<String> {
    let parameters = || c.md.variables.iter().filter(|v| v.causality == Causality::Parameter);
    let used: HashSet<&str> = parameters()
        .filter_map(|v| if let Type::Real { unit, .. } = v.ty { unit } else { None })
        .collect();
    let units: Vec<&Unit> = c.md.units.iter().filter(|u| used.contains(u.name)).collect();
    xml(|w| {
        w.create_element("ssv:ParameterSet")
            .with_attribute(("xmlns:ssv", SSV))
            .with_attribute(("xmlns:ssc", SSC))
            .with_attribute(("version", "1.0"))
            .with_attribute(("name", set))
            .write_inner_content(|w| {
                w.create_element("ssv:Parameters").write_inner_content(|w| {
                    for v in parameters() {
                        let value = variant
                            .overrides
                            .iter()
                            .find(|(comp, name, _)| *comp == c.name && *name == v.name)
                            .map(|o| o.2);
                        w.create_element("ssv:Parameter")
                            .with_attribute(("name", v.name))
                            .write_inner_content(|w| type_element(w, "ssv", &v.ty, value))?;
                    }
                    Ok(())
                })?;
                if !units.is_empty() {
                    w.create_element("ssv:Units").write_inner_content(|w| unit_list(w, &units))?;
                }
                Ok(())
            })?;
        Ok(())
    })
}

/// Every file of the archive: the SSDs, the parameter sets, the FMUs (`fmus`: the bytes of
/// each component's FMU).
pub fn files(system: &System, fmus: &[Vec<u8>]) -> Result<Vec<(String, Vec<u8>)>> {
    let mut files = Vec::new();
    for variant in system.variants {
        files.push((variant.file.to_string(), ssd(system, variant)?.into_bytes()));
        for c in &system.components {
            let set = system.set_of(c, variant);
            let name = ssv_file(c.name, set);
            if !files.iter().any(|(n, _)| *n == name) {
                files.push((name, ssv(c, set, variant)?.into_bytes()));
            }
        }
    }
    for (c, bytes) in system.components.iter().zip(fmus) {
        files.push((fmu_file(c.md), bytes.clone()));
    }
    Ok(files)
}

/// The archive's bytes: a deflated zip of `files`.
pub fn pack(files: &[(String, Vec<u8>)]) -> Result<Vec<u8>> {
    let mut zip = zip::ZipWriter::new(Cursor::new(Vec::new()));
    let options = SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    for (name, bytes) in files {
        zip.start_file(name.as_str(), options).map_err(|e| e.to_string())?;
        zip.write_all(bytes).map_err(|e| e.to_string())?;
    }
    Ok(zip.finish().map_err(|e| e.to_string())?.into_inner())
}

// ---- reading an archive back ----

/// An XML element: name as written (with its prefix), attributes, children.
#[derive(Debug, Default)]
struct Node {
    name: String,
    attrs: HashMap<String, String>,
    children: Vec<Node>,
}

impl Node {
    fn attr(&self, key: &str) -> &str {
        self.attrs.get(key).map(String::as_str).unwrap_or("")
    }
    fn all<'a>(&'a self, path: &'a [&'a str]) -> Box<dyn Iterator<Item = &'a Node> + 'a> {
        match path.split_first() {
            None => Box::new(std::iter::once(self)),
            Some((first, rest)) => Box::new(
                self.children.iter().filter(move |c| c.name == *first).flat_map(|c| c.all(rest)),
            ),
        }
    }
}

fn parse(text: &str) -> Result<Node> {
    let mut reader = Reader::from_str(text);
    let mut stack = vec![Node::default()];
    let open = |e: &BytesStart| -> Result<Node> {
        let mut attrs = HashMap::new();
        for a in e.attributes() {
            let a = a.map_err(|e| e.to_string())?;
            let value = a
                .normalized_value(quick_xml::XmlVersion::Explicit1_0)
                .map_err(|e| e.to_string())?
                .into_owned();
            attrs.insert(a.key.as_ref().to_string(), value);
        }
        let name = e.name().as_ref().to_string();
        Ok(Node { name, attrs, children: Vec::new() })
    };
    loop {
        match reader.read_event().map_err(|e| format!("XML: {e}"))? {
            Event::Start(e) => stack.push(open(&e)?),
            Event::Empty(e) => {
                let node = open(&e)?;
                stack.last_mut().ok_or("XML: unbalanced")?.children.push(node);
            }
            Event::End(_) => {
                let node = stack.pop().ok_or("XML: unbalanced")?;
                stack.last_mut().ok_or("XML: unbalanced")?.children.push(node);
            }
            Event::Eof => break,
            _ => {}
        }
    }
    let mut document = stack.pop().filter(|_| stack.is_empty()).ok_or("XML: unclosed element")?;
    document.children.pop().ok_or_else(|| "XML: no root element".to_string())
}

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
fn typed(node: &Node) -> Option<Typed> {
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

#[cfg(test)]
mod tests {
    use super::*;
    use diffdrive_fmu::adaptive_controller::AdaptivePathController;
    use diffdrive_fmu::plant::DiffDrivePlant;
    use fmi_glue::description;

    const VARIANTS: [Variant; 2] = [
        Variant { file: "SystemStructure.ssd", set: "paper", description: "a", overrides: &[] },
        Variant {
            file: "Other.ssd",
            set: "other",
            description: "b",
            overrides: &[("plant", "c", 0.05)],
        },
    ];

    /// An FMU stand-in: a zip with the model description alone (all the checker reads).
    fn fmu(md: &ModelDescription) -> Vec<u8> {
        pack(&[("modelDescription.xml".into(), model_description::to_xml(md).into_bytes())])
            .unwrap()
    }

    fn archive(change: impl FnOnce(&mut Vec<(String, Vec<u8>)>)) -> Vec<u8> {
        let (plant, ctrl) =
            (description::<DiffDrivePlant>(), description::<AdaptivePathController>());
        let system = System {
            name: "S",
            description: "d",
            components: vec![
                Component { name: "plant", md: &plant },
                Component { name: "controller", md: &ctrl },
            ],
            step_size: 1e-3,
            variants: &VARIANTS,
        };
        let mut files = files(&system, &[fmu(&plant), fmu(&ctrl)]).unwrap();
        change(&mut files);
        pack(&files).unwrap()
    }

    fn text(files: &[(String, Vec<u8>)], name: &str) -> String {
        String::from_utf8(files.iter().find(|f| f.0 == name).unwrap().1.clone()).unwrap()
    }

    #[test]
    fn the_written_system_checks_clean_and_sets_are_typed() {
        assert_eq!(check(&archive(|_| {})), Vec::<String>::new());
        archive(|files| {
            let ssv = text(files, "resources/controller-paper.ssv");
            assert!(ssv.contains(r#"<ssv:Boolean value="false"/>"#), "adapt_coupling");
            assert!(ssv.contains(r#"<ssv:Integer value="0"/>"#), "path_type");
            assert!(text(files, "resources/plant-other.ssv").contains(r#"value="0.05" unit="m""#));
            assert!(!files.iter().any(|f| f.0 == "resources/controller-other.ssv"), "unchanged");
            let ssd = text(files, "Other.ssd");
            assert!(ssd.contains("resources/plant-other.ssv") && ssd.contains("controller-paper"));
        });
    }

    #[test]
    fn a_connection_to_an_unknown_component_and_a_wrong_kind_are_named() {
        let broken = archive(|files| {
            let ssd = text(files, "SystemStructure.ssd")
                .replace(
                    r#"endElement="plant" endConnector="tau2""#,
                    r#"endElement="robot" endConnector="tau2""#,
                )
                .replace(
                    r#"<ssd:Connector name="y" kind="output""#,
                    r#"<ssd:Connector name="y" kind="input""#,
                );
            files.iter_mut().find(|f| f.0 == "SystemStructure.ssd").unwrap().1 = ssd.into_bytes();
        });
        let problems = check(&broken).join("\n");
        assert!(problems.contains("connection controller.tau2 -> robot.tau2: no component robot"));
        assert!(problems
            .contains("connector plant.y is of kind input, the variable's causality is output"));
        assert!(problems
            .contains("connection plant.y -> controller.y: plant.y is an input, not an output"));
    }

    #[test]
    fn an_archive_without_the_default_description_is_refused() {
        let broken = archive(|files| files.retain(|f| f.0 != "SystemStructure.ssd"));
        assert!(check(&broken)[0].contains("no SystemStructure.ssd"));
    }
}
