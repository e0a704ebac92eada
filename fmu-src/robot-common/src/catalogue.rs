//! The one catalogue of the variables the FMUs share: each row (name, unit, start,
//! description) is written once here, and the FMUs' tables list the rows they have. A start
//! value that follows from the paper's Section 5 start (the robot's initial pose and
//! velocities) is computed from it ([`paper::start_pose`]), never typed in.

use diffdrive_model::{paper, Invalid, Quantity};
use fmi_glue::Variable;

// robot parameters (Pioneer 3-DX, Section 5)
pub const M: Variable = Variable::parameter(
    "m",
    Some("kg"),
    paper::M,
    "Total mass of the robot (body and wheels), Pioneer 3-DX",
);
pub const J: Variable = Variable::parameter(
    "J",
    Some("kg.m2"),
    paper::J,
    "Moment of inertia about the vertical axis through P",
);
pub const B: Variable = Variable::parameter(
    "b",
    Some("m"),
    paper::B,
    "Wheel base: distance between the driving wheels",
);
pub const R: Variable = Variable::parameter("r", Some("m"), paper::R, "Wheel radius");
pub const C: Variable = Variable::parameter(
    "c",
    Some("m"),
    paper::C,
    "Distance of the centre of mass ahead of P (0: the paper's linearized case)",
);
pub const M_NOM: Variable = Variable::parameter(
    "m_nom",
    Some("kg"),
    0.0,
    "Nominal mass the controller's speed loop assumes (0: the plant's m, the paper's assumption)",
);
pub const H_MAX: Variable = Variable::parameter("h_max", Some("s"), 0.0, "Longest internal step (0: automatic, RK4 steps of 1 ms and no cap on the adaptive solver); RK4 splits each communication step into equal steps no longer than this");
pub const SOLVER: Variable = Variable::integer_parameter(
    "solver",
    (1, 0, 1),
    "Integrator of a communication step: 0 fixed-step RK4 (steps of at most h_max), 1 adaptive Dormand-Prince 5(4) to the experiment's tolerance",
);

// controller parameters
pub const K1: Variable =
    Variable::parameter("k1", Some("1/s"), paper::GAINS.k1, "Outer-loop gain k1 of eq. (22)")
        .tunable();
pub const K2: Variable =
    Variable::parameter("k2", Some("1/s"), paper::GAINS.k2, "Inner-loop gain k2 of eq. (32)")
        .tunable();
pub const GAMMA_RHO: Variable = Variable::parameter(
    "gamma_rho",
    Some("kg.m2.s2"),
    paper::GAINS.gamma_rho,
    "Adaptation gain gamma_rho of eq. (33)",
)
.tunable();
pub const K_V: Variable = Variable::parameter(
    "k_v",
    Some("1/s"),
    paper::GAINS.k_v,
    "Gain of the speed loop u1 = m r k_v (v_ref - v)",
)
.tunable();
pub const A_HAT_0: Variable = Variable::parameter(
    "a_hat_0",
    Some("1/(kg.m2)"),
    paper::START.a_hat,
    "Initial estimate a_hat(0) = 1/rho_hat(0) of a = b/(2 r J)",
);

// the coupling extension (the book's "Beyond the paper", docs/src/model/beyond-the-paper.md)
pub const ADAPT_COUPLING: Variable = Variable::boolean_parameter(
    "adapt_coupling",
    false,
    "Use the coupling-adaptive law that also estimates beta = 2 r m c / b and mu = m c (see the documentation, Beyond the paper); false: the paper's law, the coupling estimates neither used nor adapted",
);
pub const GAMMA_BETA: Variable = Variable::parameter(
    "gamma_beta",
    Some("kg.s2"),
    10.0,
    "Adaptation gain of beta_hat' = -gamma_beta e_omega v omega (with adapt_coupling)",
)
.tunable();
pub const GAMMA_MU: Variable = Variable::parameter(
    "gamma_mu",
    Some("kg.s2"),
    200.0,
    "Adaptation gain of mu_hat' = gamma_mu omega^2 (e_v - g e_omega), g = d omega_d / d v (with adapt_coupling)",
)
.tunable();
pub const BETA_HAT_0: Variable = Variable::parameter(
    "beta_hat_0",
    Some("kg.m"),
    paper::START.beta_hat,
    "Initial estimate beta_hat(0) of beta = 2 r m c / b",
);
pub const MU_HAT_0: Variable = Variable::parameter(
    "mu_hat_0",
    Some("kg.m"),
    paper::START.mu_hat,
    "Initial estimate mu_hat(0) of mu = m c",
);
pub const BETA_HAT: Variable = Variable::output(
    "beta_hat",
    Some("kg.m"),
    "Estimate of beta = 2 r m c / b, the coupling m c v omega of the turning equation in u2 (held without adapt_coupling)",
);
pub const MU_HAT: Variable = Variable::output(
    "mu_hat",
    Some("kg.m"),
    "Estimate of mu = m c, the centripetal term m c omega^2 of the speed equation in u1 (held without adapt_coupling)",
);
pub const DER_BETA_HAT: Variable = Variable::derivative(
    "der(beta_hat)",
    "beta_hat",
    Some("kg.m/s"),
    "beta_hat' = -gamma_beta e_omega v omega (0 without adapt_coupling)",
);
pub const DER_MU_HAT: Variable = Variable::derivative(
    "der(mu_hat)",
    "mu_hat",
    Some("kg.m/s"),
    "mu_hat' = gamma_mu omega^2 (e_v - g e_omega) (0 without adapt_coupling)",
);

