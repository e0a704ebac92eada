//! The fmi-cross-check layout of an FMU: its reference run from the independent scipy
//! solution, its options and inputs.

use std::fs;
use std::path::Path;
use std::process::Command;

use model_description::{Causality, ModelDescription};

use crate::Result;

/// One model's folder of the fmi-cross-check layout.
pub fn cross_check(root: &Path, dir: &Path, fmu: &Path, md: &ModelDescription) -> Result<()> {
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
