//! Reads an SSP archive back and names every problem: an entry that inflates past a bound
//! (read no further), an element or attribute the SSP 1.0 schemas require that is missing or
//! repeated ([`STRUCTURE`], for every element this checker reads), and every broken
//! reference (a missing file, an unknown connector, a unit that differs from the FMU's).

use std::collections::{HashMap, HashSet};
use std::io::{Cursor, Read};

use model_description::xml::{parse, Element};

use super::write::{OPENMODELICA, OPEN_SIMULATION_PLATFORM};
use super::Result;

/// The most one entry of an archive (or of an FMU inside it) may inflate to, and all of an
/// archive's entries together: far above what a system of FMUs needs (these FMUs are about
/// 4 MB each), far below what would exhaust the machine.
const MAX_ENTRY: u64 = 256 << 20;
const MAX_TOTAL: u64 = 1 << 30;

/// The bytes of one entry, refused when they inflate past `limit` (whatever the entry's
/// header claims: the reader stops one byte past the limit).
fn read_bounded(entry: impl Read, name: &str, limit: u64) -> Result<Vec<u8>> {
    let mut bytes = Vec::new();
    entry
        .take(limit + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| format!("{name}: cannot be read: {e}"))?;
    if bytes.len() as u64 > limit {
        return Err(format!(
            "{name} inflates to more than {} MB: refused, read no further (a zip bomb, or not \
             an SSP archive)",
            limit >> 20
        ));
    }
    Ok(bytes)
}

/// What a connector or parameter refers to in an FMU: causality, type, unit.
struct FmuVariable {
    causality: String,
    ty: String,
    unit: Option<String>,
}

fn fmu_variables(fmu: &[u8]) -> Result<HashMap<String, FmuVariable>> {
    let mut zip = zip::ZipArchive::new(Cursor::new(fmu)).map_err(|e| format!("not a zip: {e}"))?;
    let entry =
        zip.by_name("modelDescription.xml").map_err(|_| "no modelDescription.xml".to_string())?;
    let bytes = read_bounded(entry, "modelDescription.xml", MAX_ENTRY)?;
    let md = parse(&String::from_utf8_lossy(&bytes))?;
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
    // every entry read once, each and all of them bounded, before anything is parsed
    let mut files: HashMap<String, Vec<u8>> = HashMap::new();
    let mut total = 0u64;
    for name in &names {
        let entry = zip.by_name(name).map_err(|e| format!("{name}: {e}"))?;
        let limit = MAX_ENTRY.min(MAX_TOTAL - total);
        if entry.size() > limit {
            return Err(format!(
                "{name} says it inflates to {} MB, more than the {} MB an entry may: refused \
                 unread (a zip bomb, or not an SSP archive)",
                entry.size() >> 20,
                limit >> 20
            ));
        }
        let bytes = read_bounded(entry, name, limit)?;
        total += bytes.len() as u64;
        files.insert(name.clone(), bytes);
    }
    let read = |name: &str| -> Option<Vec<u8>> { files.get(name).cloned() };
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
        structure(&root, &mut problem);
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
                structure(&parsed, &mut |p| problem(format!("{set}: {p}")));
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
        master_steps(&root, &mut problem);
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

/// The fixed steps the masters this archive is written for read from their annotations:
/// libcosim's `osp:FixedStepAlgorithm baseStepSize` (on ssd:DefaultExperiment) and
/// OMSimulator's `oms:FixedStepMaster stepSize` (on ssd:System). Each that is present must be
/// a positive number, and both the same step.
fn master_steps(root: &Element, problem: &mut dyn FnMut(String)) {
    let of = |at: &'static [&'static str], kind: &'static str, path: &'static [&'static str]| {
        root.all(at)
            .filter(move |a| a.attr("type") == kind)
            .flat_map(move |a| a.all(path))
            .collect::<Vec<_>>()
    };
    let found = [
        (
            "libcosim's osp:FixedStepAlgorithm baseStepSize",
            of(
                &["ssd:DefaultExperiment", "ssd:Annotations", "ssc:Annotation"],
                OPEN_SIMULATION_PLATFORM,
                &["osp:Algorithm", "osp:FixedStepAlgorithm"],
            ),
            "baseStepSize",
        ),
        (
            "OMSimulator's oms:FixedStepMaster stepSize",
            of(
                &["ssd:System", "ssd:Annotations", "ssc:Annotation"],
                OPENMODELICA,
                &["oms:Annotations", "oms:SimulationInformation", "oms:FixedStepMaster"],
            ),
            "stepSize",
        ),
    ];
    let mut steps = Vec::new();
    for (what, elements, attr) in found {
        for e in elements {
            let text = e.attr(attr);
            match text.parse::<f64>() {
                Ok(h) if h.is_finite() && h > 0.0 => steps.push((what, h)),
                _ => problem(format!("{what} = {text:?} is not a positive number")),
            }
        }
    }
    if let [(a, ha), (b, hb), ..] = steps[..] {
        if ha != hb {
            problem(format!("the masters' steps differ: {a} {ha}, {b} {hb}"));
        }
    }
}

