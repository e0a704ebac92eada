//! Paths from files: the reference line of an ASAM OpenDRIVE road's `<planView>` (`.xodr`:
//! `<geometry s x y hdg length>` holding `<line/>`, `<arc curvature/>` or
//! `<spiral curvStart curvEnd/>`), or a CSV of segments (`.csv`: a start-pose row
//! `x,y,heading`, then rows `kind,length,curvature_start,curvature_end`, `#` comments).
//! Every refusal names the file, the element or line, and the rule.

use std::fmt;
use std::path::{Path, PathBuf};

use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;

use super::chain::poly::{Cubic, CubicError};
use super::chain::{Chain, ChainError, Geometry, Pose, Segment};

/// The largest path file read; a larger one is refused by its size before it is read, or
/// when the read passes the limit (a size the file system reports is not trusted).
pub const MAX_FILE_BYTES: u64 = 16 << 20;

/// The largest |x|, |y|, s or length a path file may give [m]: there f64's spacing is
/// 1.2e-7 m, the fidelity the paths are held to (the book's Paths page).
pub const MAX_COORDINATE: f64 = 1e9;
/// The largest |heading| a path file may give [rad]: there f64's spacing is 1.2e-10 rad, so
/// that sin and cos keep the heading to 1.2e-7 m over a kilometre of road; beyond it they
/// drift (at 1e300 they answer for another angle altogether).
pub const MAX_HEADING: f64 = 1e6;

/// `x` if |x| <= `bound`, else why not (`what` names it, `unit` its unit).
fn within(x: f64, bound: f64, what: &str, unit: &str) -> Result<f64, String> {
    if x.abs() <= bound {
        Ok(x)
    } else {
        Err(format!(
            "{what} is beyond {bound:e} {unit}, where f64 no longer keeps a path to 1.2e-7 m"
        ))
    }
}

/// Line numbers of a text, counted forwards once: asking for increasing positions costs the
/// text's length in all, not its square.
struct Lines<'t> {
    text: &'t [u8],
    at: usize,
    line: usize,
}

impl Lines<'_> {
    /// The line (from 1) of byte `pos`.
    fn of(&mut self, pos: u64) -> usize {
        let pos = (pos as usize).min(self.text.len());
        if pos < self.at {
            (self.at, self.line) = (0, 1);
        }
        self.line += self.text[self.at..pos].iter().filter(|&&b| b == b'\n').count();
        self.at = pos;
        self.line
    }
}

/// Why a path file gives no path: `at` is the line or element ("" for the whole file).
#[derive(Clone, Debug, PartialEq)]
pub struct FileError {
    pub file: PathBuf,
    pub at: String,
    pub rule: String,
}

impl fmt::Display for FileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.at.is_empty() {
            write!(f, "{}: {}", self.file.display(), self.rule)
        } else {
            write!(f, "{}: {}: {}", self.file.display(), self.at, self.rule)
        }
    }
}

/// A path file read: its chain, and what the reading warns of (the joints it tolerated, in
/// the order the importer is told them).
#[derive(Clone, Debug, PartialEq)]
pub struct PathFile {
    pub chain: Chain,
    pub warnings: Vec<String>,
    /// FNV-1a (64 bits) of the file's bytes: what an FMU state taken on it is tied to
    pub digest: u64,
}

/// FNV-1a, 64 bits, of `bytes`.
pub fn digest(bytes: &[u8]) -> u64 {
    bytes
        .iter()
        .fold(0xcbf2_9ce4_8422_2325u64, |h, &b| (h ^ b as u64).wrapping_mul(0x100_0000_01b3))
}

/// The most tolerated joints listed before a summary line is added.
pub const LISTED_JOINTS: usize = 10;

/// One warning per discontinuous joint of `chain`, the largest gap first (then the largest
/// kink), each naming `file`, the road, the joint's segment `at` and its size, and with more
/// than [`LISTED_JOINTS`] a summary line after them.
fn joint_warnings(
    chain: &Chain,
    file: &Path,
    road: &str,
    at: impl Fn(usize) -> String,
) -> Vec<String> {
    let mut joints = chain.discontinuities().to_vec();
    joints.sort_by(|a, b| b.gap.total_cmp(&a.gap).then(b.kink.abs().total_cmp(&a.kink.abs())));
    let (file, limits) =
        (file.display(), "tolerated up to 0.01 m and 0.01 rad, as ASAM's OpenDRIVE checker does");
    let mut lines: Vec<String> = joints
        .iter()
        .map(|j| {
            format!(
                "{file}: road {road}: the joint at s = {} m, before {}: a gap of {:.3e} m and a kink of {:.3e} rad, {limits}",
                crate::Num(j.s),
                at(j.segment),
                j.gap,
                j.kink
            )
        })
        .collect();
    if joints.len() > LISTED_JOINTS {
        let (gap, kink) =
            joints.iter().fold((0.0f64, 0.0f64), |(g, k), j| (g.max(j.gap), k.max(j.kink.abs())));
        lines.push(format!(
            "{file}: road {road}: {} joints with a gap or a kink in all, the largest gap {gap:.3e} m and the largest kink {kink:.3e} rad, {limits}",
            joints.len()
        ));
    }
    lines
}

