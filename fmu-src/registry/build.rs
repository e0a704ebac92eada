//! Writes `$OUT_DIR/registry.rs` from this crate's Cargo.toml: every dependency whose path is
//! a folder of `../fmus/` is an FMU, in the order listed; its Cargo.toml says whether it is an
//! example (`[package.metadata.fmu]`, `example = true`).

use std::fmt::Write as _;
use std::path::Path;

fn main() {
    let dir = std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR");
    let manifest = Path::new(&dir).join("Cargo.toml");
    println!("cargo::rerun-if-changed={}", manifest.display());
    let text = std::fs::read_to_string(&manifest).expect("the registry's Cargo.toml");
    let (mut shipped, mut examples) = (String::new(), String::new());
    let (mut crates, mut shipped_crates) = (String::new(), Vec::new());
    for line in text.lines() {
        let Some((package, rest)) = line.split_once(" = { path = \"../fmus/") else { continue };
        let folder = rest.split('"').next().expect("a quoted path");
        let own = Path::new(&dir).join("../fmus").join(folder).join("Cargo.toml");
        println!("cargo::rerun-if-changed={}", own.display());
        let own = std::fs::read_to_string(&own).unwrap_or_else(|e| panic!("{package}: {e}"));
        let example = own.lines().any(|l| l.replace(' ', "") == "example=true");
        let krate = package.trim().replace('-', "_");
        let row = format!("    fmu!({krate}, {:?}, {:?}),\n", package.trim(), folder);
        let _ = write!(if example { &mut examples } else { &mut shipped }, "{row}");
        let _ = writeln!(crates, "pub use {krate};");
        if !example {
            shipped_crates.push(krate);
        }
    }
    let out = Path::new(&std::env::var("OUT_DIR").expect("cargo sets OUT_DIR")).join("registry.rs");
    let code = format!(
        "/// Every shipped FMU, in the registry's order.\npub const FMUS: &[Fmu] = &[\n{shipped}];\n\
         /// Every example FMU: built into `target/fmu/examples/` and tested, never shipped.\n\
         pub const EXAMPLES: &[Fmu] = &[\n{examples}];\n\
         {crates}\n\
         /// Calls `$then!` with the crate of every shipped FMU (re-exported here), as\n\
         /// `crate_a, crate_b, ...`: each names its model `FmuModel`.\n\
         #[macro_export]\nmacro_rules! for_each_fmu {{\n    ($then:path) => {{ $then! {{ {} }} }};\n}}\n",
        shipped_crates.join(", ")
    );
    std::fs::write(out, code).expect("OUT_DIR is writable");
}
