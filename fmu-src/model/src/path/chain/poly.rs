//! OpenDRIVE's `<paramPoly3>` and `<poly3>` (ASAM OpenDRIVE 1.8, section 9.5.5 and 9.5.4):
//! cubics u(p), v(p) in the frame of the geometry's pose, cut into pieces, each with its
//! heading as a Taylor series in arc length about the piece's centre. The series come from
//! power-series arithmetic, no quadrature: about a parameter p_c the speed
//! `sigma = |(u', v')|` is the square root of a quartic, its integral the arc length in p,
//! the parameter as a function of arc length w follows from `dp/dw = 1 / sigma(p)` (one exact
//! coefficient per pass), and the heading's rate is `(x y' - y x') / (x^2 + y^2)` of
//! `(x, y) = (u', v')(p(w))`. A piece is short enough when the series' last terms are below
//! rounding over it: then s is the arc length to rounding.

/// Terms of each series.
const ORDER: usize = 20;

type Series = [f64; ORDER];

/// 2^-56, rounding of a unit quantity: a series' last terms over a piece must be below it.
const ROUNDING: f64 = 1.0 / (1u64 << 56) as f64;

/// The series the cubics of one chain may evaluate in all, an arc-length series counting 1
/// and a heading series [`HEADING_COST`] (their cost here): bounds the time a file of cubics
/// takes to read, whatever they hold: a file of 20,000 nearly cusped paramPoly3 (3 MB) is
/// refused at the 981st in 1.3 s here; a road's take some 100 series each.
pub const WORK: usize = 1 << 21;
const HEADING_COST: usize = 16;

/// A cubic curve in a geometry's frame: `u(p) = u[0] + u[1] p + u[2] p^2 + u[3] p^3` along
/// the pose's heading and `v(p)` to its left, for p in [0, `p_end`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cubic {
    pub u: [f64; 4],
    pub v: [f64; 4],
    pub p_end: f64,
    /// a poly3's arc length: `p_end` is then its first guess, found when it is cut
    pub arc: Option<f64>,
}

/// A piece's parameter at its centre, and its arc length before and after it.
type Cut = (f64, f64, f64);

/// A piece of a cubic: its extent in arc length before and after its centre, and its
/// heading (in the frame, the pose's heading not added) as a Taylor series in the arc
/// length w from the centre.
#[derive(Clone, Debug, PartialEq)]
pub struct CurvePiece {
    pub before: f64,
    pub after: f64,
    pub heading: Series,
}

/// Why a cubic has no pieces.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CubicError {
    /// its parameter range is not finite and > 0
    Range,
    /// it stops somewhere (u' = v' = 0): no heading there, or so sharp a turn that no
    /// piece is short enough
    Stops,
    /// the chain's cubics need more than [`WORK`] series to be cut
    TooMuch,
}

fn mul(a: &Series, b: &Series, n: usize) -> Series {
    let mut c = [0.0; ORDER];
    for k in 0..n {
        c[k] = (0..=k).map(|j| a[j] * b[k - j]).sum();
    }
    c
}

/// `1 / sqrt(s)`, from `s r' + r s' / 2 = 0`: `r_k = -(1 / (k s_0)) sum_m (k - m/2) s_m r_(k-m)`.
fn rsqrt(s: &Series, n: usize) -> Series {
    let mut r = [0.0; ORDER];
    r[0] = 1.0 / s[0].sqrt();
    for k in 1..n {
        let sum: f64 = (1..=k).map(|m| (k as f64 - 0.5 * m as f64) * s[m] * r[k - m]).sum();
        r[k] = -sum / (k as f64 * s[0]);
    }
    r
}

fn div(a: &Series, b: &Series, n: usize) -> Series {
    let mut q = [0.0; ORDER];
    for k in 0..n {
        let sum: f64 = (1..=k).map(|j| b[j] * q[k - j]).sum();
        q[k] = (a[k] - sum) / b[0];
    }
    q
}

/// The value of a series at w (Horner).
fn at(a: &Series, w: f64) -> f64 {
    a.iter().rev().fold(0.0, |acc, c| acc * w + c)
}

