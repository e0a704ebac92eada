//! The DiffDriveRobot FMU: the closed loop (plant, path, adaptive controller) in one FMU.
fmi_glue::export_fmi2!(diffdrive_fmu::robot::Robot);
fmi_glue::export_fmi3!(diffdrive_fmu::robot::Robot);
