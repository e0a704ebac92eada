//! The DiffDrivePlant FMU's library: the 44 FMI 2.0 and 75 FMI 3.0 functions of its model
//! (build-fmu builds this example target, a cdylib, and packs it).
fmi_glue::export!(diffdrive_plant::FmuModel);
