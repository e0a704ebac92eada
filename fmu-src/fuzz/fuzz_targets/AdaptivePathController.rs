//! The fuzz target of the AdaptivePathController FMU: program.rs and program3.rs on its exported FMI 2.0 and FMI 3.0 functions.
#![no_main]

use adaptive_path_controller::fmi2_exports as fmi;
use adaptive_path_controller::fmi3_exports as fmi3;
type M = diffdrive_fmu::adaptive_controller::AdaptivePathController;

include!("program.rs");
include!("program3.rs");
