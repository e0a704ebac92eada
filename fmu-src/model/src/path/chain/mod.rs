//! A chain of lines, arcs and clothoids (curvature linear in arc length) from a start pose:
//! the "smooth planar curve" of Section 3, parameterised by arc length s from 0 at the
//! start. Joints are G1 (position and heading continuous) to [`POSITION_TOLERANCE`] and
//! [`HEADING_TOLERANCE`], and the curvature may jump there; a chain of posed segments (an
//! OpenDRIVE plan view) may also jump in position and heading at a joint, up to [`GAP_LIMIT`]
//! and [`KINK_LIMIT`]: there the projection keeps to the side of its guess ([`Break`]).
//!
//! Each segment is cut into pieces short enough that the Taylor series of the unit tangent
//! `t(w) = exp(i theta(w))` about the piece's centre, with `theta' = c + c' w`, converges to
//! rounding in a few terms (`(n + 1) a_{n+1} = i (c a_n + c' a_{n-1})`); the position is its
//! integral. Evaluating a point is then two short polynomials, no trigonometry and no
//! quadrature, and a point's piece is found by bisection over the pieces' starts.
//!
//! Here the pieces and the chain; [`build`]: a chain from its segments, checked;
//! [`evaluate`]: its points, joints and projections.

use std::fmt;

use std::ops::{Add, Mul, Sub};

use super::{wrap_angle, Heading, Projection};
use crate::{Num, Real};

mod build;
mod evaluate;
pub mod poly;

pub use build::ChainError;

/// A query scalar `Self` against a chain of scalars `P`: f64 on f64 (the run), a dual number
/// on an f64 chain (derivatives along the pose), or on a chain of dual numbers (along its
/// sizes too).
pub trait Mixed<P>:
    Real + Add<P, Output = Self> + Sub<P, Output = Self> + Mul<P, Output = Self> + From<P>
{
}

impl<P, Q> Mixed<P> for Q where
    Q: Real + Add<P, Output = Q> + Sub<P, Output = Q> + Mul<P, Output = Q> + From<P>
{
}

/// Position (1e-9 m) and heading (1e-9 rad) continuity below which a joint is continuous
/// (the rounding of the files' coordinates); beyond, it is a [`Discontinuity`].
pub const POSITION_TOLERANCE: f64 = 1e-9;
pub const HEADING_TOLERANCE: f64 = 1e-9;

/// The largest gap (0.01 m) and kink (0.01 rad) a joint of posed segments may have: the
/// bounds of ASAM's OpenDRIVE checker for a plan view's geometries.
pub const GAP_LIMIT: f64 = 0.01;
pub const KINK_LIMIT: f64 = 0.01;

/// A joint of posed segments that is not continuous: where, and by how much the segment
/// `segment` (from 0) starts off the end of the one before.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Discontinuity {
    pub segment: usize,
    /// the joint's arc length
    pub s: f64,
    /// the distance [m] and the heading difference [rad], wrapped to (-pi, pi]
    pub gap: f64,
    pub kink: f64,
}

/// A [`Discontinuity`] as the projection sees it: the end of the segment before and the
/// start of the one after, from which each side continues along its tangent, so that a
/// projection whose guess lies on one side finds its foot on that side's geometry.
#[derive(Clone, Debug, PartialEq)]
struct Break<P> {
    s: f64,
    before: Point<P>,
    after: Point<P>,
}

/// The most pieces a chain may have (each turns at most 0.2 rad): a chain that needs more
/// is refused rather than allocated.
pub const MAX_PIECES: usize = 1 << 20;

/// A piece's half length h keeps |c| h and |c'|^(1/2) h at most this: its Taylor series
/// then reaches rounding in about eight terms.
const REACH: f64 = 0.1;

/// Terms of a piece's Taylor series, at most.
const TERMS: usize = 24;

/// A pose in the plane: position [m] and heading [rad].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Pose<T = f64> {
    pub x: T,
    pub y: T,
    pub heading: T,
}

/// One segment: its length and the curvature at its start and end (equal for an arc,
/// both 0 for a line; positive for a left turn), linear in between.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment<T = f64> {
    pub length: T,
    pub curvature_start: T,
    pub curvature_end: T,
}

impl Segment {
    pub const fn line(length: f64) -> Self {
        Segment { length, curvature_start: 0.0, curvature_end: 0.0 }
    }
    pub const fn arc(length: f64, curvature: f64) -> Self {
        Segment { length, curvature_start: curvature, curvature_end: curvature }
    }
    pub const fn clothoid(length: f64, curvature_start: f64, curvature_end: f64) -> Self {
        Segment { length, curvature_start, curvature_end }
    }

