//! The fuzz target of the DiffDrivePlant FMU: program.rs and program3.rs on its exported FMI 2.0 and FMI 3.0 functions.
#![no_main]

use diffdrive_plant::fmi2_exports as fmi;
use diffdrive_plant::fmi3_exports as fmi3;
type M = diffdrive_fmu::plant::DiffDrivePlant;

include!("program.rs");
include!("program3.rs");