/// Where `name` is: as given when absolute, else in the FMU's resources folder.
pub fn resolve(name: &str, resources: Option<&Path>) -> Result<PathBuf, FileError> {
    let path = Path::new(name);
    if path.is_absolute() {
        return Ok(path.to_path_buf());
    }
    match resources {
        Some(folder) => Ok(folder.join(path)),
        None => Err(FileError {
            file: path.to_path_buf(),
            at: String::new(),
            rule: "a relative name is looked up in the FMU's resources folder, which the \
                   importer did not give (name the file by its absolute path)"
                .into(),
        }),
    }
}

/// The chain of the file `name` (relative to `resources` unless absolute); of an OpenDRIVE
/// file, the road of id `road` (empty: the first).
pub fn load(name: &str, road: &str, resources: Option<&Path>) -> Result<PathFile, FileError> {
    let file = resolve(name, resources)?;
    let fail = |rule: String| FileError { file: file.clone(), at: String::new(), rule };
    let meta = std::fs::metadata(&file).map_err(|e| match e.kind() {
        std::io::ErrorKind::NotFound if Path::new(name).is_relative() => fail(
            "is not in the FMU's resources folder, where a relative name is looked up (name a \
             file of your own by its absolute path or a file: URI)"
                .into(),
        ),
        _ => fail(format!("cannot be read: {e}")),
    })?;
    if !meta.is_file() {
        return Err(fail("is not a file".into()));
    }
    if meta.len() > MAX_FILE_BYTES {
        let rule =
            format!("{} bytes, more than the {MAX_FILE_BYTES} a path file may have", meta.len());
        return Err(fail(rule));
    }
    // read to the limit, whatever the size said (a file of /proc says 0)
    let bytes = read_bounded(&file).map_err(|e| fail(format!("cannot be read: {e}")))?;
    let Some(bytes) = bytes else {
        let rule = format!("holds more than the {MAX_FILE_BYTES} bytes a path file may have");
        return Err(fail(rule));
    };
    let sum = digest(&bytes);
    let text = String::from_utf8(bytes).map_err(|e| fail(format!("is not UTF-8: {e}")))?;
    let kind = file.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    let read = match kind.as_deref() {
        Some("xodr") => opendrive_road(&text, &file, road),
        Some("csv") if road.is_empty() => {
            csv(&text, &file).map(|chain| PathFile { chain, warnings: Vec::new(), digest: 0 })
        }
        Some("csv") => Err(fail(format!(
            "is a segment table, which has no roads: path_road = \"{road}\" names a road of \
             an OpenDRIVE file (leave it empty)"
        ))),
        _ => Err(fail("is neither OpenDRIVE (.xodr) nor a segment table (.csv)".into())),
    };
    read.map(|read| PathFile { digest: sum, ..read })
}

/// The bytes of `file`, or `None` once they pass [`MAX_FILE_BYTES`]: read in blocks of
/// 64 KiB (a multiple of what any special file reads in), never more than one block past
/// the limit.
fn read_bounded(file: &Path) -> std::io::Result<Option<Vec<u8>>> {
    use std::io::Read;
    let mut f = std::fs::File::open(file)?;
    let (mut bytes, mut block) = (Vec::new(), vec![0u8; 1 << 16]);
    loop {
        match f.read(&mut block) {
            Ok(0) => return Ok(Some(bytes)),
            Ok(n) => bytes.extend_from_slice(&block[..n]),
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(e),
        }
        if bytes.len() as u64 > MAX_FILE_BYTES {
            return Ok(None);
        }
    }
}

fn chain_error(file: &Path, err: ChainError, at: impl Fn(usize) -> String) -> FileError {
    let (at, rule) = match &err {
        ChainError::Length { segment, .. }
        | ChainError::Curvature { segment, .. }
        | ChainError::Start { segment }
        | ChainError::Gap { segment, .. }
        | ChainError::Kink { segment, .. }
        | ChainError::Unresolved { segment, .. }
        | ChainError::Cubic { segment, .. } => (at(*segment), err.to_string()),
        ChainError::Empty | ChainError::TooLong { .. } => (String::new(), err.to_string()),
    };
    FileError { file: file.to_path_buf(), at, rule }
}