/// The largest of the last three terms of `a` at |w| = `reach`: what the truncation leaves.
fn tail(a: &Series, reach: f64, valid: usize) -> f64 {
    (valid - 3..valid).map(|k| a[k].abs() * reach.powi(k as i32)).fold(0.0, f64::max)
}

impl Cubic {
    /// `<poly3 a b c d>`: v = a + b u + c u^2 + d u^3 along u, for the `length` of arc (its
    /// end u is found when it is cut, [`Cubic::resolved`]).
    pub fn poly3(a: f64, b: f64, c: f64, d: f64, length: f64) -> Result<Cubic, CubicError> {
        if !(length.is_finite() && length > 0.0) {
            return Err(CubicError::Range);
        }
        Ok(Cubic { u: [0.0, 1.0, 0.0, 0.0], v: [a, b, c, d], p_end: length, arc: Some(length) })
    }

    /// This curve with its parameter range known: a poly3's end u by Newton's method on the
    /// arc length (which grows at speed >= 1 from u = length, beyond the end), at most twelve
    /// steps, each cut charged to `work`.
    pub fn resolved(&self, work: &mut usize) -> Result<Cubic, CubicError> {
        let Some(length) = self.arc else { return Ok(*self) };
        let mut cubic = Cubic { arc: None, ..*self };
        for _ in 0..12 {
            let arc: f64 = cubic.cut(work, false)?.iter().map(|(c, _)| c.1 + c.2).sum();
            let step = (arc - length) / cubic.speed(cubic.p_end);
            cubic.p_end -= step;
            if !cubic.p_end.is_finite() || cubic.p_end <= 0.0 {
                return Err(CubicError::Range);
            }
            if step.abs() <= 1e-15 * length {
                return Ok(cubic);
            }
        }
        Err(CubicError::Stops)
    }

    /// (u', v') at p.
    fn rate(&self, p: f64) -> (f64, f64) {
        let d = |c: &[f64; 4]| (3.0 * c[3] * p + 2.0 * c[2]) * p + c[1];
        (d(&self.u), d(&self.v))
    }

    fn speed(&self, p: f64) -> f64 {
        let (x, y) = self.rate(p);
        x.hypot(y)
    }

    /// The point and heading at p in the frame.
    pub fn point(&self, p: f64) -> (f64, f64, f64) {
        let value = |c: &[f64; 4]| ((c[3] * p + c[2]) * p + c[1]) * p + c[0];
        let (x, y) = self.rate(p);
        (value(&self.u), value(&self.v), y.atan2(x))
    }

    /// (u', v') about p_c as series in δ = p - p_c (quadratics).
    fn rate_series(&self, p_c: f64) -> (Series, Series) {
        let q = |c: &[f64; 4]| {
            let mut s = [0.0; ORDER];
            s[0] = (3.0 * c[3] * p_c + 2.0 * c[2]) * p_c + c[1];
            s[1] = 6.0 * c[3] * p_c + 2.0 * c[2];
            s[2] = 3.0 * c[3];
            s
        };
        (q(&self.u), q(&self.v))
    }

    /// The arc length as a series in δ about p_c.
    fn arc_series(&self, p_c: f64) -> Result<Series, CubicError> {
        let (x, y) = self.rate_series(p_c);
        let mut s2 = mul(&x, &x, 5);
        let y2 = mul(&y, &y, 5);
        (0..5).for_each(|k| s2[k] += y2[k]);
        if !(s2[0] > 0.0 && s2[0].is_finite()) {
            return Err(CubicError::Stops);
        }
        // sigma = s2 / sqrt(s2), then integrated
        let sigma = mul(&s2, &rsqrt(&s2, ORDER), ORDER);
        let mut arc = [0.0; ORDER];
        (1..ORDER).for_each(|k| arc[k] = sigma[k - 1] / k as f64);
        Ok(arc)
    }

    /// The curve's arc length.
    pub fn length(&self) -> Result<f64, CubicError> {
        let mut work = WORK;
        let cubic = self.resolved(&mut work)?;
        Ok(cubic.cut(&mut work, false)?.iter().map(|(c, _)| c.1 + c.2).sum())
    }

