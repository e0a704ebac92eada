//! A chain of lines, arcs and clothoids (curvature linear in arc length) from a start pose:
//! the "smooth planar curve" of Section 3, parameterised by arc length s from 0 at the
//! start. Joints are G1 (position and heading continuous); the curvature may jump there.
//!
//! Each segment is cut into pieces short enough that the Taylor series of the unit tangent
//! `t(w) = exp(i theta(w))` about the piece's centre, with `theta' = c + c' w`, converges to
//! rounding in a few terms (`(n + 1) a_{n+1} = i (c a_n + c' a_{n-1})`); the position is its
//! integral. Evaluating a point is then two short polynomials, no trigonometry and no
//! quadrature, and a point's piece is found by bisection over the pieces' starts.

use std::fmt;

use std::ops::{Add, Mul, Sub};

use super::{wrap_angle, Heading, Projection};
use crate::{Num, Real};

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

/// Position (1e-9 m) and heading (1e-9 rad) continuity demanded at a joint.
pub const POSITION_TOLERANCE: f64 = 1e-9;
pub const HEADING_TOLERANCE: f64 = 1e-9;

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

/// Why a chain cannot be built. `segment` counts from 0.
#[derive(Clone, Debug, PartialEq)]
pub enum ChainError {
    /// no segment at all
    Empty,
    /// a length that is not finite and > 0
    Length { segment: usize, length: f64 },
    /// a curvature that is not finite
    Curvature { segment: usize, curvature: f64 },
    /// a start pose that is not finite
    Start { segment: usize },
    /// the segment does not start where the previous one ends
    Gap { segment: usize, distance: f64 },
    /// the segment does not start in the previous one's end heading
    Kink { segment: usize, angle: f64 },
    /// the chain turns so much that it needs more than [`MAX_PIECES`] pieces
    TooLong { pieces: usize },
    /// the segment is shorter than the rounding of the arc length where it starts
    Unresolved { segment: usize, length: f64, at: f64 },
}

impl fmt::Display for ChainError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            ChainError::Empty => write!(f, "the path has no segment"),
            ChainError::Length { segment, length } => {
                write!(f, "segment {segment}: length {} must be finite and > 0", Num(length))
            }
            ChainError::Curvature { segment, curvature } => {
                write!(f, "segment {segment}: curvature {} must be finite", Num(curvature))
            }
            ChainError::Start { segment } => {
                write!(f, "segment {segment}: its start pose must be finite")
            }
            ChainError::Gap { segment, distance } => write!(
                f,
                "segment {segment} starts {distance:.3e} m from where segment {} ends: more \
                 than the {} m a joint may leave",
                segment - 1,
                Num(POSITION_TOLERANCE)
            ),
            ChainError::Kink { segment, angle } => write!(
                f,
                "segment {segment} starts {angle:.3e} rad off the heading segment {} ends \
                 in: more than the {} rad a joint may turn",
                segment - 1,
                Num(HEADING_TOLERANCE)
            ),
            ChainError::Unresolved { segment, length, at } => write!(
                f,
                "segment {segment}: length {} is below the rounding of the arc length {} where \
                 it starts",
                Num(length),
                Num(at)
            ),
            ChainError::TooLong { pieces } => write!(
                f,
                "the path turns too often: it needs {pieces} pieces of about a radian each, \
                 at most {MAX_PIECES}"
            ),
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
}

