//! The built-in paths beyond the circle and the line, sized by the least radius R of their
//! curves and the length L of their straights; each curve is a clothoid-arc-clothoid (or
//! clothoid pair), so the curvature is continuous everywhere (G2) and at most 1/R.

use std::f64::consts::{FRAC_PI_4, FRAC_PI_6, PI};

use super::chain::{Chain, ChainError, Pose, Segment};

/// A lane change: a straight of length L along +x from the origin, an S of four clothoids
/// (0 to 1/R, back to 0, to -1/R, back to 0) with a straight between the pairs when the
/// offset needs more than 30 degrees of heading, and a straight of length L, ending
/// `width` to the left (right if negative). The S's heading peaks at 30 degrees at most.
pub fn lane_change(radius: f64, width: f64, length: f64) -> Result<Chain, ChainError> {
    let k = width.signum() / radius;
    let pair = |lc: f64| {
        let segs = [Segment::clothoid(lc, 0.0, k), Segment::clothoid(lc, k, 0.0)];
        Chain::new(Pose::default(), &segs).map(|c| c.point(c.length()).y)
    };
    // the pair's clothoids turn k lc / 2 each: a peak heading of 30 degrees at lc = R pi / 6
    let most = radius * FRAC_PI_6;
    let offset_at_most = 2.0 * pair(most)?;
    let (lc, middle) = if width.abs() >= offset_at_most.abs() {
        (most, (width - offset_at_most) / FRAC_PI_6.sin() * width.signum())
    } else {
        // the pair's offset grows with lc: bisect for the half offset
        let (mut lo, mut hi) = (0.0, most);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if (2.0 * pair(mid)?).abs() < width.abs() {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        (0.5 * (lo + hi), 0.0)
    };
    let mut segs =
        vec![Segment::line(length), Segment::clothoid(lc, 0.0, k), Segment::clothoid(lc, k, 0.0)];
    if middle > 0.0 {
        segs.push(Segment::line(middle));
    }
    segs.extend([Segment::clothoid(lc, 0.0, -k), Segment::clothoid(lc, -k, 0.0)]);
    segs.push(Segment::line(length));
    Chain::new(Pose::default(), &segs)
}

/// A figure-eight through the origin, closed: from the crossing at 45 degrees, a loop to
/// the left above (a straight, a clothoid to 1/R turning half a radian, an arc, a clothoid
/// back to 0) and the mirror loop to the right below. The straights make each loop close
/// on the crossing (the first half-loop's x displacement vanishes).
pub fn figure_eight(radius: f64) -> Result<Chain, ChainError> {
    let k = 1.0 / radius;
    let lc = radius;
    let la = radius * (1.5 * PI - 1.0);
    let start = Pose { x: 0.0, y: 0.0, heading: FRAC_PI_4 };
    let half = Chain::new(start, &[Segment::clothoid(lc, 0.0, k), Segment::arc(0.5 * la, k)])?;
    let a = -std::f64::consts::SQRT_2 * half.point(half.length()).x;
    let segs = [
        Segment::line(a),
        Segment::clothoid(lc, 0.0, k),
        Segment::arc(la, k),
        Segment::clothoid(lc, k, 0.0),
        Segment::line(2.0 * a),
        Segment::clothoid(lc, 0.0, -k),
        Segment::arc(la, -k),
        Segment::clothoid(lc, -k, 0.0),
        Segment::line(a),
    ];
    Chain::new(start, &segs)
}

/// A rounded rectangle, counter-clockwise and closed, from the middle of its lower side at
/// the origin heading +x: straights of L (lower, upper) and L / 2 (sides), each corner a
/// clothoid to 1/R, an arc and a clothoid back (pi / 8, pi / 4 and pi / 8 of turn).
pub fn rounded_rectangle(radius: f64, length: f64) -> Result<Chain, ChainError> {
    let k = 1.0 / radius;
    let lc = radius * FRAC_PI_4;
    let corner = [
        Segment::clothoid(lc, 0.0, k),
        Segment::arc(radius * FRAC_PI_4, k),
        Segment::clothoid(lc, k, 0.0),
    ];
    let mut segs = vec![Segment::line(0.5 * length)];
    for side in [0.5 * length, length, 0.5 * length, 0.5 * length] {
        segs.extend(corner);
        segs.push(Segment::line(side));
    }
    Chain::new(Pose::default(), &segs)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_lane_change_ends_the_lane_width_to_the_left_heading_as_it_started() {
        for width in [0.5, 3.5, 20.0, -3.5] {
            let chain = lane_change(2.0, width, 10.0).unwrap();
            let end = chain.point(chain.length());
            assert!((end.y - width).abs() < 1e-12, "{width}: {end:?}");
            assert!(end.tangent.1.abs() < 1e-14 && !chain.is_closed());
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
