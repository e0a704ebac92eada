//! `cargo run --release -p build-fmu`: for each FMU of the registry ([`FMUS`]: DiffDriveRobot,
//! DiffDrivePlant, AdaptivePathController) builds the release library, writes and checks
//! `modelDescription.xml`, and packs `target/fmu/<modelIdentifier>.fmu` (FMI 2.0, section
//! 2.4: a deflated zip with the XML at the root and `binaries/linux64/<modelIdentifier>.so`)
//! and `target/fmu/fmi3/<modelIdentifier>.fmu` (FMI 3.0, section 2.5: the FMI 3.0 XML and
//! the same library under `binaries/x86_64-linux/`, since each library exports both
//! standards' functions), and lists the model identifiers in `target/fmu/fmus.txt` for the
//! tests.
//!
//! `-- --all-platforms` also cross-builds each library for every platform of
//! [`platforms::CROSS`] (linux32, win64, win32, aarch64-linux) into the same FMU;
//! `-- --platform-tests` also builds, for every platform built (with `--all-platforms`: all), the
//! programs the platform tests run under wine and qemu into `target/platform-tests/<folder>/`:
//! `fmu-run`, `fmu-bridge`, the `PanicProbe` library and the Rust unit tests of the FMU crates.
//!
//! `-- --macos` also builds the macOS libraries ([`macos`]: x86_64 and arm64, a universal
//! `binaries/darwin64/` file in FMI 2.0, `x86_64-darwin` and `aarch64-darwin` in FMI 3.0).
//!
//! `cargo run --release -p build-fmu -- --cross-check DIR` also writes the fmi-cross-check
//! layout `DIR/fmus/2.0/cs/linux64/build-fmu/<version>/<Model>/`: the FMU, `_ref.opt`,
//! `_ref.csv` from the independent scipy solution of `tests/support/reference.py` (run with the
//! project's `.venv`), `_in.csv` for the FMUs with inputs, and a README.

mod macos;
mod platforms;

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

use build_fmu::ssp;
use fmu_registry::{Fmu, EXAMPLES, FMUS};
use model_description::{Causality, Fmi, ModelDescription};
use platforms::{Platform, CROSS, HOST};
use zip::write::SimpleFileOptions;

type Result<T> = std::result::Result<T, String>;

/// The crates besides the FMUs' whose unit tests the platform tests run on each platform.
const UNIT_TESTED: [&str; 5] =
    ["diffdrive-model", "fmi-glue", "model-description", "robot-common", "fmu-registry"];

fn workspace_root() -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    root.canonicalize().unwrap_or(root)
}

/// Writes and checks `target/fmu/<system>.ssp` from the FMUs just built.
fn build_system(root: &Path) -> Result<PathBuf> {
    let out = root.join("target").join("fmu");
    let read = |identifier: &str| {
        let path = out.join(format!("{identifier}.fmu"));
        fs::read(&path).map_err(|e| format!("{}: {e}", path.display()))
    };
    let archive = ssp::system::archive(&read)?;
    let problems = ssp::check(&archive);
    let name = ssp::system::NAME;
    if !problems.is_empty() {
        return Err(format!("{name}.ssp has problems:\n  {}", problems.join("\n  ")));
    }
    let path = out.join(format!("{name}.ssp"));
    fs::write(&path, archive).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(path)
}

/// Builds the library of the FMU crate `package` for `platform` (its example target, the
/// cdylib with the FMI functions, named as the crate); returns its bytes.
fn build_library(root: &Path, platform: &Platform, package: &str) -> Result<Vec<u8>> {
    let name = package.replace('-', "_");
    let built = platform.cargo(root, &["build", "--example", &name, "-p", package])?;
    let library = built.file(&name, &format!(".{}", platform.extension()))?;
    fs::read(library).map_err(|e| format!("{}: {e}", library.display()))
}

/// What an FMU carries besides its description and library (FMI 2.0, section 2.4).
struct Extras {
    documentation: String,
    icon: Option<Vec<u8>>,
    /// `resources/<name>` entries
    resources: Vec<(String, Vec<u8>)>,
}

/// One `binaries/<folder>/<modelIdentifier>.<ext>` entry per platform.
type Libraries = Vec<(String, Vec<u8>)>;