/// One element's rule of the SSP 1.0 schemas (SystemStructureDescription.xsd,
/// SystemStructureParameterValues.xsd, SystemStructureCommon.xsd): its required attributes,
/// and how often each child may occur (min, max; [`MANY`] for unbounded).
struct Rule {
    element: &'static str,
    required: &'static [&'static str],
    children: &'static [(&'static str, u32, u32)],
}

const MANY: u32 = u32::MAX;
/// the type choice of a connector or parameter: Real, Integer, ... (ssc: or ssv:)
const TYPE: &str = "*type";
/// the element choice of ssd:Elements: ssd:Component, ssd:SignalDictionaryReference, ssd:System
const ELEMENT: &str = "*element";
/// The elements of a TElement (ssd:System and ssd:Component) that may occur once.
const ELEMENT_PARTS: [(&str, u32, u32); 4] = [
    ("ssd:Connectors", 0, 1),
    ("ssd:ElementGeometry", 0, 1),
    ("ssd:ParameterBindings", 0, 1),
    ("ssd:Annotations", 0, 1),
];

/// The rules of every element this checker reads.
const STRUCTURE: &[Rule] = &[
    Rule {
        element: "ssd:SystemStructureDescription",
        required: &["version", "name"],
        children: &[
            ("ssd:System", 1, 1),
            ("ssd:Enumerations", 0, 1),
            ("ssd:Units", 0, 1),
            ("ssd:DefaultExperiment", 0, 1),
            ("ssd:Annotations", 0, 1),
        ],
    },
    Rule {
        element: "ssd:System",
        required: &["name"],
        children: &[
            ELEMENT_PARTS[0],
            ELEMENT_PARTS[1],
            ELEMENT_PARTS[2],
            ELEMENT_PARTS[3],
            ("ssd:Elements", 0, 1),
            ("ssd:Connections", 0, 1),
            ("ssd:SignalDictionaries", 0, 1),
            ("ssd:SystemGeometry", 0, 1),
            ("ssd:GraphicalElements", 0, 1),
        ],
    },
    Rule { element: "ssd:Elements", required: &[], children: &[(ELEMENT, 1, MANY)] },
    Rule { element: "ssd:Component", required: &["name", "source"], children: &ELEMENT_PARTS },
    Rule { element: "ssd:Connectors", required: &[], children: &[("ssd:Connector", 1, MANY)] },
    Rule {
        element: "ssd:Connector",
        required: &["name", "kind"],
        children: &[(TYPE, 0, 1), ("ssd:ConnectorGeometry", 0, 1), ("ssd:Annotations", 0, 1)],
    },
    Rule { element: "ssd:Connections", required: &[], children: &[("ssd:Connection", 1, MANY)] },
    Rule {
        element: "ssd:Connection",
        required: &["startConnector", "endConnector"],
        children: &[("ssd:ConnectionGeometry", 0, 1), ("ssd:Annotations", 0, 1)],
    },
    Rule {
        element: "ssd:ParameterBindings",
        required: &[],
        children: &[("ssd:ParameterBinding", 1, MANY)],
    },
    Rule {
        element: "ssd:ParameterBinding",
        required: &[],
        children: &[
            ("ssd:ParameterValues", 0, 1),
            ("ssd:ParameterMapping", 0, 1),
            ("ssd:Annotations", 0, 1),
        ],
    },
    Rule { element: "ssd:Units", required: &[], children: &[("ssc:Unit", 1, MANY)] },
    Rule { element: "ssc:Unit", required: &["name"], children: &[("ssc:BaseUnit", 1, 1)] },
    Rule {
        element: "ssd:DefaultExperiment",
        required: &[],
        children: &[("ssd:Annotations", 0, 1)],
    },
    Rule { element: "ssd:Annotations", required: &[], children: &[("ssc:Annotation", 1, MANY)] },
    Rule { element: "ssv:Annotations", required: &[], children: &[("ssc:Annotation", 1, MANY)] },
    Rule { element: "ssv:Units", required: &[], children: &[("ssc:Unit", 1, MANY)] },
    Rule { element: "ssc:Annotation", required: &["type"], children: &[] },
    Rule {
        element: "ssv:ParameterSet",
        required: &["version", "name"],
        children: &[
            ("ssv:Parameters", 1, 1),
            ("ssv:Enumerations", 0, 1),
            ("ssv:Units", 0, 1),
            ("ssv:Annotations", 0, 1),
        ],
    },
    Rule { element: "ssv:Parameters", required: &[], children: &[("ssv:Parameter", 0, MANY)] },
    Rule {
        element: "ssv:Parameter",
        required: &["name"],
        children: &[(TYPE, 1, 1), ("ssv:Annotations", 0, 1)],
    },
    Rule { element: "ssv:Real", required: &["value"], children: &[] },
    Rule { element: "ssv:Integer", required: &["value"], children: &[] },
    Rule { element: "ssv:Boolean", required: &["value"], children: &[] },
    Rule { element: "ssv:String", required: &["value"], children: &[] },
];