pub const PATH_RADIUS: Variable = Variable::parameter(
    "path_radius",
    Some("m"),
    paper::RADIUS,
    "Radius of the counter-clockwise circular path centred at the origin (path_type 0); the least radius of the other built-in paths' curves (2 to 4)",
);
pub const PATH_TYPE: Variable = Variable::integer_parameter(
    "path_type",
    (0, 0, 5),
    "Reference path: 0 circle of radius path_radius, 1 straight line along x, 2 lane change, 3 figure-eight, 4 rounded rectangle (lines, arcs and clothoids), 5 the file path_file names",
);
pub const PATH_FILE: Variable = Variable::string_parameter(
    "path_file",
    "",
    "With path_type 5: an OpenDRIVE road (.xodr: the planView of the road path_road names, of line, arc, spiral, poly3 and paramPoly3) or a segment table (.csv); an absolute path, a file: URI or a name in the FMU's resources folder; ignored for the other path types",
)
.file_name();
pub const PATH_ROAD: Variable = Variable::string_parameter(
    "path_road",
    "",
    "With path_type 5 and an OpenDRIVE path_file: the id of the road to follow; empty: the file's first road",
);
pub const LANE_WIDTH: Variable = Variable::parameter(
    "lane_width",
    Some("m"),
    paper::LANE_WIDTH,
    "Lateral offset of the lane change (path_type 2), to the left if > 0",
);
pub const PATH_LENGTH: Variable = Variable::parameter(
    "path_length",
    Some("m"),
    paper::PATH_LENGTH,
    "Straights of the built-in paths: the lane change's lead-in and lead-out, the rounded rectangle's long sides (its short sides are half)",
);
pub const E_Y_0: Variable = Variable::parameter(
    "e_y_0",
    Some("m"),
    paper::START.e_y,
    "Initial lateral error e_y(0) at s = 0, positive to the left of the path (towards the circle's centre)",
);
pub const E_THETA_0: Variable = Variable::parameter(
    "e_theta_0",
    Some("rad"),
    paper::START.e_theta,
    "Initial heading error e_theta(0)",
);
pub const E_OMEGA_0: Variable = Variable::parameter(
    "e_omega_0",
    Some("rad/s"),
    paper::START.e_omega,
    "Initial angular-velocity error e_omega(0) = omega(0) - omega_d(0)",
);
pub const V_REF: Variable = Variable::input(
    "v_ref",
    Some("m/s"),
    paper::START.v,
    "Reference forward speed held by the speed loop",
);

// the robot's pose and velocities (eq. 5)
pub const X: Variable = Variable::output("x", Some("m"), "x position of P");
pub const Y: Variable = Variable::output("y", Some("m"), "y position of P");
pub const THETA: Variable =
    Variable::output("theta", Some("rad"), "Heading angle theta (continuous, not wrapped)");
pub const VEL: Variable = Variable::output("v", Some("m/s"), "Forward speed of P, eq. (5)");
pub const OMEGA: Variable = Variable::output("omega", Some("rad/s"), "Angular velocity, eq. (5)");
pub const PHI1_DOT: Variable =
    Variable::output("phi1_dot", Some("rad/s"), "Angular speed of the right wheel");
pub const PHI2_DOT: Variable =
    Variable::output("phi2_dot", Some("rad/s"), "Angular speed of the left wheel");

// path errors and the control law
pub const E_Y: Variable = Variable::output("e_y", Some("m"), "Lateral path error, eq. (17)");
pub const E_THETA: Variable =
    Variable::output("e_theta", Some("rad"), "Heading path error, eq. (17)");
pub const E_OMEGA: Variable =
    Variable::output("e_omega", Some("rad/s"), "Angular-velocity error omega - omega_d");
