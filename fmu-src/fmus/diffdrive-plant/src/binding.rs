//! DiffDrivePlant: the robot's dynamics alone (eq. 5, 12-16) as an FMU, driven by the wheel
//! torques as inputs; `VARIABLES` is the one declaration of its variables.

use diffdrive_model::dynamics::{Plant, PlantState};
use diffdrive_model::integrator;
use diffdrive_model::{Dual, Real as Scalar};
use fmi_glue::values::Real;
use fmi_glue::{Model, ModelInfo, Phase, StepFailure, Values, Variable};
use robot_common::ROBOT_INFO;
use robot_common::{check_internal_step, check_substeps, integrator, RobotKeys, StateAndStep};

/// Where the values live; `real(&catalogue::X)` and friends are their typed keys.
type Store = Values<{ VARIABLES.len() }>;
fmi_glue::lookup!(VARIABLES);
/// The keys of the robot's parameters, which the robot FMUs read alike.
const ROBOT: RobotKeys = RobotKeys::of(VARIABLES);

/// The value references of the state vector [x, y, theta, phi1', phi2'] and of its
/// derivative.
const STATE: [Real; 5] = [
    real(&catalogue::X),
    real(&catalogue::Y),
    real(&catalogue::THETA),
    real(&catalogue::PHI1_DOT),
    real(&catalogue::PHI2_DOT),
];
const RATE: [Real; 5] = [
    real(&catalogue::DER_X),
    real(&catalogue::DER_Y),
    real(&catalogue::DER_THETA),
    real(&catalogue::DER_PHI1_DOT),
    real(&catalogue::DER_PHI2_DOT),
];

/// The plant and its state (the glue keeps the values).
#[derive(Clone, Debug, Default)]
pub struct DiffDrivePlant {
    plant: Plant,
    /// the state [`PlantState`], then the carried step size
    kept: StateAndStep<6>,
}

impl DiffDrivePlant {
    fn tau(v: &Store) -> [f64; 2] {
        [v[const { real(&catalogue::TAU1) }], v[const { real(&catalogue::TAU2) }]]
    }

    /// The plant's derivative at a state; a state that is no longer finite is refused.
    fn evaluate(&self, s: &PlantState, tau: [f64; 2]) -> Result<(PlantState, ()), String> {
        if !s.sum().is_finite() {
            return Err("the state is no longer finite (overflow)".into());
        }
        let rate = self.plant.derivative(s, tau);
        if !rate.sum().is_finite() {
            return Err("the acceleration is no longer finite (overflow)".into());
        }
        Ok((rate, ()))
    }

    /// Writes the state, its derivative `rate` and the body velocity into the value array.
    fn store(&self, out: &mut Store, rate: &PlantState) {
        let s = self.kept.as_slice();
        each_value(&self.plant, s, rate.as_slice(), |k, x| out[k] = x);
    }
}

/// Every value the plant computes, by key, in scalars `T`: the state, its rate and the
/// body velocity (eq. 5).
#[inline(always)]
fn each_value<T: Scalar>(plant: &Plant<T>, s: &[T], rate: &[T], mut put: impl FnMut(Real, T)) {
    let (v, omega) = plant.body_velocity([s[3], s[4]]);
    for k in 0..STATE.len() {
        put(STATE[k], s[k]);
        put(RATE[k], rate[k]);
    }
    put(const { real(&catalogue::VEL) }, v);
    put(const { real(&catalogue::OMEGA) }, omega);
}

impl Model for DiffDrivePlant {
    const INFO: ModelInfo = ModelInfo {
        model_name: "DiffDrivePlant",
        model_identifier: "DiffDrivePlant",
        description: "Differential-drive mobile robot dynamics (Boltzmann-Hamel, eq. 12-16 \
                      with the corrected H), driven by the two wheel torques",
        documentation: &[
            "docs/DiffDrivePlant.html",
            "../../robot-common/docs/paper-corrections.html",
        ],
        ..ROBOT_INFO
    };

    const VARIABLES: &'static [Variable] = VARIABLES;

    type Values = Store;

    fn update(&mut self, v: &mut Store, phase: Phase) -> Result<(), String> {
        let params = ROBOT.read(|k| v[k]);
        check_internal_step(v[const { real(&catalogue::H_MAX) }])?;
        self.plant = Plant::new(params).map_err(catalogue::named)?;
        if phase == Phase::Start {
            let phi = params.wheel_speeds(v[const { real(&V_0) }], v[const { real(&OMEGA_0) }]);
            let (x, y, theta) =
                (v[const { real(&X_0) }], v[const { real(&Y_0) }], v[const { real(&THETA_0) }]);
            self.kept.keep(&PlantState::from([x, y, theta, phi[0], phi[1]]), 0.0);
        }
        let (rate, ()) = self.evaluate(&self.kept.state(), Self::tau(v))?;
        self.store(v, &rate);
        Ok(())
    }

    fn step(&mut self, v: &mut Store, h: f64, tolerance: f64) -> Result<(), StepFailure> {
        let solver = integrator(
            v[const { integer(&catalogue::SOLVER) }],
            v[const { real(&catalogue::H_MAX) }],
            tolerance,
            self.kept.carried_step(),
        );
        check_substeps(h, &solver)?;
        let tau = Self::tau(v);
        // the derivative at the state under these torques, stored by the update or the last
        // step (the glue updates after every Set): the first stage of this step
        let k0 = PlantState::from_fn(|k, _| v[RATE[k]]);
        let f = |s: &PlantState| self.evaluate(s, tau);
        match integrator::advance(f, self.kept.state(), Some(k0), h, solver) {
            Ok(end) => {
                self.kept.keep(&end.state, end.step);
                self.store(v, &end.rate);
                Ok(())
            }
            Err(stop) => {
                self.kept.keep(&stop.state, self.kept.carried_step());
                let rate = self.plant.derivative(&stop.state, tau);
                self.store(v, &rate);
                let (message, retry) = (stop.error.to_string(), stop.error.retry());
                Err(StepFailure { advanced: stop.time, message, retry })
            }
        }
    }

