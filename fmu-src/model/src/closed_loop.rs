//! The closed loop: plant (eq. 12), path projection (eq. 17, 20) and controller (eq. 22,
//! 32, 33) as one autonomous ODE over the state
//! `[x, y, theta, phi1', phi2', rho_hat, s, b_x, b_y, beta_hat, mu_hat]`: s is the arc
//! length of the projection point and b the unit vector from the centre of curvature to it,
//! both followed along eq. (20), so that the projection stays on its branch and a pass
//! through the centre of curvature is seen (eq. 20 singular) without trigonometry. The last
//! two are the coupling extension's estimates ([`crate::controller::Coupling`]); the paper's
//! law integrates the first [`PAPER`] components alone, exactly as before the extension.

use nalgebra::SVector;

use crate::controller::{Control, Controller, Estimates, Measurement};
use crate::dynamics::{Plant, RobotParams};
use crate::integrator::{self, Halt, Reached, Solver, Stopped, System};
use crate::path::{Circle, Heading, Path, Projector, Singular, Straight, Track, LEAST_CLEARANCE};
use crate::{Invalid, Num, Quantity, Real, Rule};

/// The closed loop's state `[x, y, theta, phi1', phi2', rho_hat, s, b_x, b_y, beta_hat,
/// mu_hat]`; `LoopState<PAPER>` is its first nine, the paper's law.
pub type LoopState<const N: usize = FULL> = SVector<f64, N>;

/// The length of the paper's state, and of the state with the coupling estimates.
pub const PAPER: usize = 9;
pub const FULL: usize = 11;

/// Positions in [`LoopState`].
pub mod at {
    pub const X: usize = 0;
    pub const Y: usize = 1;
    pub const THETA: usize = 2;
    pub const PHI1_DOT: usize = 3;
    pub const PHI2_DOT: usize = 4;
    pub const RHO_HAT: usize = 5;
    pub const S: usize = 6;
    pub const B_X: usize = 7;
    pub const B_Y: usize = 8;
    pub const BETA_HAT: usize = 9;
    pub const MU_HAT: usize = 10;
}

/// Why the closed loop cannot be evaluated at a state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Breakdown {
    /// at or past the path's centre of curvature (eq. 20)
    Singular(Singular),
    /// so close to the centre of curvature (clearance below [`LEAST_CLEARANCE`]) that the
    /// adaptive solver's steps shrank to nothing
    NearlySingular(Singular),
    /// the state overflowed (parameters far outside the physical range)
    NonFinite,
}

impl From<Singular> for Breakdown {
    fn from(s: Singular) -> Self {
        Breakdown::Singular(s)
    }
}

impl std::fmt::Display for Breakdown {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Breakdown::Singular(s) => s.fmt(f),
            Breakdown::NearlySingular(s) => write!(
                f,
                "the robot reached the path's centre of curvature, where eq. (20) is singular: \
                 1 - c_r e_y = {} (e_y = {} m, c_r = {} 1/m), and the solver's steps shrank to \
                 nothing",
                Num(1.0 - s.curvature * s.e_y),
                Num(s.e_y),
                Num(s.curvature)
            ),
            Breakdown::NonFinite => write!(f, "the state is no longer finite (overflow)"),
        }
    }
}

/// Everything a user may want to see at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Outputs<T = f64> {
    pub x: T,
    pub y: T,
    pub theta: T,
    pub v: T,
    pub omega: T,
    pub phi1_dot: T,
    pub phi2_dot: T,
    pub e_y: T,
    pub e_theta: T,
    pub rho_hat: T,
    /// arc length of the projection point travelled since t = 0
    pub s: T,
    /// `1 - c_r e_y` (eq. 20): > 0 before the centre of curvature
    pub clearance: T,
    pub control: Control<T>,
}

/// The initial condition of Section 5, in error coordinates.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct InitialErrors<T = f64> {
    pub e_y: T,
    pub e_theta: T,
    /// e_omega(0) = omega(0) - omega_d(0)
    pub e_omega: T,
    /// initial speed v(0)
    pub v: T,
    /// a_hat(0) = 1 / rho_hat(0)
    pub a_hat: T,
    /// beta_hat(0) and mu_hat(0) of the coupling extension
    pub beta_hat: T,
    pub mu_hat: T,
}

#[derive(Clone, Debug, Default, PartialEq)]
pub struct ClosedLoop<T = f64> {
    pub plant: Plant<T>,
    pub path: Path<T>,
    pub controller: Controller<T>,
}

