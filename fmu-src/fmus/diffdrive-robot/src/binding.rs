//! DiffDriveRobot: the closed loop of `diffdrive_model` bound to the FMI glue. The table
//! `VARIABLES` is the one declaration of the FMU's variables; the model description is
//! written from it, and the glue keeps the values, which the model reads by typed keys.

use diffdrive_model::closed_loop::{ClosedLoop, InitialErrors, LoopState, Outputs};
use diffdrive_model::controller::{Controller, Gains};
use diffdrive_model::dynamics::Plant;
use diffdrive_model::path::{Path, LEAST_CLEARANCE};
use diffdrive_model::{Dual, Invalid, Quantity, Real as Scalar, Rule};
use fmi_glue::values::Real;
use fmi_glue::{Model, ModelInfo, Phase, StepFailure, Values, Variable};
use robot_common::ROBOT_INFO;
use robot_common::{check_internal_step, check_substeps, integrator, PathCache, StateAndStep};
use robot_common::{CouplingKeys, PathKeys, RobotKeys};

/// The value references of the state vector's variables and of their derivatives, in the
/// order of [`LoopState`].
const STATE: [Real; 11] = [
    real(&catalogue::X),
    real(&catalogue::Y),
    real(&catalogue::THETA),
    real(&catalogue::PHI1_DOT),
    real(&catalogue::PHI2_DOT),
    real(&catalogue::RHO_HAT),
    real(&S),
    real(&B_X),
    real(&B_Y),
    real(&catalogue::BETA_HAT),
    real(&catalogue::MU_HAT),
];
const RATE: [Real; 11] = [
    real(&catalogue::DER_X),
    real(&catalogue::DER_Y),
    real(&catalogue::DER_THETA),
    real(&catalogue::DER_PHI1_DOT),
    real(&catalogue::DER_PHI2_DOT),
    real(&catalogue::DER_RHO_HAT),
    real(&DER_S),
    real(&DER_B_X),
    real(&DER_B_Y),
    real(&catalogue::DER_BETA_HAT),
    real(&catalogue::DER_MU_HAT),
];

/// Closed loop and simulated state of one robot (the glue keeps the values).
#[derive(Clone, Debug, Default)]
pub struct Robot {
    closed_loop: ClosedLoop,
    paths: PathCache,
    /// the state ([`LoopState`]) and the step size the adaptive solver carries to the next
    /// communication step (0: none yet), which an FMU state keeps too
    kept: StateAndStep<12>,
    /// the derivative at `state`, for the next step's first stage (dropped by any change)
    rate: Option<LoopState>,
}

/// Where the values live; `real(&catalogue::X)` and friends are their typed keys.
type Store = Values<{ VARIABLES.len() }, { fmi_glue::values::strings_in(VARIABLES) }>;
fmi_glue::lookup!(VARIABLES);
/// The keys of what the robot FMUs read alike: the gains, the robot's, the path's and the
/// coupling extension's parameters.
const GAINS: [Option<Real>; Gains::N] = robot_common::gain_keys(VARIABLES);
const ROBOT: RobotKeys = RobotKeys::of(VARIABLES);
const PATH: PathKeys = PathKeys::of(VARIABLES);
const COUPLING: CouplingKeys = CouplingKeys::of(VARIABLES);

impl Robot {
    fn build(v: &Store, paths: &mut PathCache) -> Result<ClosedLoop, String> {
        let path = paths.read(&PATH, v)?.clone();
        let gains = robot_common::gains(&GAINS, |k| v[k]);
        gains.validate().map_err(catalogue::named)?;
        check_internal_step(v[const { real(&catalogue::H_MAX) }])?;
        let robot = ROBOT.read(|k| v[k]);
        let plant = Plant::new(robot).map_err(catalogue::named)?;
        let coupling = COUPLING.read(v, robot.r)?;
        let m_nom = v[const { real(&catalogue::M_NOM) }];
        Invalid::check(Quantity::NominalMass, m_nom, Rule::FiniteAndNonNegative)
            .map_err(catalogue::named)?;
        let m_nom = if m_nom == 0.0 { robot.m } else { m_nom };
        let mass_times_radius = m_nom * robot.r;
        if !mass_times_radius.is_finite() {
            let what = "m_nom r, the speed loop's gain";
            return Err(catalogue::named(Invalid::new(
                Quantity::NominalMass,
                m_nom,
                Rule::Overflows(what),
            )));
        }
        let controller = Controller { gains, mass_times_radius, coupling };
        Ok(ClosedLoop { plant, path, controller })
    }

