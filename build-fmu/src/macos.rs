//! The macOS libraries, opt-in (`--macos`): x86_64 and arm64, cross-built with Debian's Rust
//! (`-Zbuild-std`, as the other cross platforms) and linked by LLVM's `ld64.lld` (Debian's
//! lld-14) against the libSystem stub that zig's package carries (PyPI `ziglang`, pinned in
//! `requirements.txt`: `lib/libc/darwin/libSystem.tbd`, macOS SDK 14). ld64.lld honours
//! rustc's exported-symbols list, so the library exports the FMI functions and nothing else
//! (zig's own linker refuses the list and exports its compiler-rt's version checks); it signs
//! the arm64 file ad hoc. FMI 2.0 carries one universal file in `binaries/darwin64/`
//! (`llvm-lipo`), FMI 3.0 each architecture in `x86_64-darwin` and `aarch64-darwin` (section
//! 2.5.1.4). The install name is `@rpath/<modelIdentifier>.dylib`. Checked structurally by
//! `tests/platforms/test_macos.py`; nothing here can load a Mach-O file.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

use crate::platforms::{parse_artifacts, DEBIAN_CARGO, DEBIAN_RUSTC};
use crate::Result;

/// One macOS architecture.
pub struct Mac {
    pub triple: &'static str,
    /// the FMI 3.0 folder under `binaries/` (section 2.5.1.4)
    pub fmi3_folder: &'static str,
    /// the oldest macOS it runs on: rustc's own default for the target
    deployment_target: &'static str,
}

pub const ARCHITECTURES: [Mac; 2] = [
    Mac { triple: "x86_64-apple-darwin", fmi3_folder: "x86_64-darwin", deployment_target: "10.12" },
    Mac {
        triple: "aarch64-apple-darwin",
        fmi3_folder: "aarch64-darwin",
        deployment_target: "11.0",
    },
];

/// The FMI 2.0 folder of the universal library (section 2.4: darwin64).
pub const FMI2_FOLDER: &str = "darwin64";

/// The first of `names` on PATH.
fn tool(names: &[&str]) -> Result<String> {
    let path = std::env::var_os("PATH").unwrap_or_default();
    for name in names {
        if std::env::split_paths(&path).any(|dir| dir.join(name).is_file()) {
            return Ok(name.to_string());
        }
    }
    Err(format!("none of {names:?} is installed (run scripts/install-cross once)"))
}

/// `target/cross/macos-sdk`: `usr/lib/libSystem.tbd` from zig's package, with `libc.tbd` and
/// `libm.tbd` (on macOS both are libSystem), and `target/cross/macos-tools/rust-objcopy`, the
/// stripper rustc runs for Apple targets (Debian's rustc has none): LLVM's objcopy.
fn sdk(root: &Path) -> Result<(PathBuf, PathBuf)> {
    let python = root.join(".venv/bin/python");
    let out = Command::new(&python)
        .args(["-c", "import ziglang, os; print(os.path.dirname(ziglang.__file__))"])
        .output()
        .map_err(|e| format!("cannot run {}: {e}", python.display()))?;
    if !out.status.success() {
        return Err("ziglang is not in .venv (scripts/setup-venv installs it)".into());
    }
    let zig = PathBuf::from(String::from_utf8_lossy(&out.stdout).trim());
    let stub = fs::read(zig.join("lib/libc/darwin/libSystem.tbd"))
        .map_err(|e| format!("zig's libSystem.tbd: {e}"))?;
    let sdk = root.join("target/cross/macos-sdk");
    let lib = sdk.join("usr/lib");
    fs::create_dir_all(&lib).map_err(|e| format!("{}: {e}", lib.display()))?;
    for name in ["libSystem.tbd", "libc.tbd", "libm.tbd"] {
        fs::write(lib.join(name), &stub).map_err(|e| format!("{name}: {e}"))?;
    }
    let tools = root.join("target/cross/macos-tools");
    fs::create_dir_all(&tools).map_err(|e| format!("{}: {e}", tools.display()))?;
    let objcopy = tool(&["llvm-objcopy", "llvm-objcopy-14"])?;
    let shim = tools.join("rust-objcopy");
    fs::write(&shim, format!("#!/bin/sh\nexec {objcopy} \"$@\"\n")).map_err(|e| e.to_string())?;
    let chmod = Command::new("chmod").arg("+x").arg(&shim).status();
    if !chmod.is_ok_and(|s| s.success()) {
        return Err(format!("cannot make {} executable", shim.display()));
    }
    Ok((sdk, tools))
}

