//! The one list of this project's FMUs. build-fmu builds, packs and documents each one,
//! the fuzz target fuzzes each one, and the tests below tell their FMU-state handles apart;
//! the tests of the built FMUs read the list build-fmu writes from it (`target/fmu/fmus.txt`).
//! A new FMU is a binding module here, a crate in `fmus/` and one line in [`crate::for_each_fmu!`].

use fmi_glue::Model;
use model_description::ModelDescription;

/// Calls `$then!` with every FMU, one `identifier: binding, "crate in fmus/", [pages];` each:
/// the model identifier (checked against the binding's), the binding type, the FMU's crate,
/// and its documentation pages in `modelDescription/docs/`, in order.
#[macro_export]
macro_rules! for_each_fmu {
    ($then:path) => {
        $then! {
            DiffDriveRobot: $crate::robot::Robot, "diffdrive-robot",
                ["DiffDriveRobot.html", "coupling-adaptive.html"];
            DiffDrivePlant: $crate::plant::DiffDrivePlant, "diffdrive-plant",
                ["DiffDrivePlant.html"];
            AdaptivePathController: $crate::adaptive_controller::AdaptivePathController,
                "adaptive-path-controller", ["AdaptivePathController.html", "coupling-adaptive.html"];
        }
    };
}

/// One FMU of the registry, as build-fmu and the tests use it.
pub struct Fmu {
    /// the model identifier, as the registry names it
    pub identifier: &'static str,
    /// the crate in `fmus/` whose library is the FMU's binary
    pub package: &'static str,
    /// the model description written from the binding's table
    pub description: fn() -> ModelDescription,
    /// the binding's instantiation token (FMI 2.0: GUID)
    pub token: fn() -> &'static str,
    /// the token's bits in the FMU's FMU-state handles
    pub salt: usize,
    /// the binding's model identifier
    pub model_identifier: &'static str,
    /// its documentation pages in `modelDescription/docs/`, in order
    pub pages: &'static [&'static str],
}

macro_rules! table {
    ($($id:ident: $binding:ty, $package:literal, [$($page:literal),*];)*) => {
        /// Every FMU of [`crate::for_each_fmu!`].
        pub const FMUS: &[Fmu] = &[$(Fmu {
            identifier: stringify!($id),
            package: $package,
            description: fmi_glue::description::<$binding>,
            token: fmi_glue::token::token::<$binding>,
            salt: fmi_glue::state_store::salt::<$binding>(),
            model_identifier: <$binding as Model>::INFO.model_identifier,
            pages: &[$($page),*],
        },)*];
    };
}

for_each_fmu!(table);

#[cfg(test)]
mod tests {
    use super::FMUS;

    /// The registry names each FMU by its binding's model identifier.
    #[test]
    fn each_registered_fmu_is_named_by_its_model_identifier() {
        for fmu in FMUS {
            assert_eq!(fmu.identifier, fmu.model_identifier);
            assert_eq!((fmu.description)().model_identifier, fmu.identifier);
        }
    }

    /// A multi-FMU master that hands one FMU's FMU state to another gets "another FMU": the
    /// GUID bits in the FMUs' handles differ (on every platform's pointer width, as these
    /// tests run on each).
    #[test]
    fn the_fmus_fmu_state_handles_differ_in_their_guid_bits() {
        for (i, a) in FMUS.iter().enumerate() {
            for b in &FMUS[i + 1..] {
                assert_ne!(a.salt, b.salt, "{} and {}", a.identifier, b.identifier);
                assert_ne!((a.token)(), (b.token)());
            }
        }
    }
}