    /// The initial errors, each value paired by `scalar` (f64 itself, or a dual number
    /// with its seed).
    fn initial_errors<T: Scalar>(scalar: impl Fn(Real) -> T) -> InitialErrors<T> {
        InitialErrors {
            e_y: scalar(const { real(&catalogue::E_Y_0) }),
            e_theta: scalar(const { real(&catalogue::E_THETA_0) }),
            e_omega: scalar(const { real(&catalogue::E_OMEGA_0) }),
            v: scalar(const { real(&catalogue::V_REF) }),
            a_hat: scalar(const { real(&catalogue::A_HAT_0) }),
            beta_hat: scalar(const { real(&catalogue::BETA_HAT_0) }),
            mu_hat: scalar(const { real(&catalogue::MU_HAT_0) }),
        }
    }

    /// Writes the outputs, the state (x, y, theta, rho_hat and s among them), its derivative
    /// and the event indicator into their slots of the value array.
    fn store(&self, v: &mut Store, o: &Outputs, rate: &LoopState) {
        let state = self.kept.as_slice();
        each_value(state, o, rate.as_slice(), |k, x| v[k] = x);
        v[const { real(&JOINT_SWITCH) }] = self.closed_loop.path.joint_indicator(o.s);
    }

    /// The closed loop in dual numbers: each parameter's value with its seed (the checks
    /// are the f64 build's: the glue has updated first). A chain's geometry carries no
    /// derivative: every built-in chain starts with a straight, so nothing at the start
    /// depends on its sizes, which are fixed parameters, knowns in Initialization Mode
    /// only.
    fn dual_loop(&self, d: impl Fn(Real) -> Dual) -> ClosedLoop<Dual> {
        let params = ROBOT.read(&d);
        let r = params.r;
        let gains = robot_common::gains(&GAINS, &d);
        let coupling = self.closed_loop.controller.coupling.map(|_| COUPLING.gains(&d, r));
        let m_nom = d(const { real(&catalogue::M_NOM) });
        let m_nom = if m_nom.re == 0.0 { params.m } else { m_nom };
        let path = match &self.closed_loop.path {
            Path::Circle { .. } => {
                Path::Circle { radius: d(const { real(&catalogue::PATH_RADIUS) }) }
            }
            other => other.lift(),
        };
        let controller = Controller { gains, mass_times_radius: m_nom * r, coupling };
        ClosedLoop { plant: Plant::unchecked(params), path, controller }
    }
}

/// Every value the closed loop computes, by key, in scalars `T`: the state, its rate and
/// the outputs (not the joint indicator, an event indicator of the path alone).
#[inline(always)]
fn each_value<T: Scalar>(state: &[T], o: &Outputs<T>, rate: &[T], mut put: impl FnMut(Real, T)) {
    let c = &o.control;
    for k in 0..STATE.len() {
        put(STATE[k], state[k]);
        put(RATE[k], rate[k]);
    }
    put(const { real(&catalogue::CLEARANCE) }, o.clearance);
    put(const { real(&catalogue::CLEARANCE_LEFT) }, o.clearance - LEAST_CLEARANCE);
    put(const { real(&catalogue::VEL) }, o.v);
    put(const { real(&catalogue::OMEGA) }, o.omega);
    put(const { real(&catalogue::E_Y) }, o.e_y);
    put(const { real(&catalogue::E_THETA) }, o.e_theta);
    put(const { real(&catalogue::E_OMEGA) }, c.e_omega);
    put(const { real(&catalogue::OMEGA_D) }, c.omega_d);
    put(const { real(&catalogue::U1) }, c.u1);
    put(const { real(&catalogue::U2) }, c.u2);
    put(const { real(&catalogue::TAU1) }, c.tau1);
    put(const { real(&catalogue::TAU2) }, c.tau2);
    put(const { real(&catalogue::A_HAT) }, T::from(1.0) / o.rho_hat);
    put(const { real(&OMEGA_R) }, c.omega_r);
}

