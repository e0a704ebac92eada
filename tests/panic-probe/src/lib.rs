//! A test-only FMU library whose `fmi2DoStep` panics, built with the same glue, profile and
//! toolchain as the FMUs: the platform tests load it (natively, under wine and qemu) and
//! check that the panic comes back as fmi2Fatal with a message, and the process lives on.
//! Never packed into an FMU.

use fmi_glue::{Model, ModelInfo, StepFailure, Variable};

const VARIABLES: [Variable; 1] = [Variable::output("x", None, "Never computed")];

#[derive(Clone, Debug, Default)]
pub struct PanicProbe;

impl Model for PanicProbe {
    const INFO: ModelInfo = ModelInfo {
        model_name: "PanicProbe",
        model_identifier: "PanicProbe",
        description: "fmi2DoStep panics",
        ..ModelInfo::DEFAULT
    };
    const VARIABLES: &'static [Variable] = &VARIABLES;

    type Values = fmi_glue::Values<1>;

    fn update(&mut self, _: &mut Self::Values, _phase: fmi_glue::Phase) -> Result<(), String> {
        Ok(())
    }

    fn step(&mut self, _: &mut Self::Values, _h: f64, _tol: f64) -> Result<(), StepFailure> {
        panic!("deliberate panic inside fmi2DoStep")
    }

    /// x is never computed: it depends on nothing, its tangent stays 0.
    fn directional(
        &self,
        _: &Self::Values,
        _: bool,
        _: &[f64],
        _: &mut [f64],
    ) -> Result<(), String> {
        Ok(())
    }

    fn continuous_state(&self) -> &[f64] {
        &[]
    }

    fn set_continuous_state(&mut self, _x: &[f64]) -> Result<(), String> {
        Ok(())
    }
}

fmi_glue::export_fmi2!(crate::PanicProbe);
