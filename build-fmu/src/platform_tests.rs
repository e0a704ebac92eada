//! The programs the platform tests run under wine and qemu, and wine's stand-in DLL.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

use fmu_registry::{EXAMPLES, FMUS};

use crate::platforms::{Platform, HOST};
use crate::Result;

/// The crates besides the FMUs' whose unit tests the platform tests run on each platform.
const UNIT_TESTED: [&str; 5] =
    ["diffdrive-model", "fmi-glue", "model-description", "robot-common", "fmu-registry"];

/// The programs the platform tests run on `platform`, into `target/platform-tests/<folder>/`
/// (for a cross platform also the unit tests, in its `unit-tests/`), with wine's stand-in
/// bcryptprimitives.dll beside the Windows ones.
pub fn platform_tests(root: &Path, platform: &Platform) -> Result<()> {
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