    /// The curve in ranges of p, from p = 0 on, each halved until it is short enough: its arc
    /// series' last terms below rounding, a turn of at most 0.2 rad (a clothoid's piece's),
    /// and with `headings` the heading series' last terms below rounding too (the series
    /// kept). Each series is charged to `work`.
    fn cut(
        &self,
        work: &mut usize,
        headings: bool,
    ) -> Result<Vec<(Cut, Option<Series>)>, CubicError> {
        if !(self.p_end.is_finite() && self.p_end > 0.0) {
            return Err(CubicError::Range);
        }
        let mut charge = |cost: usize| {
            *work = work.checked_sub(cost).ok_or(CubicError::TooMuch)?;
            Ok(())
        };
        let (mut ranges, mut cut) = (vec![(0.0, self.p_end)], Vec::new());
        while let Some((a, b)) = ranges.pop() {
            charge(1)?;
            let (p_c, half) = (0.5 * (a + b), 0.5 * (b - a));
            if !(p_c > a && p_c < b) {
                // no shorter range in f64: a cusp
                return Err(CubicError::Stops);
            }
            let arc = self.arc_series(p_c)?;
            let (left, scale) = (tail(&arc, half, ORDER), self.speed(p_c) * half);
            if !(left.is_finite() && scale.is_finite()) {
                return Err(CubicError::Stops);
            }
            let (before, after) = (-at(&arc, -half), at(&arc, half));
            let mut fine = left <= ROUNDING * scale && self.turn(p_c, half) <= 0.2;
            let mut heading = None;
            if fine && headings {
                charge(HEADING_COST)?;
                let series = self.heading_series(p_c)?;
                fine = tail(&series, before.max(after), ORDER) <= ROUNDING;
                heading = Some(series);
            }
            if fine {
                cut.push(((p_c, before, after), heading));
            } else {
                // the left half first: the ranges come out in order of p
                ranges.push((p_c, b));
                ranges.push((a, p_c));
            }
        }
        Ok(cut)
    }

    /// How far the heading turns over p_c ± half, from the curvature's bound at the centre.
    fn turn(&self, p_c: f64, half: f64) -> f64 {
        let (x, y) = self.rate(p_c);
        let d2 = |c: &[f64; 4]| 6.0 * c[3] * p_c + 2.0 * c[2];
        let (xx, yy) = (d2(&self.u), d2(&self.v));
        ((x * yy - y * xx) / (x * x + y * y)).abs() * 2.0 * half
    }

    /// The pieces, in order from p = 0, charged to `work` ([`WORK`] for a whole chain).
    pub fn pieces(&self, work: &mut usize) -> Result<Vec<CurvePiece>, CubicError> {
        let cubic = self.resolved(work)?;
        let cut = cubic.cut(work, true)?;
        let piece = |((_, before, after), heading): (Cut, Option<Series>)| {
            heading.map(|heading| CurvePiece { before, after, heading }).ok_or(CubicError::Stops)
        };
        cut.into_iter().map(piece).collect()
    }