/// The segment table: `x,y,heading`, then `line,L`, `arc,L,c`, `clothoid,L,c0,c1` (the
/// curvatures of a line may be given as 0, an arc's as two equal values).
pub fn csv(text: &str, file: &Path) -> Result<Chain, FileError> {
    let fail = |line: usize, rule: String| FileError {
        file: file.into(),
        at: format!("line {line}"),
        rule,
    };
    let mut start = None;
    let mut segments = Vec::new();
    let mut lines = Vec::new();
    for (k, raw) in text.lines().enumerate() {
        let line = k + 1;
        let row = raw.trim();
        if row.is_empty() || row.starts_with('#') {
            continue;
        }
        let cells: Vec<&str> = row.split(',').map(str::trim).collect();
        let number = |i: usize, what: &str| -> Result<f64, FileError> {
            let cell = cells.get(i).ok_or_else(|| fail(line, format!("no {what}")))?;
            let x: f64 =
                cell.parse().map_err(|_| fail(line, format!("{what} {cell:?} is not a number")))?;
            if x.is_finite() {
                Ok(x)
            } else {
                Err(fail(line, format!("{what} {cell} must be finite")))
            }
        };
        let Some(_) = start else {
            if cells.len() != 3 {
                let rule = "the first row is the start pose: x,y,heading (m, m, rad)".to_string();
                return Err(fail(line, rule));
            }
            let bounded = |i: usize, what: &str, bound: f64, unit: &str| {
                let x = number(i, what)?;
                within(x, bound, &format!("{what} {x:e}"), unit).map_err(|r| fail(line, r))
            };
            start = Some(Pose {
                x: bounded(0, "x", MAX_COORDINATE, "m")?,
                y: bounded(1, "y", MAX_COORDINATE, "m")?,
                heading: bounded(2, "heading", MAX_HEADING, "rad")?,
            });
            continue;
        };
        let length = number(1, "the length")?;
        within(length, MAX_COORDINATE, &format!("the length {length:e}"), "m")
            .map_err(|r| fail(line, r))?;
        let seg = match cells[0].to_ascii_lowercase().as_str() {
            "line" => {
                for i in 2..cells.len() {
                    if number(i, "a curvature")? != 0.0 {
                        return Err(fail(line, "a line's curvature is 0".into()));
                    }
                }
                Segment::line(length)
            }
            "arc" => {
                let c = number(2, "the curvature")?;
                if cells.len() > 3 && number(3, "the end curvature")? != c {
                    return Err(fail(
                        line,
                        "an arc's curvature is constant: start and end equal".into(),
                    ));
                }
                Segment::arc(length, c)
            }
            "clothoid" | "spiral" => Segment::clothoid(
                length,
                number(2, "the start curvature")?,
                number(3, "the end curvature")?,
            ),
            other => {
                let rule = format!("kind {other:?}: must be line, arc or clothoid");
                return Err(fail(line, rule));
            }
        };
        if cells.len() > 4 {
            return Err(fail(line, "at most kind,length,curvature_start,curvature_end".into()));
        }
        segments.push(seg);
        lines.push(line);
    }
    let start = start.ok_or_else(|| FileError {
        file: file.into(),
        at: String::new(),
        rule: "no start pose and no segment".into(),
    })?;
    Chain::new(start, &segments).map_err(|e| chain_error(file, e, |k| format!("line {}", lines[k])))
}

/// The reference line of the first `<road>`'s `<planView>`.
pub fn opendrive(text: &str, file: &Path) -> Result<PathFile, FileError> {
    opendrive_road(text, file, "")
}

