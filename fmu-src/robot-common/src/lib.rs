//! What the robot FMUs share (each FMU is a folder of `fmu-src/fmus/`): the variable rows
//! they have in common, their description's units and experiment, the path they follow,
//! the integrator's choice and its rules. Nothing here names an FMU.
//!
//! - [`catalogue`]: the shared variable rows, each written once, and the paper's start pose;
//! - [`info`]: units, author, icon and experiment ([`ROBOT_INFO`]);
//! - [`paths`]: the path the parameters choose, built again only when they change;
//! - [`readers`]: what the FMUs read alike (gains, robot, path and coupling parameters);
//! - [`solver`]: the integrator `solver` and `h_max` choose, and the step rules;
//! - [`state_and_step`]: the state vector and the carried step in one array;
//! - `testing` (feature `testing`): the checks every binding's tests run.

pub mod catalogue;
pub mod info;
pub mod paths;
pub mod readers;
pub mod solver;
pub mod state_and_step;
#[cfg(feature = "testing")]
pub mod testing;

pub use info::{PAPER_EXPERIMENT, ROBOT_INFO, UNITS};
pub use paths::{PathCache, PATH_FILES, PATH_FROM_FILE};
pub use readers::{gain_keys, gains, CouplingKeys, PathKeys, RobotKeys};
pub use solver::{check_internal_step, check_substeps, integrator};
pub use state_and_step::StateAndStep;