impl ClosedLoop {
    /// The state whose error posture is `init` at s = 0 of the path.
    pub fn initial_state(&self, init: &InitialErrors) -> Result<LoopState, Invalid> {
        self.initial_state_in(init).map(LoopState::from)
    }

    /// The closed-loop right-hand side and the outputs at one state, from one evaluation; a
    /// state at or past the centre of curvature is refused.
    #[inline]
    pub fn evaluate(&self, s: &LoopState, v_ref: f64) -> Result<(LoopState, Outputs), Breakdown> {
        let (rate, outputs) =
            self.evaluate_with::<false, FULL, _>(&self.path, &s.data.0[0], v_ref)?;
        Ok((LoopState::from(rate), outputs))
    }

    /// [`ClosedLoop::evaluate`] continued past the centre of curvature, where the
    /// clearance is <= 0: for an ODE solver that locates that point as a state event.
    pub fn evaluate_continued(
        &self,
        s: &LoopState,
        v_ref: f64,
    ) -> Result<(LoopState, Outputs), Breakdown> {
        let (rate, outputs) =
            self.evaluate_with::<true, FULL, _>(&self.path, &s.data.0[0], v_ref)?;
        Ok((LoopState::from(rate), outputs))
    }

    /// This closed loop in scalars `T` (its parameters constants: no derivative).
    pub fn lift<T: Real>(&self) -> ClosedLoop<T> {
        let RobotParams { m, j, b, r, c } = self.plant.params;
        let params =
            RobotParams { m: m.into(), j: j.into(), b: b.into(), r: r.into(), c: c.into() };
        ClosedLoop {
            plant: Plant::unchecked(params),
            path: self.path.lift(),
            controller: self.controller.lift(),
        }
    }
}

impl<T: Real> ClosedLoop<T> {
    /// `CONTINUED`: past the centre of curvature too ([`Path::project_continued`]); `path`
    /// is this loop's path, or its kind ([`Projector`]).
    #[inline(always)]
    fn measure<const CONTINUED: bool, const N: usize, G: Projector<T> + ?Sized>(
        &self,
        path: &G,
        s: &[T; N],
    ) -> Result<Measured<T>, Breakdown> {
        // a state that is not finite fails the one finite test of the evaluation (below);
        // here it must not pass for a singular one
        let phi_dot = [s[at::PHI1_DOT], s[at::PHI2_DOT]];
        let (v, omega) = self.plant.body_velocity(phi_dot);
        let heading = Heading::new(s[at::THETA]);
        let track = Track { branch: (s[at::B_X], s[at::B_Y]), s: s[at::S] };
        let projection = path.project_continued(s[at::X], s[at::Y], &heading, track);
        let projection = if CONTINUED {
            projection
        } else {
            projection.checked().map_err(|singular| {
                if singular.e_y.is_finite() && sum_of_values(s).is_finite() {
                    Breakdown::Singular(singular)
                } else {
                    Breakdown::NonFinite
                }
            })?
        };
        Ok((Measurement { projection, v, omega }, phi_dot, heading))
    }

    /// [`ClosedLoop::initial_state`] in any scalar: with [`crate::Dual`] parameters and
    /// initial errors, the state comes with its derivative along their direction. The
    /// checks look at the values.
    pub fn initial_state_in(&self, init: &InitialErrors<T>) -> Result<[T; FULL], Invalid> {
        use Quantity::*;
        for (q, value) in [
            (InitialLateralError, init.e_y),
            (InitialHeadingError, init.e_theta),
            (InitialRateError, init.e_omega),
            (InitialSpeed, init.v),
            (InitialCouplingEstimate, init.beta_hat),
            (InitialMassOffsetEstimate, init.mu_hat),
        ] {
            Invalid::check(q, value.re(), Rule::Finite)?;
        }
        Invalid::check(InitialEstimate, init.a_hat.re(), Rule::FiniteAndPositive)?;
        let (x, y, theta) = self.path.pose_from_errors(init.e_y, init.e_theta);
        // A pose past the centre projects to the far side of the path: check the request,
        // then that the pose projects back to it. The projection's e_y = R - |P| carries the
        // rounding of coordinates of size R (eq. 17), hence the tolerance.
        let c_r = self.path.curvature_at_start().re();
        let past = |e_y| {
            let singular = Singular { e_y, curvature: c_r };
            Invalid::new(InitialLateralError, init.e_y.re(), Rule::PastTheCentre(singular))
        };
        if 1.0 - c_r * init.e_y.re() <= 0.0 {
            return Err(past(init.e_y.re()));
        }
        let (bx, by) = self.path.start_branch();
        let start = Track { branch: (T::from(bx), T::from(by)), s: T::from(0.0) };
        let p = self.path.project_continued(x, y, &Heading::new(theta), start);
        let (xr, yr, e_y) = (x.re(), y.re(), p.e_y.re());
        if !(xr.is_finite() && yr.is_finite() && e_y.is_finite()) {
            let what = "the start pose's distance from the path (eq. 17)";
            return Err(Invalid::new(InitialLateralError, init.e_y.re(), Rule::Overflows(what)));
        }
        let tolerance =
            1e-9 * (1.0 + init.e_y.re().abs()) + 8.0 * f64::EPSILON * (xr.abs() + yr.abs());
        if p.clearance().re() <= 0.0 || (e_y - init.e_y.re()).abs() > tolerance {
            return Err(past(e_y));
        }
        let projection = p;
        let rho_hat = T::from(1.0) / init.a_hat;
        // omega_d(0) does not depend on omega itself (eq. 22)
        let meas = Measurement { projection, v: init.v, omega: T::from(0.0) };
        let est = Estimates { rho_hat, beta_hat: init.beta_hat, mu_hat: init.mu_hat };
        let omega_d = self.controller.control(&meas, init.v, &est).omega_d;
        let phi = self.plant.params.wheel_speeds(init.v, omega_d + init.e_omega);
        let (beta, mu) = (init.beta_hat, init.mu_hat);
        let (bx, by, zero) = (T::from(bx), T::from(by), T::from(0.0));
        Ok([x, y, theta, phi[0], phi[1], rho_hat, zero, bx, by, beta, mu])
    }

