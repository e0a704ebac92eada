//! This project's system, `target/fmu/DiffDriveSystem.ssp`: the plant and the controller of
//! the FMU registry coupled at a fixed step, in two variants (the paper's Section 5 start and
//! one robustness case).

use fmu_registry::FMUS;

use super::{files, pack, Component, Result, System, Variant};

/// The system's name, and its archive's.
pub const NAME: &str = "DiffDriveSystem";
const DESCRIPTION: &str = "DiffDrivePlant and AdaptivePathController coupled at a fixed step";
/// Its components: their names in the system and their FMUs' model identifiers.
const COMPONENTS: [(&str, &str); 2] =
    [("plant", "DiffDrivePlant"), ("controller", "AdaptivePathController")];
/// The master's step.
const STEP_SIZE: f64 = 1e-3;
const VARIANTS: [Variant; 2] = [
    Variant {
        file: "SystemStructure.ssd",
        set: "paper",
        description: "the paper's Section 5 start",
        overrides: &[],
    },
    Variant {
        file: "OffsetCentreOfMass.ssd",
        set: "c005",
        description: "the centre of mass 0.05 m ahead of the axle",
        overrides: &[("plant", "c", 0.05)],
    },
];

/// The archive, with each component's FMU as `fmu(model identifier)` gives it.
pub fn archive(fmu: &dyn Fn(&str) -> Result<Vec<u8>>) -> Result<Vec<u8>> {
    let mut mds = Vec::new();
    let mut fmus = Vec::new();
    for (_, identifier) in COMPONENTS {
        let entry = FMUS.iter().find(|f| f.identifier == identifier);
        let entry = entry.ok_or(format!("{NAME}: no FMU {identifier} in the registry"))?;
        mds.push((entry.description)());
        fmus.push(fmu(identifier)?);
    }
    let components =
        COMPONENTS.iter().zip(&mds).map(|((name, _), md)| Component { name, md }).collect();
    let system = System {
        name: NAME,
        description: DESCRIPTION,
        components,
        step_size: STEP_SIZE,
        variants: &VARIANTS,
    };
    pack(&files(&system, &fmus)?)
}