impl Model for Robot {
    const INFO: ModelInfo = ModelInfo {
        model_name: "DiffDriveRobot",
        model_identifier: "DiffDriveRobot",
        description: "Differential-drive mobile robot (Boltzmann-Hamel dynamics) following a \
                      path under a two-layer adaptive controller that estimates its inertia",
        documentation: &[
            "docs/DiffDriveRobot.html",
            "../../robot-common/docs/coupling-adaptive.html",
            "../../robot-common/docs/paper-corrections.html",
        ],
        resources: robot_common::PATH_FILES,
        ..ROBOT_INFO
    };

    const VARIABLES: &'static [Variable] = VARIABLES;

    type Values = Store;

    /// The outputs at the state; also past the centre of curvature (the event indicator
    /// `clearance` <= 0), which a Model Exchange solver may try, and which the next
    /// co-simulation step refuses.
    fn update(&mut self, v: &mut Store, phase: Phase) -> Result<(), String> {
        self.closed_loop = Self::build(v, &mut self.paths)?;
        if phase == Phase::Start {
            let start = self
                .closed_loop
                .initial_state(&Self::initial_errors(|k| v[k]))
                .map_err(catalogue::named)?;
            self.kept.keep(&start, 0.0);
        }
        let v_ref = v[const { real(&catalogue::V_REF) }];
        let (rate, out) = self
            .closed_loop
            .evaluate_continued(&self.kept.state(), v_ref)
            .map_err(|e| e.to_string())?;
        // the first stage of the next step, only where the step itself may start
        self.rate = (out.clearance > 0.0).then_some(rate);
        self.store(v, &out, &rate);
        Ok(())
    }

    fn step(&mut self, v: &mut Store, h: f64, tolerance: f64) -> Result<(), StepFailure> {
        let v_ref = v[const { real(&catalogue::V_REF) }];
        let solver = integrator(
            v[const { integer(&catalogue::SOLVER) }],
            v[const { real(&catalogue::H_MAX) }],
            tolerance,
            self.kept.carried_step(),
        );
        check_substeps(h, &solver)?;
        let cl = &self.closed_loop;
        match cl.advance(self.kept.state(), self.rate.take(), v_ref, h, solver) {
            Ok(end) => {
                self.kept.keep(&end.state, end.step);
                self.rate = Some(end.rate);
                self.store(v, &end.read, &end.rate);
                Ok(())
            }
            Err(stop) => {
                // the stopped state passed its evaluation, so its outputs exist
                let mut advanced = 0.0;
                if let Ok((rate, out)) = cl.evaluate(&stop.state, v_ref) {
                    self.kept.keep(&stop.state, self.kept.carried_step());
                    self.rate = Some(rate);
                    self.store(v, &out, &rate);
                    advanced = stop.time;
                }
                let (message, retry) = (stop.error.to_string(), stop.error.retry());
                Err(StepFailure { advanced, message, retry })
            }
        }
    }

    /// The state vector, then the carried step size.
    fn continuous_state(&self) -> &[f64] {
        self.kept.as_slice()
    }

    fn set_continuous_state(&mut self, x: &[f64]) -> Result<(), String> {
        self.kept.restore(x, "robot")?;
        self.rate = None;
        Ok(())
    }

