//! The fuzz target of the AdaptivePathController FMU: program.rs on its exported functions.
#![no_main]

use adaptive_path_controller::fmi2_exports as fmi;
type M = diffdrive_fmu::adaptive_controller::AdaptivePathController;

include!("program.rs");
