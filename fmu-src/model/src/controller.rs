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
//!
//! Beyond the paper, [`Coupling`]: with the centre of mass c ahead of the axle the plant is
//! `m v' - m c omega^2 = u1 / r`, `J omega' + m c v omega = b u2 / (2 r)` (see
//! [`crate::dynamics`]), whose coupling terms eq. (25) drops. The extended law (the book,
//! "Beyond the paper") adds two estimates: `u2 = rho_hat nu + beta_hat v omega` with
//! `nu = omega_d' - k2 e_omega`, `beta_hat' = -gamma_beta e_omega v omega` (ideal
//! beta = 2 r m c / b), and `u1 = r (m_nom nu_v - mu_hat omega^2)` with
//! `nu_v = -k_v (v - v_ref)`, `mu_hat' = gamma_mu omega^2 (e_v - g e_omega)`,
//! `g = d omega_d / d v` (ideal mu = m c). omega_d' is taken along `v' = nu_v`, as before.
//! With the Lyapunov function
//! `V = e_omega^2/2 + e_v^2/2 + a rho~^2/(2 gamma_rho) + a beta~^2/(2 gamma_beta) + mu~^2/(2 m gamma_mu)`
//! every parameter term cancels and `V' = -k2 e_omega^2 - k_v e_v^2` when m_nom = m
//! (v_ref held).

use crate::path::Projection;
use crate::{Invalid, Quantity, Real, Rule};

crate::parameters! {
    /// Controller gains (Section 4) and the speed-loop gain, with the paper's values.
    pub struct Gains {
        /// outer-loop gain k1 of eq. (22) [1/s]
        k1 = 2.0, FiniteAndPositive;
        /// inner-loop gain k2 of eq. (32) [1/s]
        k2 = 2.0, FiniteAndPositive;
        /// adaptation gain gamma_rho of eq. (33) [kg.m2.s2]
        gamma_rho = 2.0, FiniteAndNonNegative;
        /// speed-loop gain k_v [1/s]
        k_v = 5.0, FiniteAndPositive;
    }
}

/// The coupling extension's adaptation gains and the wheel radius of its speed loop.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Coupling<T = f64> {
    /// gain of beta_hat' = -gamma_beta e_omega v omega [kg.s2]
    pub gamma_beta: T,
    /// gain of mu_hat' = gamma_mu omega^2 (e_v - g e_omega) [kg.s2]
    pub gamma_mu: T,
    /// r [m] of u1 = r (m_nom nu_v - mu_hat omega^2)
    pub radius: T,
}

impl Coupling {
    pub fn validate(&self) -> Result<(), Invalid> {
        use Quantity::*;
        for (q, value) in [(GammaBeta, self.gamma_beta), (GammaMu, self.gamma_mu)] {
            Invalid::check(q, value, Rule::FiniteAndNonNegative)?;
        }
        Invalid::check(WheelRadius, self.radius, Rule::FiniteAndPositive)
    }
}

/// The adaptive estimates: rho_hat of eq. (33); beta_hat and mu_hat of the coupling
/// extension (unused without it).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Estimates<T = f64> {
    pub rho_hat: T,
    pub beta_hat: T,
    pub mu_hat: T,
}

/// What the controller measures.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measurement<T = f64> {
    pub projection: Projection<T>,
    pub v: T,
    pub omega: T,
}

/// Everything the control law computes at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Control<T = f64> {
    /// speed of the projection point along the path, s' = v cos e_theta / (1 - c_r e_y)
    pub s_dot: T,
    pub omega_r: T,
    pub omega_d: T,
    pub omega_d_dot: T,
    pub e_omega: T,
    pub u1: T,
    pub u2: T,
    pub tau1: T,
    pub tau2: T,
    pub rho_hat_dot: T,
    /// 0 without the coupling extension
    pub beta_hat_dot: T,
    /// 0 without the coupling extension
    pub mu_hat_dot: T,
}

/// The controller: gains and what it assumes of the robot (m r for the speed loop); the
/// paper's law, or with `coupling` the extended one.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Controller<T = f64> {
    pub gains: Gains<T>,
    /// nominal m r [kg.m] of the speed loop
    pub mass_times_radius: T,
    pub coupling: Option<Coupling<T>>,
}

impl Controller {
    /// This controller in scalars `T` (constants: no derivative).
    pub fn lift<T: Real>(&self) -> Controller<T> {
        let gains = self.gains.map(T::from);
        let coupling = self.coupling.map(|c| Coupling {
            gamma_beta: c.gamma_beta.into(),
            gamma_mu: c.gamma_mu.into(),
            radius: c.radius.into(),
        });
        Controller { gains, mass_times_radius: self.mass_times_radius.into(), coupling }
    }
}

