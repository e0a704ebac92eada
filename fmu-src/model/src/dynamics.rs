//! Wheel-space dynamics of the differential-drive robot, eq. (5) and (12)-(16).
//!
//! The seed's eq. (14) has a dimensionally wrong coefficient (`m c r / b^2`, which gives
//! kg/s^2 instead of N.m when multiplied by a wheel speed). Here `H` is derived from the
//! body-frame equations (CoM `c` ahead of P, `J` about P):
//!
//! ```text
//! m v' - m c omega^2   = u1 / r          u1 = tau1 + tau2
//! J omega' + m c v omega = b u2 / (2 r)    u2 = tau1 - tau2
//! ```
//!
//! Substituting eq. (5) gives `M` exactly as eq. (13) and
//! `H = m c r^3 / b^2 (phi1' - phi2') [[0, 1], [-1, 0]]` (sign and `r^3` differ from the
//! seed's (14)). `H` is skew-symmetric, so the kinetic energy is conserved at zero torque.

use nalgebra::{Matrix2, SVector, Vector2};

use crate::{Invalid, Quantity, Real, Rule};

/// Physical parameters of the robot (Section 2). Wheel 1 is the right wheel.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RobotParams<T = f64> {
    /// total mass m [kg]
    pub m: T,
    /// moment of inertia about the vertical axis through P, J [kg.m2]
    pub j: T,
    /// wheel base (distance between the driving wheels) b [m]
    pub b: T,
    /// wheel radius r [m]
    pub r: T,
    /// distance of the centre of mass ahead of P, c [m]
    pub c: T,
}

impl RobotParams {
    /// Checks that the parameters describe a physical robot; names the rule that fails.
    pub fn validate(&self) -> Result<(), Invalid> {
        use Quantity::*;
        for (q, value) in
            [(Mass, self.m), (Inertia, self.j), (WheelBase, self.b), (WheelRadius, self.r)]
        {
            Invalid::check(q, value, Rule::FiniteAndPositive)?;
        }
        Invalid::check(CentreOfMassOffset, self.c, Rule::Finite)?;
        let why = "J is about P, the CoM is c ahead of P";
        let least = Rule::AtLeast { what: "m c^2", bound: self.m * self.c * self.c, why };
        Invalid::check(Inertia, self.j, least)
    }

    /// Inertia matrix M of eq. (13).
    pub fn mass_matrix(&self) -> Matrix2<f64> {
        let [a, b, c, d] = self.mass_entries();
        Matrix2::new(a, b, c, d)
    }

    /// Coriolis/centripetal matrix H(phi') of eq. (14), corrected (see module doc).
    pub fn coriolis_matrix(&self, phi_dot: &Vector2<f64>) -> Matrix2<f64> {
        let h = self.m * self.c * self.r.powi(3) / (self.b * self.b) * (phi_dot[0] - phi_dot[1]);
        Matrix2::new(0.0, h, -h, 0.0)
    }

    /// Body velocities (v, omega) from wheel speeds, eq. (5).
    pub fn body_velocity(&self, phi_dot: &Vector2<f64>) -> (f64, f64) {
        (self.r / 2.0 * (phi_dot[0] + phi_dot[1]), self.r / self.b * (phi_dot[0] - phi_dot[1]))
    }

    /// Kinetic energy T = 1/2 phi'^T M phi' (= 1/2 m v^2 + 1/2 J omega^2).
    pub fn kinetic_energy(&self, phi_dot: &Vector2<f64>) -> f64 {
        0.5 * phi_dot.dot(&(self.mass_matrix() * phi_dot))
    }
}

impl<T: Real> RobotParams<T> {
    /// The entries of M, eq. (13), row by row.
    fn mass_entries(&self) -> [T; 4] {
        let d = self.m * self.r * self.r / 4.0;
        let o = self.r * self.r * self.j / (self.b * self.b);
        [d + o, d - o, d - o, d + o]
    }

    /// Wheel speeds from body velocities, the inverse of eq. (5).
    pub fn wheel_speeds(&self, v: T, omega: T) -> [T; 2] {
        let half = self.b * omega / 2.0;
        [(v + half) / self.r, (v - half) / self.r]
    }
}

