//! What the robot FMUs' descriptions share: their units, author, icon and the paper's
//! experiment.

use fmi_glue::ModelInfo;
use model_description::{BaseUnit, DefaultExperiment, Unit};

const fn u(name: &'static str, kg: i32, m: i32, s: i32, rad: i32) -> Unit {
    Unit { name, base: BaseUnit { kg, m, s, rad, ..BaseUnit::ONE } }
}

/// Every unit a variable of these FMUs uses (`<UnitDefinitions>`).
pub const UNITS: &[Unit] = &[
    u("m", 0, 1, 0, 0),
    u("rad", 0, 0, 0, 1),
    u("s", 0, 0, 1, 0),
    u("1/s", 0, 0, -1, 0),
    u("kg", 1, 0, 0, 0),
    u("m/s", 0, 1, -1, 0),
    u("rad/s", 0, 0, -1, 1),
    u("N.m", 1, 2, -2, 0),
    u("kg.m2", 1, 2, 0, 0),
    u("1/(kg.m2)", -1, -2, 0, 0),
    u("kg.m2.s2", 1, 2, 2, 0),
    u("rad/s2", 0, 0, -2, 1),
    u("kg.m2/s", 1, 2, -1, 0),
    u("kg.m", 1, 1, 0, 0),
    u("kg.m/s", 1, 1, -1, 0),
    u("kg.s2", 1, 0, 2, 0),
];

/// What the three FMUs' descriptions share: author, units, the paper's experiment, the icon;
/// each binding adds its names, description and documentation pages.
pub const ROBOT_INFO: ModelInfo = ModelInfo {
    author: "DiffDriveRobot developers",
    units: UNITS,
    default_experiment: PAPER_EXPERIMENT,
    // the files the robot FMUs share, in this crate's folder (paths are from an FMU's)
    icon: Some("../../robot-common/model.png"),
    resources_folder: "../../robot-common/resources",
    ..ModelInfo::DEFAULT
};

/// The paper's Section 5 run: 0 to 20 s, communication step 0.01 s; the tolerance of the
/// adaptive solver (the book's "Solvers and tolerance").
pub const PAPER_EXPERIMENT: DefaultExperiment =
    DefaultExperiment { start_time: 0.0, stop_time: 20.0, step_size: 0.01, tolerance: 1e-10 };
