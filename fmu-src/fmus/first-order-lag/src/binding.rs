//! The example FMU of the book's "Adding an FMU": a first-order lag `T y' = K u - y`, solved
//! exactly over each Co-Simulation step with the input held, `y(t + h) = K u + (y - K u)
//! e^(-h/T)`. Nothing of the robot: its own author, units, documentation page and no icon.
//! Built by build-fmu into `target/fmu/examples/`, never shipped.

use diffdrive_model::{Dual, Real};
use fmi_glue::{Model, ModelInfo, Phase, StepFailure, Values, Variable};
use model_description::{BaseUnit, DefaultExperiment, Unit};

/// The rows the code reads by key (`real(&ROW)`: the name is written in the row alone).
const T: Variable = Variable::parameter("T", Some("s"), 1.0, "Time constant");
const K: Variable = Variable::parameter("K", None, 1.0, "Static gain");
const Y_0: Variable = Variable::parameter("y_0", None, 0.0, "Initial output y(0)");
const U: Variable = Variable::input("u", None, 1.0, "Input, held over a Co-Simulation step");
const Y: Variable = Variable::output("y", None, "Output, the lag's state");
const DER_Y: Variable = Variable::derivative("der(y)", "y", Some("1/s"), "(K u - y) / T");
/// The variable table: value references are the positions.
pub const VARIABLES: &[Variable] = &[T, K, Y_0, U, Y, DER_Y];

fmi_glue::lookup!(VARIABLES);

type Store = Values<{ VARIABLES.len() }>;

/// The state y; the glue keeps the values.
#[derive(Clone, Debug, Default)]
pub struct FirstOrderLag {
    y: [f64; 1],
}

impl FirstOrderLag {
    fn store(&self, v: &mut Store) {
        let (t, k, u) = (v[const { real(&T) }], v[const { real(&K) }], v[const { real(&U) }]);
        v[const { real(&Y) }] = self.y[0];
        v[const { real(&DER_Y) }] = rate(t, k, u, self.y[0]);
    }
}

/// `y' = (K u - y) / T`, in f64 or in dual numbers.
fn rate<T: Real>(t: T, k: T, u: T, y: T) -> T {
    (k * u - y) / t
}

impl Model for FirstOrderLag {
    const INFO: ModelInfo = ModelInfo {
        model_name: "FirstOrderLag",
        model_identifier: "FirstOrderLag",
        description: "First-order lag T y' = K u - y",
        author: "fmi-glue example",
        units: &[
            Unit { name: "s", base: BaseUnit { s: 1, ..BaseUnit::ONE } },
            Unit { name: "1/s", base: BaseUnit { s: -1, ..BaseUnit::ONE } },
        ],
        default_experiment: DefaultExperiment {
            start_time: 0.0,
            stop_time: 5.0,
            step_size: 0.01,
            tolerance: 1e-8,
        },
        documentation: &["docs/FirstOrderLag.html"],
        ..ModelInfo::DEFAULT
    };
    const VARIABLES: &'static [Variable] = VARIABLES;
    type Values = Store;

    fn update(&mut self, v: &mut Store, phase: Phase) -> Result<(), String> {
        let t = v[const { real(&T) }];
        if !(t.is_finite() && t > 0.0) {
            return Err(format!("T = {t} must be finite and > 0"));
        }
        if phase == Phase::Start {
            self.y[0] = v[const { real(&Y_0) }];
        }
        self.store(v);
        Ok(())
    }

    /// y and y' in dual numbers: in Initialization Mode y = y_0, after it the state.
    fn directional(
        &self,
        v: &Store,
        initial: bool,
        seed: &[f64],
        tangent: &mut [f64],
    ) -> Result<(), String> {
        let d = |k: fmi_glue::values::Real| Dual::new(v[k], seed[k.vr()]);
        let y = if initial { d(const { real(&Y_0) }) } else { d(const { real(&Y) }) };
        let der = rate(d(const { real(&T) }), d(const { real(&K) }), d(const { real(&U) }), y);
        tangent[const { real(&Y) }.vr()] = y.du;
        tangent[const { real(&DER_Y) }.vr()] = der.du;
        Ok(())
    }

    fn step(&mut self, v: &mut Store, h: f64, _tolerance: f64) -> Result<(), StepFailure> {
        let target = v[const { real(&K) }] * v[const { real(&U) }];
        let y = target + (self.y[0] - target) * (-h / v[const { real(&T) }]).exp();
        if !y.is_finite() {
            let message = format!("y = {y} after a step of {h} s");
            return Err(StepFailure { advanced: 0.0, message, retry: false });
        }
        self.y[0] = y;
        self.store(v);
        Ok(())
    }

    fn continuous_state(&self) -> &[f64] {
        &self.y
    }

    fn set_continuous_state(&mut self, x: &[f64]) -> Result<(), String> {
        match x {
            [y] => {
                self.y[0] = *y;
                Ok(())
            }
            _ => Err(format!("{} state values, the model has 1", x.len())),
        }
    }
}