impl<T: Real> Controller<T> {
    /// The control law at one instant with the adaptive estimates `est`. Inlined into the
    /// closed loop's rate, where the outputs it does not need are never computed.
    #[inline(always)]
    pub fn control(&self, meas: &Measurement<T>, v_ref: T, est: &Estimates<T>) -> Control<T> {
        self.law(meas, v_ref, est, self.coupling)
    }

    /// [`Controller::control`] by the paper's law, whatever `coupling` says: for the
    /// closed loop's integrators where it is `None`, whose copies of the law then hold no
    /// code of the extension.
    #[inline(always)]
    pub fn paper_law(&self, meas: &Measurement<T>, v_ref: T, est: &Estimates<T>) -> Control<T> {
        self.law(meas, v_ref, est, None)
    }

    #[inline(always)]
    fn law(
        &self,
        meas: &Measurement<T>,
        v_ref: T,
        est: &Estimates<T>,
        coupling: Option<Coupling<T>>,
    ) -> Control<T> {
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
        let omega_d = -p.e_y * v + omega_r - p.e_theta * k1;

        // omega_d' analytically, along eq. (18) and the speed loop's v' = k_v (v_ref - v)
        let v_dot = (v_ref - v) * k_v;
        let e_y_dot = v * sin_e;
        let e_theta_dot = omega - omega_r;
        // with c_r varying along s (c_r' = dc_r/ds, 0 on lines and arcs), c_r changes at
        // c_r' s' in time: d' = -(c_r e_y' + c_r' s' e_y) and omega_r' = c_r s'' + c_r' s'^2
        // (on lines and arcs, c_r' = 0, the terms in c_r' are exact zeros and left out: each
        // would add an addition to the chain of dependent operations that ends in u2)
        let c_r_rate = p.curvature_rate;
        let varying = c_r_rate != T::from(0.0);
        let d_dot =
            if varying { -(c_r * e_y_dot + c_r_rate * s_dot * p.e_y) } else { -(c_r * e_y_dot) };
        let s_ddot = ((v_dot * cos_e - v * sin_e * e_theta_dot) * d - v * cos_e * d_dot) / (d * d);
        let omega_r_dot =
            if varying { c_r * s_ddot + c_r_rate * s_dot * s_dot } else { c_r * s_ddot };
        let omega_d_dot = -(e_y_dot * v + p.e_y * v_dot) + omega_r_dot - e_theta_dot * k1;

        // eq. (32), (33)
        let e_omega = omega - omega_d;
        let w = e_omega * -k2 + omega_d_dot;
        let rho_hat_dot = e_omega * -gamma_rho * w;
        let zero = T::from(0.0);
        let (u1, u2, beta_hat_dot, mu_hat_dot) = match coupling {
            None => (v_dot * self.mass_times_radius, est.rho_hat * w, zero, zero),
            Some(Coupling { gamma_beta, gamma_mu, radius }) => {
                let (v_omega, omega2) = (v * omega, omega * omega);
                // g = d omega_d / d v of eq. (22): -e_y + c_r cos e_theta / (1 - c_r e_y)
                let g = -p.e_y + c_r * cos_e / d;
                let e_v = v - v_ref;
                (
                    v_dot * self.mass_times_radius - est.mu_hat * radius * omega2,
                    est.rho_hat * w + est.beta_hat * v_omega,
                    e_omega * -gamma_beta * v_omega,
                    omega2 * gamma_mu * (e_v - g * e_omega),
                )
            }
        };
        // inverse of eq. (26)
        Control {
            s_dot,
            omega_r,
            omega_d,
            omega_d_dot,
            e_omega,
            u1,
            u2,
            tau1: (u1 + u2) * 0.5,
            tau2: (u1 - u2) * 0.5,
            rho_hat_dot,
            beta_hat_dot,
            mu_hat_dot,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn controller() -> Controller {
        Controller { gains: Gains::PAPER, mass_times_radius: 0.9, coupling: None }
    }

    fn rho(rho_hat: f64) -> Estimates {
        Estimates { rho_hat, ..Estimates::default() }
    }

    fn measurement(e_y: f64, e_theta: f64, v: f64, omega: f64) -> Measurement {
        Measurement {
            projection: Projection {
                e_y,
                e_theta,
                sin_e: e_theta.sin(),
                cos_e: e_theta.cos(),
                curvature: 0.5,
                curvature_rate: 0.0,
                s: 0.0,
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
        let c = ctl.control(&measurement(e_y, e_theta, v, omega), v_ref, &rho(1.0));
        let h = 1e-6;
        let at = |t: f64| {
            let m = measurement(
                e_y + t * v * e_theta.sin(),
                e_theta + t * (omega - c.omega_r),
                v + t * 5.0 * (v_ref - v),
                omega,
            );
            ctl.control(&m, v_ref, &rho(1.0)).omega_d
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
        let c = ctl.control(&measurement(0.2, -0.1, 1.0, 0.9), 1.0, &rho(rho_hat));
        let e_omega_dot = a * c.u2 - c.omega_d_dot;
        let rho_tilde = 1.0 / a - rho_hat;
        let v2_dot = c.e_omega * e_omega_dot - a / 2.0 * rho_tilde * c.rho_hat_dot;
        assert!((v2_dot + 2.0 * c.e_omega * c.e_omega).abs() < 1e-12);
    }

    /// The coupling extension on the plant `m v' - m c omega^2 = u1 / r`,
    /// `J omega' + m c v omega = b u2 / (2 r)` with m_nom = m: the Lyapunov function of the
    /// module doc has `V' = -k2 e_omega^2 - k_v e_v^2`, at any estimates and state. Here
    /// omega_d' along the true v' is the formula's plus g (v' - nu_v), g by a difference.
    #[test]
    fn coupling_law_gives_a_lyapunov_rate_of_minus_k2_e_omega2_minus_k_v_e_v2() {
        let (m, j, b, r, c_com) = (9.0, 0.5, 0.5, 0.1, 0.07);
        let (gamma_beta, gamma_mu) = (10.0, 200.0);
        let mut ctl = controller();
        ctl.mass_times_radius = m * r;
        ctl.coupling = Some(Coupling { gamma_beta, gamma_mu, radius: r });
        let a = b / (2.0 * r * j);
        let (rho, beta, mu) = (1.0 / a, 2.0 * r * m * c_com / b, m * c_com);
        let est = Estimates { rho_hat: 0.6, beta_hat: 0.1, mu_hat: 0.3 };
        let (e_y, e_theta, v, omega, v_ref) = (0.2, -0.1, 0.8, 0.9, 1.0);
        let k = ctl.control(&measurement(e_y, e_theta, v, omega), v_ref, &est);
        let v_dot = k.u1 / (m * r) + c_com * omega * omega;
        let omega_dot = (b * k.u2 / (2.0 * r) - m * c_com * v * omega) / j;
        let nu_v = 5.0 * (v_ref - v);
        let h = 1e-6;
        let omega_d_at = |v: f64| ctl.control(&measurement(e_y, e_theta, v, omega), v_ref, &est);
        let g = (omega_d_at(v + h).omega_d - omega_d_at(v - h).omega_d) / (2.0 * h);
        let e_omega_dot = omega_dot - (k.omega_d_dot + g * (v_dot - nu_v));
        let e_v = v - v_ref;
        let (rho_t, beta_t, mu_t) = (rho - est.rho_hat, beta - est.beta_hat, mu - est.mu_hat);
        let v_rate = k.e_omega * e_omega_dot + e_v * v_dot
            - a * rho_t * k.rho_hat_dot / 2.0
            - a * beta_t * k.beta_hat_dot / gamma_beta
            - mu_t * k.mu_hat_dot / (m * gamma_mu);
        let expected = -2.0 * k.e_omega * k.e_omega - 5.0 * e_v * e_v;
        assert!((v_rate - expected).abs() < 1e-8, "{v_rate} vs {expected}");
    }

    /// With zero gains and estimates the extension is the paper's law, bit for bit.
    #[test]
    fn coupling_with_zero_gains_and_estimates_is_the_papers_law() {
        let paper = controller();
        let mut ext = paper;
        ext.coupling = Some(Coupling { gamma_beta: 0.0, gamma_mu: 0.0, radius: 0.1 });
        let m = measurement(0.3, 0.2, 0.9, 0.4);
        let (a, b) = (paper.control(&m, 1.0, &rho(0.7)), ext.control(&m, 1.0, &rho(0.7)));
        assert_eq!(a, b);
    }

    #[test]
    fn torques_invert_eq26() {
        let c = controller().control(&measurement(0.2, 0.1, 0.7, 0.3), 1.0, &rho(0.8));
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