fn pack(fmu: &Path, xml: &str, libraries: &Libraries, extras: &Extras) -> Result<()> {
    let file = fs::File::create(fmu).map_err(|e| format!("{}: {e}", fmu.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    let options = SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .unix_permissions(0o644);
    let mut entries: Vec<(&str, &[u8])> = vec![("modelDescription.xml", xml.as_bytes())];
    entries.extend(libraries.iter().map(|(name, bytes)| (name.as_str(), bytes.as_slice())));
    entries.push(("documentation/index.html", extras.documentation.as_bytes()));
    if let Some(icon) = &extras.icon {
        entries.push(("model.png", icon));
    }
    entries.extend(extras.resources.iter().map(|(name, bytes)| (name.as_str(), bytes.as_slice())));
    for (name, bytes) in entries {
        zip.start_file(name, options).map_err(|e| e.to_string())?;
        zip.write_all(bytes).map_err(|e| e.to_string())?;
    }
    zip.finish().map_err(|e| e.to_string())?;
    Ok(())
}

/// Builds, checks and packs one FMU with the libraries of `platforms` into `out` (FMI 2.0)
/// and `out/fmi3` (FMI 3.0).
fn build(
    root: &Path,
    out: &Path,
    platforms: &[&Platform],
    with_macos: bool,
    fmu: &Fmu,
) -> Result<PathBuf> {
    let description = (fmu.description)();
    let xml = model_description::to_xml(&description);
    let problems = model_description::check(&xml, &description);
    let identifier = description.model_identifier;
    if !problems.is_empty() {
        let problems = problems.join("\n  ");
        return Err(format!("{identifier}: modelDescription.xml has problems:\n  {problems}"));
    }
    let mut libraries = Libraries::new();
    for platform in platforms {
        let name = format!("binaries/{}/{identifier}.{}", platform.folder, platform.extension());
        libraries.push((name, build_library(root, platform, fmu.package)?));
    }
    let mut libraries3: Libraries = platforms
        .iter()
        .zip(&libraries)
        .map(|(platform, (name, bytes))| {
            (name.replacen(platform.folder, platform.fmi3_folder, 1), bytes.clone())
        })
        .collect();
    if with_macos {
        let (two, three) = macos::libraries(root, fmu.package, identifier)?;
        libraries.extend(two);
        libraries3.extend(three);
    }
    let out3 = out.join("fmi3");
    fs::create_dir_all(&out3).map_err(|e| e.to_string())?;
    fs::write(out.join(format!("{identifier}.xml")), &xml).map_err(|e| e.to_string())?;
    let path = out.join(format!("{identifier}.fmu"));
    let intro = pages(fmu)?;
    let icon = match fmu.info.icon {
        Some(file) => {
            let path = fmu.file(file);
            Some(fs::read(&path).map_err(|e| format!("{}: {e}", path.display()))?)
        }
        None => None,
    };
    let mut resources = Vec::new();
    for (file, path) in fmu.resources() {
        let bytes = fs::read(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        resources.push((format!("resources/{file}"), bytes));
    }
    let extras = |fmi| Extras {
        documentation: model_description::to_html(&description, &intro, fmi, icon.is_some()),
        icon: icon.clone(),
        resources: resources.clone(),
    };
    pack(&path, &xml, &libraries, &extras(Fmi::V2))?;
    // FMI 3.0: the same libraries under the FMI 3.0 platform folders
    let xml3 = model_description::to_xml3(&description);
    fs::write(out3.join(format!("{identifier}.xml")), &xml3).map_err(|e| e.to_string())?;
    pack(&out3.join(format!("{identifier}.fmu")), &xml3, &libraries3, &extras(Fmi::V3))?;
    Ok(path)
}

/// One model's folder of the fmi-cross-check layout.
fn cross_check(root: &Path, dir: &Path, fmu: &Path, md: &ModelDescription) -> Result<()> {
    let id = md.model_identifier;
    let version = env!("CARGO_PKG_VERSION");
    let out = dir.join(format!("fmus/2.0/cs/linux64/build-fmu/{version}/{id}"));
    fs::create_dir_all(&out).map_err(|e| format!("{}: {e}", out.display()))?;
    fs::copy(fmu, out.join(format!("{id}.fmu"))).map_err(|e| e.to_string())?;
    let de = &md.default_experiment;
    let opt = format!(
        "StartTime,{}\nStopTime,{}\nStepSize,{}\nRelTol,{}\n",
        de.start_time, de.stop_time, de.step_size, de.tolerance
    );
    fs::write(out.join(format!("{id}_ref.opt")), opt).map_err(|e| e.to_string())?;
    let python = root.join(".venv/bin/python");
    if !python.exists() {
        return Err(format!("{} is missing: run scripts/setup-venv first", python.display()));
    }
    let has_inputs = md.variables.iter().any(|v| v.causality == Causality::Input);
    let mut cmd = Command::new(python);
    cmd.current_dir(root)
        .arg("tests/support/reference.py")
        .arg(id)
        .arg(out.join(format!("{id}_ref.csv")));
    if has_inputs {
        cmd.arg(out.join(format!("{id}_in.csv")));
    }
    let status = cmd.status().map_err(|e| format!("cannot run the reference: {e}"))?;
    if !status.success() {
        return Err(format!("the reference solution of {id} failed: {status}"));
    }
    let readme = format!(
        "# {id}\n\n{}\n\nExported by build-fmu {version} (Rust). `{id}_ref.csv` is an \
         independent solution (scipy DOP853, rtol = atol = 1e-13) of the paper's equations, \
         not the FMU's own output{}. See `documentation/index.html` inside the FMU.\n",
        md.description,
        if has_inputs { "; the inputs are held at the values of `_in.csv`" } else { "" }
    );
    fs::write(out.join("README.md"), readme).map_err(|e| e.to_string())?;
    Ok(())
}

/// The programs the platform tests run on `platform`, into `target/platform-tests/<folder>/`
/// (for a cross platform also the unit tests, in its `unit-tests/`), with wine's stand-in
/// bcryptprimitives.dll beside the Windows ones.
fn platform_tests(root: &Path, platform: &Platform) -> Result<()> {
    let out = root.join("target/platform-tests").join(platform.folder);
    let unit = out.join("unit-tests");
    fs::create_dir_all(&out).map_err(|e| format!("{}: {e}", out.display()))?;
    let copy = |from: &Path, to: PathBuf| {
        fs::copy(from, &to)
            .map(|_| ())
            .map_err(|e| format!("{} -> {}: {e}", from.display(), to.display()))
    };
    let programs = platform.cargo(root, &["build", "-p", "fmu-importer", "--bins"])?;
    for name in ["fmu-run", "fmu-bridge"] {
        let exe = platform.executable(name);
        copy(programs.file(&exe, "")?, out.join(&exe))?;
    }
    let probe = platform.cargo(root, &["build", "-p", "panic-probe"])?;
    let ext = platform.extension();
    copy(probe.file("panic_probe", &format!(".{ext}"))?, out.join(format!("PanicProbe.{ext}")))?;
    if platform.folder != HOST.folder {
        // only this build's test executables (their names carry a hash that changes)
        let _ = fs::remove_dir_all(&unit);
        fs::create_dir_all(&unit).map_err(|e| format!("{}: {e}", unit.display()))?;
        // the crates the FMUs are made of, and every FMU's own
        let mut crates = vec!["test", "--no-run"];
        for krate in UNIT_TESTED.iter().chain(FMUS.iter().chain(EXAMPLES).map(|f| &f.package)) {
            crates.extend(["-p", krate]);
        }
        let tests = platform.cargo(root, &crates)?;
        for exe in &tests.executables {
            copy(exe, unit.join(exe.file_name().unwrap_or_default()))?;
        }
    }
    if platform.is_windows() {
        wine_shim(root, platform, &out)?;
        copy(&out.join("bcryptprimitives.dll"), unit.join("bcryptprimitives.dll"))?;
    }
    Ok(())
}

/// Builds tests/wine-shim's bcryptprimitives.dll into `dir`: wine 8.0 lacks it, Windows 10
/// has it. Test-only: never packed into an FMU.
fn wine_shim(root: &Path, platform: &Platform, dir: &Path) -> Result<()> {
    let shim = root.join("tests/wine-shim");
    let (gcc, def) = if platform.folder == "win64" {
        ("x86_64-w64-mingw32-gcc", "bcryptprimitives.def")
    } else {
        ("i686-w64-mingw32-gcc", "bcryptprimitives-i686.def")
    };
    let status = Command::new(gcc)
        .args(["-O2", "-shared", "-Wl,--kill-at", "-o"])
        .arg(dir.join("bcryptprimitives.dll"))
        .arg(shim.join("bcryptprimitives.c"))
        .arg(shim.join(def))
        .arg("-ladvapi32")
        .status()
        .map_err(|e| format!("cannot run {gcc}: {e} (run scripts/install-cross once)"))?;
    if !status.success() {
        return Err(format!("{gcc} failed on the wine shim: {status}"));
    }
    Ok(())
}

struct Options {
    all_platforms: bool,
    /// also the macOS libraries (opt-in: built and checked here, never loaded)
    macos: bool,
    platform_tests: bool,
    cross_check: Option<PathBuf>,
    /// check this SSP archive only (`--check-ssp FILE`)
    check_ssp: Option<PathBuf>,
}

fn parse(args: &[String]) -> Option<Options> {
    let mut o = Options {
        all_platforms: false,
        macos: false,
        platform_tests: false,
        cross_check: None,
        check_ssp: None,
    };
    let mut args = args.iter();
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "--all-platforms" => o.all_platforms = true,
            "--macos" => o.macos = true,
            "--platform-tests" => o.platform_tests = true,
            "--cross-check" => o.cross_check = Some(PathBuf::from(args.next()?)),
            "--check-ssp" => o.check_ssp = Some(PathBuf::from(args.next()?)),
            _ => return None,
        }
    }
    Some(o)
}

/// The FMU's own documentation pages (its model names them), in order.
fn pages(fmu: &Fmu) -> Result<String> {
    let read = |page: &&str| {
        let path = fmu.file(page);
        fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))
    };
    Ok(fmu.info.documentation.iter().map(read).collect::<Result<Vec<_>>>()?.concat())
}