    /// The heading change over the segment.
    pub fn turn(&self) -> f64 {
        0.5 * (self.curvature_start + self.curvature_end) * self.length
    }
}

impl<T: Real> Segment<T> {
    /// A line, an arc and a clothoid of scalars `T`.
    pub fn line_of(length: T) -> Self {
        Segment { length, curvature_start: T::from(0.0), curvature_end: T::from(0.0) }
    }
    pub fn arc_of(length: T, curvature: T) -> Self {
        Segment { length, curvature_start: curvature, curvature_end: curvature }
    }
    pub fn clothoid_of(length: T, curvature_start: T, curvature_end: T) -> Self {
        Segment { length, curvature_start, curvature_end }
    }

    fn values(&self) -> Segment {
        Segment {
            length: self.length.re(),
            curvature_start: self.curvature_start.re(),
            curvature_end: self.curvature_end.re(),
        }
    }
}

/// A leg of a chain: a segment of linear curvature, or a cubic (OpenDRIVE's paramPoly3 and
/// poly3) in the frame of its pose, which is then the frame's, not the curve's start.
#[derive(Clone, Debug, PartialEq)]
pub enum Geometry<P = f64> {
    Segment(Segment<P>),
    Cubic(poly::Cubic),
}

impl<P: Real> Geometry<P> {
    /// Where the leg posed at `pose` starts: a cubic at its curve's start, in the heading of
    /// its derivative there.
    pub fn start(&self, pose: &Pose<P>) -> Pose<P> {
        match self {
            Geometry::Segment(_) => *pose,
            Geometry::Cubic(c) => {
                let (sin, cos) = pose.heading.sin_cos();
                let (u, v) = (c.u[0], c.v[0]);
                Pose {
                    x: cos * u - sin * v + pose.x,
                    y: sin * u + cos * v + pose.y,
                    heading: pose.heading + c.v[1].atan2(c.u[1]),
                }
            }
        }
    }
}

/// A point of the chain: position, heading and unit tangent, curvature and its rate dc/ds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Point<T = f64> {
    pub x: T,
    pub y: T,
    /// the heading, exact (the segments' quadratic in s, not an angle of the tangent)
    pub heading: T,
    pub tangent: (T, T),
    pub curvature: T,
    pub curvature_rate: T,
    /// the rate's own rate (0 but on a cubic), for the derivatives of the projection
    pub curvature_jerk: T,
}

#[inline(always)]
fn mul<T: Real>(a: [T; 2], b: [T; 2]) -> [T; 2] {
    [a[0] * b[0] - a[1] * b[1], a[0] * b[1] + a[1] * b[0]]
}

/// A piece of one segment, expanded about its centre; its Taylor coefficients are rows of
/// the chain's one table: `[t_re, t_im, d_re, d_im]`, the unit tangent's `a_n` and the
/// position's offset from the centre divided by w, `a_n / (n + 1)`.
#[derive(Clone, Debug, PartialEq)]
struct Piece<T = f64> {
    /// arc length at the piece's centre
    centre: T,
    /// position and heading at the centre
    at: [T; 2],
    heading: T,
    curvature: T,
    curvature_rate: T,
    /// its rows of the coefficient table
    first: u32,
    count: u32,
    /// a cubic's piece: its heading's Taylor coefficients in w (a clothoid's heading is the
    /// quadratic of `heading`, `curvature` and `curvature_rate`)
    shape: Option<Box<[T]>>,
}

