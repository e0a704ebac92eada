//! The two-layer adaptive path-following controller of Section 4.
//!
//! Outer loop, eq. (22): `omega_d = -e_y v + omega_r - k1 e_theta`, with omega_r of eq. (20).
//! Inner loop, eq. (32)-(33): `u2 = rho_hat (-k2 e_omega + omega_d')`,
//! `rho_hat' = -gamma_rho e_omega (-k2 e_omega + omega_d')`, `e_omega = omega - omega_d`.
//! The seed's eq. (25) drops the wheel radius: with M of eq. (13), `v' = u1 / (m r)` and
//! `omega' = b u2 / (2 r J)`, so the unknown parameter of eq. (28) is `a = b / (2 r J)` and
//! `rho = 1/a`. The speed loop the paper assumes is `u1 = m r k_v (v_ref - v)`, which makes
//! `v' = k_v (v_ref - v)` for c = 0. Torques invert eq. (26).
//! Eq. (22) adds `-e_y v` (m^2/s) to an angular velocity: the paper's implicit gain of
//! 1 1/m^2 is kept.

use crate::path::Projection;
use crate::{Invalid, Quantity, Rule};

/// Controller gains (Section 4) and the speed-loop gain.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Gains {
    pub k1: f64,
    pub k2: f64,
    pub gamma_rho: f64,
    /// speed-loop gain k_v [1/s]
    pub k_v: f64,
}

impl Gains {
    pub fn validate(&self) -> Result<(), Invalid> {
        use Quantity::*;
        for (q, value) in [(K1, self.k1), (K2, self.k2), (KV, self.k_v)] {
            Invalid::check(q, value, Rule::FiniteAndPositive)?;
        }
        Invalid::check(GammaRho, self.gamma_rho, Rule::FiniteAndNonNegative)
    }
}

/// What the controller measures.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measurement {
    pub projection: Projection,
    pub v: f64,
    pub omega: f64,
}

/// Everything the control law computes at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Control {
    /// speed of the projection point along the path, s' = v cos e_theta / (1 - c_r e_y)
    pub s_dot: f64,
    pub omega_r: f64,
    pub omega_d: f64,
    pub omega_d_dot: f64,
    pub e_omega: f64,
    pub u1: f64,
    pub u2: f64,
    pub tau1: f64,
    pub tau2: f64,
    pub rho_hat_dot: f64,
}

/// The controller: gains and what it assumes of the robot (m r for the speed loop).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Controller {
    pub gains: Gains,
    /// nominal m r [kg.m] of the speed loop
    pub mass_times_radius: f64,
}

impl Controller {
    /// The control law at one instant; `rho_hat` is the adaptive estimate.
    pub fn control(&self, meas: &Measurement, v_ref: f64, rho_hat: f64) -> Control {
        let Gains { k1, k2, gamma_rho, k_v } = self.gains;
        let p = &meas.projection;
        let (v, omega) = (meas.v, meas.omega);
        let (sin_e, cos_e) = (p.sin_e, p.cos_e);
        let c_r = p.curvature;

        // eq. (20): omega_r = c_r s', s' = v cos e_theta / (1 - c_r e_y)
        let d = p.clearance();
        let s_dot = v * cos_e / d;
        let omega_r = c_r * s_dot;
        // eq. (22)
        let omega_d = -p.e_y * v + omega_r - k1 * p.e_theta;

        // omega_d' analytically, along eq. (18) and the speed loop's v' = k_v (v_ref - v)
        let v_dot = k_v * (v_ref - v);
        let e_y_dot = v * sin_e;
        let e_theta_dot = omega - omega_r;
        // both paths have a constant curvature: c_r' = 0
        let d_dot = -(c_r * e_y_dot);
        let s_ddot = ((v_dot * cos_e - v * sin_e * e_theta_dot) * d - v * cos_e * d_dot) / (d * d);
        let omega_r_dot = c_r * s_ddot;
        let omega_d_dot = -(e_y_dot * v + p.e_y * v_dot) + omega_r_dot - k1 * e_theta_dot;

        // eq. (32), (33)
        let e_omega = omega - omega_d;
        let w = -k2 * e_omega + omega_d_dot;
        let u2 = rho_hat * w;
        let rho_hat_dot = -gamma_rho * e_omega * w;
        let u1 = self.mass_times_radius * v_dot;
        // inverse of eq. (26)
        Control {
            s_dot,
            omega_r,
            omega_d,
            omega_d_dot,
            e_omega,
            u1,
            u2,
            tau1: 0.5 * (u1 + u2),
            tau2: 0.5 * (u1 - u2),
            rho_hat_dot,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn controller() -> Controller {
        Controller {
            gains: Gains { k1: 2.0, k2: 2.0, gamma_rho: 2.0, k_v: 5.0 },
            mass_times_radius: 0.9,
        }
    }

    fn measurement(e_y: f64, e_theta: f64, v: f64, omega: f64) -> Measurement {
        Measurement {
            projection: Projection {
                e_y,
                e_theta,
                sin_e: e_theta.sin(),
                cos_e: e_theta.cos(),
                curvature: 0.5,
            },
            v,
            omega,
        }
    }

    /// omega_d' equals the derivative of omega_d along the reduced kinematics (18).
    #[test]
    fn omega_d_dot_matches_central_difference_along_eq18() {
        let ctl = controller();
        let (e_y, e_theta, v, omega, v_ref) = (0.4, 0.3, 0.8, 0.7, 1.0);
        let c = ctl.control(&measurement(e_y, e_theta, v, omega), v_ref, 1.0);
        let h = 1e-6;
        let at = |t: f64| {
            let m = measurement(
                e_y + t * v * e_theta.sin(),
                e_theta + t * (omega - c.omega_r),
                v + t * 5.0 * (v_ref - v),
                omega,
            );
            ctl.control(&m, v_ref, 1.0).omega_d
        };
        let fd = (at(h) - at(-h)) / (2.0 * h);
        assert!((fd - c.omega_d_dot).abs() < 1e-7, "{fd} vs {}", c.omega_d_dot);
    }

    /// With (32)-(33) the Lyapunov function (29) has V2' = -k2 e_omega^2 (eq. 34).
    #[test]
    fn adaptive_law_gives_eq34_lyapunov_rate() {
        let ctl = controller();
        let a = 5.0;
        let rho_hat = 0.6;
        let c = ctl.control(&measurement(0.2, -0.1, 1.0, 0.9), 1.0, rho_hat);
        let e_omega_dot = a * c.u2 - c.omega_d_dot;
        let rho_tilde = 1.0 / a - rho_hat;
        let v2_dot = c.e_omega * e_omega_dot - a / 2.0 * rho_tilde * c.rho_hat_dot;
        assert!((v2_dot + 2.0 * c.e_omega * c.e_omega).abs() < 1e-12);
    }

    #[test]
    fn torques_invert_eq26() {
        let c = controller().control(&measurement(0.2, 0.1, 0.7, 0.3), 1.0, 0.8);
        assert!((c.tau1 + c.tau2 - c.u1).abs() < 1e-15);
        assert!((c.tau1 - c.tau2 - c.u2).abs() < 1e-15);
    }

    #[test]
    fn nonpositive_gains_are_refused_with_the_rule() {
        let mut g = controller().gains;
        g.k1 = -1.0;
        assert!(g.validate().unwrap_err().to_string().contains("k1 = -1"));
        g.k1 = 2.0;
        g.gamma_rho = f64::INFINITY;
        assert!(g.validate().unwrap_err().to_string().contains("gamma_rho"));
    }
}