/// The plant with its inverted inertia matrix precomputed.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Plant<T = f64> {
    pub params: RobotParams<T>,
    /// M^-1, row by row
    m_inv: [T; 4],
    /// eq. (5) as a matrix, row by row: (v, omega) = W phi'
    wheels_to_body: [T; 4],
    /// m c r^3 / b^2, the coefficient of H
    coriolis: T,
}

/// The plant alone: `[x, y, theta, phi1', phi2']`.
pub type PlantState = SVector<f64, 5>;

/// Time derivative of the plant state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantRates<T = f64> {
    pub x_dot: T,
    pub y_dot: T,
    pub theta_dot: T,
    /// wheel accelerations phi''
    pub phi_ddot: [T; 2],
}

impl Plant {
    /// Also refuses parameters that are each in range but together overflow a constant of
    /// eq. (5), (13) or (14), naming the parameter furthest from 1.
    pub fn new(params: RobotParams) -> Result<Self, Invalid> {
        use Quantity::*;
        params.validate()?;
        let RobotParams { m, j, b, r, c } = params;
        let overflow =
            |what, among: &[(Quantity, f64)]| Err(Invalid::culprit(among, Rule::Overflows(what)));
        if !(r / b).is_finite() {
            return overflow("r / b of eq. (5)", &[(WheelRadius, r), (WheelBase, b)]);
        }
        let plant = Plant::unchecked(params);
        if !plant.coriolis.is_finite() {
            let among = [(Mass, m), (CentreOfMassOffset, c), (WheelRadius, r), (WheelBase, b)];
            return overflow("m c r^3 / b^2, the coefficient of H in eq. (14)", &among);
        }
        let inertia = [(Mass, m), (Inertia, j), (WheelRadius, r), (WheelBase, b)];
        if !params.mass_entries().iter().all(|x| x.is_finite()) {
            return overflow("the inertia matrix M of eq. (13)", &inertia);
        }
        // det M overflows (m r^2 / 4 beyond about 1e154) or vanishes: the inverse is then
        // not finite
        if !plant.m_inv.iter().all(|x| x.is_finite()) {
            return Err(Invalid::culprit(&inertia, Rule::SingularInertia));
        }
        Ok(plant)
    }

    /// The derivative of the plant alone under the torques `tau` (eq. 12 and the pose).
    pub fn derivative(&self, s: &PlantState, tau: [f64; 2]) -> PlantState {
        let r = self.rates(s[2].sin_cos(), [s[3], s[4]], tau);
        PlantState::from([r.x_dot, r.y_dot, r.theta_dot, r.phi_ddot[0], r.phi_ddot[1]])
    }
}

impl<T: Real> Plant<T> {
    /// The plant of parameters [`Plant::new`] accepted (here, or as the values of these):
    /// M^-1 by the cofactors over det M, as nalgebra inverts a 2 x 2 matrix.
    pub fn unchecked(params: RobotParams<T>) -> Self {
        let RobotParams { m, b, r, c, .. } = params;
        let [m11, m12, m21, m22] = params.mass_entries();
        let det = m11 * m22 - m21 * m12;
        let m_inv = [m22 / det, -m12 / det, -m21 / det, m11 / det];
        let wheels_to_body = [r / 2.0, r / 2.0, r / b, -r / b];
        let coriolis = m * c * r * r * r / (b * b);
        Plant { params, m_inv, wheels_to_body, coriolis }
    }

    /// (v, omega) from the wheel speeds, eq. (5), with the constants precomputed.
    #[inline(always)]
    pub fn body_velocity(&self, phi_dot: [T; 2]) -> (T, T) {
        let w = &self.wheels_to_body;
        (w[0] * phi_dot[0] + w[1] * phi_dot[1], w[2] * phi_dot[0] + w[3] * phi_dot[1])
    }