/// The reference line of the `<planView>` of the `<road>` of id `road` (empty: the first).
pub fn opendrive_road(text: &str, file: &Path, road: &str) -> Result<PathFile, FileError> {
    let mut lines = Lines { text: text.as_bytes(), at: 0, line: 1 };
    let fail = |at: String, rule: String| FileError { file: file.into(), at, rule };
    let mut reader = Reader::from_str(text);
    reader.config_mut().check_end_names = true;
    // where we are: inside the first road, its plan view, a geometry
    let (mut roads, mut in_road, mut in_plan, mut plan_views) = (0, false, false, 0);
    let mut geometry: Option<(Pose, f64, usize)> = None;
    let mut road_id = String::new();
    // the roads' ids, to name when `road` is none of them, and whether it was found
    let (mut ids, mut found): (Vec<String>, bool) = (Vec::new(), false);
    let mut legs: Vec<(Pose, Geometry)> = Vec::new();
    let mut where_: Vec<String> = Vec::new();
    // the elements open (where each starts), and the root elements seen
    let (mut open, mut roots): (Vec<u64>, usize) = (Vec::new(), 0);
    loop {
        let pos = reader.buffer_position();
        let event = match reader.read_event() {
            Ok(event) => event,
            Err(e) => {
                let at = format!("line {}", lines.of(reader.error_position()));
                return Err(fail(at, format!("not well-formed XML: {e}")));
            }
        };
        // well-formed as a whole (XML 1.0 section 2.1): one root, closed, nothing but
        // markup and space outside it, every reference declared and every attribute legal
        match &event {
            Event::Start(e) | Event::Empty(e) => {
                let line = lines.of(pos);
                let here = || format!("<{}> at line {line}", e.name().as_ref());
                if open.is_empty() {
                    roots += 1;
                    if roots > 1 {
                        return Err(fail(
                            here(),
                            "is a second root element: a document has one (XML 1.0 section 2.1)"
                                .into(),
                        ));
                    }
                }
                legal_attributes(e).map_err(|r| fail(here(), r))?;
                if matches!(event, Event::Start(_)) {
                    if open.len() == MAX_DEPTH {
                        let rule = format!(
                            "nests deeper than {MAX_DEPTH} elements, more than any road needs"
                        );
                        return Err(fail(here(), rule));
                    }
                    open.push(pos);
                }
            }
            Event::End(_) => {
                open.pop();
            }
            Event::Text(t) if open.is_empty() && !t.chars().all(|c| c.is_ascii_whitespace()) => {
                let at = format!("line {}", lines.of(pos));
                return Err(fail(at, "text outside the root element (XML 1.0 section 2.1)".into()));
            }
            Event::GeneralRef(r) => {
                legal_reference(r).map_err(|rule| fail(format!("line {}", lines.of(pos)), rule))?
            }
            Event::Eof => {
                if let Some(&start) = open.last() {
                    let rule = format!(
                        "ends inside an element opened at line {}: the document is cut short (XML 1.0 section 2.1: the root element is closed)",
                        lines.of(start)
                    );
                    return Err(fail(String::new(), rule));
                }
            }
            _ => {}
        }
        let (e, empty) = match &event {
            Event::Start(e) => (Some(e), false),
            Event::Empty(e) => (Some(e), true),
            Event::End(e) => {
                match e.name().as_ref() {
                    "road" if in_road => in_road = false,
                    "planView" if in_plan => in_plan = false,
                    "geometry" if geometry.is_some() => {
                        let (_, _, line) = geometry.take().unwrap_or_default();
                        let rule = "holds no <line/>, <arc/>, <spiral/>, <poly3/> or <paramPoly3/>"
                            .to_string();
                        return Err(fail(format!("<geometry> at line {line}"), rule));
                    }
                    _ => {}
                }
                (None, false)
            }
            Event::Eof => break,
            _ => (None, false),
        };
        let Some(e) = e else { continue };
        let line = lines.of(pos);
        let name = e.name();
        let name = name.as_ref();
        let at = |what: &str| format!("<{what}> at line {line}");
        match name {
            "road" => {
                roads += 1;
                let id = text_attribute(e, "id").unwrap_or_default();
                let chosen = !found && (id == road || (road.is_empty() && roads == 1));
                in_road = chosen && !empty;
                if chosen {
                    (found, road_id) = (true, id.clone());
                }
                if ids.len() <= LISTED_ROADS {
                    ids.push(id);
                }
            }
            "planView" if in_road => {
                plan_views += 1;
                in_plan = plan_views == 1 && !empty;
            }
            "geometry" if in_plan => {
                let number = |key: &str, bound: f64, unit: &str| {
                    let x = attribute(e, key).map_err(|r| fail(at("geometry"), r))?;
                    within(x, bound, &format!("{key}=\"{x:e}\""), unit)
                        .map_err(|r| fail(at("geometry"), r))
                };
                let (x, y) = (number("x", MAX_COORDINATE, "m")?, number("y", MAX_COORDINATE, "m")?);
                let pose = Pose { x, y, heading: number("hdg", MAX_HEADING, "rad")? };
                let length = number("length", MAX_COORDINATE, "m")?;
                number("s", MAX_COORDINATE, "m")?;
                if empty {
                    return Err(fail(
                        at("geometry"),
                        "holds no <line/>, <arc/>, <spiral/>, <poly3/> or <paramPoly3/>".into(),
                    ));
                }
                geometry = Some((pose, length, line));
            }
            "line" | "arc" | "spiral" | "poly3" | "paramPoly3" if geometry.is_some() => {
                let (pose, length, _) = geometry.take().unwrap_or_default();
                let kind = name.to_string();
                let number = |key: &str| attribute(e, key).map_err(|r| fail(at(&kind), r));
                // a poly3 is refused here only for its length (its end is found when cut)
                let cubic = |c: Result<Cubic, CubicError>| {
                    let rule = format!("length {length} must be finite and > 0");
                    c.map(Geometry::Cubic).map_err(|_| fail(at(&kind), rule))
                };
                let geometry = match name {
                    "line" => Geometry::Segment(Segment::line(length)),
                    "arc" => Geometry::Segment(Segment::arc(length, number("curvature")?)),
                    "spiral" => Geometry::Segment(Segment::clothoid(
                        length,
                        number("curvStart")?,
                        number("curvEnd")?,
                    )),
                    "poly3" => {
                        let [a, b, c, d] = ["a", "b", "c", "d"].map(number);
                        cubic(Cubic::poly3(a?, b?, c?, d?, length))?
                    }
                    _ => {
                        let u = ["aU", "bU", "cU", "dU"].map(number);
                        let v = ["aV", "bV", "cV", "dV"].map(number);
                        let p_end = match text_attribute(e, "pRange").as_deref() {
                            None | Some("normalized") => 1.0,
                            Some("arcLength") => length,
                            Some(other) => {
                                let rule =
                                    format!("pRange=\"{other}\" must be arcLength or normalized");
                                return Err(fail(at(&kind), rule));
                            }
                        };
                        let [au, bu, cu, du] = u;
                        let [av, bv, cv, dv] = v;
                        let (u, v) = ([au?, bu?, cu?, du?], [av?, bv?, cv?, dv?]);
                        Geometry::Cubic(Cubic { u, v, p_end, arc: None })
                    }
                };
                legs.push((pose, geometry));
                where_.push(at(&kind));
            }
            // OpenDRIVE's additional data may stand anywhere
            "userData" | "include" | "dataQuality" => {}
            _ if geometry.is_some() => {
                let kind = name.to_string();
                let rule = "is not a geometry: a <geometry> holds <line/>, <arc/>, <spiral/>, \
                            <poly3/> or <paramPoly3/>";
                return Err(fail(at(&kind), rule.into()));
            }
            _ => {}
        }
    }
    let whole = |rule: &str| fail(String::new(), rule.into());
    if roads == 0 {
        return Err(whole("holds no <road>"));
    }
    if !found {
        let listed = ids.iter().take(LISTED_ROADS).map(|i| format!("\"{i}\""));
        let mut known: Vec<String> = listed.collect();
        if roads > LISTED_ROADS {
            known.push(format!("and {} more", roads - LISTED_ROADS));
        }
        let rule = format!(
            "has no road of id \"{road}\" (path_road); its {roads} roads: {}",
            known.join(", ")
        );
        return Err(whole(&rule));
    }
    let which =
        if road.is_empty() { "the first <road>".to_string() } else { format!("road \"{road}\"") };
    if plan_views == 0 {
        return Err(whole(&format!("{which} has no <planView>")));
    }
    if legs.is_empty() {
        return Err(whole(&format!("{which}'s <planView> holds no <geometry>")));
    }
    let chain =
        Chain::from_geometries(&legs).map_err(|e| chain_error(file, e, |k| where_[k].clone()))?;
    let warnings = joint_warnings(&chain, file, &road_id, |k| where_[k].clone());
    Ok(PathFile { chain, warnings, digest: digest(text.as_bytes()) })
}

