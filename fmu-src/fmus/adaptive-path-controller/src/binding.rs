//! AdaptivePathController: the two-layer controller of Section 4 alone as an FMU, a digital
//! controller. At each communication point it reads the measured pose and velocities,
//! outputs the torques of eq. (22), (32) and (26), and over the step integrates its own
//! state, rho_hat of eq. (33) (and with `adapt_coupling` beta_hat and mu_hat of the coupling
//! extension), from the sampled, held measurements. It also keeps the side of
//! the path's centre of curvature the last measurement was on, so that a robot that crossed
//! it between two samples is refused (eq. 20 singular) rather than projected on the far side.
//! The control law is the one of [`diffdrive_model::controller`].

use diffdrive_model::controller::{Control, Controller, Estimates, Gains, Measurement};
use diffdrive_model::path::{Heading, Path, Projection, Track, LEAST_CLEARANCE};
use diffdrive_model::{Dual, Invalid, Quantity, Real as Scalar, Rule};
use fmi_glue::values::Real;
use fmi_glue::{Model, ModelInfo, Phase, StepFailure, Values, Variable};
use robot_common::ROBOT_INFO;
use robot_common::{CouplingKeys, PathCache, PathKeys};

/// Where the values live; `real(&catalogue::X)` and friends are their typed keys.
type Store = Values<{ VARIABLES.len() }, { fmi_glue::values::strings_in(VARIABLES) }>;
fmi_glue::lookup!(VARIABLES);
/// The keys of what the robot FMUs read alike: the gains, the path's and the coupling
/// extension's parameters.
const GAINS: [Option<Real>; Gains::N] = robot_common::gain_keys(VARIABLES);
const PATH: PathKeys = PathKeys::of(VARIABLES);
const COUPLING: CouplingKeys = CouplingKeys::of(VARIABLES);

/// The controller's own state `[rho_hat, beta_hat, mu_hat, b_x, b_y]`: the estimates (eq. 33
/// and the coupling extension's; the Model Exchange state vector) and the branch vector of
/// the last accepted measurement (see [`Path::project`]).
type Internal = [f64; 6];
const RHO_HAT: usize = 0;
const BETA_HAT: usize = 1;
const MU_HAT: usize = 2;
/// The estimates, the Model Exchange state vector; the branch vector follows them.
const ESTIMATES: usize = 3;
const B_X: usize = ESTIMATES;
const B_Y: usize = ESTIMATES + 1;
/// the arc length of the last accepted projection: where a chain's next one starts
const S: usize = ESTIMATES + 2;

/// The control law, the path and the controller's own state (the glue keeps the values).
#[derive(Clone, Debug, Default)]
pub struct AdaptivePathController {
    controller: Controller,
    path: Path,
    paths: PathCache,
    internal: Internal,
    control: Control,
}

impl AdaptivePathController {
    fn build(&mut self, v: &Store) -> Result<(), String> {
        let path = self.paths.read(&PATH, v)?;
        if *path != self.path {
            self.path = path.clone();
        }
        let gains = robot_common::gains(&GAINS, |k| v[k]);
        gains.validate().map_err(catalogue::named)?;
        let (m, r) = (v[const { real(&catalogue::M) }], v[const { real(&catalogue::R) }]);
        for (q, x) in [(Quantity::Mass, m), (Quantity::WheelRadius, r)] {
            Invalid::check(q, x, Rule::FiniteAndPositive).map_err(catalogue::named)?;
        }
        let coupling = COUPLING.read(v, r)?;
        self.controller = Controller { gains, mass_times_radius: m * r, coupling };
        Ok(())
    }

