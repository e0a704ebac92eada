//! The SSP checker's program (`build-fmu --check-ssp`): each input is, by its first byte, a
//! whole archive (0), or a text put into this project's archive in place of its
//! SystemStructure.ssd (1), OffsetCentreOfMass.ssd (2) or a parameter set (3); the FMUs in
//! it are stand-ins that hold their model description only, which is all the checker reads.
//! The checker must answer every input, with problems or none, and never crash or panic.

use std::sync::OnceLock;

use build_fmu::ssp;
use fmu_registry::FMUS;

/// The archive's files, with stand-in FMUs.
fn template() -> &'static [(String, Vec<u8>)] {
    static FILES: OnceLock<Vec<(String, Vec<u8>)>> = OnceLock::new();
    FILES.get_or_init(|| {
        let stand_in = |identifier: &str| {
            let fmu = FMUS.iter().find(|f| f.identifier == identifier).expect("registered");
            let xml = model_description::to_xml(&(fmu.description)());
            ssp::pack(&[("modelDescription.xml".into(), xml.into_bytes())])
        };
        let archive = ssp::system::archive(&stand_in).expect("the system's archive");
        let mut zip = zip::ZipArchive::new(std::io::Cursor::new(archive)).expect("a zip");
        (0..zip.len())
            .map(|i| {
                let mut f = zip.by_index(i).expect("an entry");
                let mut bytes = Vec::new();
                std::io::Read::read_to_end(&mut f, &mut bytes).expect("readable");
                (f.name().expect("a name").to_string(), bytes)
            })
            .collect()
    })
}

/// Checks one input.
pub fn run(data: &[u8]) {
    let Some((kind, rest)) = data.split_first() else {
        ssp::check(data);
        return;
    };
    let file = match kind % 4 {
        0 => {
            ssp::check(rest);
            return;
        }
        1 => "SystemStructure.ssd",
        2 => "OffsetCentreOfMass.ssd",
        _ => "resources/plant-paper.ssv",
    };
    let mut files = template().to_vec();
    for (name, bytes) in &mut files {
        if name == file {
            *bytes = rest.to_vec();
        }
    }
    ssp::check(&ssp::pack(&files).expect("packed"));
}