/// The library of FMU crate `package` for `mac`, its install name `@rpath/<identifier>.dylib`.
fn library(root: &Path, mac: &Mac, package: &str, identifier: &str) -> Result<Vec<u8>> {
    let (sdk, tools) = sdk(root)?;
    let linker = tool(&["ld64.lld", "ld64.lld-14"])?;
    let key = mac.triple.to_uppercase().replace('-', "_");
    let path = std::env::var_os("PATH").unwrap_or_default();
    let path = std::env::join_paths(std::iter::once(tools).chain(std::env::split_paths(&path)))
        .map_err(|e| e.to_string())?;
    let install_name = format!("@rpath/{identifier}.dylib");
    // the FMU crate's example target, the cdylib with the FMI functions
    let name = package.replace('-', "_");
    let started = Instant::now();
    let output = Command::new(DEBIAN_CARGO)
        .current_dir(root)
        .args(["rustc", "--example", &name, "-p", package, "--release", "--quiet"])
        .args(["--message-format=json-render-diagnostics", "--target", mac.triple])
        .args(["-Zbuild-std=std,panic_unwind", "--target-dir"])
        .arg(root.join("target").join("cross"))
        .args(["--", "-C", "link-arg=-install_name", "-C"])
        .arg(format!("link-arg={install_name}"))
        .env("RUSTC", DEBIAN_RUSTC)
        .env("RUSTC_BOOTSTRAP", "1")
        .env("SDKROOT", &sdk)
        .env("MACOSX_DEPLOYMENT_TARGET", mac.deployment_target)
        .env("PATH", path)
        .env(format!("CARGO_TARGET_{key}_LINKER"), linker)
        .env(format!("CARGO_TARGET_{key}_RUSTFLAGS"), "-C linker-flavor=ld64.lld")
        .env_remove("RUSTFLAGS")
        .env_remove("CARGO_ENCODED_RUSTFLAGS")
        .env_remove("CARGO_BUILD_TARGET")
        .stderr(Stdio::inherit())
        .output()
        .map_err(|e| format!("cannot run {DEBIAN_CARGO}: {e}"))?;
    if !output.status.success() {
        return Err(format!(
            "cargo rustc -p {package} for {} failed: {}",
            mac.triple, output.status
        ));
    }
    eprintln!(
        "build-fmu: {} cargo rustc --example {name} -p {package} ({:.1} s)",
        mac.triple,
        started.elapsed().as_secs_f64()
    );
    let built = parse_artifacts(&String::from_utf8_lossy(&output.stdout));
    let file = built.file(&name, ".dylib")?;
    fs::read(file).map_err(|e| format!("{}: {e}", file.display()))
}

/// The macOS entries of an FMU's `binaries/`: FMI 2.0's universal `darwin64` file and FMI
/// 3.0's two, as (FMI 2.0 entries, FMI 3.0 entries).
pub type Entries = (Vec<(String, Vec<u8>)>, Vec<(String, Vec<u8>)>);

pub fn libraries(root: &Path, package: &str, identifier: &str) -> Result<Entries> {
    let mut fmi3 = Vec::new();
    let mut slices = Vec::new();
    for mac in &ARCHITECTURES {
        let bytes = library(root, mac, package, identifier)?;
        let slice = root.join("target/cross").join(format!("{identifier}-{}.dylib", mac.triple));
        fs::write(&slice, &bytes).map_err(|e| format!("{}: {e}", slice.display()))?;
        slices.push(slice);
        fmi3.push((format!("binaries/{}/{identifier}.dylib", mac.fmi3_folder), bytes));
    }
    let universal = root.join("target/cross").join(format!("{identifier}-universal.dylib"));
    let lipo = tool(&["llvm-lipo", "llvm-lipo-14"])?;
    let status = Command::new(&lipo)
        .arg("-create")
        .args(&slices)
        .arg("-output")
        .arg(&universal)
        .status()
        .map_err(|e| format!("cannot run {lipo}: {e}"))?;
    if !status.success() {
        return Err(format!("{lipo} -create failed: {status}"));
    }
    let bytes = fs::read(&universal).map_err(|e| format!("{}: {e}", universal.display()))?;
    Ok((vec![(format!("binaries/{FMI2_FOLDER}/{identifier}.dylib"), bytes)], fmi3))
}