/// The most road ids a refusal lists.
pub const LISTED_ROADS: usize = 10;

/// The deepest nesting read: an OpenDRIVE road nests about eight deep.
pub const MAX_DEPTH: usize = 256;

/// Every attribute of `e` well-formed (XML 1.0 section 3.1, AttValue): no `<`, every
/// reference declared (the five predefined entities, or a character XML allows).
fn legal_attributes(e: &BytesStart) -> Result<(), String> {
    for a in e.attributes() {
        let a = a.map_err(|e| format!("an attribute is not well-formed: {e}"))?;
        let key = a.key.as_ref().to_owned();
        if a.value.contains('<') {
            return Err(format!(
                "attribute {key} holds '<', which XML 1.0 forbids there (section 3.1)"
            ));
        }
        let value = a
            .normalized_value(quick_xml::XmlVersion::Explicit1_0)
            .map_err(|e| format!("attribute {key}: {e}"))?;
        if let Some(c) = value.chars().find(|&c| !legal_char(c)) {
            return Err(format!(
                "attribute {key} holds U+{:04X}, not a character XML 1.0 allows (section 2.2)",
                c as u32
            ));
        }
    }
    Ok(())
}

/// A reference in text: a predefined entity, or a character XML allows (no entity is
/// declared, a path file has no DTD).
fn legal_reference(r: &quick_xml::events::BytesRef) -> Result<(), String> {
    let name: &str = r;
    if matches!(name, "lt" | "gt" | "amp" | "apos" | "quot") {
        return Ok(());
    }
    match r.resolve_char_ref() {
        Ok(Some(c)) if legal_char(c) => Ok(()),
        Ok(Some(c)) => Err(format!(
            "&{name}; is U+{:04X}, not a character XML 1.0 allows (section 2.2)",
            c as u32
        )),
        Ok(None) => {
            Err(format!("&{name}; refers to an entity no declaration names (XML 1.0 section 4.1)"))
        }
        Err(e) => Err(format!("&{name};: {e}")),
    }
}

/// XML 1.0's Char (section 2.2).
fn legal_char(c: char) -> bool {
    matches!(c, '\t' | '\n' | '\r' | '\u{20}'..='\u{D7FF}' | '\u{E000}'..='\u{FFFD}' | '\u{10000}'..)
}

/// An attribute's text, if `e` has it (and it is well-formed).
fn text_attribute(e: &BytesStart, key: &str) -> Option<String> {
    e.attributes().flatten().find(|a| a.key.as_ref() == key).and_then(|a| {
        a.normalized_value(quick_xml::XmlVersion::Explicit1_0).ok().map(|v| v.into_owned())
    })
}