impl<P: Real> Piece<P> {
    /// The piece about arc length `centre` (heading, curvature and rate there), its
    /// coefficients appended to `table` up to the last term above rounding (2^-56 of the
    /// unit tangent) over the half length: the series runs until two consecutive terms are
    /// below it, then those are dropped (the count decided on the values).
    fn new(
        centre: P,
        half: P,
        heading: P,
        curvature: P,
        rate: P,
        table: &mut Vec<[P; 4]>,
    ) -> Piece<P> {
        const ROUNDING: f64 = 1.0 / (1u64 << 56) as f64;
        let (sin, cos) = heading.sin_cos();
        let first = table.len();
        let zero = P::from(0.0);
        let (mut an, mut before) = ([cos, sin], [zero, zero]);
        let (mut small, mut scale, mut n) = (0, 1.0, 0);
        loop {
            let k = 1.0 / (n as f64 + 1.0);
            table.push([an[0], an[1], an[0] * k, an[1] * k]);
            if n + 1 == TERMS || small == 2 {
                break;
            }
            let sum = [curvature * an[0] + rate * before[0], curvature * an[1] + rate * before[1]];
            let next = mul([zero, P::from(k)], sum);
            (before, an) = (an, next);
            scale *= half.re();
            let size = (next[0].re().abs() + next[1].re().abs()) * scale;
            small = if size < ROUNDING { small + 1 } else { 0 };
            n += 1;
        }
        table.truncate(table.len() - small);
        let count = (table.len() - first) as u32;
        Piece {
            centre,
            at: [zero, zero],
            heading,
            curvature,
            curvature_rate: rate,
            first: first as u32,
            count,
        }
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
        Point {
            x: w * acc[2] + self.at[0],
            y: w * acc[3] + self.at[1],
            heading: (w * (self.curvature_rate * 0.5) + self.curvature) * w + self.heading,
            tangent: (acc[0], acc[1]),
            curvature: w * self.curvature_rate + self.curvature,
            curvature_rate: T::from(self.curvature_rate),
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

impl<P: Real> Chain<P> {
    /// The chain of `segments` from `start`, each joint continuous by construction.
    pub fn new(start: Pose<P>, segments: &[Segment<P>]) -> Result<Chain<P>, ChainError> {
        let legs: Vec<(Option<Pose<P>>, Segment<P>)> =
            segments.iter().map(|s| (None, *s)).collect();
        Self::build(start, &legs)
    }

    /// The chain of segments that each carry their own start pose (as OpenDRIVE's
    /// `<geometry>` does): each must start where the previous one ends, to
    /// [`POSITION_TOLERANCE`] and [`HEADING_TOLERANCE`].
    pub fn from_poses(legs: &[(Pose<P>, Segment<P>)]) -> Result<Chain<P>, ChainError> {
        let first = legs.first().ok_or(ChainError::Empty)?.0;
        let legs: Vec<(Option<Pose<P>>, Segment<P>)> =
            legs.iter().map(|(p, s)| (Some(*p), *s)).collect();
        Self::build(first, &legs)
    }

    /// Every check looks at the values; the arithmetic is in `P`.
    fn build(
        start: Pose<P>,
        legs: &[(Option<Pose<P>>, Segment<P>)],
    ) -> Result<Chain<P>, ChainError> {
        if legs.is_empty() {
            return Err(ChainError::Empty);
        }
        let values = |p: &Pose<P>| Pose { x: p.x.re(), y: p.y.re(), heading: p.heading.re() };
        let mut pieces_needed = 0usize;
        for (k, (pose, seg)) in legs.iter().enumerate() {
            let (pose, seg) = (pose.as_ref().map(values), seg.values());
            if !(seg.length.is_finite() && seg.length > 0.0) {
                return Err(ChainError::Length { segment: k, length: seg.length });
            }
            for curvature in [seg.curvature_start, seg.curvature_end] {
                if !curvature.is_finite() {
                    return Err(ChainError::Curvature { segment: k, curvature });
                }
            }
            let p = pose.unwrap_or(values(&start));
            if !(p.x.is_finite() && p.y.is_finite() && p.heading.is_finite()) {
                return Err(ChainError::Start { segment: k });
            }
            pieces_needed = pieces_needed.saturating_add(Self::pieces_of(&seg));
        }
        if pieces_needed > MAX_PIECES {
            return Err(ChainError::TooLong { pieces: pieces_needed });
        }
        let mut pieces = Vec::with_capacity(pieces_needed);
        let mut starts = Vec::with_capacity(pieces_needed);
        let mut table = Vec::new();
        let mut joints = Vec::with_capacity(legs.len());
        let zero = P::from(0.0);
        let (mut at, mut heading, mut s) = ([start.x, start.y], start.heading, zero);
        let mut end = None;
        for (k, (pose, seg)) in legs.iter().enumerate() {
            if let (Some(p), true) = (pose, k > 0) {
                let distance = (p.x.re() - at[0].re()).hypot(p.y.re() - at[1].re());
                if distance.is_nan() || distance > POSITION_TOLERANCE {
                    return Err(ChainError::Gap { segment: k, distance });
                }
                let angle = wrap_angle(p.heading.re() - heading.re());
                if angle.is_nan() || angle.abs() > HEADING_TOLERANCE {
                    return Err(ChainError::Kink { segment: k, angle });
                }
                (at, heading) = ([p.x, p.y], p.heading);
            }
            if k > 0 {
                joints.push(s.re());
            }
            // the segment must end past its start in f64, or its joints would coincide
            let past = s.re() + seg.length.re();
            if !past.is_finite() || past - s.re() < 0.5 * seg.length.re() {
                let (length, at) = (seg.length.re(), s.re());
                return Err(ChainError::Unresolved { segment: k, length, at });
            }
            let n = Self::pieces_of(&seg.values());
            let half = seg.length * 0.5 / n as f64;
            let rate = (seg.curvature_end - seg.curvature_start) / seg.length;
            for j in 0..n {
                // the centre's offset into the segment, its heading and curvature exactly
                let u = half * (2 * j + 1) as f64;
                let centre_heading = heading + seg.curvature_start * u + rate * 0.5 * u * u;
                let curvature = seg.curvature_start + rate * u;
                let start = s + half * (2.0 * j as f64);
                let mut piece =
                    Piece::new(start + half, half, centre_heading, curvature, rate, &mut table);
                // the centre is the start plus the offset from -half to 0
                let back = piece.point(&table, -half);
                piece.at = [at[0] - back.x, at[1] - back.y];
                let ahead = piece.point(&table, half);
                at = [ahead.x, ahead.y];
                end = Some(ahead);
                starts.push(start.re());
                pieces.push(piece);
            }
            heading += seg.curvature_start * seg.length + rate * 0.5 * seg.length * seg.length;
            s += seg.length;
        }
        let mut end = end.ok_or(ChainError::Empty)?;
        let (hs, hc) = heading.sin_cos();
        (end.tangent, end.heading) = ((hc, hs), heading);
        let first = &legs[0].1;
        let closed = (end.x.re() - start.x.re()).hypot(end.y.re() - start.y.re())
            <= POSITION_TOLERANCE
            && wrap_angle(heading.re() - start.heading.re()).abs() <= HEADING_TOLERANCE
            && (end.curvature.re() - first.curvature_start.re()).abs() <= 1e-9;
        let (ss, sc) = start.heading.sin_cos();
        let start_tangent = (sc, ss);
        // two cells per piece: most lookups then compare one or two starts
        let cells = 2 * pieces.len();
        let cells_per_metre = cells as f64 / s.re();
        let grid = (0..=cells)
            .map(|k| {
                (starts.partition_point(|&a| a <= k as f64 / cells_per_metre).max(1) - 1) as u32
            })
            .collect();
        Ok(Chain {
            start,
            start_tangent,
            end,
            length: s,
            closed,
            joints,
            starts,
            grid,
            cells_per_metre,
            pieces,
            table,
        })
    }

    /// Pieces for a segment: the half length h keeps |c| h and |c'|^(1/2) h at most [`REACH`].
    fn pieces_of(seg: &Segment) -> usize {
        let c = seg.curvature_start.abs().max(seg.curvature_end.abs());
        let rate = (seg.curvature_end - seg.curvature_start).abs() / seg.length;
        let n = (c * seg.length).max(seg.length * rate.sqrt()) / (2.0 * REACH);
        let n = n.ceil();
        if n.is_finite() && n >= 1.0 {
            n.min(MAX_PIECES as f64 + 1.0) as usize
        } else if n.is_finite() {
            1
        } else {
            MAX_PIECES + 1
        }
    }
}

impl Chain {
    pub fn length(&self) -> f64 {
        self.length
    }

    /// Whether the end pose and curvature equal the start's: s then wraps.
    pub fn is_closed(&self) -> bool {
        self.closed
    }

    pub fn start(&self) -> Pose {
        self.start
    }

    pub fn start_tangent(&self) -> (f64, f64) {
        self.start_tangent
    }

    /// The arc lengths of the joints between segments, in (0, length).
    pub fn joints(&self) -> &[f64] {
        &self.joints
    }

    /// The first joint (where the curvature or its rate may change) met going from arc
    /// length `a` to `b`, strictly after `a`: the joints between segments, and for a closed
    /// chain its start, repeating with its length.
    pub fn joint_between(&self, a: f64, b: f64) -> Option<f64> {
        if !(a.is_finite() && b.is_finite()) || a == b {
            return None;
        }
        let (base, period) = if self.closed {
            let period = self.length;
            ((a / period).floor() * period, period)
        } else {
            (0.0, f64::INFINITY)
        };
        let local = a - base;
        let joint = if b > a {
            // the first joint after `local`, or the next turn's start
            let k = self.joints.partition_point(|&j| j <= local);
            match self.joints.get(k) {
                Some(&j) => base + j,
                None if self.closed => base + period,
                None => return None,
            }
        } else {
            let k = self.joints.partition_point(|&j| j < local);
            match k.checked_sub(1).map(|k| self.joints[k]) {
                Some(j) => base + j,
                None if self.closed && local > 0.0 => base,
                None if self.closed => base - period + self.joints.last().copied().unwrap_or(0.0),
                None => return None,
            }
        };
        let inside = if b > a { joint > a && joint < b } else { joint < a && joint > b };
        inside.then_some(joint)
    }

    /// A function of s that changes sign at each joint and nowhere else, smooth between
    /// them: `(-1)^k (s - s_k) (s_{k+1} - s) / (s_{k+1} - s_k)` on segment k (counted on
    /// over the turns of a closed chain), continued past an open chain's ends: the event
    /// indicator of an ODE solver, which then restarts on the joint.
    pub fn joint_indicator(&self, s: f64) -> f64 {
        let n = self.joints.len() + 1;
        let (turn, local) = if self.closed {
            let turn = (s / self.length).floor();
            (turn, (s - turn * self.length).clamp(0.0, self.length))
        } else {
            (0.0, s)
        };
        let k = self.joints.partition_point(|&j| j <= local);
        let start = if k == 0 { 0.0 } else { self.joints[k - 1] };
        let end = self.joints.get(k).copied().unwrap_or(self.length);
        let parity = (k as i64).wrapping_add((n as i64).wrapping_mul(turn as i64)) & 1;
        let sign = if parity == 0 { 1.0 } else { -1.0 };
        sign * (local - start) * (end - local) / (end - start)
    }

    /// The point at arc length s. A closed chain wraps; an open one continues along its
    /// end tangents as straight lines before 0 and past its length.
    #[inline]
    pub fn point(&self, s: f64) -> Point {
        self.point_within(s).0
    }

    /// The heading at s.
    pub fn heading(&self, s: f64) -> f64 {
        self.point(s).heading
    }
}

impl<P: Real> Chain<P> {
    /// The point at arc length s in `P` (for a chain of dual numbers, with the derivatives
    /// of its geometry along its sizes).
    #[inline]
    pub fn point_of(&self, s: P) -> Point<P> {
        self.point_within(s).0
    }

    /// The length in `P`.
    pub fn length_of(&self) -> P {
        self.length
    }

    /// The end point as a point of scalars `T`.
    #[inline(always)]
    fn end_as<T: Mixed<P>>(&self) -> Point<T> {
        let e = &self.end;
        Point {
            x: T::from(e.x),
            y: T::from(e.y),
            heading: T::from(e.heading),
            tangent: (T::from(e.tangent.0), T::from(e.tangent.1)),
            curvature: T::from(0.0),
            curvature_rate: T::from(0.0),
        }
    }

    /// [`Chain::point`], and the interval of arc length around s over which the chain is
    /// one smooth piece (no joint inside).
    #[inline(always)]
    fn point_within<T: Mixed<P>>(&self, s: T) -> (Point<T>, f64, f64) {
        let length = self.length.re();
        let (s, turn) = if self.closed && !(0.0..length).contains(&s.re()) {
            let turn = (s.re() / length).floor() * length;
            // clamped into [0, length] as f64::clamp does (a NaN stays)
            let local = s - turn;
            let local = if local.re() < 0.0 {
                T::from(0.0)
            } else if local.re() > length {
                T::from(self.length)
            } else {
                local
            };
            (local, turn)
        } else {
            (s, 0.0)
        };
        if s.re() < 0.0 {
            let (c, d) = self.start_tangent;
            let point = Point {
                x: s * c + self.start.x,
                y: s * d + self.start.y,
                heading: T::from(self.start.heading),
                tangent: (T::from(c), T::from(d)),
                curvature: T::from(0.0),
                curvature_rate: T::from(0.0),
            };
            return (point, f64::NEG_INFINITY, 0.0);
        }
        if s.re() > length {
            let e = self.end_as::<T>();
            let w = s - self.length;
            let point = Point { x: w * e.tangent.0 + e.x, y: w * e.tangent.1 + e.y, ..e };
            return (point, length, f64::INFINITY);
        }
        let k = self.piece_at(s.re());
        let piece = &self.pieces[k];
        let end = self.starts.get(k + 1).copied().unwrap_or(length);
        (piece.point(&self.table, s - piece.centre), turn + self.starts[k], turn + end)
    }

    /// The piece that holds s in [0, length]: the last one starting at or before s, searched
    /// for between the pieces of s's cell and of the next.
    #[inline(always)]
    fn piece_at(&self, s: f64) -> usize {
        let cell = ((s * self.cells_per_metre) as usize).min(self.grid.len() - 2);
        let (lo, hi) = (self.grid[cell] as usize, self.grid[cell + 1] as usize);
        if hi <= lo + 1 {
            return if hi > lo && self.starts[hi] <= s { hi } else { lo };
        }
        lo + self.starts[lo..=hi].partition_point(|&a| a <= s).max(1) - 1
    }

    /// Projects P = (x, y) with `heading` on the chain by Newton's method on
    /// `(P - r(s)) . t(s) = 0` from `guess` (the tracked arc length, so the branch followed
    /// stays the one the guess is on): the step is `(P - r) . t / (1 - c_r e_y)`. Stops
    /// where the clearance is <= 0, or where the step is small enough (1e-5 m and rad,
    /// within one smooth piece) to be taken by the local expansion of the chain to second
    /// order, without evaluating it again: the guess of an integrated s needs one evaluation.
    #[inline(always)]
    pub fn project<T: Mixed<P>>(
        &self,
        x: T,
        y: T,
        heading: &Heading<T>,
        guess: T,
    ) -> Projection<T> {
        let mut s = guess;
        let mut iterations = 0;
        loop {
            let (r, lo, hi) = self.point_within(s);
            let (dx, dy) = (x - r.x, y - r.y);
            let (tx, ty) = r.tangent;
            let along = dx * tx + dy * ty;
            let e_y = tx * dy - ty * dx;
            let clearance = T::from(1.0) - r.curvature * e_y;
            let step = along / clearance;
            let turn = r.curvature * step + r.curvature_rate * 0.5 * step * step;
            let (step_re, next) = (step.re(), (s + step).re());
            let small =
                step_re.abs() <= 1e-5 && turn.re().abs() <= 1e-5 && (lo..=hi).contains(&next);
            iterations += 1;
            if small || iterations == 8 || clearance.re() <= 0.0 || !step_re.is_finite() {
                let step = if small { step } else { T::from(0.0) };
                return Self::expanded(&r, (x, y), heading, s, step);
            }
            s += step;
        }
    }

    /// The projection at `s + w` from the point `r` at s, by the chain's expansion to
    /// second order in w: the tangent turned by `c w + c' w^2 / 2`, the point moved by
    /// `w t + c w^2 / 2 n` (n the left normal).
    #[inline(always)]
    fn expanded<T: Mixed<P>>(
        r: &Point<T>,
        (x, y): (T, T),
        heading: &Heading<T>,
        s: T,
        w: T,
    ) -> Projection<T> {
        let (tx, ty) = r.tangent;
        let phi = r.curvature * w + r.curvature_rate * 0.5 * w * w;
        let (sin, cos) = (phi, T::from(1.0) - phi * 0.5 * phi);
        let half = r.curvature * 0.5 * w * w;
        let (px, py) = (r.x + w * tx - half * ty, r.y + w * ty + half * tx);
        let (ux, uy) = (cos * tx - sin * ty, sin * tx + cos * ty);
        let (dx, dy) = (x - px, y - py);
        let e_y = ux * dy - uy * dx;
        let cos_e = ux * heading.cos + uy * heading.sin;
        let sin_e = ux * heading.sin - uy * heading.cos;
        // e_theta from the headings, not atan2 of (sin_e, cos_e): glibc's correctly rounded
        // atan2 takes its slow path on the pair of a rounded angle, as on an axis-parallel line
        let d = heading.angle - (r.heading + phi);
        let inside = d.re() > -std::f64::consts::PI && d.re() <= std::f64::consts::PI;
        let e_theta = if inside { d } else { wrap_angle(d) };
        Projection {
            e_y,
            e_theta,
            sin_e,
            cos_e,
            curvature: r.curvature + r.curvature_rate * w,
            curvature_rate: r.curvature_rate,
            s: s + w,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// An arc of the chain lies on its circle: centre (0, R) from (0, 0) heading +x.
    #[test]
    fn an_arc_lies_on_its_circle_to_rounding() {
        let r = 2.0;
        let chain = Chain::new(Pose::default(), &[Segment::arc(10.0, 1.0 / r)]).unwrap();
        for k in 0..=100 {
            let s = 0.1 * k as f64;
            let p = chain.point(s);
            let (x, y) = (r * (s / r).sin(), r - r * (s / r).cos());
            assert!((p.x - x).abs() < 1e-14 && (p.y - y).abs() < 1e-14, "s = {s}: {p:?}");
            assert!((p.tangent.0 - (s / r).cos()).abs() < 1e-15);
        }
    }

    /// A clothoid from curvature 0: heading s^2 / (2 A^2), position by a fine midpoint
    /// quadrature of (cos, sin) of it.
    #[test]
    fn a_clothoid_matches_a_quadrature_of_its_heading() {
        let (l, k1) = (5.0, 1.5);
        let chain = Chain::new(Pose::default(), &[Segment::clothoid(l, 0.0, k1)]).unwrap();
        let n = 200_000;
        let h = l / n as f64;
        let (mut x, mut y) = (0.0, 0.0);
        for i in 0..n {
            let u = (i as f64 + 0.5) * h;
            let th = 0.5 * k1 / l * u * u;
            x += h * th.cos();
            y += h * th.sin();
        }
        let p = chain.point(l);
        assert!((p.x - x).abs() < 1e-9 && (p.y - y).abs() < 1e-9, "{p:?} vs {x}, {y}");
        assert!((p.curvature - k1).abs() < 1e-15 && (p.curvature_rate - k1 / l).abs() < 1e-15);
    }

    #[test]
    fn a_gap_or_kink_between_posed_segments_is_refused_with_where() {
        let a = (Pose::default(), Segment::line(1.0));
        let b = (Pose { x: 1.0 + 1e-6, y: 0.0, heading: 0.0 }, Segment::line(1.0));
        let err = Chain::from_poses(&[a, b]).unwrap_err();
        assert!(matches!(err, ChainError::Gap { segment: 1, .. }), "{err}");
        assert!(err.to_string().contains("segment 1 starts 1.000e-6 m"), "{err}");
        let c = (Pose { x: 1.0, y: 0.0, heading: 1e-6 }, Segment::line(1.0));
        let err = Chain::from_poses(&[a, c]).unwrap_err();
        assert!(matches!(err, ChainError::Kink { segment: 1, .. }), "{err}");
    }

    #[test]
    fn bad_lengths_and_curvatures_are_refused() {
        for length in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let err = Chain::new(Pose::default(), &[Segment::line(length)]).unwrap_err();
            assert!(matches!(err, ChainError::Length { segment: 0, .. }), "{err}");
        }
        for k in [f64::NAN, f64::INFINITY] {
            let err = Chain::new(Pose::default(), &[Segment::line(1.0), Segment::arc(1.0, k)]);
            assert!(matches!(err.unwrap_err(), ChainError::Curvature { segment: 1, .. }));
        }
        let err = Chain::new(Pose::default(), &[Segment::arc(1e9, 1e3)]).unwrap_err();
        assert!(matches!(err, ChainError::TooLong { .. }), "{err}");
        // a segment below the rounding of where it starts (found by the fuzz target)
        let err = Chain::new(Pose::default(), &[Segment::line(1.7e20), Segment::arc(1.2, 0.6)]);
        let err = err.unwrap_err();
        assert!(matches!(err, ChainError::Unresolved { segment: 1, .. }), "{err}");
        assert!(err.to_string().contains("below the rounding of the arc length 1.7e20"), "{err}");
    }

    /// Newton's projection finds the foot point: P - r(s) is normal to the tangent.
    #[test]
    fn the_projection_is_the_foot_of_the_normal() {
        let segs = [Segment::line(2.0), Segment::clothoid(3.0, 0.0, 0.8), Segment::arc(2.0, 0.8)];
        let chain = Chain::new(Pose { x: 1.0, y: -1.0, heading: 0.3 }, &segs).unwrap();
        for (s0, e_y) in [(1.0, 0.3), (3.5, -0.4), (4.9, 0.5), (6.0, -0.2)] {
            let r = chain.point(s0);
            let (x, y) = (r.x - e_y * r.tangent.1, r.y + e_y * r.tangent.0);
            let p = chain.project(x, y, &Heading::new(0.0), s0 + 0.05);
            assert!((p.s - s0).abs() < 1e-12 && (p.e_y - e_y).abs() < 1e-12, "{s0}: {p:?}");
        }
    }

    #[test]
    fn the_joint_met_between_two_arc_lengths_is_the_first_one_either_way() {
        let segs = [Segment::line(1.0), Segment::arc(2.0, 0.1), Segment::line(3.0)];
        let open = Chain::new(Pose::default(), &segs).unwrap();
        assert_eq!(open.joint_between(0.5, 2.0), Some(1.0));
        assert_eq!(open.joint_between(1.0, 2.5), None, "strictly after the start");
        assert_eq!(open.joint_between(3.5, 0.5), Some(3.0), "backwards");
        assert_eq!(open.joint_between(3.5, 9.0), None);
        let r = 1.0;
        let circle = [Segment::arc(PI * r, 1.0 / r), Segment::arc(PI * r, 1.0 / r)];
        let closed = Chain::new(Pose::default(), &circle).unwrap();
        assert!(closed.is_closed());
        let l = closed.length();
        assert_eq!(closed.joint_between(0.9 * l, 1.1 * l), Some(l), "the start, again");
        assert_eq!(closed.joint_between(l + 0.1, l + 0.6 * l), Some(l + PI));
        assert_eq!(closed.joint_between(0.1, -0.1), Some(0.0));
    }

    /// The indicator changes sign at each joint and nowhere else, over the turns of a
    /// closed chain with an odd number of segments too.
    #[test]
    fn the_joint_indicator_changes_sign_exactly_at_the_joints() {
        let r = 1.0;
        let thirds = [Segment::arc(2.0 * PI * r / 3.0, 1.0 / r); 3];
        let closed = Chain::new(Pose::default(), &thirds).unwrap();
        let open =
            Chain::new(Pose::default(), &[Segment::line(1.0), Segment::arc(2.0, 0.3)]).unwrap();
        for (chain, from, to) in [(&closed, -3.0, 3.0 * closed.length()), (&open, -2.0, 6.0)] {
            let mut joints = vec![];
            let n = 100_000;
            let step = (to - from) / n as f64;
            for i in 0..n {
                let (a, b) = (from + i as f64 * step, from + (i + 1) as f64 * step);
                let (za, zb) = (chain.joint_indicator(a), chain.joint_indicator(b));
                if za * zb < 0.0 || (zb == 0.0 && za != 0.0) {
                    joints.push(b);
                }
            }
            let expected: Vec<f64> = if chain.is_closed() {
                let l = chain.length();
                (-1..=9).map(|k| k as f64 * l / 3.0).filter(|s| *s > from && *s <= to).collect()
            } else {
                vec![0.0, 1.0, 3.0]
            };
            assert_eq!(joints.len(), expected.len(), "{joints:?} vs {expected:?}");
            for (j, e) in joints.iter().zip(&expected) {
                assert!((j - e).abs() <= step, "{j} vs {e}");
            }
        }
    }

    /// The grid's lookup finds the piece a bisection over all the starts finds.
    #[test]
    fn the_grid_lookup_finds_the_piece_of_any_arc_length() {
        let segs = [
            Segment::line(100.0),
            Segment::arc(0.3, 20.0),
            Segment::clothoid(0.5, 20.0, -3.0),
            Segment::line(0.01),
            Segment::arc(7.0, 0.4),
        ];
        let chain = Chain::new(Pose::default(), &segs).unwrap();
        let n = 200_003;
        for i in 0..=n {
            let s = chain.length() * i as f64 / n as f64;
            let bisected = chain.starts.partition_point(|&a| a <= s).max(1) - 1;
            assert_eq!(chain.piece_at(s), bisected, "s = {s}");
        }
        for &a in &chain.starts {
            let bisected = chain.starts.partition_point(|&b| b <= a).max(1) - 1;
            assert_eq!(chain.piece_at(a), bisected, "at a start {a}");
        }
    }

    #[test]
    fn a_chain_that_returns_to_its_start_pose_is_closed_and_wraps() {
        let r = 1.5;
        let chain = Chain::new(Pose::default(), &[Segment::arc(2.0 * PI * r, 1.0 / r)]).unwrap();
        assert!(chain.is_closed());
        let (a, b) = (chain.point(0.3), chain.point(0.3 + chain.length()));
        assert!((a.x - b.x).abs() < 1e-12 && (a.y - b.y).abs() < 1e-12);
        let open = Chain::new(Pose::default(), &[Segment::arc(PI * r, 1.0 / r)]).unwrap();
        assert!(!open.is_closed());
        let past = open.point(open.length() + 1.0);
        assert!((past.x - -1.0).abs() < 1e-12 && (past.y - 2.0 * r).abs() < 1e-12, "{past:?}");
    }
}