pub const OMEGA_D: Variable =
    Variable::output("omega_d", Some("rad/s"), "Desired angular velocity, eq. (22)");
pub const U1: Variable = Variable::output(
    "u1",
    Some("N.m"),
    "Sum of the wheel torques tau1 + tau2, from the speed loop (eq. 26)",
);
pub const U2: Variable =
    Variable::output("u2", Some("N.m"), "Difference of the wheel torques tau1 - tau2, eq. (32)");
pub const TAU1: Variable =
    Variable::output("tau1", Some("N.m"), "Torque of the right wheel, inverse of eq. (26)");
pub const TAU2: Variable =
    Variable::output("tau2", Some("N.m"), "Torque of the left wheel, inverse of eq. (26)");
pub const RHO_HAT: Variable =
    Variable::output("rho_hat", Some("kg.m2"), "Estimate of rho = 1/a = 2 r J / b, eq. (33)");
pub const A_HAT: Variable =
    Variable::output("a_hat", Some("1/(kg.m2)"), "Estimate of a = b/(2 r J), 1/rho_hat");

// derivatives of the continuous states (Model Exchange)
pub const DER_X: Variable =
    Variable::derivative("der(x)", "x", Some("m/s"), "x' = v cos theta, eq. (5)");
pub const DER_Y: Variable =
    Variable::derivative("der(y)", "y", Some("m/s"), "y' = v sin theta, eq. (5)");
pub const DER_THETA: Variable =
    Variable::derivative("der(theta)", "theta", Some("rad/s"), "theta' = omega, eq. (5)");
pub const DER_PHI1_DOT: Variable = Variable::derivative(
    "der(phi1_dot)",
    "phi1_dot",
    Some("rad/s2"),
    "Angular acceleration of the right wheel, eq. (12)",
);
pub const DER_PHI2_DOT: Variable = Variable::derivative(
    "der(phi2_dot)",
    "phi2_dot",
    Some("rad/s2"),
    "Angular acceleration of the left wheel, eq. (12)",
);
pub const DER_RHO_HAT: Variable =
    Variable::derivative("der(rho_hat)", "rho_hat", Some("kg.m2/s"), "Adaptation law, eq. (33)");

// the distance to the centre of curvature (eq. 20)
pub const CLEARANCE: Variable = Variable::local(
    "clearance",
    None,
    "1 - c_r e_y, eq. (20): 0 at the path's centre of curvature, where eq. (20) is singular",
);
pub const CLEARANCE_LEFT: Variable = Variable::local("clearance_left", None, "1 - c_r e_y - 0.001: the run ends where it reaches 0, the robot so near the path's centre of curvature that eq. (20) and the control law grow without bound").event_indicator();

/// The variable that sets a quantity of the model.
pub fn variable_of(q: Quantity) -> &'static str {
    use Quantity::*;
    let row = match q {
        Mass => M,
        Inertia => J,
        WheelBase => B,
        WheelRadius => R,
        CentreOfMassOffset => C,
        // a parameter struct's field: the variable of its name
        Parameter(name) => return name,
        PathRadius => PATH_RADIUS,
        PathType => PATH_TYPE,
        LaneWidth => LANE_WIDTH,
        PathLength => PATH_LENGTH,
        InitialLateralError => E_Y_0,
        InitialHeadingError => E_THETA_0,
        InitialRateError => E_OMEGA_0,
        InitialSpeed => V_REF,
        InitialEstimate => A_HAT_0,
        GammaBeta => GAMMA_BETA,
        GammaMu => GAMMA_MU,
        NominalMass => M_NOM,
        InitialCouplingEstimate => BETA_HAT_0,
        InitialMassOffsetEstimate => MU_HAT_0,
    };
    row.name
}

/// The model's refusal as the FMU reports it, with the variable's name.
pub fn named(e: Invalid) -> String {
    e.message(variable_of(e.quantity))
}

/// The paper's start pose and velocities ([`paper::start_pose`]), the start values of the
/// plant's initial state and of the controller's measurements; computed once per process
/// (instantiation and reset only read them).
pub mod paper_start {
    use diffdrive_model::paper::{start_pose, StartPose};
    use std::sync::OnceLock;

    fn pose() -> &'static StartPose {
        static POSE: OnceLock<StartPose> = OnceLock::new();
        POSE.get_or_init(start_pose)
    }
    pub fn x() -> f64 {
        pose().x
    }
    pub fn y() -> f64 {
        pose().y
    }
    pub fn theta() -> f64 {
        pose().theta
    }
    pub fn v() -> f64 {
        pose().v
    }
    pub fn omega() -> f64 {
        pose().omega
    }
}