/// A finite number attribute.
fn attribute(e: &BytesStart, key: &str) -> Result<f64, String> {
    for a in e.attributes() {
        let a = a.map_err(|e| format!("an attribute is not well-formed: {e}"))?;
        if a.key.as_ref() == key {
            let value = a
                .normalized_value(quick_xml::XmlVersion::Explicit1_0)
                .map_err(|e| format!("{key}: {e}"))?
                .into_owned();
            let x: f64 =
                value.trim().parse().map_err(|_| format!("{key}=\"{value}\" is not a number"))?;
            return if x.is_finite() {
                Ok(x)
            } else {
                Err(format!("{key}=\"{value}\" must be finite"))
            };
        }
    }
    Err(format!("has no {key} attribute"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn xodr(geometries: &str) -> String {
        format!(
            "<?xml version=\"1.0\"?>\n<OpenDRIVE>\n<header/>\n<road length=\"1\" id=\"1\">\n\
             <planView>\n{geometries}</planView>\n</road>\n</OpenDRIVE>\n"
        )
    }

    #[test]
    fn a_plan_view_of_line_arc_and_spiral_reads_into_its_chain() {
        let text = xodr(
            "<geometry s=\"0\" x=\"1\" y=\"2\" hdg=\"0\" length=\"3\"><line/></geometry>\n\
             <geometry s=\"3\" x=\"4\" y=\"2\" hdg=\"0\" length=\"2\"><spiral curvStart=\"0\" curvEnd=\"0.5\"/></geometry>\n",
        );
        let chain = opendrive(&text, Path::new("r.xodr")).unwrap().chain;
        assert_eq!(chain.length(), 5.0);
        assert_eq!(chain.joints(), [3.0]);
        assert!((chain.point(5.0).curvature - 0.5).abs() < 1e-15);
    }

    /// Joints off by up to 0.01 m and 0.01 rad are read, each placed at its own pose, and
    /// warned of largest first, with a summary past ten; beyond, the largest is refused
    /// with the count over the limits.
    #[test]
    fn gaps_and_kinks_within_the_limits_are_warned_of_largest_first() {
        let row_at = |x: f64, y: f64, hdg: f64| {
            format!("<geometry s=\"0\" x=\"{x}\" y=\"{y}\" hdg=\"{hdg}\" length=\"1\"><line/></geometry>\n")
        };
        let row = |x: f64, hdg: f64| row_at(x, 0.0, hdg);
        // unit lines, each starting its gap (along x) and kink off the previous one's end
        let (gaps, kinks) = ([0.0, 2e-3, 5e-6, 1e-12, 9e-3], [0.0, 0.0, 3e-3, 0.0, -1e-8]);
        let (mut rows, mut end) = (String::new(), (0.0f64, 0.0f64, 0.0f64));
        for k in 0..5 {
            let (x, y, h) = (end.0 + gaps[k], end.1, end.2 + kinks[k]);
            rows += &row_at(x, y, h);
            end = (x + h.cos(), y + h.sin(), h);
        }
        let read = opendrive(&xodr(&rows), Path::new("r.xodr")).unwrap();
        assert_eq!(read.chain.discontinuities().len(), 3, "1e-12 m is continuous");
        assert_eq!(read.warnings.len(), 3);
        assert!(read.warnings[0].starts_with("r.xodr: road 1: the joint at s = 4 m, before <line> at line 10: a gap of 9.000e-3 m and a kink of -1.000e-8 rad, tolerated"), "{:?}", read.warnings);
        assert!(read.warnings[1].contains("s = 1 m, before <line> at line 7: a gap of 2.000e-3 m"));
        assert!(read.warnings[2].contains("a gap of 5.000e-6 m and a kink of 3.000e-3 rad"));
        // the second segment starts where its pose says, 2e-3 m on
        assert_eq!(read.chain.point(1.0).x, 1.002);
        let many: String = (0..13).map(|k| row(k as f64 * 1.001, 0.0)).collect();
        let read = opendrive(&xodr(&many), Path::new("r.xodr")).unwrap();
        assert_eq!(read.warnings.len(), 13);
        assert!(
            read.warnings[12].contains(
                "road 1: 12 joints with a gap or a kink in all, the largest gap 1.000e-3 m"
            ),
            "{}",
            read.warnings[12]
        );
        let over: String =
            [row(0.0, 0.0), row(1.02, 0.0), row(2.05, 0.0), row(3.06, 0.02)].concat();
        let err = opendrive(&xodr(&over), Path::new("r.xodr")).unwrap_err().to_string();
        assert!(err.starts_with("r.xodr: <line> at line 8: segment 2 starts 3.000e-2 m"), "{err}");
        assert!(
            err.contains("(the largest of 3 joints over the limits, 0.01 m and 0.01 rad)"),
            "{err}"
        );
        let kink = [row(0.0, 0.0), row(1.0, 0.02)].concat();
        let err = opendrive(&xodr(&kink), Path::new("r.xodr")).unwrap_err().to_string();
        assert!(err.contains("segment 1 starts 2.000e-2 rad off the heading"), "{err}");
    }

    /// A paramPoly3 (both ranges) and a poly3 read into pieces whose points are the
    /// polynomials' at the parameter of their arc length, found here independently (Simpson's
    /// rule of the speed, 20,000 panels, and bisection): position and heading to 1e-12, the
    /// length to 1e-12 relative.
    #[test]
    fn a_param_poly3_and_a_poly3_are_followed_at_their_true_arc_length() {
        let (u, v) = ([0.5, 20.0, 0.0, 0.0], [0.2, 0.0, 3.0, -2.0]);
        let frame = (1.0f64, 2.0f64, 0.4f64);
        // the curve of parameter t in [0, 1]; the poly3 is the same with u = 20 t, no offset
        let rates = |k: usize, t: f64| {
            let du = if k == 2 { 20.0 } else { (3.0 * u[3] * t + 2.0 * u[2]) * t + u[1] };
            (du, (3.0 * v[3] * t + 2.0 * v[2]) * t + v[1])
        };
        for k in 0..3 {
            let arc = |to: f64| {
                let (n, f) = (20_000, |t: f64| {
                    let (du, dv) = rates(k, t);
                    du.hypot(dv)
                });
                let h = to / n as f64;
                let simpson = |a: f64| h / 6.0 * (f(a) + 4.0 * f(a + 0.5 * h) + f(a + h));
                (0..n).map(|i| simpson(i as f64 * h)).sum::<f64>()
            };
            let length = arc(1.0);
            let shape = match k {
                0 => format!("<paramPoly3 aU=\"{}\" bU=\"{}\" cU=\"0\" dU=\"0\" aV=\"{}\" bV=\"0\" cV=\"{}\" dV=\"{}\" pRange=\"normalized\"/>", u[0], u[1], v[0], v[2], v[3]),
                1 => format!("<paramPoly3 aU=\"{}\" bU=\"{}\" cU=\"0\" dU=\"0\" aV=\"{}\" bV=\"0\" cV=\"{}\" dV=\"{}\" pRange=\"arcLength\"/>", u[0], u[1] / length, v[0], v[2] / length.powi(2), v[3] / length.powi(3)),
                _ => format!("<poly3 a=\"{}\" b=\"0\" c=\"{}\" d=\"{}\"/>", v[0], v[2] / 400.0, v[3] / 8000.0),
            };
            let text = xodr(&format!(
                "<geometry s=\"0\" x=\"{}\" y=\"{}\" hdg=\"{}\" length=\"{length}\">{shape}</geometry>\n",
                frame.0, frame.1, frame.2
            ));
            let chain = opendrive(&text, Path::new("p.xodr")).unwrap().chain;
            let relative = (chain.length() - length).abs() / length;
            assert!(relative < 1e-12, "{k}: {} vs {length}", chain.length());
            for i in 0..=16 {
                let s = length * i as f64 / 16.0;
                let (mut lo, mut hi) = (0.0, 1.0);
                for _ in 0..60 {
                    let mid = 0.5 * (lo + hi);
                    (lo, hi) = if arc(mid) < s { (mid, hi) } else { (lo, mid) };
                }
                let t = 0.5 * (lo + hi);
                let value = |c: &[f64; 4]| ((c[3] * t + c[2]) * t + c[1]) * t + c[0];
                let pu = if k == 2 { 20.0 * t } else { value(&u) };
                let (du, dv) = rates(k, t);
                let (sin, cos) = frame.2.sin_cos();
                let (x, y) =
                    (frame.0 + cos * pu - sin * value(&v), frame.1 + sin * pu + cos * value(&v));
                let p = chain.point(s);
                let err = (p.x - x).hypot(p.y - y);
                assert!(err < 1e-12, "{k} s {s}: {err:e}");
                assert!((p.heading - (frame.2 + dv.atan2(du))).abs() < 1e-12, "{k} s {s}");
            }
        }
    }

    /// `path_road` picks a road by its id, whatever its place; an id no road has is refused
    /// with the ids there are.
    #[test]
    fn a_road_is_chosen_by_its_id_and_a_missing_id_names_those_there_are() {
        let road = |id: &str, x: f64| {
            format!("<road id=\"{id}\" length=\"2\"><planView><geometry s=\"0\" x=\"{x}\" y=\"0\" hdg=\"0\" length=\"2\"><line/></geometry></planView></road>\n")
        };
        let text = format!(
            "<OpenDRIVE>\n{}{}{}</OpenDRIVE>\n",
            road("7", 1.0),
            road("a b", 2.0),
            road("3", 3.0)
        );
        let file = Path::new("town.xodr");
        let start = |id: &str| opendrive_road(&text, file, id).unwrap().chain.start().x;
        assert_eq!((start(""), start("7"), start("a b"), start("3")), (1.0, 1.0, 2.0, 3.0));
        let err = opendrive_road(&text, file, "12").unwrap_err().to_string();
        assert_eq!(
            err,
            "town.xodr: has no road of id \"12\" (path_road); its 3 roads: \"7\", \"a b\", \"3\""
        );
        let many: String = (0..14).map(|k| road(&k.to_string(), 0.0)).collect();
        let err = opendrive_road(&format!("<OpenDRIVE>{many}</OpenDRIVE>"), file, "x").unwrap_err();
        assert!(err.to_string().ends_with("its 14 roads: \"0\", \"1\", \"2\", \"3\", \"4\", \"5\", \"6\", \"7\", \"8\", \"9\", and 4 more"), "{err}");
        let bare = "<OpenDRIVE><road id=\"1\"/><road id=\"2\"><planView/></road></OpenDRIVE>";
        let err = opendrive_road(bare, file, "2").unwrap_err().to_string();
        assert_eq!(err, "town.xodr: road \"2\"'s <planView> holds no <geometry>");
    }

    #[test]
    fn refusals_name_the_file_the_element_and_the_rule() {
        let file = Path::new("road.xodr");
        let err = |g: &str| opendrive(&xodr(g), file).unwrap_err().to_string();
        let geometry = |shape: &str| {
            format!("<geometry s=\"0\" x=\"0\" y=\"0\" hdg=\"0\" length=\"1\">{shape}</geometry>\n")
        };
        let poly = err(&geometry("<poly3 a=\"0\" b=\"0\" c=\"0\"/>"));
        assert_eq!(poly, "road.xodr: <poly3> at line 6: has no d attribute");
        let cusp = err(&geometry(
            "<paramPoly3 aU=\"0\" bU=\"0\" cU=\"1\" dU=\"0\" aV=\"0\" bV=\"0\" cV=\"0\" dV=\"1\"/>",
        ));
        assert_eq!(cusp, "road.xodr: <paramPoly3> at line 6: segment 0: the curve stops (its derivative vanishes, so it has no heading there) or turns too sharply to be followed");
        let range = err(&geometry("<paramPoly3 aU=\"0\" bU=\"1\" cU=\"0\" dU=\"0\" aV=\"0\" bV=\"0\" cV=\"0\" dV=\"0\" pRange=\"unit\"/>"));
        assert_eq!(
            range,
            "road.xodr: <paramPoly3> at line 6: pRange=\"unit\" must be arcLength or normalized"
        );
        let gap = err("<geometry s=\"0\" x=\"0\" y=\"0\" hdg=\"0\" length=\"1\"><line/></geometry>\n\
                       <geometry s=\"1\" x=\"1.011\" y=\"0\" hdg=\"0\" length=\"1\"><line/></geometry>\n");
        assert!(
            gap.starts_with("road.xodr: <line> at line 7: segment 1 starts 1.100e-2 m"),
            "{gap}"
        );
        let nan =
            err("<geometry s=\"0\" x=\"0\" y=\"0\" hdg=\"0\" length=\"NaN\"><line/></geometry>\n");
        assert!(nan.contains("<geometry> at line 6: length=\"NaN\" must be finite"), "{nan}");
        let zero =
            err("<geometry s=\"0\" x=\"0\" y=\"0\" hdg=\"0\" length=\"0\"><line/></geometry>\n");
        assert!(
            zero.contains("<line> at line 6: segment 0: length 0 must be finite and > 0"),
            "{zero}"
        );
        let broken = opendrive("<OpenDRIVE><road></OpenDRIVE>", file).unwrap_err().to_string();
        assert!(broken.starts_with("road.xodr: line 1: not well-formed XML"), "{broken}");
        let none = opendrive("<OpenDRIVE/>", file).unwrap_err().to_string();
        assert_eq!(none, "road.xodr: holds no <road>");
        let far = err(
            "<geometry s=\"0\" x=\"0\" y=\"0\" hdg=\"1e300\" length=\"1\"><line/></geometry>\n",
        );
        assert_eq!(far, "road.xodr: <geometry> at line 6: hdg=\"1e300\" is beyond 1e6 rad, where f64 no longer keeps a path to 1.2e-7 m");
        let wide =
            err("<geometry s=\"0\" x=\"-2e9\" y=\"0\" hdg=\"0\" length=\"1\"><line/></geometry>\n");
        assert!(wide.contains("x=\"-2e9\" is beyond 1e9 m"), "{wide}");
        // a heading within the bound (the same arc as -2.1839 rad) is read as it is
        assert!(opendrive(&xodr("<geometry s=\"0\" x=\"0\" y=\"0\" hdg=\"999998.1\" length=\"1\"><line/></geometry>\n"), file).is_ok());
        let unknown =
            err("<geometry s=\"0\" x=\"0\" y=\"0\" hdg=\"0\" length=\"1\"><circle/></geometry>\n");
        assert!(unknown.contains("<circle> at line 6: is not a geometry"), "{unknown}");
    }

    #[test]
    fn a_segment_table_reads_and_its_faults_name_the_line() {
        let file = Path::new("p.csv");
        let chain = csv("# a path\nx,y,heading\n", file);
        assert!(chain.is_err(), "a header row is no start pose");
        let chain = csv("0,0,0\nline,2\narc,1,0.5\nclothoid,1,0.5,0\n", file).unwrap();
        assert_eq!(chain.length(), 4.0);
        let err = |t: &str| csv(t, file).unwrap_err().to_string();
        assert_eq!(
            err("0,0,0\nline,2\nspline,1,0,0\n"),
            "p.csv: line 3: kind \"spline\": must be line, arc or clothoid"
        );
        assert_eq!(
            err("0,0,0\nline,-2\n"),
            "p.csv: line 2: segment 0: length -2 must be finite and > 0"
        );
        assert_eq!(err("0,0,0\narc,1,inf\n"), "p.csv: line 2: the curvature inf must be finite");
        assert_eq!(
            err("0,0,-1e7\nline,1\n"),
            "p.csv: line 1: heading -1e7 is beyond 1e6 rad, where f64 no longer keeps a path to 1.2e-7 m"
        );
        assert!(err("0,0,0\nline,1e10\n").contains("line 2: the length 1e10 is beyond 1e9 m"));
        assert_eq!(
            err("0,0,0\narc,1,0.5,0.4\n"),
            "p.csv: line 2: an arc's curvature is constant: start and end equal"
        );
    }
}
