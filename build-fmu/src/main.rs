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
//!
//! Here: the arguments and the order of the work; [`pack`]: one FMU built, described and
//! packed; [`platforms`], [`macos`]: the toolchains; [`cross_check`]: the cross-check
//! layout; [`platform_tests`]: the programs the platform tests run; [`tables`]: the tables
//! of the tests and the book; the SSP archive is the library's ([`ssp`]).

mod cross_check;
mod macos;
mod pack;
mod platform_tests;
mod platforms;
mod tables;

use std::fs;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use build_fmu::ssp;
use fmu_registry::{EXAMPLES, FMUS};
use platforms::{CROSS, HOST};

type Result<T> = std::result::Result<T, String>;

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
            let path = pack::build(&root, &out, &platforms, options.macos, fmu)?;
            if let Some(dir) = options.cross_check.as_ref().filter(|_| shipped) {
                cross_check::cross_check(&root, dir, &path, &(fmu.description)())?;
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
    tables::write_calling_sequence(&root.join("target").join("fmu"))?;
    tables::write_variables(&root.join("target").join("fmu"))?;
    if options.platform_tests {
        for platform in &platforms {
            platform_tests::platform_tests(&root, platform)?;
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
