//! The integrators of a co-simulation step: classical RK4 in equal steps ([`rk4`]) and
//! Dormand-Prince 5(4) with error control ([`dp5`]). Both end exactly on the communication
//! point (an input may change there) and never evaluate past it.

pub mod dp5;
pub mod rk4;

use nalgebra::SVector;

/// An autonomous ODE `y' = f(y)` and what the caller reads at a state. The stages of a
/// step need only [`System::rate`]; the state a step ends on is evaluated fully, so a model
/// computes its outputs once per step, not per stage. A closure returning (rate, read) is a
/// system.
pub trait System<const N: usize> {
    type Error;
    type Read;
    /// `f(y)`, or why `y` is not a valid state
    fn rate(&self, y: &SVector<f64, N>) -> Result<SVector<f64, N>, Self::Error>;
    /// `f(y)` and what the caller reads at `y`
    fn evaluate(&self, y: &SVector<f64, N>) -> Result<(SVector<f64, N>, Self::Read), Self::Error>;
    /// Where between `from` and `to` (a fraction in (0, 1], linear in some component) the
    /// right-hand side stops being smooth, if it does: the adaptive solver ends a step there
    /// rather than across it.
    fn crossing(&self, from: &SVector<f64, N>, to: &SVector<f64, N>) -> Option<f64> {
        let _ = (from, to);
        None
    }
}

impl<F, E, T, const N: usize> System<N> for F
where
    F: Fn(&SVector<f64, N>) -> Result<(SVector<f64, N>, T), E>,
{
    type Error = E;
    type Read = T;
    #[inline(always)]
    fn rate(&self, y: &SVector<f64, N>) -> Result<SVector<f64, N>, E> {
        self(y).map(|r| r.0)
    }
    #[inline(always)]
    fn evaluate(&self, y: &SVector<f64, N>) -> Result<(SVector<f64, N>, T), E> {
        self(y)
    }
}

/// Which integrator takes a communication step, and its settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Solver {
    /// equal RK4 steps of at most `max_step`
    Rk4 { max_step: f64 },
    /// Dormand-Prince 5(4), local error per step within `tolerance` (relative and absolute),
    /// steps of at most `max_step` (infinite: no cap), the first one `first_step` if known
    /// (the step size an earlier advance proposed)
    Dp5 { tolerance: f64, max_step: f64, first_step: Option<f64> },
}

/// Why an integration stopped early.
#[derive(Clone, Debug, PartialEq)]
pub enum Halt<E> {
    /// the right-hand side refused a state
    Model(E),
    /// the error control asked for a step shorter than the floor ([`dp5::STEP_FLOOR`] of
    /// the span)
    StepTooSmall { step: f64, tolerance: f64 },
    /// more right-hand-side evaluations than [`dp5::MAX_EVALUATIONS`] in one advance
    Budget,
}

impl<E> Halt<E> {
    /// Shorter communication steps would succeed where this one did not.
    pub fn retry(&self) -> bool {
        matches!(self, Halt::Budget)
    }
}

impl<E: std::fmt::Display> std::fmt::Display for Halt<E> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Halt::Model(e) => e.fmt(f),
            Halt::StepTooSmall { step, tolerance } => write!(
                f,
                "the adaptive solver needs steps shorter than {} s for tolerance {} (stiff or \
                 nearly singular); a larger tolerance or the RK4 solver may pass",
                crate::Num(*step),
                crate::Num(*tolerance)
            ),
            Halt::Budget => write!(
                f,
                "the adaptive solver took more than {} evaluations in one step: take shorter \
                 communication steps",
                dp5::MAX_EVALUATIONS
            ),
        }
    }
}

/// Why an integration stopped early, and the time (from its start) and state of the last
/// valid state.
#[derive(Clone, Debug, PartialEq)]
pub struct Stopped<E, const N: usize> {
    pub error: E,
    pub time: f64,
    pub state: SVector<f64, N>,
}

/// Where an integration ended: the state, its derivative (to start the next integration
/// with), what the caller reads there, and the step size to carry to the next integration.
#[derive(Clone, Debug, PartialEq)]
pub struct Reached<T, const N: usize> {
    pub state: SVector<f64, N>,
    pub rate: SVector<f64, N>,
    pub read: T,
    pub step: f64,
}

/// Integrates `system` over `span` from `y0` with `solver`; `k0` is the rate at `y0` when
/// the caller knows it. A state is valid when the system accepts it; on failure the result
/// is the last valid state and its time.
#[inline]
pub fn advance<S: System<N>, const N: usize>(
    f: S,
    y0: SVector<f64, N>,
    k0: Option<SVector<f64, N>>,
    span: f64,
    solver: Solver,
) -> Result<Reached<S::Read, N>, Stopped<Halt<S::Error>, N>> {
    match solver {
        Solver::Rk4 { max_step } => rk4::integrate(f, y0, k0, 0.0, span, max_step)
            .map_err(|s| Stopped { error: Halt::Model(s.error), time: s.time, state: s.state }),
        Solver::Dp5 { tolerance, max_step, first_step } => {
            dp5::integrate(f, y0, k0, span, dp5::Settings { tolerance, max_step, first_step })
        }
    }
}