/// The calling-sequence tables of the glue's masks: `calling-sequence.json` for the tests of
/// the built FMUs, `calling-sequence.md` for the book (`scripts/docs` includes it).
fn write_calling_sequence(out: &Path) -> Result<()> {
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
fn write_variables(out: &Path) -> Result<()> {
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

fn run(options: &Options) -> Result<Vec<PathBuf>> {
    let root = workspace_root();
    let mut platforms = vec![&HOST];
    if options.all_platforms {
        platforms.extend(CROSS.iter());
    }
    let mut built = Vec::new();
    let out = root.join("target").join("fmu");
    // the example FMUs are tested like the others, never shipped: not cross-checked, not in
    // the SSP archive
    for (fmus, out, shipped) in [(FMUS, out.clone(), true), (EXAMPLES, out.join("examples"), false)]
    {
        for fmu in fmus {
            let path = build(&root, &out, &platforms, options.macos, fmu)?;
            if let Some(dir) = options.cross_check.as_ref().filter(|_| shipped) {
                cross_check(&root, dir, &path, &(fmu.description)())?;
            }
            built.push(path);
        }
        // the list the tests of the built FMUs read, so that each one is tested
        let names: Vec<&str> = fmus.iter().map(|f| f.identifier).collect();
        let list = out.join("fmus.txt");
        fs::write(&list, names.join("\n") + "\n")
            .map_err(|e| format!("{}: {e}", list.display()))?;
    }
    built.push(build_system(&root)?);
    write_calling_sequence(&root.join("target").join("fmu"))?;
    write_variables(&root.join("target").join("fmu"))?;
    if options.platform_tests {
        for platform in &platforms {
            platform_tests(&root, platform)?;
        }
    }
    Ok(built)
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(options) = parse(&args) else {
        eprintln!(
            "usage: build-fmu [--all-platforms] [--macos] [--platform-tests] [--cross-check DIR] | --check-ssp FILE"
        );
        return ExitCode::from(2);
    };
    if let Some(file) = &options.check_ssp {
        let problems = match fs::read(file) {
            Ok(bytes) => ssp::check(&bytes),
            Err(e) => vec![format!("cannot read it: {e}")],
        };
        for p in &problems {
            eprintln!("{}: {p}", file.display());
        }
        if problems.is_empty() {
            println!("{}: no problems", file.display());
            return ExitCode::SUCCESS;
        }
        return ExitCode::FAILURE;
    }
    match run(&options) {
        Ok(fmus) => {
            for fmu in fmus {
                println!("built {}", fmu.display());
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("build-fmu: {e}");
            ExitCode::FAILURE
        }
    }
}
