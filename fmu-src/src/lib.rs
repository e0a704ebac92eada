//! The robot model (crate `diffdrive-model`, no FMI) bound to the FMI 2.0 and 3.0 glue (crate
//! `fmi-glue`, no robot); each FMU is a tiny crate in `fmus/` whose library is an
//! `export_fmi2!` and an `export_fmi3!` line over its binding here.
//!
//! - [`robot`], [`plant`], [`adaptive_controller`]: the three FMUs, each a variable table
//!   binding the model to the glue (the closed loop, the plant alone, the controller alone);
//!   [`catalogue`]: the variable rows they share, and start values computed from the
//!   robot's initial state; [`shared`]: their units and internal-step rules.
#![deny(unsafe_code)]

pub mod adaptive_controller;
pub mod catalogue;
pub mod plant;
pub mod robot;
pub mod shared;

#[cfg(test)]
mod tests {
    use fmi_glue::Model;

    /// A multi-FMU master that hands one FMU's FMU state to another gets "another FMU":
    /// the GUID bits in the three FMUs' handles differ (on every platform's pointer width,
    /// as these tests run on each).
    #[test]
    fn the_three_fmus_fmu_state_handles_differ_in_their_guid_bits() {
        use fmi_glue::state_store::salt;
        let salts = [
            salt(crate::robot::Robot::INFO.guid),
            salt(crate::plant::DiffDrivePlant::INFO.guid),
            salt(crate::adaptive_controller::AdaptivePathController::INFO.guid),
        ];
        assert!(salts[0] != salts[1] && salts[1] != salts[2] && salts[0] != salts[2]);
    }
}
