//! The DiffDrivePlant FMU: the robot's dynamics alone, wheel torques in.
fmi_glue::export!(diffdrive_fmu::plant::DiffDrivePlant);
