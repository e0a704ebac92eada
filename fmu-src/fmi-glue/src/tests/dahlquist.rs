//! The glue's own test model, Dahlquist's `x' = -k x`, solved exactly over each step: the
//! glue's state machines, refusals, rollback and FMU states are tested on it, without any
//! robot. Its event indicator `x - x_end` ends a Model Exchange run where x falls to x_end,
//! and a Co-Simulation step stops there (the edge of the model's domain); steps longer than
//! [`BUDGET`] stop after it, and longer than [`LONGEST`] are refused at their start (shorter
//! steps would pass); the Boolean `held` stops the decay; `past_half`, a switch indicator,
//! changes sign where x halves, an event that does not end the run.

use model_description::{BaseUnit, DefaultExperiment, Unit};

use crate::values::{strings_in, Values};
use crate::{Model, ModelInfo, Phase, StepFailure, Variable};

/// The fixture's variables; `label`, a String, exercises text values (Set, Get, FMU states).
pub const VARIABLES: &[Variable] = &[
    Variable::parameter("k", Some("1/s"), 1.0, "Decay rate").tunable(),
    Variable::parameter("x0", None, 1.0, "Initial value"),
    Variable::output("x", None, "The decaying value"),
    Variable::derivative("der(x)", "x", None, "Its rate, -k x"),
    Variable::parameter("x_end", None, 0.0, "The value at which a run ends"),
    Variable::local("above_end", None, "x - x_end: the run ends where it reaches 0")
        .event_indicator(),
    Variable::boolean_parameter("held", false, "x is held (no decay) while true").tunable(),
    Variable::string_parameter("label", "decay", "A name for the run").tunable(),
    Variable::local(
        "past_half",
        None,
        "x0 / 2 - x: changes sign where x halves (an event, no end)",
    )
    .switch_indicator(),
];

crate::lookup!(VARIABLES);

/// The state `x`; the glue keeps the values.
#[derive(Clone, Debug, Default)]
pub struct Dahlquist {
    x: [f64; 1],
    /// the resources folder the glue gave it
    pub resources: Option<std::path::PathBuf>,
}

/// A step stops after this many seconds (as a solver's budget), its state valid there.
pub const BUDGET: f64 = 10.0;
/// A longer step is refused before it starts.
pub const LONGEST: f64 = 100.0;

type Store = Values<{ VARIABLES.len() }, { strings_in(VARIABLES) }>;

impl Dahlquist {
    fn rate(v: &Store) -> f64 {
        if v[const { boolean("held") }] {
            0.0
        } else {
            v[const { real("k") }]
        }
    }

    fn store(&self, v: &mut Store) {
        let rate = Self::rate(v);
        v[const { real("x") }] = self.x[0];
        v[const { real("der(x)") }] = -rate * self.x[0];
        v[const { real("above_end") }] = self.x[0] - v[const { real("x_end") }];
        v[const { real("past_half") }] = 0.5 * v[const { real("x0") }] - self.x[0];
    }
}

impl Model for Dahlquist {
    const INFO: ModelInfo = ModelInfo {
        model_name: "Dahlquist",
        model_identifier: "Dahlquist",
        description: "x' = -k x",
        author: "fmi-glue's tests",
        units: &[Unit { name: "1/s", base: BaseUnit { s: -1, ..BaseUnit::ONE } }],
        default_experiment: DefaultExperiment {
            start_time: 0.0,
            stop_time: 1.0,
            step_size: 0.1,
            tolerance: 1e-6,
        },
        ..ModelInfo::DEFAULT
    };
    const VARIABLES: &'static [Variable] = VARIABLES;
    type Values = Store;

    fn update(&mut self, v: &mut Store, phase: Phase) -> Result<(), String> {
        let k = v[const { real("k") }];
        if !(k.is_finite() && k >= 0.0) {
            return Err(format!("k = {k} must be finite and >= 0"));
        }
        if phase == Phase::Start {
            self.x[0] = v[const { real("x0") }];
        }
        self.store(v);
        Ok(())
    }

    fn step(&mut self, v: &mut Store, h: f64, _: f64) -> Result<(), StepFailure> {
        let retry = |advanced, message| Err(StepFailure { advanced, message, retry: true });
        if h > LONGEST {
            return retry(0.0, format!("a step of {h} s is longer than {LONGEST} s"));
        }
        let (span, rate, end) = (h.min(BUDGET), Self::rate(v), v[const { real("x_end") }]);
        let x = self.x[0] * (-rate * span).exp();
        if end > 0.0 && self.x[0] > end && x <= end {
            let advanced = (self.x[0] / end).ln() / rate;
            self.x[0] = end;
            self.store(v);
            let message = "x reached x_end".into();
            return Err(StepFailure { advanced, message, retry: false });
        }
        self.x[0] = x;
        self.store(v);
        if span < h {
            return retry(span, format!("the step's budget ends after {BUDGET} s"));
        }
        Ok(())
    }

    /// By hand (the glue's tests have no dual numbers): dx = dx0 at the start, else the
    /// state's seed; d(x') = -(dk x + k dx), 0 while held.
    fn directional(
        &self,
        v: &Store,
        initial: bool,
        seed: &[f64],
        tangent: &mut [f64],
    ) -> Result<(), String> {
        let at = |k: crate::values::Real| seed[k.vr()];
        let x = if initial { v[const { real("x0") }] } else { self.x[0] };
        let dx = if initial { at(const { real("x0") }) } else { at(const { real("x") }) };
        let (k, dk) = match v[const { boolean("held") }] {
            true => (0.0, 0.0),
            false => (v[const { real("k") }], at(const { real("k") })),
        };
        tangent[const { real("x") }.vr()] = dx;
        tangent[const { real("der(x)") }.vr()] = -(dk * x + k * dx);
        tangent[const { real("above_end") }.vr()] = dx - at(const { real("x_end") });
        tangent[const { real("past_half") }.vr()] = 0.5 * at(const { real("x0") }) - dx;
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

    fn set_resources(&mut self, folder: Option<&std::path::Path>) {
        self.resources = folder.map(Into::into);
    }
}
