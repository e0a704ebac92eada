//! Dormand-Prince 5(4) (Dormand and Prince 1980, the pair of scipy's RK45 and MATLAB's
//! ode45): seven stages, the last one the first of the next step (FSAL), the local error
//! estimated by the embedded fourth-order solution. Step-size rules as scipy's: RMS norm of
//! the error scaled by `tol (1 + max(|y|, |y_new|))`, factor `0.9 err^(-1/5)` within
//! [0.2, 10], no growth right after a rejection. Steps end exactly on the span's end; the
//! step size the error control proposes there is returned to start the next span with.
//! The fifth root of the rules is computed with basic arithmetic ([`inverse_fifth_root`]), not
//! libm's pow, so that every platform takes the same steps.

use nalgebra::SVector;

use super::{Halt, Reached, Stopped, System};

/// The shortest step relative to the span; an error test that still fails there ends the
/// advance ([`Halt::StepTooSmall`]).
pub const STEP_FLOOR: f64 = 1e-12;
/// Right-hand-side evaluations one advance may make (well under a second of computing;
/// shorter communication steps go on where it ends).
pub const MAX_EVALUATIONS: u64 = 4_000_000;

const SAFETY: f64 = 0.9;
const MIN_FACTOR: f64 = 0.2;
const MAX_FACTOR: f64 = 10.0;

const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
/// the fifth-order weights (also the seventh stage's row)
const B1: f64 = 35.0 / 384.0;
const B3: f64 = 500.0 / 1113.0;
const B4: f64 = 125.0 / 192.0;
const B5: f64 = -2187.0 / 6784.0;
const B6: f64 = 11.0 / 84.0;
/// fifth- minus fourth-order weights: the error estimate
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;

/// What the error control works to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// relative and absolute tolerance of the local error
    pub tolerance: f64,
    /// the longest step (infinite: none)
    pub max_step: f64,
    /// the first step to try; without it one is estimated (one more evaluation)
    pub first_step: Option<f64>,
}

/// `x^(-1/5)` for positive `x`, to about 3e-3 (a step-size factor, itself times a safety
/// factor of 0.9, needs no more): two steps of Newton's
/// method without division from a guess read off the exponent bits. Only correctly rounded
/// operations, so the same on every platform (libm's pow differs in the last bit between
/// glibc and msvcrt, and would change the steps).
#[inline]
pub fn inverse_fifth_root(x: f64) -> f64 {
    let x = x.clamp(1e-300, 1e300);
    // log2 of an f64 is about bits / 2^52 - 1023: times -1/5
    const MAGIC: u64 = (1023 << 52) / 5 * 6;
    let mut w = f64::from_bits(MAGIC - x.to_bits() / 5);
    for _ in 0..2 {
        let w2 = w * w;
        w *= (6.0 - x * (w2 * w2 * w)) * 0.2;
    }
    w
}

/// RMS norm of `e` scaled by `tol (1 + max(|a|, |b|))`.
#[inline(always)]
fn scaled_norm<const N: usize>(
    e: &SVector<f64, N>,
    a: &SVector<f64, N>,
    b: &SVector<f64, N>,
    tol: f64,
) -> f64 {
    let mut sum = 0.0;
    for i in 0..N {
        let scale = tol * (1.0 + a[i].abs().max(b[i].abs()));
        let q = e[i] / scale;
        sum += q * q;
    }
    (sum / N as f64).sqrt()
}

/// Hairer, Norsett and Wanner's starting step (scipy's `select_initial_step`, order 4).
fn first_step<S: System<N>, const N: usize>(
    f: &S,
    y0: &SVector<f64, N>,
    k0: &SVector<f64, N>,
    tol: f64,
) -> f64 {
    let zero = SVector::<f64, N>::zeros();
    let d0 = scaled_norm(y0, y0, &zero, tol);
    let d1 = scaled_norm(k0, y0, &zero, tol);
    let h0 = if d0 < 1e-5 || d1 < 1e-5 { 1e-6 } else { 0.01 * d0 / d1 };
    let Ok(k1) = f.rate(&(y0 + k0 * h0)) else { return h0 };
    let d2 = scaled_norm(&(k1 - k0), y0, &zero, tol) / h0;
    let h1 = if d1 <= 1e-15 && d2 <= 1e-15 {
        (h0 * 1e-3).max(1e-6)
    } else {
        1.0 / inverse_fifth_root(0.01 / d1.max(d2))
    };
    (100.0 * h0).min(h1)
}