    /// `phi'' = M^-1 (tau - H phi')` (eq. 12) and the pose kinematics `x' = v cos theta`,
    /// `y' = v sin theta`, `theta' = omega`, given `(sin theta, cos theta)`.
    #[inline(always)]
    pub fn rates(&self, (s, c): (T, T), phi_dot: [T; 2], tau: [T; 2]) -> PlantRates<T> {
        let (v, omega) = self.body_velocity(phi_dot);
        // H phi' with H = h [[0, 1], [-1, 0]] (module doc)
        let h = self.coriolis * (phi_dot[0] - phi_dot[1]);
        let (f0, f1) = (tau[0] - h * phi_dot[1], tau[1] - -h * phi_dot[0]);
        let m = &self.m_inv;
        PlantRates {
            x_dot: v * c,
            y_dot: v * s,
            theta_dot: omega,
            phi_ddot: [m[0] * f0 + m[1] * f1, m[2] * f0 + m[3] * f1],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn robot(c: f64) -> RobotParams {
        RobotParams { c, ..crate::paper::ROBOT }
    }

    /// The wheel equations reproduce the body-frame equations of the module doc.
    #[test]
    fn wheel_dynamics_match_body_frame_equations() {
        let p = robot(0.05);
        let plant = Plant::new(p).unwrap();
        let phi_dot = Vector2::new(12.0, 7.0);
        let tau = Vector2::new(0.3, -0.2);
        let rates = plant.rates(0.3f64.sin_cos(), phi_dot.into(), tau.into());
        let (v, omega) = p.body_velocity(&phi_dot);
        let (v_dot, omega_dot) = p.body_velocity(&rates.phi_ddot.into());
        let (u1, u2) = (tau[0] + tau[1], tau[0] - tau[1]);
        let lhs1 = p.m * v_dot - p.m * p.c * omega * omega;
        let lhs2 = p.j * omega_dot + p.m * p.c * v * omega;
        assert!((lhs1 - u1 / p.r).abs() < 1e-12, "{lhs1} vs {}", u1 / p.r);
        assert!((lhs2 - p.b * u2 / (2.0 * p.r)).abs() < 1e-12);
    }

    /// M of eq. (13) is the Hessian of the kinetic energy 1/2 m v^2 + 1/2 J omega^2 in phi'.
    #[test]
    fn mass_matrix_equals_eq13_from_kinetic_energy() {
        let p = robot(0.0);
        let m = p.mass_matrix();
        // T(phi') = 1/2 m (r/2 (p1+p2))^2 + 1/2 J (r/b (p1-p2))^2: exact second derivatives.
        let a = p.m * p.r * p.r / 4.0;
        let g = p.j * p.r * p.r / (p.b * p.b);
        assert!((m[(0, 0)] - (a + g)).abs() < 1e-15);
        assert!((m[(0, 1)] - (a - g)).abs() < 1e-15);
        assert_eq!(m[(0, 1)], m[(1, 0)]);
        let phi_dot = Vector2::new(3.0, -1.0);
        let (v, omega) = p.body_velocity(&phi_dot);
        let t = 0.5 * p.m * v * v + 0.5 * p.j * omega * omega;
        assert!((p.kinetic_energy(&phi_dot) - t).abs() < 1e-12);
    }

    #[test]
    fn coriolis_matrix_is_skew_symmetric_and_dimensionally_torque() {
        let p = robot(0.1);
        let phi_dot = Vector2::new(5.0, 2.0);
        let h = p.coriolis_matrix(&phi_dot);
        assert_eq!(h.transpose(), -h);
        assert!(phi_dot.dot(&(h * phi_dot)).abs() < 1e-15);
        // H phi' equals the centripetal torques of the body-frame equations at zero acceleration.
        let (v, omega) = p.body_velocity(&phi_dot);
        let u1 = -p.r * p.m * p.c * omega * omega;
        let u2 = 2.0 * p.r / p.b * p.m * p.c * v * omega;
        let hp = h * phi_dot;
        assert!((hp[0] - (u1 + u2) / 2.0).abs() < 1e-12);
        assert!((hp[1] - (u1 - u2) / 2.0).abs() < 1e-12);
    }

    /// Zero torque: the kinetic energy stays constant (H is skew-symmetric), also with c != 0.
    #[test]
    fn plant_alone_conserves_kinetic_energy_at_zero_torque() {
        for c in [0.0, 0.05, -0.08] {
            let p = robot(c);
            let plant = Plant::new(p).unwrap();
            let rhs = |s: &PlantState| Ok::<_, ()>((plant.derivative(s, [0.0; 2]), ()));
            let w0 = p.wheel_speeds(1.0, 0.8);
            let s0 = PlantState::from([0.0, 0.0, 0.0, w0[0], w0[1]]);
            let s =
                crate::integrator::rk4::integrate(rhs, s0, None, 0.0, 100.0, 1e-3).unwrap().state;
            let e0 = p.kinetic_energy(&w0.into());
            let e1 = p.kinetic_energy(&Vector2::new(s[3], s[4]));
            let drift = ((e1 - e0) / e0).abs();
            assert!(drift <= 1e-9, "c = {c}: relative energy drift {drift:e}");
            if c != 0.0 {
                let (v, _) = p.body_velocity(&Vector2::new(s[3], s[4]));
                assert!((v - 1.0).abs() > 1e-3, "with c != 0 energy moves between v and omega");
            }
        }
    }

    #[test]
    fn plant_uses_the_same_eq5_and_h_as_the_parameters() {
        let p = robot(0.07);
        let plant = Plant::new(p).unwrap();
        let phi_dot = Vector2::new(4.0, -1.5);
        let (v, w) = plant.body_velocity(phi_dot.into());
        let (v0, w0) = p.body_velocity(&phi_dot);
        assert!((v - v0).abs() < 1e-15 && (w - w0).abs() < 1e-15);
        let r = plant.rates((0.0, 1.0), phi_dot.into(), [0.0; 2]);
        let expected =
            Matrix2::from_row_slice(&plant.m_inv) * -(p.coriolis_matrix(&phi_dot) * phi_dot);
        assert!((Vector2::from(r.phi_ddot) - expected).norm() < 1e-12);
    }

    #[test]
    fn wheel_speeds_invert_eq5() {
        let p = robot(0.0);
        let w = p.wheel_speeds(1.0, 0.5);
        let (v, omega) = p.body_velocity(&w.into());
        assert!((v - 1.0).abs() < 1e-15 && (omega - 0.5).abs() < 1e-15);
        assert!(w[0] > w[1], "turning left (omega > 0) needs the right wheel (1) faster");
    }

    #[test]
    fn nonphysical_parameters_are_refused_with_the_rule() {
        let mut p = robot(0.0);
        p.m = 0.0;
        assert!(Plant::new(p).unwrap_err().to_string().contains("m = 0"));
        let mut p = robot(0.0);
        p.r = f64::NAN;
        assert!(Plant::new(p).unwrap_err().to_string().contains("r = NaN"));
        let p = robot(1.0);
        assert!(Plant::new(p).unwrap_err().to_string().contains("m c^2"));
    }

    /// Found by the fuzz target: m = 3.6e281 kg overflows det M (inf - inf), and nalgebra
    /// returns a NaN inverse rather than none; it is refused like a singular M.
    #[test]
    fn an_inertia_matrix_whose_inverse_overflows_is_refused() {
        let p = RobotParams { m: 3.6e281, ..robot(0.0) };
        let err = Plant::new(p).unwrap_err();
        assert_eq!(err.rule, Rule::SingularInertia, "{err}");
        assert_eq!(err.quantity, Quantity::Mass, "{err}");
        assert!(Plant::new(robot(0.0)).is_ok());
    }

    /// Each parameter in range, yet a constant of eq. (5), (13) or (14)
    /// overflows; the message names the parameter that does it, in exponent notation.
    #[test]
    fn parameters_that_overflow_a_constant_are_refused_naming_the_cause() {
        let cases = [
            (
                RobotParams { b: 5e-324, ..robot(0.05) },
                "b = 5e-324 makes r / b of eq. (5) overflow",
            ),
            (RobotParams { r: 1e308, ..robot(0.05) }, "r = 1e308 makes r / b of eq. (5) overflow"),
            (RobotParams { r: 1e120, ..robot(0.05) }, "r = 1e120 makes m c r^3 / b^2"),
            (RobotParams { j: 1e308, ..robot(0.0) }, "J = 1e308 makes the inertia matrix M"),
        ];
        for (p, expected) in cases {
            let err = Plant::new(p).unwrap_err().to_string();
            assert!(err.starts_with(expected), "{err}");
        }
    }
}