    /// The control law at the measured inputs and the internal state; stores the outputs.
    /// `continued`: also past the centre of curvature (for a Model Exchange solver, which
    /// locates that point by the event indicator).
    fn control(&mut self, v: &mut Store, continued: bool) -> Result<(), String> {
        let heading = Heading::new(v[const { real(&catalogue::THETA) }]);
        let (x, y) = (v[const { real(&catalogue::X) }], v[const { real(&catalogue::Y) }]);
        let projection = if continued {
            self.path.project_continued(x, y, &heading, self.track())
        } else {
            self.path.project(x, y, &heading, self.track()).map_err(|e| e.to_string())?
        };
        let meas = Measurement {
            projection,
            v: v[const { real(&catalogue::VEL) }],
            omega: v[const { real(&catalogue::OMEGA) }],
        };
        let est = Estimates {
            rho_hat: self.internal[RHO_HAT],
            beta_hat: self.internal[BETA_HAT],
            mu_hat: self.internal[MU_HAT],
        };
        let c = self.controller.control(&meas, v[const { real(&catalogue::V_REF) }], &est);
        let rates = [c.rho_hat_dot, c.beta_hat_dot, c.mu_hat_dot];
        if !(c.u1 + c.u2 + c.s_dot + rates.iter().sum::<f64>() + est.beta_hat + est.mu_hat)
            .is_finite()
        {
            return Err("the control law is no longer finite (overflow)".into());
        }
        self.control = c;
        each_output(&projection, &c, &est, |k, x| v[k] = x);
        Ok(())
    }

    /// The controller in dual numbers: each parameter's value with its seed (the checks
    /// are the f64 build's: the glue has updated first). A chain's geometry carries none
    /// here ([`Model::directional`] builds it in dual numbers where that matters).
    fn dual_controller(&self, d: impl Fn(Real) -> Dual) -> (Controller<Dual>, Path<Dual>) {
        let gains = robot_common::gains(&GAINS, &d);
        let (m, r) = (d(const { real(&catalogue::M) }), d(const { real(&catalogue::R) }));
        let coupling = self.controller.coupling.map(|_| COUPLING.gains(&d, r));
        let path = match &self.path {
            Path::Circle { .. } => {
                Path::Circle { radius: d(const { real(&catalogue::PATH_RADIUS) }) }
            }
            other => other.lift(),
        };
        (Controller { gains, mass_times_radius: m * r, coupling }, path)
    }
}

/// Every value the control law computes, by key, in scalars `T`.
#[inline(always)]
fn each_output<T: Scalar>(
    projection: &Projection<T>,
    c: &Control<T>,
    est: &Estimates<T>,
    mut put: impl FnMut(Real, T),
) {
    put(const { real(&catalogue::TAU1) }, c.tau1);
    put(const { real(&catalogue::TAU2) }, c.tau2);
    put(const { real(&catalogue::E_Y) }, projection.e_y);
    put(const { real(&catalogue::E_THETA) }, projection.e_theta);
    put(const { real(&catalogue::E_OMEGA) }, c.e_omega);
    put(const { real(&catalogue::OMEGA_D) }, c.omega_d);
    put(const { real(&catalogue::U1) }, c.u1);
    put(const { real(&catalogue::U2) }, c.u2);
    put(const { real(&catalogue::RHO_HAT) }, est.rho_hat);
    put(const { real(&catalogue::A_HAT) }, T::from(1.0) / est.rho_hat);
    put(const { real(&catalogue::BETA_HAT) }, est.beta_hat);
    put(const { real(&catalogue::MU_HAT) }, est.mu_hat);
    // the continuous-time law (Model Exchange), eq. (33) and the extension's
    put(const { real(&catalogue::DER_RHO_HAT) }, c.rho_hat_dot);
    put(const { real(&catalogue::DER_BETA_HAT) }, c.beta_hat_dot);
    put(const { real(&catalogue::DER_MU_HAT) }, c.mu_hat_dot);
    put(const { real(&CLEARANCE) }, projection.clearance());
    put(const { real(&catalogue::CLEARANCE_LEFT) }, projection.clearance() - LEAST_CLEARANCE);
}

impl AdaptivePathController {
    fn track(&self) -> Track {
        Track { branch: (self.internal[B_X], self.internal[B_Y]), s: self.internal[S] }
    }

