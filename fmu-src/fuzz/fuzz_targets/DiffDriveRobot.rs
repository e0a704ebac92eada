//! The fuzz target of the DiffDriveRobot FMU: program.rs on its exported functions.
#![no_main]

use diffdrive_robot::fmi2_exports as fmi;
type M = diffdrive_fmu::robot::Robot;

include!("program.rs");
