//! Classical fourth-order Runge-Kutta in equal internal steps that end exactly on the
//! communication point (no "hold the last value" grid).

use nalgebra::SVector;

use super::{Reached, Stopped, System};

/// One RK4 step of size h from y, whose derivative `k1` may already be known; an error
/// carries the index (0-3) of the failing stage.
#[inline(always)]
pub fn rk4_step<S: System<N>, const N: usize>(
    f: &S,
    y: &SVector<f64, N>,
    k1: Option<SVector<f64, N>>,
    h: f64,
) -> Result<SVector<f64, N>, (u8, S::Error)> {
    let rate = |stage: u8, y: &SVector<f64, N>| f.rate(y).map_err(|e| (stage, e));
    let k1 = match k1 {
        Some(k) => k,
        None => rate(0, y)?,
    };
    let k2 = rate(1, &(y + k1 * (h / 2.0)))?;
    let k3 = rate(2, &(y + k2 * (h / 2.0)))?;
    let k4 = rate(3, &(y + k3 * h))?;
    Ok(y + (k1 + (k2 + k3) * 2.0 + k4) * (h / 6.0))
}

/// Number of equal internal steps of at most `max_step` that cover `span` (at least one).
pub fn substeps(span: f64, max_step: f64) -> u64 {
    // a step a hair longer than max_step (rounding in span) is not worth another substep
    let n = (span / max_step * (1.0 - 1e-12)).ceil();
    if n.is_finite() && n >= 1.0 {
        n.min(u64::MAX as f64) as u64
    } else {
        1
    }
}

/// Integrates the autonomous system `f` from `t0` over `span` in equal steps of at most
/// `max_step`; internal times are `t0 + i span / n`, so the last one is `t0 + span`. `k0`
/// is the rate at `y0` when the caller has it from the previous integration (saving one
/// evaluation); what the caller reads is evaluated at the end.
///
/// A state is valid when `f` accepts it. On failure the result is the last valid state and
/// its time.
#[inline]
pub fn integrate<S: System<N>, const N: usize>(
    f: S,
    y0: SVector<f64, N>,
    k0: Option<SVector<f64, N>>,
    t0: f64,
    span: f64,
    max_step: f64,
) -> Result<Reached<S::Read, N>, Stopped<S::Error, N>> {
    let n = substeps(span, max_step);
    let h = span / n as f64;
    let time = |i: u64| t0 + span * (i as f64 / n as f64);
    let (mut previous, mut y, mut k1) = (y0, y0, k0);
    for i in 0..n {
        match rk4_step(&f, &y, k1.take(), h) {
            Ok(next) => (previous, y) = (y, next),
            Err((stage, error)) => {
                // the first stage evaluates y itself: then y is not valid, the one before is
                let (i, state) = if stage == 0 && i > 0 { (i - 1, previous) } else { (i, y) };
                return Err(Stopped { error, time: time(i), state });
            }
        }
    }
    match f.evaluate(&y) {
        Ok((rate, read)) => Ok(Reached { state: y, rate, read, step: h }),
        Err(error) => Err(Stopped { error, time: time(n - 1), state: previous }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    /// Harmonic oscillator: RK4 global error scales as h^4.
    #[test]
    fn rk4_converges_with_fourth_order() {
        let f = |y: &Vector2<f64>| Ok::<_, ()>((Vector2::new(y[1], -y[0]), ()));
        let err = |h: f64| {
            let end = integrate(f, Vector2::new(1.0, 0.0), None, 0.0, 10.0, h).unwrap();
            (end.state[0] - 10f64.cos()).abs()
        };
        let ratio = err(0.02) / err(0.01);
        assert!((ratio - 16.0).abs() < 1.0, "error ratio {ratio}, expected 16");
        assert!(err(0.001) < 1e-11);
    }

    #[test]
    fn substeps_cover_the_span_with_steps_no_longer_than_max() {
        assert_eq!(substeps(0.1, 1e-3), 100);
        assert_eq!(substeps(0.30000000000000004 - 0.2, 0.1), 1);
        assert_eq!(substeps(1e-4, 1e-3), 1);
        assert_eq!(substeps(0.0105, 1e-3), 11);
    }

    fn past(y: &Vector2<f64>, limit: f64) -> Result<(Vector2<f64>, ()), &'static str> {
        if y[0] > limit {
            Err("past")
        } else {
            Ok((Vector2::new(1.0, 0.0), ()))
        }
    }

    #[test]
    fn a_failing_stage_reports_the_last_valid_state() {
        // steps of 0.1 from 0: the step from 0.5 has its second stage at 0.55 > 0.52
        let s = integrate(|y: &Vector2<f64>| past(y, 0.52), Vector2::zeros(), None, 1.0, 1.0, 0.1)
            .unwrap_err();
        assert_eq!(s.error, "past");
        assert!((s.time - 1.5).abs() < 1e-12, "{}", s.time);
        assert!((s.state[0] - 0.5).abs() < 1e-12);
    }

    #[test]
    fn a_final_state_that_fails_its_check_is_not_reported_valid() {
        // the last stage of the step from 0.4 is at 0.5 > 0.499
        let s = integrate(|y: &Vector2<f64>| past(y, 0.499), Vector2::zeros(), None, 0.0, 1.0, 0.1)
            .unwrap_err();
        assert!((s.time - 0.4).abs() < 1e-12 && (s.state[0] - 0.4).abs() < 1e-12, "{s:?}");
        // the step to 1.0 fails at its last stage: 0.75 is the last valid state
        let s = integrate(|y: &Vector2<f64>| past(y, 0.95), Vector2::zeros(), None, 0.0, 1.0, 0.25)
            .unwrap_err();
        assert!((s.time - 0.75).abs() < 1e-12 && (s.state[0] - 0.75).abs() < 1e-12, "{s:?}");
    }

    #[test]
    fn a_known_first_derivative_is_used_instead_of_evaluated() {
        let calls = std::cell::Cell::new(0);
        let f = |y: &Vector2<f64>| {
            calls.set(calls.get() + 1);
            Ok::<_, ()>((Vector2::new(y[1], -y[0]), ()))
        };
        let y0 = Vector2::new(1.0, 0.0);
        let a = integrate(f, y0, None, 0.0, 0.1, 0.1).unwrap();
        assert_eq!(calls.replace(0), 5);
        let b = integrate(f, y0, Some(Vector2::new(0.0, -1.0)), 0.0, 0.1, 0.1).unwrap();
        assert_eq!(calls.get(), 4);
        assert_eq!(a, b);
    }
}