/// The type choice of a connector or parameter (SystemStructureCommon.xsd GTypeChoice, and
/// the parameter values' types).
fn is_type(name: &str) -> bool {
    let types = ["Real", "Integer", "Boolean", "String", "Enumeration", "Binary"];
    name.split_once(':').is_some_and(|(p, t)| matches!(p, "ssc" | "ssv") && types.contains(&t))
}

/// Reports every element of `root`'s tree that breaks its [`STRUCTURE`] rule.
fn structure(root: &Element, problem: &mut dyn FnMut(String)) {
    if let Some(rule) = STRUCTURE.iter().find(|r| r.element == root.name) {
        for attribute in rule.required {
            if !root.attrs.contains_key(*attribute) {
                problem(format!("{} without its required attribute {attribute}", root.name));
            }
        }
        for (child, min, max) in rule.children {
            let n = root
                .children
                .iter()
                .filter(|c| match *child {
                    TYPE => is_type(&c.name),
                    ELEMENT => matches!(
                        c.name.as_str(),
                        "ssd:Component" | "ssd:SignalDictionaryReference" | "ssd:System"
                    ),
                    name => c.name == name,
                })
                .count() as u32;
            let what = match *child {
                TYPE => "type element (Real, Integer, ...)",
                ELEMENT => "element (ssd:Component, ssd:System, ...)",
                name => name,
            };
            if n < *min {
                problem(format!("{} needs {min} {what}, it has {n}", root.name));
            }
            if n > *max {
                problem(format!("{} may have {max} {what}, it has {n}", root.name));
            }
        }
    }
    for child in &root.children {
        structure(child, problem);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct CountingReader<'a>(&'a [u8], usize);

    impl Read for CountingReader<'_> {
        fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
            let n = self.0.read(buf)?;
            self.1 += n;
            Ok(n)
        }
    }

    /// An entry is read no further than its bound, whatever its header says.
    #[test]
    fn an_entry_past_its_bound_is_refused_after_reading_one_byte_more() {
        let source = vec![b' '; 5000];
        assert_eq!(read_bounded(&source[..1000], "a", 1000).unwrap().len(), 1000);
        let mut counted = CountingReader(&source[..], 0);
        let err = read_bounded(&mut counted, "big.ssd", 1000).unwrap_err();
        assert!(err.contains("big.ssd inflates to more than"), "{err}");
        assert_eq!(counted.1, 1001, "read one byte past the bound, no more");
    }

    /// The structure rules refuse what the schemas refuse among the elements read: a
    /// missing System, a repeated one, a missing required attribute, an empty list, a
    /// parameter without its type.
    #[test]
    fn the_structure_rules_name_missing_and_repeated_elements_and_attributes() {
        let problems = |xml: &str| {
            let mut found = Vec::new();
            structure(&parse(xml).unwrap(), &mut |p| found.push(p));
            found
        };
        let root = r#"<ssd:SystemStructureDescription version="1.0" name="s">"#;
        assert_eq!(
            problems(&format!("{root}</ssd:SystemStructureDescription>")),
            ["ssd:SystemStructureDescription needs 1 ssd:System, it has 0"]
        );
        let two = format!(
            r#"{root}<ssd:System name="a"/><ssd:System name="b"/></ssd:SystemStructureDescription>"#
        );
        assert_eq!(
            problems(&two),
            ["ssd:SystemStructureDescription may have 1 ssd:System, it has 2"]
        );
        let unnamed = r#"<ssd:SystemStructureDescription version="1.0"><ssd:System name="a"><ssd:Elements/></ssd:System></ssd:SystemStructureDescription>"#;
        assert_eq!(
            problems(unnamed),
            [
                "ssd:SystemStructureDescription without its required attribute name",
                "ssd:Elements needs 1 element (ssd:Component, ssd:System, ...), it has 0",
            ]
        );
        let untyped = r#"<ssv:ParameterSet version="1.0" name="p"><ssv:Parameters><ssv:Parameter name="m"/></ssv:Parameters></ssv:ParameterSet>"#;
        assert_eq!(
            problems(untyped),
            ["ssv:Parameter needs 1 type element (Real, Integer, ...), it has 0"]
        );
    }
}
