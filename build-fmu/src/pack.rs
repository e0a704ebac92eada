//! One FMU: its library built for each platform, its description written and checked, its
//! pages, icon and resources gathered, and both standards' zips packed (FMI 2.0 section
//! 2.4, FMI 3.0 section 2.5).

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use fmu_registry::Fmu;
use model_description::Fmi;
use zip::write::SimpleFileOptions;

use crate::macos;
use crate::platforms::Platform;
use crate::Result;

/// Builds the library of the FMU crate `package` for `platform` (its example target, the
/// cdylib with the FMI functions, named as the crate); returns its bytes.
fn build_library(root: &Path, platform: &Platform, package: &str) -> Result<Vec<u8>> {
    let name = package.replace('-', "_");
    let built = platform.cargo(root, &["build", "--example", &name, "-p", package])?;
    let library = built.file(&name, &format!(".{}", platform.extension()))?;
    fs::read(library).map_err(|e| format!("{}: {e}", library.display()))
}

/// What an FMU carries besides its description and library (FMI 2.0, section 2.4).
struct Extras {
    documentation: String,
    icon: Option<Vec<u8>>,
    /// `resources/<name>` entries
    resources: Vec<(String, Vec<u8>)>,
}

/// One `binaries/<folder>/<modelIdentifier>.<ext>` entry per platform.
type Libraries = Vec<(String, Vec<u8>)>;

fn pack(fmu: &Path, xml: &str, libraries: &Libraries, extras: &Extras) -> Result<()> {
    let file = fs::File::create(fmu).map_err(|e| format!("{}: {e}", fmu.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    let options = SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .unix_permissions(0o644);
    let mut entries: Vec<(&str, &[u8])> = vec![("modelDescription.xml", xml.as_bytes())];
    entries.extend(libraries.iter().map(|(name, bytes)| (name.as_str(), bytes.as_slice())));
    entries.push(("documentation/index.html", extras.documentation.as_bytes()));
    if let Some(icon) = &extras.icon {
        entries.push(("model.png", icon));
    }
    entries.extend(extras.resources.iter().map(|(name, bytes)| (name.as_str(), bytes.as_slice())));
    for (name, bytes) in entries {
        zip.start_file(name, options).map_err(|e| e.to_string())?;
        zip.write_all(bytes).map_err(|e| e.to_string())?;
    }
    zip.finish().map_err(|e| e.to_string())?;
    Ok(())
}

/// Builds, checks and packs one FMU with the libraries of `platforms` into `out` (FMI 2.0)
/// and `out/fmi3` (FMI 3.0).
pub fn build(
    root: &Path,
    out: &Path,
    platforms: &[&Platform],
    with_macos: bool,
    fmu: &Fmu,
) -> Result<PathBuf> {
    let description = (fmu.description)();
    let xml = model_description::to_xml(&description);
    let problems = model_description::check(&xml, &description);
    let identifier = description.model_identifier;
    if !problems.is_empty() {
        let problems = problems.join("\n  ");
        return Err(format!("{identifier}: modelDescription.xml has problems:\n  {problems}"));
    }
    let mut libraries = Libraries::new();
    for platform in platforms {
        let name = format!("binaries/{}/{identifier}.{}", platform.folder, platform.extension());
        libraries.push((name, build_library(root, platform, fmu.package)?));
    }
    let mut libraries3: Libraries = platforms
        .iter()
        .zip(&libraries)
        .map(|(platform, (name, bytes))| {
            (name.replacen(platform.folder, platform.fmi3_folder, 1), bytes.clone())
        })
        .collect();
    if with_macos {
        let (two, three) = macos::libraries(root, fmu.package, identifier)?;
        libraries.extend(two);
        libraries3.extend(three);
    }
    let out3 = out.join("fmi3");
    fs::create_dir_all(&out3).map_err(|e| e.to_string())?;
    fs::write(out.join(format!("{identifier}.xml")), &xml).map_err(|e| e.to_string())?;
    let path = out.join(format!("{identifier}.fmu"));
    let intro = pages(fmu)?;
    let icon = match fmu.info.icon {
        Some(file) => {
            let path = fmu.file(file);
            Some(fs::read(&path).map_err(|e| format!("{}: {e}", path.display()))?)
        }
        None => None,
    };
    let mut resources = Vec::new();
    for (file, path) in fmu.resources() {
        let bytes = fs::read(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        resources.push((format!("resources/{file}"), bytes));
    }
    let extras = |fmi| Extras {
        documentation: model_description::to_html(&description, &intro, fmi, icon.is_some()),
        icon: icon.clone(),
        resources: resources.clone(),
    };
    pack(&path, &xml, &libraries, &extras(Fmi::V2))?;
    // FMI 3.0: the same libraries under the FMI 3.0 platform folders
    let xml3 = model_description::to_xml3(&description);
    fs::write(out3.join(format!("{identifier}.xml")), &xml3).map_err(|e| e.to_string())?;
    pack(&out3.join(format!("{identifier}.fmu")), &xml3, &libraries3, &extras(Fmi::V3))?;
    Ok(path)
}

/// The FMU's own documentation pages (its model names them), in order.
fn pages(fmu: &Fmu) -> Result<String> {
    let read = |page: &&str| {
        let path = fmu.file(page);
        fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))
    };
    Ok(fmu.info.documentation.iter().map(read).collect::<Result<Vec<_>>>()?.concat())
}
