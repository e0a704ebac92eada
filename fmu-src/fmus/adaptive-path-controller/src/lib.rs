//! The AdaptivePathController FMU: the controller alone, measurements in, torques out.
fmi_glue::export_fmi2!(diffdrive_fmu::adaptive_controller::AdaptivePathController);
fmi_glue::export_fmi3!(diffdrive_fmu::adaptive_controller::AdaptivePathController);
