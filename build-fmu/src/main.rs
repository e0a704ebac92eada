//! `cargo run --release -p build-fmu`: for each FMU of the crate (DiffDriveRobot,
//! DiffDrivePlant, AdaptivePathController) builds the release library, writes and checks
//! `modelDescription.xml`, and packs `target/fmu/<modelIdentifier>.fmu` (FMI 2.0, section
//! 2.4: a deflated zip with the XML at the root and `binaries/linux64/<modelIdentifier>.so`).
//!
//! `cargo run --release -p build-fmu -- --cross-check DIR` also writes the fmi-cross-check
//! layout `DIR/fmus/2.0/cs/linux64/build-fmu/<version>/<Model>/`: the FMU, `_ref.opt`,
//! `_ref.csv` from the independent scipy solution of `tests/reference.py` (run with the
//! project's `.venv`), `_in.csv` for the FMUs with inputs, and a README.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

use diffdrive_fmu::adaptive_controller::AdaptivePathController;
use diffdrive_fmu::fmi;
use diffdrive_fmu::plant::DiffDrivePlant;
use diffdrive_fmu::robot::Robot;
use model_description::{Causality, ModelDescription};
use zip::write::SimpleFileOptions;

type Result<T> = std::result::Result<T, String>;

fn workspace_root() -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    root.canonicalize().unwrap_or(root)
}

/// Builds the cdylib in release mode with the feature that selects the FMU and returns the
/// path of the shared library.
fn build_library(root: &Path, feature: Option<&str>) -> Result<PathBuf> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let mut args = vec!["build", "--release", "--lib", "-p", "diffdrive-fmu"];
    if let Some(f) = feature {
        args.extend(["--features", f]);
    }
    let status = Command::new(cargo)
        .current_dir(root)
        .args(args)
        .status()
        .map_err(|e| format!("cannot run cargo: {e}"))?;
    if !status.success() {
        return Err(format!("cargo build of the FMU library failed: {status}"));
    }
    let target = std::env::var("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|_| root.join("target"));
    Ok(target.join("release").join("libdiffdrive_fmu.so"))
}

/// What an FMU carries besides its description and library (FMI 2.0, section 2.4).
struct Extras {
    documentation: String,
    icon: &'static [u8],
}

const ICON: &[u8] = include_bytes!("../../modelDescription/assets/model.png");
const CORRECTIONS: &str = include_str!("../../modelDescription/docs/paper-corrections.html");

/// The model's own introduction for documentation/index.html.
fn intro(identifier: &str) -> &'static str {
    match identifier {
        "DiffDriveRobot" => include_str!("../../modelDescription/docs/DiffDriveRobot.html"),
        "DiffDrivePlant" => include_str!("../../modelDescription/docs/DiffDrivePlant.html"),
        _ => include_str!("../../modelDescription/docs/AdaptivePathController.html"),
    }
}

fn pack(fmu: &Path, xml: &str, library: &[u8], identifier: &str, extras: &Extras) -> Result<()> {
    let file = fs::File::create(fmu).map_err(|e| format!("{}: {e}", fmu.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    let options = SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .unix_permissions(0o644);
    let entries: [(String, &[u8]); 4] = [
        ("modelDescription.xml".into(), xml.as_bytes()),
        (format!("binaries/linux64/{identifier}.so"), library),
        ("documentation/index.html".into(), extras.documentation.as_bytes()),
        ("model.png".into(), extras.icon),
    ];
    for (name, bytes) in entries {
        zip.start_file(name.as_str(), options).map_err(|e| e.to_string())?;
        zip.write_all(bytes).map_err(|e| e.to_string())?;
    }
    zip.finish().map_err(|e| e.to_string())?;
    Ok(())
}

/// Builds, checks and packs one FMU.
fn build(root: &Path, feature: Option<&str>, description: ModelDescription) -> Result<PathBuf> {
    let xml = model_description::to_xml(&description);
    let problems = model_description::check(&xml, &description);
    let identifier = description.model_identifier;
    if !problems.is_empty() {
        let problems = problems.join("\n  ");
        return Err(format!("{identifier}: modelDescription.xml has problems:\n  {problems}"));
    }
    let library_path = build_library(root, feature)?;
    let library =
        fs::read(&library_path).map_err(|e| format!("{}: {e}", library_path.display()))?;
    let out = root.join("target").join("fmu");
    fs::create_dir_all(&out).map_err(|e| e.to_string())?;
    fs::write(out.join(format!("{identifier}.xml")), &xml).map_err(|e| e.to_string())?;
    let fmu = out.join(format!("{identifier}.fmu"));
    let intro = format!("{}\n{CORRECTIONS}", intro(identifier));
    let extras =
        Extras { documentation: model_description::to_html(&description, &intro), icon: ICON };
    pack(&fmu, &xml, &library, identifier, &extras)?;
    Ok(fmu)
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
        "StartTime,{}\nStopTime,{}\nStepSize,{}\nRelTol,1e-6\n",
        de.start_time, de.stop_time, de.step_size
    );
    fs::write(out.join(format!("{id}_ref.opt")), opt).map_err(|e| e.to_string())?;
    let python = root.join(".venv/bin/python");
    if !python.exists() {
        return Err(format!("{} is missing: run scripts/setup-venv first", python.display()));
    }
    let has_inputs = md.variables.iter().any(|v| v.causality == Causality::Input);
    let mut cmd = Command::new(python);
    cmd.current_dir(root).arg("tests/reference.py").arg(id).arg(out.join(format!("{id}_ref.csv")));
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

fn run(cross_check_dir: Option<PathBuf>) -> Result<Vec<PathBuf>> {
    let root = workspace_root();
    let models = [
        (None, fmi::description::<Robot>()),
        (Some("plant"), fmi::description::<DiffDrivePlant>()),
        (Some("controller"), fmi::description::<AdaptivePathController>()),
    ];
    let mut built = Vec::new();
    for (feature, md) in models {
        let fmu = build(&root, feature, md.clone())?;
        if let Some(dir) = &cross_check_dir {
            cross_check(&root, dir, &fmu, &md)?;
        }
        built.push(fmu);
    }
    Ok(built)
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let cross_check_dir = match args.as_slice() {
        [] => None,
        [flag, dir] if flag == "--cross-check" => Some(PathBuf::from(dir)),
        _ => {
            eprintln!("usage: build-fmu [--cross-check DIR]");
            return ExitCode::from(2);
        }
    };
    match run(cross_check_dir) {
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