    fn set_resources(&mut self, folder: Option<&std::path::Path>) {
        self.paths.set_resources(folder);
    }

    fn take_warnings(&mut self) -> Vec<String> {
        self.paths.take_warnings()
    }

    fn external_data(&self) -> Option<(u64, String)> {
        self.paths.read_from()
    }

    /// The closed loop in dual numbers (eq. 12-33 as evaluated by [`Model::update`]): in
    /// Initialization Mode from the seeded parameters and inputs through the initial state,
    /// after it at the state seeded by the states' directions.
    fn directional(
        &self,
        v: &Store,
        initial: bool,
        seed: &[f64],
        tangent: &mut [f64],
    ) -> Result<(), String> {
        let d = |k: Real| Dual::new(v[k], seed[k.vr()]);
        let cl = self.dual_loop(d);
        let state = if initial {
            cl.initial_state_in(&Self::initial_errors(d)).map_err(catalogue::named)?
        } else {
            let s: LoopState = self.kept.state();
            std::array::from_fn(|k| Dual::new(s[k], seed[STATE[k].vr()]))
        };
        let v_ref = d(const { real(&catalogue::V_REF) });
        let (rate, out) = cl.evaluate_in(&state, v_ref, true).map_err(|e| e.to_string())?;
        each_value(&state, &out, &rate, |k, x| tangent[k.vr()] = x.du);
        Ok(())
    }
}

use robot_common::catalogue;
/// The rows the code reads by key (`real(&ROW)`: the name is written in the row alone).
const OMEGA_R: Variable =
    Variable::output("omega_r", Some("rad/s"), "Angular velocity of the path frame, eq. (20)");
const S: Variable = Variable::output(
    "s",
    Some("m"),
    "Arc length of the projection point R travelled since the start",
);
const B_X: Variable = Variable::local("b_x", None, "x of the unit vector from the centre of curvature to R, followed along eq. (20) (a continuous state)");
const B_Y: Variable = Variable::local(
    "b_y",
    None,
    "y of the unit vector from the centre of curvature to R (a continuous state)",
);
const DER_S: Variable = Variable::derivative(
    "der(s)",
    "s",
    Some("m/s"),
    "s' = v cos e_theta / (1 - c_r e_y), eq. (20)",
);
const DER_B_X: Variable =
    Variable::derivative("der(b_x)", "b_x", Some("1/s"), "b_x' = -omega_r b_y, eq. (20)");
const DER_B_Y: Variable =
    Variable::derivative("der(b_y)", "b_y", Some("1/s"), "b_y' = omega_r b_x, eq. (20)");
const JOINT_SWITCH: Variable = Variable::local("joint_switch", Some("m"), "Changes sign at each joint of a path of segments (path_type 2 to 5), where the curvature or its rate jumps: a state event, at which a Model Exchange solver restarts; 1 on the circle and the line").switch_indicator();
/// The FMU's variables; a value reference is the index here (append only).
#[rustfmt::skip]
const VARIABLES: &[Variable] = &[
    catalogue::M, catalogue::J, catalogue::B, catalogue::R, catalogue::C,
    catalogue::K1, catalogue::K2, catalogue::GAMMA_RHO, catalogue::K_V, catalogue::A_HAT_0, catalogue::PATH_RADIUS,
    catalogue::E_Y_0, catalogue::E_THETA_0, catalogue::E_OMEGA_0,
    catalogue::H_MAX, catalogue::PATH_TYPE,
    catalogue::V_REF.described("Reference forward speed held by the speed loop; v(0) = v_ref"),
    catalogue::X, catalogue::Y, catalogue::THETA, catalogue::VEL, catalogue::OMEGA,
    catalogue::E_Y, catalogue::E_THETA, catalogue::E_OMEGA, catalogue::OMEGA_D, catalogue::U1, catalogue::U2, catalogue::TAU1, catalogue::TAU2,
    catalogue::RHO_HAT, catalogue::A_HAT,
    OMEGA_R,
    S,
    catalogue::PHI1_DOT, catalogue::PHI2_DOT,
    B_X,
    B_Y,
    catalogue::DER_X, catalogue::DER_Y, catalogue::DER_THETA, catalogue::DER_PHI1_DOT, catalogue::DER_PHI2_DOT, catalogue::DER_RHO_HAT,
    DER_S,
    DER_B_X,
    DER_B_Y,
    catalogue::CLEARANCE, catalogue::CLEARANCE_LEFT,
    catalogue::SOLVER,
    catalogue::ADAPT_COUPLING, catalogue::GAMMA_BETA, catalogue::GAMMA_MU, catalogue::BETA_HAT_0, catalogue::MU_HAT_0, catalogue::M_NOM,
    catalogue::BETA_HAT, catalogue::MU_HAT, catalogue::DER_BETA_HAT, catalogue::DER_MU_HAT,
    catalogue::LANE_WIDTH, catalogue::PATH_LENGTH, catalogue::PATH_FILE,
    JOINT_SWITCH,
    catalogue::PATH_ROAD,
];

