//! A co-simulation system as an SSP 1.0 archive (System Structure and Parameterization,
//! Modelica Association): `SystemStructure.ssd` with the FMUs as components (their files
//! under `resources/`), one connector per input and output, typed and with its unit, a
//! connection from every output of a component to each same-named input of another (the
//! plant + controller wiring of the co-simulation examples), the units and the default
//! experiment (with libcosim's fixed-step annotation); per component a parameter set `.ssv`
//! of its parameters at their start values; each variant another `.ssd` whose sets override
//! some of them. Written from the model descriptions of the FMU registry, the same way as
//! `modelDescription.xml`; [`check`] reads an archive back and names every broken
//! reference (a missing file, an unknown connector, a unit that differs from the FMU's).
//!
//! `write.rs` writes the archive, `check.rs` reads one back (through
//! [`model_description::xml`], the checkers' one XML reader).

mod check;
pub mod system;
mod write;

pub use check::check;
pub use write::{files, pack};

use model_description::ModelDescription;

pub type Result<T> = std::result::Result<T, String>;

/// A component: its name in the system and the model description of its FMU.
pub struct Component<'a> {
    pub name: &'static str,
    pub md: &'a ModelDescription,
}

/// A system description: its file in the archive, and per component the parameter set it
/// binds (its name) with start values overridden.
pub struct Variant {
    pub file: &'static str,
    pub set: &'static str,
    pub description: &'static str,
    pub overrides: &'static [(&'static str, &'static str, f64)],
}

/// The system: components, communication step, variants (the first is
/// `SystemStructure.ssd`).
pub struct System<'a> {
    pub name: &'static str,
    pub description: &'static str,
    pub components: Vec<Component<'a>>,
    pub step_size: f64,
    pub variants: &'a [Variant],
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmu_registry::find;

    fn description(identifier: &str) -> ModelDescription {
        (find(identifier).expect("a registered FMU").description)()
    }

    const VARIANTS: [Variant; 2] = [
        Variant { file: "SystemStructure.ssd", set: "paper", description: "a", overrides: &[] },
        Variant {
            file: "Other.ssd",
            set: "other",
            description: "b",
            overrides: &[("plant", "c", 0.05)],
        },
    ];

    /// An FMU stand-in: a zip with the model description alone (all the checker reads).
    fn fmu(md: &ModelDescription) -> Vec<u8> {
        pack(&[("modelDescription.xml".into(), model_description::to_xml(md).into_bytes())])
            .unwrap()
    }

    fn archive(change: impl FnOnce(&mut Vec<(String, Vec<u8>)>)) -> Vec<u8> {
        let (plant, ctrl) = (description("DiffDrivePlant"), description("AdaptivePathController"));
        let system = System {
            name: "S",
            description: "d",
            components: vec![
                Component { name: "plant", md: &plant },
                Component { name: "controller", md: &ctrl },
            ],
            step_size: 1e-3,
            variants: &VARIANTS,
        };
        let mut files = files(&system, &[fmu(&plant), fmu(&ctrl)]).unwrap();
        change(&mut files);
        pack(&files).unwrap()
    }

    fn text(files: &[(String, Vec<u8>)], name: &str) -> String {
        String::from_utf8(files.iter().find(|f| f.0 == name).unwrap().1.clone()).unwrap()
    }

    #[test]
    fn the_written_system_checks_clean_and_sets_are_typed() {
        assert_eq!(check(&archive(|_| {})), Vec::<String>::new());
        archive(|files| {
            let ssv = text(files, "resources/controller-paper.ssv");
            assert!(ssv.contains(r#"<ssv:Boolean value="false"/>"#), "adapt_coupling");
            assert!(ssv.contains(r#"<ssv:Integer value="0"/>"#), "path_type");
            assert!(text(files, "resources/plant-other.ssv").contains(r#"value="0.05" unit="m""#));
            assert!(!files.iter().any(|f| f.0 == "resources/controller-other.ssv"), "unchanged");
            let ssd = text(files, "Other.ssd");
            assert!(ssd.contains("resources/plant-other.ssv") && ssd.contains("controller-paper"));
        });
    }

    #[test]
    fn a_connection_to_an_unknown_component_and_a_wrong_kind_are_named() {
        let broken = archive(|files| {
            let ssd = text(files, "SystemStructure.ssd")
                .replace(
                    r#"endElement="plant" endConnector="tau2""#,
                    r#"endElement="robot" endConnector="tau2""#,
                )
                .replace(
                    r#"<ssd:Connector name="y" kind="output""#,
                    r#"<ssd:Connector name="y" kind="input""#,
                );
            files.iter_mut().find(|f| f.0 == "SystemStructure.ssd").unwrap().1 = ssd.into_bytes();
        });
        let problems = check(&broken).join("\n");
        assert!(problems.contains("connection controller.tau2 -> robot.tau2: no component robot"));
        assert!(problems
            .contains("connector plant.y is of kind input, the variable's causality is output"));
        assert!(problems
            .contains("connection plant.y -> controller.y: plant.y is an input, not an output"));
    }

    /// Both masters' annotations carry the system's step (libcosim's on the default
    /// experiment, OMSimulator's on the system); a step that is no number, or two that differ,
    /// are named.
    #[test]
    fn both_masters_annotations_carry_the_same_step_and_the_checker_compares_them() {
        archive(|files| {
            let ssd = text(files, "SystemStructure.ssd");
            let flat: String = ssd.split_whitespace().collect::<Vec<_>>().join(" ");
            assert!(flat.contains(r#"</ssd:Connections> <ssd:Annotations> <ssc:Annotation type="org.openmodelica"> <oms:Annotations> <oms:SimulationInformation> <oms:FixedStepMaster description="oms-ma" stepSize="0.001"/>"#), "{ssd}");
            assert!(ssd.contains(r#"<osp:FixedStepAlgorithm baseStepSize="0.001"/>"#), "{ssd}");
        });
        let edit = |from: &'static str, to: &'static str| {
            check(&archive(|files| {
                let ssd = text(files, "SystemStructure.ssd").replace(from, to);
                files.iter_mut().find(|f| f.0 == "SystemStructure.ssd").unwrap().1 =
                    ssd.into_bytes();
            }))
            .join("\n")
        };
        let differ = edit(r#"stepSize="0.001""#, r#"stepSize="0.002""#);
        assert!(differ.contains("the masters' steps differ: libcosim's osp:FixedStepAlgorithm baseStepSize 0.001, OMSimulator's oms:FixedStepMaster stepSize 0.002"), "{differ}");
        let nonsense = edit(r#"baseStepSize="0.001""#, r#"baseStepSize="-1""#);
        assert!(nonsense.contains(r#"baseStepSize = "-1" is not a positive number"#), "{nonsense}");
    }

    #[test]
    fn an_archive_without_the_default_description_is_refused() {
        let broken = archive(|files| files.retain(|f| f.0 != "SystemStructure.ssd"));
        assert!(check(&broken)[0].contains("no SystemStructure.ssd"));
    }
}