    /// [`ClosedLoop::evaluate`] (or with `continued` [`ClosedLoop::evaluate_continued`]) in
    /// any scalar: with [`crate::Dual`] numbers seeded along a direction of the state,
    /// v_ref and the parameters, the rates and outputs come with their exact derivatives.
    pub fn evaluate_in(
        &self,
        s: &[T; FULL],
        v_ref: T,
        continued: bool,
    ) -> Result<([T; FULL], Outputs<T>), Breakdown> {
        if continued {
            self.evaluate_with::<true, FULL, _>(&self.path, s, v_ref)
        } else {
            self.evaluate_with::<false, FULL, _>(&self.path, s, v_ref)
        }
    }

    /// `N` = [`PAPER`] (the paper's law, no coupling estimates) or [`FULL`]; `path` as
    /// [`ClosedLoop::measure`]'s.
    #[inline(always)]
    fn evaluate_with<const CONTINUED: bool, const N: usize, G: Projector<T> + ?Sized>(
        &self,
        path: &G,
        s: &[T; N],
        v_ref: T,
    ) -> Result<([T; N], Outputs<T>), Breakdown> {
        const { assert!(N == PAPER || N == FULL) };
        let (meas, phi_dot, heading) = self.measure::<CONTINUED, N, G>(path, s)?;
        let coupled = |k| if N == FULL { s[k] } else { T::from(0.0) };
        let est = Estimates {
            rho_hat: s[at::RHO_HAT],
            beta_hat: coupled(at::BETA_HAT),
            mu_hat: coupled(at::MU_HAT),
        };
        let control = if N == PAPER {
            self.controller.paper_law(&meas, v_ref, &est)
        } else {
            self.controller.control(&meas, v_ref, &est)
        };
        let c = &control;
        let r = self.plant.rates((heading.sin, heading.cos), phi_dot, [c.tau1, c.tau2]);
        let full = [
            r.x_dot,
            r.y_dot,
            r.theta_dot,
            r.phi_ddot[0],
            r.phi_ddot[1],
            c.rho_hat_dot,
            c.s_dot,
            -c.omega_r * s[at::B_Y],
            c.omega_r * s[at::B_X],
            c.beta_hat_dot,
            c.mu_hat_dot,
        ];
        let rate: [T; N] = std::array::from_fn(|i| full[i]);
        // One test for all: a NaN or inf of the state (each component but s enters a rate:
        // x, y, theta, b through the projection, the wheel speeds through v and omega,
        // rho_hat through u2; the coupling estimates are added, as the paper's law leaves
        // them out), of the control law (omega_d' and the estimates' rates enter the rates)
        // or of the plant (a barely invertible inertia matrix, u2 = rho_hat w past f64)
        // survives this sum; a finite sum that overflows is an overflow too.
        let held = coupled(at::BETA_HAT).re() + coupled(at::MU_HAT).re();
        let (omega_d, u1, u2) = (c.omega_d.re(), c.u1.re(), c.u2.re());
        if !(s[at::S].re() + held + sum_of_values(&rate) + omega_d + u1 + u2).is_finite() {
            return Err(Breakdown::NonFinite);
        }
        let outputs = Outputs {
            x: s[at::X],
            y: s[at::Y],
            theta: s[at::THETA],
            v: meas.v,
            omega: meas.omega,
            phi1_dot: s[at::PHI1_DOT],
            phi2_dot: s[at::PHI2_DOT],
            e_y: meas.projection.e_y,
            e_theta: meas.projection.e_theta,
            rho_hat: s[at::RHO_HAT],
            s: s[at::S],
            clearance: meas.projection.clearance(),
            control,
        };
        Ok((rate, outputs))
    }
}

