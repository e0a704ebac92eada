//! The one list of this project's FMUs: the FMU crates that this crate's `Cargo.toml`
//! depends on, one line each (`build.rs` reads them). build-fmu builds, packs and documents
//! each one, the fuzz target fuzzes each shipped one, and the tests below tell their
//! FMU-state handles apart; the tests of the built FMUs read the list build-fmu writes from
//! it (`target/fmu/fmus.txt`). A new FMU is a folder of `fmu-src/fmus/` (copy one) and its
//! line in `Cargo.toml`.

use std::path::{Path, PathBuf};

use fmi_glue::Model;
use model_description::ModelDescription;

/// One FMU of the registry, as build-fmu and the tests use it.
pub struct Fmu {
    /// the model identifier (the model's own)
    pub identifier: &'static str,
    /// the FMU's crate, whose library is the FMU's binary
    pub package: &'static str,
    /// the FMU's folder: its crate, pages, icon, resources and fuzz seeds
    pub folder: &'static str,
    /// the model description written from the model's table
    pub description: fn() -> ModelDescription,
    /// the model's instantiation token (FMI 2.0: GUID)
    pub token: fn() -> &'static str,
    /// the token's bits in the FMU's FMU-state handles
    pub salt: usize,
    /// what the model says of itself: its pages, icon and resources (relative to `folder`)
    pub info: fmi_glue::ModelInfo,
}

impl Fmu {
    /// A file the model names (a page, the icon), relative to the FMU's folder.
    pub fn file(&self, name: &str) -> PathBuf {
        Path::new(self.folder).join(name)
    }

    /// Its resource files, each as `(name in the FMU's resources/, path here)`.
    pub fn resources(&self) -> Vec<(&'static str, PathBuf)> {
        let folder = self.file(self.info.resources_folder);
        self.info.resources.iter().map(|name| (*name, folder.join(name))).collect()
    }
}

/// The description of `M` (whose FMU's folder is `folder`), its dependencies found with
/// its resource files at hand; found once per process (running the model takes a while,
/// and build-fmu asks several times).
pub fn described<M: Model>(folder: &str) -> ModelDescription {
    use std::collections::HashMap;
    use std::sync::{Mutex, OnceLock};
    static FOUND: OnceLock<Mutex<HashMap<&'static str, ModelDescription>>> = OnceLock::new();
    let id = M::INFO.model_identifier;
    let found = FOUND.get_or_init(Default::default);
    if let Some(md) = found.lock().unwrap_or_else(|e| e.into_inner()).get(id) {
        return md.clone();
    }
    let resources = Path::new(folder).join(M::INFO.resources_folder);
    let md = fmi_describe::description::<M>(Some(&resources));
    found.lock().unwrap_or_else(|e| e.into_inner()).insert(id, md.clone());
    md
}

/// The row of the FMU crate `$krate` (its library's `fmi_glue::export!` names its model
/// `$krate::FmuModel`), whose package is `$package` in the folder `fmus/$folder`.
macro_rules! fmu {
    ($krate:ident, $package:literal, $folder:literal) => {
        Fmu {
            identifier: <$krate::FmuModel as Model>::INFO.model_identifier,
            package: $package,
            folder: concat!(env!("CARGO_MANIFEST_DIR"), "/../fmus/", $folder),
            description: || {
                described::<$krate::FmuModel>(concat!(
                    env!("CARGO_MANIFEST_DIR"),
                    "/../fmus/",
                    $folder
                ))
            },
            token: fmi_glue::token::token::<$krate::FmuModel>,
            salt: fmi_glue::state_store::salt::<$krate::FmuModel>(),
            info: <$krate::FmuModel as Model>::INFO,
        }
    };
}

include!(concat!(env!("OUT_DIR"), "/registry.rs"));

/// The registered FMU `identifier`, shipped or example.
pub fn find(identifier: &str) -> Option<&'static Fmu> {
    FMUS.iter().chain(EXAMPLES).find(|f| f.identifier == identifier)
}

#[cfg(test)]
mod tests {
    use super::{EXAMPLES, FMUS};

    /// Each FMU's description names it as its model does, and every file its model names
    /// is in its folder.
    #[test]
    fn each_registered_fmu_is_named_by_its_model_and_has_its_files() {
        for fmu in FMUS.iter().chain(EXAMPLES) {
            assert_eq!((fmu.description)().model_identifier, fmu.identifier);
            let pages = fmu.info.documentation.iter().map(|p| fmu.file(p));
            for path in pages.chain(fmu.info.icon.map(|i| fmu.file(i))) {
                assert!(path.is_file(), "{}: {}", fmu.identifier, path.display());
            }
            for (_, path) in fmu.resources() {
                assert!(path.is_file(), "{}: {}", fmu.identifier, path.display());
            }
        }
    }

    /// A multi-FMU master that hands one FMU's FMU state to another gets "another FMU": the
    /// GUID bits in the FMUs' 64-bit handles differ. A 32-bit handle keeps only six of them,
    /// which two FMUs may share (the controller's and the robot's do): such a state is still
    /// refused, with the reason of any handle the instance does not know
    /// (`tests/fmi2/fmi2_state_cases.py` accepts that reason there).
    #[test]
    fn the_fmus_fmu_state_handles_differ_in_their_guid_bits() {
        let all: Vec<_> = FMUS.iter().chain(EXAMPLES).collect();
        for (i, a) in all.iter().enumerate() {
            for b in &all[i + 1..] {
                if usize::BITS == 64 {
                    assert_ne!(a.salt, b.salt, "{} and {}", a.identifier, b.identifier);
                }
                assert_ne!((a.token)(), (b.token)());
            }
        }
    }
}