/// Integrates `y' = f(y).0` over `span` from `y0` (its derivative `k0` if known) with error
/// control. A stage that `f` refuses rejects the step like a failed error test.
#[inline]
pub fn integrate<S: System<N>, const N: usize>(
    f: S,
    y0: SVector<f64, N>,
    k0: Option<SVector<f64, N>>,
    span: f64,
    settings: Settings,
) -> Result<Reached<S::Read, N>, Stopped<Halt<S::Error>, N>> {
    let Settings { tolerance: tol, max_step, .. } = settings;
    let stop = |error, time, state| Err(Stopped { error, time, state });
    let mut evaluations = 0u64;
    let mut k1 = match k0 {
        Some(k) => k,
        None => {
            evaluations += 1;
            match f.rate(&y0) {
                Ok(k) => k,
                Err(e) => return stop(Halt::Model(e), 0.0, y0),
            }
        }
    };
    let floor = STEP_FLOOR * span;
    // a carried step below the floor (a tiny or forged one) says nothing: estimate afresh
    let natural = match settings.first_step {
        Some(h) if h >= floor && h > 0.0 => h,
        _ => {
            evaluations += 1;
            first_step(&f, &y0, &k1, tol)
        }
    };
    // a span the budget could not cover even if the steps grew by 1e12: refused at once
    if span > 1e12 * natural * (MAX_EVALUATIONS / 6) as f64 {
        return stop(Halt::Budget, 0.0, y0);
    }
    let mut h = natural.max(floor).min(max_step);
    let (mut t, mut y) = (0.0, y0);
    let mut rejected = false;
    // the step size to go on with after a step shortened to end on a joint
    let mut resume = None;
    loop {
        let remaining = span - t;
        // the last step ends on the span's end exactly
        let last = h >= remaining;
        let step = if last { remaining } else { h };
        evaluations += 6;
        if evaluations > MAX_EVALUATIONS {
            return stop(Halt::Budget, t, y);
        }
        if step < floor && !last {
            return stop(Halt::StepTooSmall { step, tolerance: tol }, t, y);
        }
        let outcome = stages(&f, &y, &k1, step)
            .map(|(y_new, k7, out, err)| (scaled_norm(&err, &y, &y_new, tol), y_new, k7, out));
        match outcome {
            Ok((error, y_new, ..)) if landing(&f, &y, &y_new).is_some() => {
                // a step across a joint of the right-hand side: again, to end on it; then
                // on at the size the error control accepted (if it did)
                let theta = landing(&f, &y, &y_new).unwrap_or(1.0);
                resume = (error < 1.0).then_some(h.max(step));
                h = step * theta;
            }
            Ok((error, y_new, k7, out)) if error < 1.0 => {
                let mut factor =
                    if error == 0.0 { MAX_FACTOR } else { SAFETY * inverse_fifth_root(error) }
                        .min(MAX_FACTOR);
                if rejected {
                    factor = factor.min(1.0);
                }
                // a step shortened to end on the span or a joint keeps the size the rules
                // gave before
                let before = resume.take().unwrap_or(if last { h } else { 0.0 });
                let proposal = (step * factor).max(before).min(max_step);
                if last {
                    return Ok(Reached { state: y_new, rate: k7, read: out, step: proposal });
                }
                (t, y, k1, h, rejected) = (t + step, y_new, k7, proposal, false);
            }
            outcome => {
                // a failed error test (NaN included), or a refused stage
                let error = outcome.as_ref().map_or(f64::INFINITY, |o| o.0);
                let factor =
                    if error.is_finite() { SAFETY * inverse_fifth_root(error) } else { 0.25 };
                h = step * factor.max(MIN_FACTOR);
                rejected = true;
                if let Err(e) = outcome {
                    // steps shrink towards the refused state, up to the floor
                    if h < floor && h < span - t {
                        return stop(Halt::Model(e), t, y);
                    }
                }
            }
        }
    }
}

