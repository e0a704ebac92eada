//! The fuzz target of the DiffDrivePlant FMU: program.rs on its exported functions.
#![no_main]

use diffdrive_plant::fmi2_exports as fmi;
type M = diffdrive_fmu::plant::DiffDrivePlant;

include!("program.rs");