#[cfg(test)]
mod tests {
    use super::*;
    use diffdrive_model::closed_loop::{LoopState, FULL};
    use fmi_glue::state::State;
    use fmi_glue::variables::start_values;
    use fmi_glue::Silent;
    use fmi_glue::ValueStore;
    use fmi_glue::{Fault, Instance};

    fn vr(name: &str) -> u32 {
        VARIABLES.iter().position(|v| v.name == name).unwrap() as u32
    }

    fn initialized() -> Instance<Robot> {
        let mut i =
            Instance::new(Box::new(Silent), 1, Some(fmi_glue::token::token::<Robot>()), false)
                .ok()
                .unwrap();
        i.setup_experiment(None, 0.0, Some(20.0)).unwrap();
        i.enter_initialization_mode().unwrap();
        i.exit_initialization_mode().unwrap();
        i
    }

    fn outputs(i: &mut Instance<Robot>) -> Vec<f64> {
        let vrs: Vec<u32> =
            (0..VARIABLES.len() as u32).filter(|&v| VARIABLES[v as usize].is_real()).collect();
        let mut out = vec![0.0; vrs.len()];
        i.get_real(&vrs, &mut out).unwrap();
        out
    }

    /// Every output slot of the value array is written by the model, at initialization and
    /// after a step: none keeps the NaN it was filled with.
    #[test]
    fn the_model_writes_every_output_of_the_table() {
        let (mut robot, mut values) = (Robot::default(), start_values::<Robot>());
        for (slot, v) in values.reals_mut().iter_mut().zip(VARIABLES) {
            if v.causality == model_description::Causality::Output {
                *slot = f64::NAN;
            }
        }
        robot.update(&mut values, Phase::Start).unwrap();
        assert!(values.reals().iter().all(|x| x.is_finite()), "{:?}", values.reals());
        let computed = values.reals_mut().iter_mut().zip(VARIABLES).skip(vr("x") as usize);
        let computed = computed.filter(|(_, v)| v.is_real() && !v.is_settable());
        computed.for_each(|(x, _)| *x = f64::NAN);
        robot.step(&mut values, 0.01, 1e-9).unwrap();
        assert!(values.reals().iter().all(|x| x.is_finite()), "{:?}", values.reals());
        assert_eq!(
            robot.continuous_state().len(),
            LoopState::<FULL>::zeros().len() + 1,
            "and the step size"
        );
    }

    #[test]
    fn model_description_written_from_the_table_has_no_problems() {
        let md = robot_common::testing::check_description::<Robot>(env!("CARGO_MANIFEST_DIR"));
        assert_eq!(md.output_indices().len(), 21);
    }