impl<P: Real> Piece<P> {
    /// The piece about arc length `centre` with `heading` there and the heading's rate
    /// `theta'(w) = sum_j rates[j] w^j` (a clothoid's: its curvature and rate there), its
    /// tangent's coefficients `(n + 1) a_(n+1) = i sum_j rates[j] a_(n-j)` appended to
    /// `table` up to the last term above rounding (2^-56 of the unit tangent) over `half`:
    /// the series runs until two consecutive terms are below it, then those are dropped (the
    /// count decided on the values).
    fn new(centre: P, half: P, heading: P, rates: &[P], table: &mut Vec<[P; 4]>) -> Piece<P> {
        const ROUNDING: f64 = 1.0 / (1u64 << 56) as f64;
        let (sin, cos) = heading.sin_cos();
        let first = table.len();
        let zero = P::from(0.0);
        let mut terms: Vec<[P; 2]> = vec![[cos, sin]];
        let (mut small, mut scale, mut n) = (0, 1.0, 0);
        loop {
            let an = terms[n];
            let k = 1.0 / (n as f64 + 1.0);
            table.push([an[0], an[1], an[0] * k, an[1] * k]);
            if n + 1 == TERMS || small == 2 {
                break;
            }
            let earlier = |j: usize| if j <= n { terms[n - j] } else { [zero, zero] };
            let mut sum = [rates[0] * an[0], rates[0] * an[1]];
            for (j, &r) in rates.iter().enumerate().skip(1) {
                let a = earlier(j);
                sum = [sum[0] + r * a[0], sum[1] + r * a[1]];
            }
            let next = mul([zero, P::from(k)], sum);
            terms.push(next);
            scale *= half.re();
            let size = (next[0].re().abs() + next[1].re().abs()) * scale;
            small = if size < ROUNDING { small + 1 } else { 0 };
            n += 1;
        }
        table.truncate(table.len() - small);
        let count = (table.len() - first) as u32;
        let rate = |j: usize| rates.get(j).copied().unwrap_or(zero);
        Piece {
            centre,
            at: [zero, zero],
            heading,
            curvature: rate(0),
            curvature_rate: rate(1),
            first: first as u32,
            count,
            shape: None,
        }
    }

    /// The heading, curvature, its rate and the rate's rate at w: a clothoid's quadratic, or
    /// a cubic's series with its first three derivatives (Horner).
    #[inline(always)]
    fn heading_at<T: Mixed<P>>(&self, w: T) -> [T; 4] {
        let Some(shape) = &self.shape else {
            return [
                (w * (self.curvature_rate * 0.5) + self.curvature) * w + self.heading,
                w * self.curvature_rate + self.curvature,
                T::from(self.curvature_rate),
                T::from(0.0),
            ];
        };
        // d[k] accumulates the k-th derivative divided by k!
        let mut d = [T::from(0.0); 4];
        for &b in shape.iter().rev() {
            for k in (1..4).rev() {
                d[k] = d[k] * w + d[k - 1];
            }
            d[0] = d[0] * w + b;
        }
        [d[0], d[1], d[2] * 2.0, d[3] * 6.0]
    }

    /// The point `w` from the centre: both series at once, each split into its even and
    /// odd terms, `p(w) = E(w^2) + w O(w^2)`, two Horner chains of half the length.
    #[inline(always)]
    fn point<T: Mixed<P>>(&self, table: &[[P; 4]], w: T) -> Point<T> {
        let rows = &table[self.first as usize..(self.first + self.count) as usize];
        let w2 = w * w;
        let (mut even, mut odd) = ([T::from(0.0); 4], [T::from(0.0); 4]);
        let pairs = rows.chunks_exact(2);
        // an odd count leaves the highest term, an even power, to start E with
        if let [last] = pairs.remainder() {
            even = last.map(T::from);
        }
        for pair in pairs.rev() {
            for i in 0..4 {
                even[i] = even[i] * w2 + pair[0][i];
                odd[i] = odd[i] * w2 + pair[1][i];
            }
        }
        let acc: [T; 4] = std::array::from_fn(|i| even[i] + w * odd[i]);
        let [heading, curvature, curvature_rate, curvature_jerk] = self.heading_at(w);
        Point {
            x: w * acc[2] + self.at[0],
            y: w * acc[3] + self.at[1],
            heading,
            tangent: (acc[0], acc[1]),
            curvature,
            curvature_rate,
            curvature_jerk,
        }
    }
}

/// A chain of segments, ready to evaluate and project on.
#[derive(Clone, Debug, PartialEq)]
pub struct Chain<P = f64> {
    start: Pose<P>,
    start_tangent: (P, P),
    end: Point<P>,
    length: P,
    closed: bool,
    /// arc length at each joint between segments (not 0 nor the end)
    joints: Vec<f64>,
    /// the joints that are not continuous, in order of s
    discontinuities: Vec<Discontinuity>,
    breaks: Vec<Break<P>>,
    /// arc length at each piece's start
    starts: Vec<f64>,
    /// the piece at each of `cells` equal steps of arc length from 0: where a lookup's
    /// search begins, and the next cell's where it ends
    grid: Vec<u32>,
    /// cells per metre
    cells_per_metre: f64,
    pieces: Vec<Piece<P>>,
    /// the pieces' Taylor coefficients
    table: Vec<[P; 4]>,
}