    /// The track at the measured pose: the circle's branch there, or where a chain's
    /// projection from the last one lands (on the side of the centre of curvature of it).
    fn track_at(&self, v: &Store) -> Option<Track> {
        let (x, y) = (v[const { real(&catalogue::X) }], v[const { real(&catalogue::Y) }]);
        if let Path::Chain(_) = self.path {
            let heading = Heading::new(v[const { real(&catalogue::THETA) }]);
            let p = self.path.project(x, y, &heading, self.track()).ok()?;
            return p.s.is_finite().then_some(Track { s: p.s, ..self.track() });
        }
        let branch = self.path.branch_at(x, y)?;
        Some(Track { branch, ..self.track() })
    }
}

impl Model for AdaptivePathController {
    const INFO: ModelInfo = ModelInfo {
        model_name: "AdaptivePathController",
        model_identifier: "AdaptivePathController",
        description: "Two-layer adaptive path-following controller of a differential-drive \
                      robot (kinematic loop eq. 22, adaptive velocity loop eq. 32-33), digital",
        documentation: &[
            "docs/AdaptivePathController.html",
            "../../robot-common/docs/coupling-adaptive.html",
            "../../robot-common/docs/paper-corrections.html",
        ],
        resources: robot_common::PATH_FILES,
        ..ROBOT_INFO
    };

    const VARIABLES: &'static [Variable] = VARIABLES;

    type Values = Store;

    fn update(&mut self, v: &mut Store, phase: Phase) -> Result<(), String> {
        self.build(v)?;
        if phase == Phase::Start {
            let a_hat_0 = v[const { real(&catalogue::A_HAT_0) }];
            Invalid::check(Quantity::InitialEstimate, a_hat_0, Rule::FiniteAndPositive)
                .map_err(catalogue::named)?;
            // finite, as every Real parameter (fmi2SetReal's rule)
            let (beta_0, mu_0) = (
                v[const { real(&catalogue::BETA_HAT_0) }],
                v[const { real(&catalogue::MU_HAT_0) }],
            );
            // before the first sample there is no history: the branch is the measurement's
            let (bx, by) = self.path.start_branch();
            self.internal = [1.0 / a_hat_0, beta_0, mu_0, bx, by, 0.0];
            let start = self.track_at(v).unwrap_or(self.track());
            (self.internal[B_X], self.internal[B_Y], self.internal[S]) =
                (start.branch.0, start.branch.1, start.s);
        }
        self.control(v, phase == Phase::SolverTrial)
    }

    /// Integrates the estimates over the step with the measurements held (their rates are
    /// then constant) and remembers the side of the centre of curvature they were on.
    /// Exact for held measurements: no estimate's rate (eq. 33 and the extension's) depends
    /// on an estimate, so the adaptive solver has nothing to do here (no `solver` parameter).
    fn step(&mut self, v: &mut Store, h: f64, _: f64) -> Result<(), StepFailure> {
        let before = self.internal;
        let track = self.track_at(v).unwrap_or(self.track());
        let c = &self.control;
        self.internal = [
            before[RHO_HAT] + h * c.rho_hat_dot,
            before[BETA_HAT] + h * c.beta_hat_dot,
            before[MU_HAT] + h * c.mu_hat_dot,
            track.branch.0,
            track.branch.1,
            track.s,
        ];
        self.control(v, false).map_err(|message| {
            self.internal = before;
            StepFailure { advanced: 0.0, message, retry: false }
        })?;
        Ok(())
    }

    fn continuous_state(&self) -> &[f64] {
        &self.internal
    }