    #[test]
    fn foreign_guid_and_unknown_interface_types_are_refused() {
        let guid = Some(fmi_glue::token::token::<Robot>());
        assert!(Instance::<Robot>::new(Box::new(Silent), 2, guid, false).is_err());
        let err = Instance::<Robot>::new(Box::new(Silent), 1, Some("{x}"), false).err().unwrap();
        assert!(err.1.contains("does not match"));
        assert!(Instance::<Robot>::new(Box::new(Silent), 1, None, false).is_err());
    }

    #[test]
    fn tunable_gain_and_input_take_effect_while_stepping() {
        let mut i = initialized();
        i.do_step(0.0, 1.0).unwrap();
        i.set_real(&[vr("v_ref")], &[1.5]).unwrap();
        i.do_step(1.0, 2.0).unwrap();
        let mut v = [0.0];
        i.get_real(&[vr("v")], &mut v).unwrap();
        assert!((v[0] - 1.5).abs() < 1e-3, "speed loop follows v_ref: v = {}", v[0]);
        i.set_real(&[vr("k1")], &[3.0]).unwrap();
        let mut k1 = [0.0];
        i.get_real(&[vr("k1")], &mut k1).unwrap();
        assert_eq!(k1[0], 3.0);
        let r = i.set_real(&[vr("k2"), vr("k1")], &[7.0, -1.0]);
        assert!(matches!(r, Err(Fault::Refused(m)) if m.contains("k1 = -1 must be")));
        let mut k = [0.0; 2];
        i.get_real(&[vr("k1"), vr("k2")], &mut k).unwrap();
        assert_eq!(k, [3.0, 2.0], "the refused call applied nothing");
        assert_eq!(i.state(), State::StepComplete);
    }

    #[test]
    fn serialized_state_restores_into_a_fresh_instance_bit_identically() {
        let mut a = initialized();
        a.set_real(&[vr("v_ref"), vr("k2")], &[1.2, 2.5]).unwrap();
        a.do_step(0.0, 0.3).unwrap();
        let saved = a.get_fmu_state(None).unwrap();
        let mut bytes = vec![0; a.serialized_size(saved).unwrap()];
        a.serialize(saved, &mut bytes).unwrap();
        a.do_step(0.3, 0.7).unwrap();
        let expected = outputs(&mut a);

        let mut b =
            Instance::new(Box::new(Silent), 1, Some(fmi_glue::token::token::<Robot>()), false)
                .ok()
                .unwrap();
        let restored = b.deserialize(&bytes, None).unwrap();
        b.set_fmu_state(restored).unwrap();
        assert_eq!(b.state(), State::StepComplete);
        b.do_step(0.3, 0.7).unwrap();
        assert_eq!(outputs(&mut b), expected);
    }

    /// The carried step size is restored with the state (a serialized FMU state holds it)
    /// and must be finite and >= 0; Model Exchange sets the state vector alone and keeps it.
    #[test]
    fn the_carried_step_size_is_part_of_the_state_and_checked() {
        let (mut robot, mut values) = (Robot::default(), start_values::<Robot>());
        robot.update(&mut values, Phase::Start).unwrap();
        robot.step(&mut values, 0.01, 1e-8).unwrap();
        let kept: Vec<f64> = robot.continuous_state().to_vec();
        assert!(kept[11] > 0.0, "the adaptive solver carried a step: {kept:?}");
        let mut other = Robot::default();
        other.set_continuous_state(&kept).unwrap();
        assert_eq!(other.continuous_state(), &kept[..]);
        other.set_continuous_state(&kept[..11]).unwrap();
        assert_eq!(other.continuous_state()[11], kept[11], "the state vector alone keeps it");
        for forged in [f64::NAN, -1e-3, f64::INFINITY] {
            let mut x = kept.clone();
            x[11] = forged;
            let err = other.set_continuous_state(&x).unwrap_err();
            assert!(err.contains("carried step size") && err.contains("forged"), "{err}");
        }
    }