impl ClosedLoop {
    /// Advances `s` over `span` seconds with `solver`, `v_ref` held; `rate` is the
    /// derivative at `s` if known from the previous advance. Returns the new state with its
    /// derivative and outputs, or where a breakdown stopped it. Without the coupling
    /// extension the paper's nine components are integrated and the estimates kept.
    #[inline]
    pub fn advance(
        &self,
        s: LoopState,
        rate: Option<LoopState>,
        v_ref: f64,
        span: f64,
        solver: Solver,
    ) -> Result<Reached<Outputs, FULL>, Stopped<Halt<Breakdown>, FULL>> {
        if self.controller.coupling.is_some() {
            return self.advance_with::<FULL>(s, rate, v_ref, span, solver);
        }
        // arrays, not nalgebra's from_fn or into_owned, which are not inlined here
        let paper = |x: &LoopState| LoopState::<PAPER>::from(std::array::from_fn(|i| x[i]));
        let lift = |x: &LoopState<PAPER>, tail: [f64; 2]| {
            LoopState::from(std::array::from_fn(|i| if i < PAPER { x[i] } else { tail[i - PAPER] }))
        };
        let held = [s[at::BETA_HAT], s[at::MU_HAT]];
        match self.advance_with::<PAPER>(paper(&s), rate.as_ref().map(paper), v_ref, span, solver) {
            Ok(end) => Ok(Reached {
                state: lift(&end.state, held),
                rate: lift(&end.rate, [0.0; 2]),
                read: end.read,
                step: end.step,
            }),
            Err(stop) => {
                Err(Stopped { error: stop.error, time: stop.time, state: lift(&stop.state, held) })
            }
        }
    }

    #[inline(always)]
    fn advance_with<const N: usize>(
        &self,
        s: LoopState<N>,
        rate: Option<LoopState<N>>,
        v_ref: f64,
        span: f64,
        solver: Solver,
    ) -> Result<Reached<Outputs, N>, Stopped<Halt<Breakdown>, N>> {
        match &self.path {
            Path::Circle { radius } => {
                self.advance_on(&Circle(*radius), s, rate, v_ref, span, solver)
            }
            Path::Line => self.advance_on(&Straight, s, rate, v_ref, span, solver),
            Path::Chain(chain) => self.advance_on(&**chain, s, rate, v_ref, span, solver),
        }
    }

    /// [`ClosedLoop::advance_with`] on this loop's path, of the kind `path`.
    #[inline(always)]
    fn advance_on<const N: usize, G: Projector<f64> + ?Sized>(
        &self,
        path: &G,
        s: LoopState<N>,
        rate: Option<LoopState<N>>,
        v_ref: f64,
        span: f64,
        solver: Solver,
    ) -> Result<Reached<Outputs, N>, Stopped<Halt<Breakdown>, N>> {
        let driven = Driven { closed_loop: self, path, v_ref };
        integrator::advance(driven, s, rate, span, solver).map_err(|mut stop| {
            if let Halt::StepTooSmall { .. } = stop.error {
                // steps that shrink towards the centre of curvature: say so
                let p = self.measure::<true, N, G>(path, &stop.state.data.0[0]).ok();
                let p = p.map(|m| m.0.projection);
                if let Some(p) = p.filter(|p| p.clearance() < LEAST_CLEARANCE) {
                    let at = Singular { e_y: p.e_y, curvature: p.curvature };
                    stop.error = Halt::Model(Breakdown::NearlySingular(at));
                }
            }
            stop
        })
    }
}

/// What [`ClosedLoop::measure`] finds: the measurement, the wheel speeds and the heading.
type Measured<T> = (Measurement<T>, [T; 2], Heading<T>);

/// The sum of the values, in order from 0 (as nalgebra's `sum`): finite exactly when every
/// term is and the sum does not overflow.
#[inline(always)]
fn sum_of_values<T: Real>(x: &[T]) -> f64 {
    x.iter().fold(0.0, |sum, x| sum + x.re())
}