/// Where a step from `y` to `y_new` crosses a joint of the system, as a fraction of the
/// step, when that is worth a shorter step: not in the step's first or last percent (a
/// step that starts or ends on the joint, as a landed one does).
#[inline(always)]
fn landing<S: System<N>, const N: usize>(
    f: &S,
    y: &SVector<f64, N>,
    y_new: &SVector<f64, N>,
) -> Option<f64> {
    f.crossing(y, y_new).filter(|theta| (0.01..0.99).contains(theta))
}

type Trial<T, const N: usize> = (SVector<f64, N>, SVector<f64, N>, T, SVector<f64, N>);

/// The six new stages of one step of size h from y (derivative k1): the fifth-order
/// solution, its derivative and outputs (FSAL), and the local error estimate.
#[inline(always)]
fn stages<S: System<N>, const N: usize>(
    f: &S,
    y: &SVector<f64, N>,
    k1: &SVector<f64, N>,
    h: f64,
) -> Result<Trial<S::Read, N>, S::Error> {
    let rate = |y: &SVector<f64, N>| f.rate(y);
    let k2 = rate(&(y + k1 * (h * A21)))?;
    let k3 = rate(&(y + (k1 * A31 + k2 * A32) * h))?;
    let k4 = rate(&(y + (k1 * A41 + k2 * A42 + k3 * A43) * h))?;
    let k5 = rate(&(y + (k1 * A51 + k2 * A52 + k3 * A53 + k4 * A54) * h))?;
    let k6 = rate(&(y + (k1 * A61 + k2 * A62 + k3 * A63 + k4 * A64 + k5 * A65) * h))?;
    let y_new = y + (k1 * B1 + k3 * B3 + k4 * B4 + k5 * B5 + k6 * B6) * h;
    let (k7, out) = f.evaluate(&y_new)?;
    let err = (k1 * E1 + k3 * E3 + k4 * E4 + k5 * E5 + k6 * E6 + k7 * E7) * h;
    Ok((y_new, k7, out, err))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    fn oscillator(y: &Vector2<f64>) -> Result<(Vector2<f64>, ()), ()> {
        Ok((Vector2::new(y[1], -y[0]), ()))
    }

    fn settings(tolerance: f64) -> Settings {
        Settings { tolerance, max_step: f64::INFINITY, first_step: None }
    }

    /// Over many periods of the harmonic oscillator the global error follows the
    /// tolerance about proportionally (error per step of order 5, steps ~ tol^(1/5)).
    #[test]
    fn error_falls_with_the_tolerance_in_proportion() {
        let err = |tol| {
            let end = integrate(oscillator, Vector2::new(1.0, 0.0), None, 10.0, settings(tol));
            (end.unwrap().state[0] - 10f64.cos()).abs()
        };
        let (e6, e9) = (err(1e-6), err(1e-9));
        let slope = (e6 / e9).log10() / 3.0;
        assert!((0.75..=1.25).contains(&slope), "error {e6:e} at 1e-6, {e9:e} at 1e-9");
        assert!(e9 < 1e-8, "{e9:e}");
    }

    /// The carried step size makes splitting a span into pieces cost about what one span
    /// costs, and the pieces end exactly where asked.
    #[test]
    fn a_carried_step_size_continues_the_integration_across_spans() {
        let calls = std::cell::Cell::new(0u32);
        let f = |y: &Vector2<f64>| {
            calls.set(calls.get() + 1);
            oscillator(y)
        };
        let one = integrate(f, Vector2::new(1.0, 0.0), None, 10.0, settings(1e-8)).unwrap();
        let single = calls.replace(0);
        let (mut y, mut k, mut h) = (Vector2::new(1.0, 0.0), None, None);
        for _ in 0..100 {
            let s = Settings { first_step: h, ..settings(1e-8) };
            let end = integrate(f, y, k, 0.1, s).unwrap();
            (y, k, h) = (end.state, Some(end.rate), Some(end.step));
        }
        let pieces = calls.get();
        assert!((y - one.state).norm() < 1e-7, "{y} vs {}", one.state);
        // 100 pieces: at most one step more per piece
        assert!(pieces < single + 100 * 6, "{pieces} evaluations in pieces, {single} in one");
        assert!(h.unwrap() > 0.05, "the carried step is not the shortened last one: {h:?}");
    }

    #[test]
    fn the_step_cap_is_respected() {
        let calls = std::cell::Cell::new(0u32);
        let f = |y: &Vector2<f64>| {
            calls.set(calls.get() + 1);
            oscillator(y)
        };
        let s = Settings { max_step: 0.01, ..settings(1e-3) };
        let end = integrate(f, Vector2::new(1.0, 0.0), None, 1.0, s).unwrap();
        assert!(calls.get() >= 100 * 6, "{} evaluations", calls.get());
        assert!(end.step <= 0.01);
    }

    /// A right-hand side that refuses states past 0.5: the steps shrink towards it and the
    /// integration stops at a valid state just before, with the model's error.
    #[test]
    fn a_refused_state_shrinks_the_step_until_the_floor_then_stops_before_it() {
        let f = |y: &Vector2<f64>| {
            if y[0] > 0.5 {
                Err("past")
            } else {
                Ok((Vector2::new(1.0, 0.0), ()))
            }
        };
        let s = integrate(f, Vector2::zeros(), None, 1.0, settings(1e-6)).unwrap_err();
        assert_eq!(s.error, Halt::Model("past"));
        assert!(s.state[0] <= 0.5 && s.state[0] > 0.5 - 1e-9, "{}", s.state[0]);
        assert!((s.time - s.state[0]).abs() < 1e-12, "{} vs {}", s.time, s.state[0]);
    }

    /// An oscillator of 1e15 rad/s asks for steps below the floor: it ends with a halt at a
    /// valid state, not a hang.
    #[test]
    fn a_hopeless_integration_ends_with_a_halt_not_a_hang() {
        let f = |y: &Vector2<f64>| Ok::<_, ()>((Vector2::new(y[1], -1e30 * y[0]), ()));
        let s = integrate(f, Vector2::new(1.0, 0.0), None, 1.0, settings(1e-6)).unwrap_err();
        assert!(matches!(s.error, Halt::StepTooSmall { .. } | Halt::Budget), "{:?}", s.error);
        assert!(s.state.iter().all(|x| x.is_finite()));
    }

    #[test]
    fn inverse_fifth_root_agrees_with_pow_where_the_rules_use_it() {
        // the error norms the factors 0.2..10 come from, and the first step's range
        for k in -1200..=400 {
            let x = 10f64.powf(k as f64 * 0.01);
            let (w, want) = (inverse_fifth_root(x), x.powf(-0.2));
            assert!(((w - want) / want).abs() < 3e-3, "{x:e}: {w} vs {want}");
        }
    }

    /// A span no budget can cover ends at once with [`Halt::Budget`] (shorter communication
    /// steps would do); a long span from a tiny first step still completes.
    #[test]
    fn a_span_beyond_the_budget_is_refused_at_once_and_a_long_one_completes() {
        let calls = std::cell::Cell::new(0u32);
        let f = |y: &Vector2<f64>| {
            calls.set(calls.get() + 1);
            oscillator(y)
        };
        let s = integrate(f, Vector2::new(1.0, 0.0), None, 1e300, settings(1e-10)).unwrap_err();
        assert_eq!(s.error, Halt::Budget);
        assert!(s.error.retry() && calls.get() < 100, "{} evaluations", calls.get());
        let tiny = Settings { first_step: Some(1e-9), ..settings(1e-8) };
        let end = integrate(oscillator, Vector2::new(1.0, 0.0), None, 100.0, tiny).unwrap();
        assert!((end.state[0] - 100f64.cos()).abs() < 1e-6);
    }

    #[test]
    fn a_carried_step_below_the_floor_is_estimated_afresh() {
        let s = Settings { first_step: Some(1e-300), ..settings(1e-8) };
        let end = integrate(oscillator, Vector2::new(1.0, 0.0), None, 1.0, s).unwrap();
        assert!((end.state[0] - 1f64.cos()).abs() < 1e-7, "{}", end.state[0]);
    }

    #[test]
    fn a_span_shorter_than_the_floor_still_completes() {
        let s = Settings { first_step: Some(1.0), ..settings(1e-6) };
        let end = integrate(oscillator, Vector2::new(1.0, 0.0), None, 1e-300, s).unwrap();
        assert_eq!(end.state[0], 1.0);
    }
}
