//! The built-in paths beyond the circle and the line, sized by the least radius R of their
//! curves and the length L of their straights; each curve is a clothoid-arc-clothoid (or
//! clothoid pair), so the curvature is continuous everywhere (G2) and at most 1/R.

use std::f64::consts::{FRAC_PI_4, FRAC_PI_6, PI};

use super::chain::{Chain, ChainError, Pose, Segment};
use crate::Real;

/// A lane change: a straight of length L along +x from the origin, an S of four clothoids
/// (0 to 1/R, back to 0, to -1/R, back to 0) with a straight between the pairs when the
/// offset needs more than 30 degrees of heading, and a straight of length L, ending
/// `width` to the left (right if negative). The S's heading peaks at 30 degrees at most.
/// In dual numbers the clothoids' length found by bisection carries the derivative of the
/// equation it solves (the implicit function theorem, one Newton step on the derivative).
pub fn lane_change<T: Real>(radius: T, width: T, length: T) -> Result<Chain<T>, ChainError> {
    let sign = width.re().signum();
    let k = T::from(sign) / radius;
    let pair = |lc: T, k: T| {
        let zero = T::from(0.0);
        let segs = [Segment::clothoid_of(lc, zero, k), Segment::clothoid_of(lc, k, zero)];
        Chain::new(Pose::default(), &segs).map(|c| c.point_of(c.length_of()).y)
    };
    // the pair's clothoids turn k lc / 2 each: a peak heading of 30 degrees at lc = R pi / 6
    let most = radius * FRAC_PI_6;
    let offset_at_most = pair(most, k)? * 2.0;
    let (lc, middle) = if width.re().abs() >= offset_at_most.re().abs() {
        (most, (width - offset_at_most) / FRAC_PI_6.sin() * sign)
    } else {
        // the pair's offset grows with lc: bisect for the half offset
        let (kr, w) = (k.re(), width.re());
        let (mut lo, mut hi) = (0.0, most.re());
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if (2.0 * pair(T::from(mid), T::from(kr))?.re()).abs() < w.abs() {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let lc = 0.5 * (lo + hi);
        // 2 pair(lc, k) = width: d lc = (d width - 2 d_k pair dk) / (2 d_lc pair), the
        // value kept as bisected
        let slope = pair(T::from(lc).seeded(), T::from(kr))?.tangent();
        let moved = (width - pair(T::from(lc), k)? * 2.0) / (2.0 * slope);
        (moved.with_value(lc), T::from(0.0))
    };
    let zero = T::from(0.0);
    let mut segs = vec![
        Segment::line_of(length),
        Segment::clothoid_of(lc, zero, k),
        Segment::clothoid_of(lc, k, zero),
    ];
    if middle.re() > 0.0 {
        segs.push(Segment::line_of(middle));
    }
    segs.extend([Segment::clothoid_of(lc, zero, -k), Segment::clothoid_of(lc, -k, zero)]);
    segs.push(Segment::line_of(length));
    Chain::new(Pose::default(), &segs)
}

/// A figure-eight through the origin, closed: from the crossing at 45 degrees, a loop to
/// the left above (a straight, a clothoid to 1/R turning half a radian, an arc, a clothoid
/// back to 0) and the mirror loop to the right below. The straights make each loop close
/// on the crossing (the first half-loop's x displacement vanishes).
pub fn figure_eight<T: Real>(radius: T) -> Result<Chain<T>, ChainError> {
    let (zero, k) = (T::from(0.0), T::from(1.0) / radius);
    let lc = radius;
    let la = radius * (1.5 * PI - 1.0);
    let start = Pose { x: zero, y: zero, heading: T::from(FRAC_PI_4) };
    let first = [Segment::clothoid_of(lc, zero, k), Segment::arc_of(la * 0.5, k)];
    let half = Chain::new(start, &first)?;
    let a = half.point_of(half.length_of()).x * -std::f64::consts::SQRT_2;
    let segs = [
        Segment::line_of(a),
        Segment::clothoid_of(lc, zero, k),
        Segment::arc_of(la, k),
        Segment::clothoid_of(lc, k, zero),
        Segment::line_of(a * 2.0),
        Segment::clothoid_of(lc, zero, -k),
        Segment::arc_of(la, -k),
        Segment::clothoid_of(lc, -k, zero),
        Segment::line_of(a),
    ];
    Chain::new(start, &segs)
}

/// A rounded rectangle, counter-clockwise and closed, from the middle of its lower side at
/// the origin heading +x: straights of L (lower, upper) and L / 2 (sides), each corner a
/// clothoid to 1/R, an arc and a clothoid back (pi / 8, pi / 4 and pi / 8 of turn).
pub fn rounded_rectangle<T: Real>(radius: T, length: T) -> Result<Chain<T>, ChainError> {
    let (zero, k) = (T::from(0.0), T::from(1.0) / radius);
    let lc = radius * FRAC_PI_4;
    let corner = [
        Segment::clothoid_of(lc, zero, k),
        Segment::arc_of(radius * FRAC_PI_4, k),
        Segment::clothoid_of(lc, k, zero),
    ];
    let mut segs = vec![Segment::line_of(length * 0.5)];
    for side in [length * 0.5, length, length * 0.5, length * 0.5] {
        segs.extend(corner);
        segs.push(Segment::line_of(side));
    }
    Chain::new(Pose::default(), &segs)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::path::chain::Point;

    #[test]
    fn the_lane_change_ends_the_lane_width_to_the_left_heading_as_it_started() {
        for width in [0.5, 3.5, 20.0, -3.5] {
            let chain = lane_change(2.0, width, 10.0).unwrap();
            let end = chain.point(chain.length());
            assert!((end.y - width).abs() < 1e-12, "{width}: {end:?}");
            assert!(end.tangent.1.abs() < 1e-14 && !chain.is_closed());
        }
    }

    /// Built in dual numbers seeded along one size, each shape's point at arc lengths along
    /// it moves as the central difference of the f64 shapes says (the lane change also where
    /// its clothoids' length is bisected), and its value is the f64 one.
    #[test]
    fn the_shapes_in_dual_numbers_carry_the_derivatives_along_their_sizes() {
        use crate::Dual;
        let sizes = [(2.0, 3.5, 10.0), (2.0, 0.3, 10.0), (1.5, -2.0, 6.0)];
        let build = |kind: usize, (r, w, l): (Dual, Dual, Dual)| match kind {
            0 => lane_change(r, w, l),
            1 => figure_eight(r),
            _ => rounded_rectangle(r, l),
        };
        for kind in 0..3 {
            for (r, w, l) in sizes {
                for k in 0..3 {
                    let seed = |x: f64, i: usize| Dual::new(x, if i == k { 1.0 } else { 0.0 });
                    let dual = build(kind, (seed(r, 0), seed(w, 1), seed(l, 2))).unwrap();
                    let at = |h: f64| {
                        let mut p = [r, w, l];
                        p[k] += h;
                        build(kind, (p[0].into(), p[1].into(), p[2].into())).unwrap()
                    };
                    let (plus, minus, base) = (at(1e-6), at(-1e-6), at(0.0));
                    for s in [0.5, 11.0, 13.0, 16.0] {
                        let p = dual.point_of(Dual::from(s));
                        let f = base.point_of(Dual::from(s));
                        assert_eq!((p.x.re, p.y.re), (f.x.re, f.y.re));
                        let fd = |g: fn(&Point<Dual>) -> f64| {
                            (g(&plus.point_of(Dual::from(s))) - g(&minus.point_of(Dual::from(s))))
                                / 2e-6
                        };
                        let (dx, dy) = (fd(|p| p.x.re), fd(|p| p.y.re));
                        let close = |a: f64, b: f64| (a - b).abs() <= 1e-7 * (1.0 + b.abs());
                        assert!(
                            close(p.x.du, dx) && close(p.y.du, dy),
                            "{kind} {k} {s}: {p:?} {dx} {dy}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn the_figure_eight_and_the_rectangle_are_closed() {
        let eight = figure_eight(2.0).unwrap();
        assert!(eight.is_closed(), "{:?}", eight.point(eight.length()));
        // the crossing: the middle of the fifth segment is the origin again
        let j = eight.joints();
        let mid = eight.point(0.5 * (j[3] + j[4]));
        assert!(mid.x.abs() < 1e-12 && mid.y.abs() < 1e-12, "{mid:?}");
        assert!(rounded_rectangle(2.0, 10.0).unwrap().is_closed());
    }
}