    /// The whole internal state, or the estimates alone (the Model Exchange state vector).
    fn set_continuous_state(&mut self, x: &[f64]) -> Result<(), String> {
        let n = self.internal.len();
        if x.len() != ESTIMATES && x.len() != n {
            return Err(format!("{} state values, the controller has {n}", x.len()));
        }
        self.internal[..x.len()].copy_from_slice(x);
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

    /// The control law (eq. 20, 22, 32, 33) in dual numbers at the measured inputs: in
    /// Initialization Mode with the estimates from the seeded initial parameters, after it
    /// at the estimates seeded by the states' directions. The tracked branch and arc length
    /// (where a projection starts) carry no derivative. Along a built-in chain's sizes
    /// (fixed parameters: knowns in Initialization Mode only) the chain is built in dual
    /// numbers.
    fn directional(
        &self,
        v: &Store,
        initial: bool,
        seed: &[f64],
        tangent: &mut [f64],
    ) -> Result<(), String> {
        let d = |k: Real| Dual::new(v[k], seed[k.vr()]);
        let (controller, path) = self.dual_controller(d);
        let est = if initial {
            Estimates {
                rho_hat: Dual::from(1.0) / d(const { real(&catalogue::A_HAT_0) }),
                beta_hat: d(const { real(&catalogue::BETA_HAT_0) }),
                mu_hat: d(const { real(&catalogue::MU_HAT_0) }),
            }
        } else {
            let x = &self.internal;
            let state = |k: usize, vr: Real| Dual::new(x[k], seed[vr.vr()]);
            Estimates {
                rho_hat: state(RHO_HAT, const { real(&catalogue::RHO_HAT) }),
                beta_hat: state(BETA_HAT, const { real(&catalogue::BETA_HAT) }),
                mu_hat: state(MU_HAT, const { real(&catalogue::MU_HAT) }),
            }
        };
        let t = self.track();
        let track = Track { branch: (t.branch.0.into(), t.branch.1.into()), s: t.s.into() };
        let heading = Heading::new(d(const { real(&catalogue::THETA) }));
        let (x, y) = (d(const { real(&catalogue::X) }), d(const { real(&catalogue::Y) }));
        let sizes = [
            const { real(&catalogue::PATH_RADIUS) },
            const { real(&catalogue::LANE_WIDTH) },
            const { real(&catalogue::PATH_LENGTH) },
        ];
        let path_type = v[const { integer(&catalogue::PATH_TYPE) }];
        let sized = (2..=4).contains(&path_type) && sizes.iter().any(|k| seed[k.vr()] != 0.0);
        let projection = if let (Path::Chain(_), true) = (&self.path, sized) {
            // along a built-in chain's sizes: its geometry in dual numbers (built here, as
            // the f64 one was from the same values)
            let [radius, width, length] = sizes.map(d);
            let chain = diffdrive_model::path::shape(path_type, radius, width, length)
                .map_err(|e| format!("the path's pieces: {e}"))?;
            chain.project(x, y, &heading, track.s)
        } else {
            path.project_continued(x, y, &heading, track)
        };
        let (v_meas, omega) =
            (d(const { real(&catalogue::VEL) }), d(const { real(&catalogue::OMEGA) }));
        let meas = Measurement { projection, v: v_meas, omega };
        let c = controller.control(&meas, d(const { real(&catalogue::V_REF) }), &est);
        each_output(&projection, &c, &est, |k, x| tangent[k.vr()] = x.du);
        Ok(())
    }

    /// Model Exchange keeps the co-simulation rule: the side of the centre of curvature is
    /// the one of the last accepted measurement.
    const NEEDS_COMPLETED_INTEGRATOR_STEP: bool = true;

    fn accept(&mut self, v: &Store) {
        let projection_ok = v[const { real(&CLEARANCE) }] > 0.0;
        if let (true, Some(t)) = (projection_ok, self.track_at(v)) {
            (self.internal[B_X], self.internal[B_Y], self.internal[S]) =
                (t.branch.0, t.branch.1, t.s);
        }
    }
}

use fmi_glue::variables::Start::Computed;
use robot_common::catalogue::{self, paper_start};

/// The rows the code reads by key (`real(&ROW)`: the name is written in the row alone).
const CLEARANCE: Variable = Variable::local("clearance", None, "1 - c_r e_y, eq. (20), on the side of the centre of curvature of the last accepted measurement: 0 at the centre, where eq. (20) is singular");
/// The controller's variables; a value reference is the index here (append only). The
/// measurement inputs start at the paper's Section 5 start, computed by DiffDriveRobot.
#[rustfmt::skip]
const VARIABLES: &[Variable] = &[
    catalogue::K1, catalogue::K2, catalogue::GAMMA_RHO, catalogue::K_V, catalogue::A_HAT_0, catalogue::PATH_RADIUS, catalogue::PATH_TYPE,
    catalogue::M.described("Nominal mass of the robot for the speed loop"),
    catalogue::R.described("Wheel radius for the speed loop"),
    catalogue::X.as_input(Computed(paper_start::x)),
    catalogue::Y.as_input(Computed(paper_start::y)),
    catalogue::THETA.as_input(Computed(paper_start::theta)),
    catalogue::VEL.as_input(Computed(paper_start::v)),
    catalogue::OMEGA.as_input(Computed(paper_start::omega)),
    catalogue::V_REF,
    catalogue::TAU1, catalogue::TAU2, catalogue::E_Y, catalogue::E_THETA, catalogue::E_OMEGA, catalogue::OMEGA_D, catalogue::U1, catalogue::U2,
    catalogue::RHO_HAT, catalogue::A_HAT,
    catalogue::DER_RHO_HAT,
    CLEARANCE,
    catalogue::CLEARANCE_LEFT,
    catalogue::ADAPT_COUPLING, catalogue::GAMMA_BETA, catalogue::GAMMA_MU, catalogue::BETA_HAT_0, catalogue::MU_HAT_0,
    catalogue::BETA_HAT, catalogue::MU_HAT, catalogue::DER_BETA_HAT, catalogue::DER_MU_HAT,
    catalogue::LANE_WIDTH, catalogue::PATH_LENGTH, catalogue::PATH_FILE,
    catalogue::PATH_ROAD,
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn model_description_written_from_the_table_has_no_problems() {
        robot_common::testing::check_description::<AdaptivePathController>(env!(
            "CARGO_MANIFEST_DIR"
        ));
    }

    /// Model Exchange keeps the side of the centre of curvature of the last accepted
    /// measurement: a measured robot that jumps past the centre between two completed
    /// integrator steps makes the event indicator negative, and the event ends the run.
    #[test]
    fn a_measurement_past_the_centre_since_the_last_accepted_step_terminates_the_run() {
        use fmi_glue::instance::EventInfo;
        use fmi_glue::Fault;
        let mut i = robot_common::testing::continuous_time_instance::<AdaptivePathController>();
        let (x, y) = (real(&catalogue::X).vr() as u32, real(&catalogue::Y).vr() as u32);
        let mut z = [0.0];
        for px in [0.5, 1e-3] {
            i.set_real(&[x, y], &[px, 0.0]).unwrap();
            i.get_event_indicators(&mut z).unwrap();
            assert!((z[0] - (px / 2.0 - 1e-3)).abs() < 1e-15, "z = rho / R - 1e-3 this side");
            assert_eq!(i.completed_integrator_step(), Ok((false, false)));
        }
        i.set_real(&[x, y], &[-1e-3, 0.0]).unwrap();
        i.get_event_indicators(&mut z).unwrap();
        assert!((z[0] + 1.5e-3).abs() < 1e-15, "past the centre: z = -rho / R - 1e-3, {}", z[0]);
        i.enter_event_mode().unwrap();
        let mut info = EventInfo::default();
        let r = i.new_discrete_states(&mut info);
        assert!(matches!(r, Err(Fault::Warning(m)) if m.contains("clearance_left")));
        assert!(info.terminate_simulation);
    }

    #[test]
    fn model_exchange_state_and_derivatives_agree_with_a_short_co_simulation_step() {
        robot_common::testing::check_model_exchange::<AdaptivePathController>();
    }
}