    /// Too many internal steps is a Discard the importer can answer with shorter steps
    /// (fmi2Terminated false); the centre of curvature ends the run (fmi2Terminated true).
    #[test]
    fn only_a_step_the_model_cannot_take_sets_terminated() {
        use fmi_glue::instance::TERMINATED;
        let mut i = Instance::<Robot>::new(
            Box::new(Silent),
            1,
            Some(fmi_glue::token::token::<Robot>()),
            false,
        )
        .ok()
        .unwrap();
        i.set_real(&[vr("h_max")], &[1e-9]).unwrap();
        i.enter_initialization_mode().unwrap();
        i.exit_initialization_mode().unwrap();
        assert!(matches!(i.do_step(0.0, 1e3), Err(Fault::Discard(m)) if m.contains("shorter")));
        assert_eq!(i.boolean_status(TERMINATED), Ok(false));

        let mut i = Instance::<Robot>::new(
            Box::new(Silent),
            1,
            Some(fmi_glue::token::token::<Robot>()),
            false,
        )
        .ok()
        .unwrap();
        let aim = [
            ("J", 1e6),
            ("k1", 1e-9),
            ("e_y_0", 1.5),
            ("e_theta_0", std::f64::consts::FRAC_PI_2),
            ("e_omega_0", 1.5),
        ];
        for (name, x) in aim {
            i.set_real(&[vr(name)], &[x]).unwrap();
        }
        i.enter_initialization_mode().unwrap();
        i.exit_initialization_mode().unwrap();
        let r = i.do_step(0.0, 1.0);
        assert!(matches!(&r, Err(Fault::Discard(m)) if m.contains("centre")), "{r:?}");
        assert_eq!(i.boolean_status(TERMINATED), Ok(true));
    }

    /// The binding's Model Exchange view: state vector, derivatives and event indicator
    /// against the co-simulation step and the closed loop's own initial state.
    #[test]
    fn model_exchange_state_and_derivatives_agree_with_a_short_co_simulation_step() {
        robot_common::testing::check_model_exchange::<Robot>();
        let mut i = robot_common::testing::continuous_time_instance::<Robot>();
        let mut z = [0.0; 2];
        i.get_event_indicators(&mut z).unwrap();
        // the paper's start: e_y = 0.5 m on a circle of radius 2 m, which has no joints
        assert!((z[0] - (1.0 - 0.5 / 2.0 - 1e-3)).abs() < 1e-15, "z = {}", z[0]);
        assert_eq!(z[1], 1.0, "joint_switch on the circle");
    }

    /// A robot aimed straight at the centre of its circle: the clearance reaches 0 there,
    /// derivatives exist on both sides (the solver may try states past it), and the event
    /// at the centre ends the run with terminateSimulation.
    #[test]
    fn the_centre_of_curvature_is_a_state_event_that_terminates_the_run() {
        use fmi_glue::instance::EventInfo;
        let mut i = robot_common::testing::continuous_time_instance::<Robot>();
        let mut x = [0.0; 11];
        i.get_continuous_states(&mut x).unwrap();
        let mut z = [0.0; 2];
        let (mut dx, mut seen) = ([0.0; 11], vec![]);
        for (px, py) in [(1e-3, 0.0), (-1e-3, 0.0)] {
            (x[0], x[1]) = (px, py);
            i.set_continuous_states(&x).unwrap();
            i.get_event_indicators(&mut z).unwrap();
            i.get_derivatives(&mut dx).unwrap();
            assert!(dx.iter().all(|d| d.is_finite()), "{dx:?}");
            seen.push(z[0]);
        }
        assert!(seen[0] < 0.0 && seen[1] < 0.0, "{seen:?}");
        assert!((seen[0] + 5e-4).abs() < 1e-12 && (seen[1] + 1.5e-3).abs() < 1e-12);
        i.enter_event_mode().unwrap();
        let mut info = EventInfo::default();
        let r = i.new_discrete_states(&mut info);
        assert!(
            matches!(r, Err(Fault::Warning(m)) if m.contains("clearance_left") && m.contains("centre of curvature"))
        );
        assert!(info.terminate_simulation);
    }
}
