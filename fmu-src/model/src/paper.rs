//! The paper's Section 5 scenario, written once: the Pioneer 3-DX's parameters, the gains,
//! the circle, the start errors and speed. The FMUs' start values, the model's tests and the
//! benchmark all read them here.

use crate::closed_loop::{ClosedLoop, InitialErrors};
use crate::controller::{Controller, Gains};
use crate::dynamics::{Plant, RobotParams};
use crate::path::{Path, PathParameters};

/// Total mass m, kg.
pub const M: f64 = 9.0;
/// Moment of inertia J about the vertical axis through P, kg m^2.
pub const J: f64 = 0.5;
/// Wheel base b, m.
pub const B: f64 = 0.5;
/// Wheel radius r, m.
pub const R: f64 = 0.1;
/// Centre of mass ahead of P, c, m: 0, the paper's linearized case.
pub const C: f64 = 0.0;
/// The robot of Section 5.
pub const ROBOT: RobotParams = RobotParams { m: M, j: J, b: B, r: R, c: C };
/// The gains k1 (eq. 22), k2 (eq. 32), gamma_rho (eq. 33) and the speed loop's k_v.
pub const GAINS: Gains = Gains::PAPER;
/// The circle's radius, m.
pub const RADIUS: f64 = 2.0;
/// The lane change's width and the built-in paths' straights, m (not the paper's: the
/// defaults of the other paths).
pub const LANE_WIDTH: f64 = 3.5;
pub const PATH_LENGTH: f64 = 10.0;
/// The start errors e_y(0), e_theta(0), e_omega(0), the speed v(0) = v_ref and a_hat(0);
/// the coupling extension's estimates start at 0.
pub const START: InitialErrors = InitialErrors {
    e_y: 0.5,
    e_theta: 0.2,
    e_omega: 0.1,
    v: 1.0,
    a_hat: 1.0,
    beta_hat: 0.0,
    mu_hat: 0.0,
};

/// The built-in path `path_type` (0 the paper's circle) at the default sizes.
pub fn path(path_type: i32) -> Path {
    let p =
        PathParameters { path_type, radius: RADIUS, lane_width: LANE_WIDTH, length: PATH_LENGTH };
    Path::from_parameters(&p).expect("the built-in paths exist at their default sizes")
}

/// The closed loop of Section 5 on the built-in path `path_type`: the paper's law, the speed
/// loop's gain m r.
pub fn closed_loop(path_type: i32) -> ClosedLoop {
    ClosedLoop {
        plant: Plant::new(ROBOT).expect("the paper's robot"),
        path: path(path_type),
        controller: Controller { gains: GAINS, mass_times_radius: M * R, coupling: None },
    }
}

/// The robot's start pose and velocities of Section 5: P 0.5 m inside the circle at s = 0,
/// heading 0.2 rad off the tangent, v = 1 m/s and omega = omega_d(0) + 0.1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StartPose {
    pub x: f64,
    pub y: f64,
    pub theta: f64,
    pub v: f64,
    pub omega: f64,
}

/// The start of Section 5, computed as the closed loop does.
pub fn start_pose() -> StartPose {
    let cl = closed_loop(0);
    let state = cl.initial_state(&START).expect("the paper's start");
    let (_, out) = cl.evaluate_continued(&state, START.v).expect("the paper's start evaluates");
    StartPose { x: state[0], y: state[1], theta: state[2], v: out.v, omega: out.omega }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Section 5: P starts 0.5 m inside the circle of radius 2 at s = 0, heading 0.2 rad
    /// off the tangent, at v = 1 m/s and omega = omega_d(0) + 0.1 with eq. (22):
    /// omega_d = -e_y v + c_r v cos(e_theta) / (1 - c_r e_y) - k1 e_theta.
    #[test]
    fn the_paper_start_follows_from_section_5_and_eq_22() {
        let (e_y, e_theta, v, c_r, k1) = (0.5, 0.2f64, 1.0, 0.5, 2.0);
        let omega_d = -e_y * v + c_r * v * e_theta.cos() / (1.0 - c_r * e_y) - k1 * e_theta;
        let p = start_pose();
        assert!((p.x - 1.5).abs() < 1e-15);
        assert!(p.y.abs() < 1e-15);
        assert!((p.theta - (std::f64::consts::FRAC_PI_2 + 0.2)).abs() < 1e-15);
        assert!((p.v - 1.0).abs() < 1e-15);
        assert!((p.omega - (omega_d + 0.1)).abs() < 1e-14);
    }
}
