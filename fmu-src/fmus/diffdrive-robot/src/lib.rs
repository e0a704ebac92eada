//! The DiffDriveRobot FMU: the closed loop (plant, path, adaptive controller) in one FMU.
fmi_glue::export!(diffdrive_fmu::robot::Robot);