    /// The state vector, then the carried step size.
    fn continuous_state(&self) -> &[f64] {
        self.kept.as_slice()
    }

    fn set_continuous_state(&mut self, x: &[f64]) -> Result<(), String> {
        self.kept.restore(x, "plant")
    }

    /// The plant (eq. 5, 12) in dual numbers: in Initialization Mode from the seeded
    /// parameters and torques through the initial state, after it at the state seeded by
    /// the states' directions.
    fn directional(
        &self,
        v: &Store,
        initial: bool,
        seed: &[f64],
        tangent: &mut [f64],
    ) -> Result<(), String> {
        let d = |k: Real| Dual::new(v[k], seed[k.vr()]);
        let params = ROBOT.read(d);
        let plant = Plant::unchecked(params);
        let s: [Dual; 5] = if initial {
            let phi = params.wheel_speeds(d(const { real(&V_0) }), d(const { real(&OMEGA_0) }));
            let (x, y) = (d(const { real(&X_0) }), d(const { real(&Y_0) }));
            [x, y, d(const { real(&THETA_0) }), phi[0], phi[1]]
        } else {
            let s = self.kept.as_slice();
            std::array::from_fn(|k| Dual::new(s[k], seed[STATE[k].vr()]))
        };
        let tau = [d(const { real(&catalogue::TAU1) }), d(const { real(&catalogue::TAU2) })];
        let r = plant.rates(s[2].sin_cos(), [s[3], s[4]], tau);
        let rate = [r.x_dot, r.y_dot, r.theta_dot, r.phi_ddot[0], r.phi_ddot[1]];
        each_value(&plant, &s, &rate, |k, x| tangent[k.vr()] = x.du);
        Ok(())
    }
}

use fmi_glue::variables::Start::Value;
use robot_common::catalogue::{self, paper_start};
/// The rows the code reads by key (`real(&ROW)`: the name is written in the row alone).
const X_0: Variable =
    Variable::computed_parameter("x_0", Some("m"), paper_start::x, "Initial x position of P");
const Y_0: Variable =
    Variable::computed_parameter("y_0", Some("m"), paper_start::y, "Initial y position of P");
const THETA_0: Variable =
    Variable::computed_parameter("theta_0", Some("rad"), paper_start::theta, "Initial heading");
const V_0: Variable =
    Variable::computed_parameter("v_0", Some("m/s"), paper_start::v, "Initial forward speed");
const OMEGA_0: Variable = Variable::computed_parameter(
    "omega_0",
    Some("rad/s"),
    paper_start::omega,
    "Initial angular velocity (the paper's start: omega_d(0) + 0.1)",
);
/// The plant's variables; a value reference is the index here (append only). The initial
/// state defaults to the paper's Section 5 start, computed by DiffDriveRobot.
#[rustfmt::skip]
const VARIABLES: &[Variable] = &[
    catalogue::M, catalogue::J, catalogue::B, catalogue::R, catalogue::C,
    X_0,
    Y_0,
    THETA_0,
    V_0,
    OMEGA_0,
    catalogue::H_MAX,
    catalogue::TAU1.as_input(Value(0.0)).described("Torque of the right wheel"),
    catalogue::TAU2.as_input(Value(0.0)).described("Torque of the left wheel"),
    catalogue::X, catalogue::Y, catalogue::THETA, catalogue::VEL, catalogue::OMEGA, catalogue::PHI1_DOT, catalogue::PHI2_DOT,
    catalogue::DER_X, catalogue::DER_Y, catalogue::DER_THETA, catalogue::DER_PHI1_DOT, catalogue::DER_PHI2_DOT,
    catalogue::SOLVER,
];

#[cfg(test)]
mod tests {
    use super::*;
    use fmi_glue::ValueStore;

    #[test]
    fn model_description_written_from_the_table_has_no_problems() {
        robot_common::testing::check_description::<DiffDrivePlant>(env!("CARGO_MANIFEST_DIR"));
    }

    /// The plant's default start is DiffDriveRobot's initial state, wheel speeds included.
    #[test]
    fn the_plant_starts_where_the_robot_starts() {
        use diffdrive_robot::Robot;
        use fmi_glue::variables::start_values;
        let mut plant = start_values::<DiffDrivePlant>();
        DiffDrivePlant::default().update(&mut plant, Phase::Start).unwrap();
        let mut robot = start_values::<Robot>();
        Robot::default().update(&mut robot, Phase::Start).unwrap();
        use catalogue::{OMEGA, PHI1_DOT, PHI2_DOT, THETA, VEL, X, Y};
        for row in [X, Y, THETA, VEL, OMEGA, PHI1_DOT, PHI2_DOT] {
            let name = row.name;
            let at_robot = Robot::VARIABLES.iter().position(|v| v.name == name).unwrap();
            let (p, r) = (plant[real(&row)], robot.reals()[at_robot]);
            assert!((p - r).abs() <= 1e-15 * (1.0 + r.abs()), "{name}: {p} vs {r}");
        }
    }

    #[test]
    fn model_exchange_state_and_derivatives_agree_with_a_short_co_simulation_step() {
        robot_common::testing::check_model_exchange::<DiffDrivePlant>();
    }
}