    /// The heading in the frame as a series in arc length about p_c.
    fn heading_series(&self, p_c: f64) -> Result<Series, CubicError> {
        // p(w): coefficient k from 1/sigma(p(w)) to order k - 1
        let mut p = [0.0; ORDER];
        let (x0, y0) = self.rate(p_c);
        if x0.hypot(y0).partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            return Err(CubicError::Stops);
        }
        let along = |p: &Series, n: usize| {
            // (u', v') of p_c + δ(w), δ = p - p_c
            let (x, y) = self.rate_series(p_c);
            let delta = {
                let mut d = *p;
                d[0] = 0.0;
                d
            };
            let d2 = mul(&delta, &delta, n);
            let combine = |s: &Series| -> Series {
                std::array::from_fn(|k| {
                    if k >= n {
                        0.0
                    } else {
                        s[1] * delta[k] + s[2] * d2[k] + if k == 0 { s[0] } else { 0.0 }
                    }
                })
            };
            (combine(&x), combine(&y))
        };
        for k in 1..ORDER {
            let (x, y) = along(&p, k);
            let mut s2 = mul(&x, &x, k);
            let y2 = mul(&y, &y, k);
            (0..k).for_each(|j| s2[j] += y2[j]);
            let inv = rsqrt(&s2, k);
            p[k] = inv[k - 1] / k as f64;
        }
        let (x, y) = along(&p, ORDER);
        let derivative = |s: &Series| -> Series {
            std::array::from_fn(|k| if k + 1 < ORDER { (k + 1) as f64 * s[k + 1] } else { 0.0 })
        };
        let (dx, dy) = (derivative(&x), derivative(&y));
        let (xdy, ydx) = (mul(&x, &dy, ORDER - 1), mul(&y, &dx, ORDER - 1));
        let mut s2 = mul(&x, &x, ORDER);
        let y2 = mul(&y, &y, ORDER);
        (0..ORDER).for_each(|j| s2[j] += y2[j]);
        let cross: Series = std::array::from_fn(|k| xdy[k] - ydx[k]);
        let rate = div(&cross, &s2, ORDER - 1);
        let mut heading = [0.0; ORDER];
        heading[0] = y0.atan2(x0);
        (1..ORDER).for_each(|k| heading[k] = rate[k - 1] / k as f64);
        if heading.iter().all(|b| b.is_finite()) {
            Ok(heading)
        } else {
            Err(CubicError::Stops)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A parabola v = u^2 / 2 has arc length (u sqrt(1 + u^2) + asinh u) / 2 and heading
    /// atan(u): as poly3 and as paramPoly3 of both ranges.
    #[test]
    fn a_parabolas_length_and_heading_match_their_closed_forms() {
        let exact = |u: f64| 0.5 * (u * (1.0 + u * u).sqrt() + u.asinh());
        let u_end = 2.5;
        let cubic =
            Cubic { u: [0.0, 1.0, 0.0, 0.0], v: [0.0, 0.0, 0.5, 0.0], p_end: u_end, arc: None };
        let length = cubic.length().unwrap();
        assert!((length - exact(u_end)).abs() <= 1e-15 * length, "{length} vs {}", exact(u_end));
        let poly3 = Cubic::poly3(0.0, 0.0, 0.5, 0.0, exact(u_end)).unwrap();
        let poly3 = poly3.resolved(&mut WORK.clone()).unwrap();
        assert!((poly3.p_end - u_end).abs() < 1e-14, "{}", poly3.p_end);
        // at each piece's centre the heading series starts at atan(u_c), and its value at
        // the piece's ends is the heading there
        let pieces = cubic.pieces(&mut WORK.clone()).unwrap();
        let mut s = 0.0;
        for piece in &pieces {
            let s_c = s + piece.before;
            let u_at = |arc: f64| {
                // u with exact(u) = arc, by bisection
                let (mut lo, mut hi) = (0.0, u_end * 1.01);
                for _ in 0..200 {
                    let mid = 0.5 * (lo + hi);
                    if exact(mid) < arc {
                        lo = mid
                    } else {
                        hi = mid
                    }
                }
                0.5 * (lo + hi)
            };
            for w in [-piece.before, 0.0, piece.after] {
                let h = at(&piece.heading, w);
                assert!((h - u_at(s_c + w).atan()).abs() < 1e-14, "s {}: {h}", s_c + w);
            }
            s = s_c + piece.after;
        }
        assert!((s - length).abs() < 1e-15 * length);
    }

    #[test]
    fn a_curve_that_stops_or_has_no_range_is_refused() {
        let cusp =
            Cubic { u: [0.0, 0.0, 1.0, 0.0], v: [0.0, 0.0, 0.0, 1.0], p_end: 1.0, arc: None };
        assert_eq!(cusp.pieces(&mut WORK.clone()), Err(CubicError::Stops));
        let none = Cubic { u: [0.0, 1.0, 0.0, 0.0], v: [0.0; 4], p_end: 0.0, arc: None };
        assert_eq!(none.length(), Err(CubicError::Range));
    }
}
