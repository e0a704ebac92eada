//! The glue's own test model, Dahlquist's `x' = -k x`, solved exactly over each step: the
//! glue is tested on it without any robot.

use model_description::{BaseUnit, DefaultExperiment, Unit};

use crate::variables::index_of;
use crate::{Model, ModelInfo, StepFailure, Variable};

const VARIABLES: [Variable; 3] = [
    Variable::parameter("k", Some("1/s"), 1.0, "Decay rate").tunable(),
    Variable::parameter("x0", None, 1.0, "Initial value"),
    Variable::output("x", None, "The decaying value"),
];

const fn at(name: &str) -> usize {
    index_of(&VARIABLES, name)
}

#[derive(Clone, Debug, Default)]
pub struct Dahlquist {
    values: [f64; 3],
    x: [f64; 1],
}

impl Model for Dahlquist {
    const INFO: ModelInfo = ModelInfo {
        model_name: "Dahlquist",
        model_identifier: "Dahlquist",
        guid: "{00000000-0000-4000-8000-00000000da11}",
        description: "x' = -k x",
        units: &[Unit { name: "1/s", base: BaseUnit { kg: 0, m: 0, s: -1, rad: 0 } }],
        default_experiment: DefaultExperiment { start_time: 0.0, stop_time: 1.0, step_size: 0.1 },
    };
    const VARIABLES: &'static [Variable] = &VARIABLES;

    fn values(&self) -> &[f64] {
        &self.values
    }

    fn values_mut(&mut self) -> &mut [f64] {
        &mut self.values
    }

    fn update(&mut self, initialized: bool) -> Result<(), String> {
        let k = self.values[const { at("k") }];
        if !(k.is_finite() && k >= 0.0) {
            return Err(format!("k = {k} must be finite and >= 0"));
        }
        if !initialized {
            self.x[0] = self.values[const { at("x0") }];
        }
        self.values[const { at("x") }] = self.x[0];
        Ok(())
    }

    fn step(&mut self, h: f64) -> Result<(), StepFailure> {
        self.x[0] *= (-self.values[const { at("k") }] * h).exp();
        self.values[const { at("x") }] = self.x[0];
        Ok(())
    }

    fn continuous_state(&self) -> &[f64] {
        &self.x
    }

    fn set_continuous_state(&mut self, x: &[f64]) -> Result<(), String> {
        match x {
            [v] => {
                self.x[0] = *v;
                Ok(())
            }
            _ => Err(format!("{} state values, the model has 1", x.len())),
        }
    }
}
