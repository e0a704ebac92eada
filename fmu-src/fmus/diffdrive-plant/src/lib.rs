//! The DiffDrivePlant FMU: the robot's dynamics alone, wheel torques in.
fmi_glue::export_fmi2!(diffdrive_fmu::plant::DiffDrivePlant);
fmi_glue::export_fmi3!(diffdrive_fmu::plant::DiffDrivePlant);
