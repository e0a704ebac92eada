//! The path the parameters choose, kept between evaluations, and the example path files.

use diffdrive_model::path::{Path, PathParameters};

use crate::readers::{PathKeys, Store};

/// The path the parameters choose, built again only when they change: a chain of
/// segments is computed (or read from its file) and allocated once, not on each evaluation.
#[derive(Clone, Debug, Default)]
pub struct PathCache {
    built: Option<(PathKey, Path)>,
    /// the FMU's resources folder, where a relative `path_file` is
    resources: Option<std::path::PathBuf>,
    /// what reading the path file warned of, not yet told
    warnings: Vec<String>,
    /// the digest of the file the path was read from, and the file
    read_from: Option<(u64, String)>,
}

/// What a path is built from: the parameters, and for `path_type` 5 the file's name, the
/// road in it and the resources folder it resolves against.
#[derive(Clone, Debug, PartialEq)]
struct PathKey {
    parameters: PathParameters,
    file: String,
    road: String,
    resources: Option<std::path::PathBuf>,
}

/// The example path files in the FMUs' `resources/` (`robot-common/resources/`), each
/// a name `path_file` can take as it is.
pub const PATH_FILES: &[&str] = &["s-bend.xodr", "warehouse-loop.csv", "chicane.xodr"];

/// `path_type` of a path read from the file `path_file` names.
pub const PATH_FROM_FILE: i32 = 5;

impl PathCache {
    /// The FMU's resources folder (`fmi_glue::Model::set_resources`).
    pub fn set_resources(&mut self, folder: Option<&std::path::Path>) {
        self.resources = folder.map(Into::into);
    }

    /// The path the parameters in `v` choose, at their keys `keys`.
    pub fn read(&mut self, keys: &PathKeys, v: &impl Store) -> Result<&Path, String> {
        let (parameters, file, road) = keys.read(v);
        let resources = self.resources.as_deref();
        let told = (&mut self.warnings, &mut self.read_from);
        build(&mut self.built, told, parameters, (file, road), resources)
    }

    /// The digest of the file the path was read from, and the file
    /// (`fmi_glue::Model::external_data`).
    pub fn read_from(&self) -> Option<(u64, String)> {
        self.read_from.clone()
    }

    /// What reading the path's file warned of since this was last asked
    /// (`fmi_glue::Model::take_warnings`).
    pub fn take_warnings(&mut self) -> Vec<String> {
        std::mem::take(&mut self.warnings)
    }
}

/// The path of `p`, kept in `built`; `file` (`path_file`) is read only when `path_type` is 5,
/// relative to the FMU's `resources` folder unless absolute.
fn build<'a>(
    built: &'a mut Option<(PathKey, Path)>,
    (warnings, read_from): (&mut Vec<String>, &mut Option<(u64, String)>),
    p: PathParameters,
    (file, road): (&str, &str),
    resources: Option<&std::path::Path>,
) -> Result<&'a Path, String> {
    let from_file = p.path_type == PATH_FROM_FILE;
    let (file, road) = if from_file { (file, road) } else { ("", "") };
    let same = |k: &PathKey| {
        k.parameters == p
            && k.file == file
            && k.road == road
            && (!from_file || k.resources.as_deref() == resources)
    };
    if !built.as_ref().is_some_and(|(key, _)| same(key)) {
        let path = if from_file {
            if file.is_empty() {
                return Err(
                    "path_type = 5 follows the file path_file names, and path_file is empty".into(),
                );
            }
            let read = load(file, road, resources)?;
            *warnings = read.warnings.iter().map(|w| format!("path_file: {w}")).collect();
            *read_from = Some((read.digest, format!("path_file {file}")));
            Path::Chain(std::sync::Arc::new(read.chain))
        } else {
            *read_from = None;
            Path::from_parameters(&p).map_err(crate::catalogue::named)?
        };
        let resources = resources.map(Into::into);
        let key = PathKey { parameters: p, file: file.into(), road: road.into(), resources };
        *built = Some((key, path));
    }
    // just built or kept
    Ok(&built.as_ref().unwrap_or_else(|| unreachable!()).1)
}

/// The chain of the file `path_file` names: an absolute path, a `file:` URI (of this
/// machine, percent-decoded, as the resource location) or a name in the FMU's resources.
fn load(
    file: &str,
    road: &str,
    resources: Option<&std::path::Path>,
) -> Result<diffdrive_model::path::file::PathFile, String> {
    let uri = file.get(..5).is_some_and(|s| s.eq_ignore_ascii_case("file:"));
    let named = if uri {
        let path = fmi_glue::resources::folder_from_uri(file).ok_or_else(|| {
            format!(
                "path_file: {file}: a file: URI names a file of this machine, \
                 file:///absolute/path, percent-encoded UTF-8"
            )
        })?;
        path.to_string_lossy().into_owned()
    } else {
        file.to_owned()
    };
    diffdrive_model::path::file::load(&named, road, resources)
        .map_err(|e| format!("path_file: {e}"))
}
