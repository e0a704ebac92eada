//! The AdaptivePathController FMU: the controller alone, measurements in, torques out.
fmi_glue::export!(diffdrive_fmu::adaptive_controller::AdaptivePathController);