/// The closed loop with `v_ref` held, as the integrator sees it, on its path of the kind
/// `G`.
struct Driven<'a, G: ?Sized> {
    closed_loop: &'a ClosedLoop,
    path: &'a G,
    v_ref: f64,
}

impl<const N: usize, G: Projector<f64> + ?Sized> System<N> for Driven<'_, G> {
    type Error = Breakdown;
    type Read = Outputs;
    /// The rate alone: the outputs are left uncomputed (dead code once inlined here).
    #[inline(always)]
    fn rate(&self, s: &LoopState<N>) -> Result<LoopState<N>, Breakdown> {
        let cl = self.closed_loop;
        let evaluated = cl.evaluate_with::<false, N, G>(self.path, &s.data.0[0], self.v_ref);
        evaluated.map(|r| LoopState::from(r.0))
    }
    #[inline(always)]
    fn evaluate(&self, s: &LoopState<N>) -> Result<(LoopState<N>, Outputs), Breakdown> {
        let cl = self.closed_loop;
        let evaluated = cl.evaluate_with::<false, N, G>(self.path, &s.data.0[0], self.v_ref);
        evaluated.map(|(rate, outputs)| (LoopState::from(rate), outputs))
    }
    /// A chain's joint between the two states' arc lengths (the curvature or its rate
    /// changes there), as a fraction of the way.
    #[inline]
    fn crossing(&self, from: &LoopState<N>, to: &LoopState<N>) -> Option<f64> {
        let Path::Chain(chain) = &self.closed_loop.path else { return None };
        let (a, b) = (from[at::S], to[at::S]);
        chain.joint_between(a, b).map(|joint| (joint - a) / (b - a))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controller::Gains;
    use crate::dynamics::RobotParams;
    use crate::paper;
    use crate::path::PathParameters;

    /// The paper's closed loop (`crate::paper`) with the centre of mass `c` ahead of P.
    fn paper_loop(c: f64) -> ClosedLoop {
        let mut cl = paper::closed_loop(0);
        cl.plant = Plant::new(RobotParams { c, ..paper::ROBOT }).unwrap();
        cl
    }

    const START: InitialErrors = paper::START;

    #[test]
    fn initial_state_reproduces_the_requested_errors() {
        let cl = paper_loop(0.0);
        let s = cl.initial_state(&START).unwrap();
        let (_, o) = cl.evaluate(&s, 1.0).unwrap();
        assert!((o.e_y - 0.5).abs() < 1e-15 && (o.e_theta - 0.2).abs() < 1e-15);
        assert!((o.control.e_omega - 0.1).abs() < 1e-12);
        assert!((o.v - 1.0).abs() < 1e-15 && (o.rho_hat - 1.0).abs() < 1e-15);
    }

    #[test]
    fn paper_scenario_converges_to_the_path() {
        let cl = paper_loop(0.0);
        let s0 = cl.initial_state(&START).unwrap();
        let o = cl.advance(s0, None, 1.0, 20.0, Solver::Rk4 { max_step: 1e-3 }).unwrap().read;
        assert!(o.e_y.abs() < 1e-3 && o.e_theta.abs() < 1e-3 && o.control.e_omega.abs() < 1e-3);
        assert!((o.x.hypot(o.y) - 2.0).abs() < 1e-3);
    }

    /// A heavy robot aimed at the centre of the circle: the step that would cross it stops
    /// at the last internal step before, with a valid state.
    #[test]
    fn a_pass_through_the_centre_of_curvature_stops_the_integration_before_it() {
        let mut cl = paper_loop(0.0);
        cl.plant = Plant::new(RobotParams { m: 9.0, j: 1e6, b: 0.5, r: 0.1, c: 0.0 }).unwrap();
        cl.controller.gains.k1 = 1e-9;
        let init =
            InitialErrors { e_y: 1.5, e_theta: std::f64::consts::FRAC_PI_2, e_omega: 1.5, ..START };
        let s0 = cl.initial_state(&init).unwrap();
        let stop = cl.advance(s0, None, 1.0, 1.0, Solver::Rk4 { max_step: 1e-3 }).unwrap_err();
        assert!(stop.time > 0.45 && stop.time <= 0.5, "stopped at {}", stop.time);
        let (_, o) = cl.evaluate(&stop.state, 1.0).unwrap();
        assert!(o.e_y < 2.0 && o.x >= 0.0 && o.x < 0.06, "{o:?}");
        assert!(stop.error.to_string().contains("1 - c_r e_y"));
    }

    /// A finite control law can still drive the plant's rates past f64: here u2 = rho_hat w
    /// with rho_hat = 5e307 is 7e307, the wheel acceleration inf. The evaluation is refused
    /// rather than returning it.
    #[test]
    fn non_finite_rates_are_a_breakdown_not_a_result() {
        let cl = paper_loop(0.0);
        let mut s = cl.initial_state(&START).unwrap();
        s[at::RHO_HAT] = 5e307;
        assert_eq!(cl.evaluate_continued(&s, 1.0).unwrap_err(), Breakdown::NonFinite);
        assert_eq!(cl.evaluate(&s, 1.0).unwrap_err(), Breakdown::NonFinite);
    }

    /// The one finite test of an evaluation sees every state component: each NaN or
    /// infinite component is a NonFinite breakdown (never a result, nor "singular").
    #[test]
    fn a_state_component_that_is_not_finite_is_a_breakdown() {
        let cl = paper_loop(0.05);
        let s0 = cl.initial_state(&START).unwrap();
        for k in 0..FULL {
            for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                let mut s = s0;
                s[k] = bad;
                assert_eq!(cl.evaluate(&s, 1.0).unwrap_err(), Breakdown::NonFinite, "{k} {bad}");
                let continued = cl.evaluate_continued(&s, 1.0).unwrap_err();
                assert_eq!(continued, Breakdown::NonFinite, "{k} {bad}");
            }
        }
    }

    /// On a chain the refusal is `1 - c_r(s) e_y <= 0` at the start's s; a robot aimed at
    /// the centre of a chain's arc stops before it as on the circle.
    #[test]
    fn a_chain_refuses_a_start_or_a_step_past_its_centre_of_curvature() {
        use crate::path::{Chain, Pose, Segment};
        let mut cl = paper_loop(0.0);
        let chain = Chain::new(Pose::default(), &[Segment::arc(3.0, 0.5), Segment::line(5.0)]);
        cl.path = Path::Chain(std::sync::Arc::new(chain.unwrap()));
        for e_y in [2.0, 2.5] {
            let err = cl.initial_state(&InitialErrors { e_y, ..START }).unwrap_err();
            assert!(err.to_string().contains("1 - c_r e_y"), "{err}");
        }
        assert!(cl.initial_state(&InitialErrors { e_y: -3.0, ..START }).is_ok());
        cl.plant = Plant::new(RobotParams { m: 9.0, j: 1e6, b: 0.5, r: 0.1, c: 0.0 }).unwrap();
        cl.controller.gains.k1 = 1e-9;
        let init =
            InitialErrors { e_y: 1.5, e_theta: std::f64::consts::FRAC_PI_2, e_omega: 1.5, ..START };
        let s0 = cl.initial_state(&init).unwrap();
        let stop = cl.advance(s0, None, 1.0, 1.0, Solver::Rk4 { max_step: 1e-3 }).unwrap_err();
        assert!(stop.time > 0.45 && stop.time <= 0.5, "stopped at {}", stop.time);
        assert!(stop.error.to_string().contains("1 - c_r e_y"), "{}", stop.error);
    }

    /// A road of a line, a paramPoly3 bend and a poly3 (OpenDRIVE cubics,
    /// [`crate::path::chain::poly`]), G2 as the shapes are (a run's integrated s then
    /// follows the projection's to the integrator's accuracy, and so does the derivative
    /// along it, which is 0 only at the exact foot).
    fn param_poly3() -> crate::path::Chain {
        use crate::path::chain::poly::Cubic;
        use crate::path::chain::{Geometry, Pose, Segment};
        let bend =
            Cubic { u: [0.0, 1.0, 0.0, 0.0], v: [0.0, 0.0, 0.0, 0.004], p_end: 8.0, arc: None };
        let mut legs = vec![(Pose::default(), Geometry::Segment(Segment::line(1.0)))];
        for k in 0..2 {
            let end = crate::path::Chain::from_geometries(&legs).unwrap();
            let end = end.point(end.length());
            let c = 0.5 * end.curvature;
            let cubic =
                if k == 0 { bend } else { Cubic::poly3(0.0, 0.0, c, -c / 15.0, 10.0).unwrap() };
            legs.push((Pose { x: end.x, y: end.y, heading: end.heading }, Geometry::Cubic(cubic)));
        }
        crate::path::Chain::from_geometries(&legs).unwrap()
    }

    /// The dual evaluation's derivative along each state component and v_ref equals the
    /// Richardson-extrapolated central difference of the f64 evaluation (relative 1e-7 of
    /// the rate's scale), on the circle, the line and chains with clothoids and cubics, with and
    /// without the coupling extension, at states along a run; its value is the f64 result.
    #[test]
    fn dual_rates_and_outputs_are_the_derivatives_of_the_f64_ones() {
        use crate::controller::Coupling;
        use crate::path::shapes;
        use crate::Dual;
        let paths = [
            Path::Circle { radius: 2.0 },
            Path::Line,
            Path::Chain(std::sync::Arc::new(shapes::figure_eight(2.0).unwrap())),
            Path::Chain(std::sync::Arc::new(shapes::lane_change(3.0, 2.0, 4.0).unwrap())),
            Path::Chain(std::sync::Arc::new(param_poly3())),
        ];
        let coupling = Coupling { gamma_beta: 10.0, gamma_mu: 200.0, radius: 0.1 };
        // the outputs a model reads, as one vector
        let flat = |o: &Outputs| {
            let c = &o.control;
            [o.v, o.omega, o.e_y, o.e_theta, o.clearance, c.omega_d, c.e_omega, c.tau1, c.tau2]
        };
        let flat_dual = |o: &Outputs<Dual>| {
            let c = &o.control;
            [o.v, o.omega, o.e_y, o.e_theta, o.clearance, c.omega_d, c.e_omega, c.tau1, c.tau2]
        };
        let mut checked = 0;
        for path in paths {
            for coupled in [None, Some(coupling)] {
                let mut cl = paper_loop(0.05);
                cl.path = path.clone();
                cl.controller.coupling = coupled;
                let init = InitialErrors { beta_hat: 0.01, mu_hat: 0.02, ..START };
                let mut s = cl.initial_state(&init).unwrap();
                for _ in 0..4 {
                    let v_ref = 1.0;
                    let at = |s: &LoopState, v_ref: f64| {
                        let (rate, o) = cl.evaluate(s, v_ref).unwrap();
                        let mut all = rate.as_slice().to_vec();
                        all.extend(flat(&o));
                        all
                    };
                    let base = at(&s, v_ref);
                    for k in 0..=FULL {
                        let seeded =
                            |x: f64, i: usize| Dual::new(x, if i == k { 1.0 } else { 0.0 });
                        let sd: [Dual; FULL] = std::array::from_fn(|i| seeded(s[i], i));
                        let dual_loop = cl.lift::<Dual>();
                        let (rate, o) =
                            dual_loop.evaluate_in(&sd, seeded(v_ref, FULL), false).unwrap();
                        let mut dual: Vec<Dual> = rate.to_vec();
                        dual.extend(flat_dual(&o));
                        let moved = |h: f64| {
                            let (mut a, mut b) = (s, s);
                            let (mut va, mut vb) = (v_ref, v_ref);
                            if k < FULL {
                                a[k] += h;
                                b[k] -= h;
                            } else {
                                va += h;
                                vb -= h;
                            }
                            let (fa, fb) = (at(&a, va), at(&b, vb));
                            fa.iter().zip(&fb).map(|(p, q)| (p - q) / (2.0 * h)).collect::<Vec<_>>()
                        };
                        let (d1, d2) = (moved(1e-4), moved(5e-5));
                        for (i, d) in dual.iter().enumerate() {
                            assert_eq!(d.re, base[i], "value {i}");
                            let richardson = (4.0 * d2[i] - d1[i]) / 3.0;
                            let scale = 1.0 + base[i].abs() + richardson.abs();
                            let err = (d.du - richardson).abs() / scale;
                            assert!(
                                err < 1e-7,
                                "{path:?} {coupled:?} k {k} i {i}: {} vs {richardson}",
                                d.du
                            );
                            checked += 1;
                        }
                    }
                    let step = Solver::Rk4 { max_step: 1e-3 };
                    s = cl.advance(s, None, v_ref, 1.5, step).unwrap().state;
                }
            }
        }
        assert_eq!(checked, 5 * 2 * 4 * (FULL + 1) * (FULL + 9));
    }

    /// The initial state, and the rates and outputs there, in dual numbers seeded along
    /// each parameter and initial error: the Richardson-extrapolated central difference of
    /// the f64 computation (relative 1e-7), with and without the coupling extension.
    #[test]
    fn dual_parameters_give_the_derivatives_of_the_initial_state_and_rates() {
        use crate::controller::Coupling;
        use crate::Dual;
        // m, J, b, r, c, k1, k2, gamma_rho, k_v, m r, R, e_y, e_theta, e_omega, v,
        // a_hat, beta_hat, mu_hat, gamma_beta, gamma_mu
        const P: [f64; 20] = [
            9.0, 0.5, 0.5, 0.1, 0.05, 2.0, 2.0, 2.0, 5.0, 0.9, 2.0, 0.5, 0.2, 0.1, 1.0, 1.0, 0.01,
            0.02, 10.0, 200.0,
        ];
        fn run<T: Real>(p: [T; 20], coupled: bool) -> Vec<T> {
            let params = RobotParams { m: p[0], j: p[1], b: p[2], r: p[3], c: p[4] };
            // (a field added to Gains keeps its paper value here)
            let mut gains = Gains::PAPER.map(T::from);
            (gains.k1, gains.k2, gains.gamma_rho, gains.k_v) = (p[5], p[6], p[7], p[8]);
            let coupling =
                coupled.then_some(Coupling { gamma_beta: p[18], gamma_mu: p[19], radius: p[3] });
            let cl = ClosedLoop {
                plant: Plant::unchecked(params),
                path: Path::Circle { radius: p[10] },
                controller: Controller { gains, mass_times_radius: p[9], coupling },
            };
            let init = InitialErrors {
                e_y: p[11],
                e_theta: p[12],
                e_omega: p[13],
                v: p[14],
                a_hat: p[15],
                beta_hat: p[16],
                mu_hat: p[17],
            };
            let s = cl.initial_state_in(&init).unwrap();
            let (rate, o) = cl.evaluate_in(&s, p[14], false).unwrap();
            let c = &o.control;
            let mut all = s.to_vec();
            all.extend(rate);
            all.extend([o.v, o.omega, o.e_y, o.e_theta, c.omega_d, c.e_omega, c.tau1, c.tau2]);
            all
        }
        for coupled in [false, true] {
            let base = run(P, coupled);
            for k in 0..P.len() {
                let seeded =
                    std::array::from_fn(|i| Dual::new(P[i], if i == k { 1.0 } else { 0.0 }));
                let dual = run(seeded, coupled);
                let moved = |h: f64| {
                    let (mut a, mut b) = (P, P);
                    a[k] += h * P[k];
                    b[k] -= h * P[k];
                    let (fa, fb) = (run(a, coupled), run(b, coupled));
                    fa.iter().zip(&fb).map(|(x, y)| (x - y) / (2.0 * h * P[k])).collect::<Vec<_>>()
                };
                let (d1, d2) = (moved(1e-4), moved(5e-5));
                for (i, d) in dual.iter().enumerate() {
                    assert_eq!(d.re, base[i], "value {i}");
                    let richardson = (4.0 * d2[i] - d1[i]) / 3.0;
                    let scale = 1.0 + base[i].abs() + richardson.abs();
                    let err = (d.du - richardson).abs() / scale;
                    assert!(
                        err < 1e-7,
                        "coupled {coupled} parameter {k} value {i}: {} vs {richardson}",
                        d.du
                    );
                }
            }
        }
    }

    #[test]
    fn starting_past_the_centre_of_curvature_is_refused() {
        let cl = paper_loop(0.0);
        for e_y in [2.0, 2.5, 1e9] {
            let err = cl.initial_state(&InitialErrors { e_y, ..START }).unwrap_err();
            assert_eq!(err.quantity, Quantity::InitialLateralError);
            assert!(err.to_string().contains("1 - c_r e_y"), "{err}");
        }
        assert!(cl.initial_state(&InitialErrors { e_y: -3.0, ..START }).is_ok());
    }

    /// A large circle is a legal path. The start's e_y = R - |P| rounds at
    /// the size of R, which the consistency check allows for; past MAX_RADIUS, or for a
    /// pose whose distance overflows, the refusal names the overflow.
    #[test]
    fn large_radii_start_and_overflow_is_named_as_overflow() {
        let mut cl = paper_loop(0.0);
        for radius in [1e7, 1e8, 1e10, 1e150] {
            cl.path = Path::Circle { radius };
            let init = InitialErrors { e_y: 0.01, ..START };
            let s = cl.initial_state(&init).unwrap_or_else(|e| panic!("R = {radius}: {e}"));
            let (_, o) = cl.evaluate(&s, 1.0).unwrap();
            assert!((o.e_y - 0.01).abs() <= 4.0 * f64::EPSILON * radius, "R = {radius}: {o:?}");
        }
        let circle = PathParameters { path_type: 0, radius: 1e308, lane_width: 3.5, length: 10.0 };
        let err = Path::from_parameters(&circle).unwrap_err().to_string();
        assert!(err.starts_with("R = 1e308 must be at most 1e150") && err.contains("overflows"));
        cl.path = Path::Circle { radius: 2.0 };
        let err = cl.initial_state(&InitialErrors { e_y: -1e300, ..START }).unwrap_err();
        assert_eq!(err.rule, Rule::Overflows("the start pose's distance from the path (eq. 17)"));
    }
}
