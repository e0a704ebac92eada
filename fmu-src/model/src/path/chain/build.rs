//! A chain built from its segments: each cut into pieces, the joints checked (G1), the
//! sizes bounded; [`ChainError`] says what was refused, and where.

use super::poly::{CubicError, CurvePiece};
use super::*;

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
    /// the segment starts farther than [`GAP_LIMIT`] from where the previous one ends: the
    /// largest such gap, and how many joints are over a limit
    Gap { segment: usize, distance: f64, over: usize },
    /// the segment starts more than [`KINK_LIMIT`] off the previous one's end heading (and
    /// no gap is over its limit): the largest such kink
    Kink { segment: usize, angle: f64, over: usize },
    /// the chain turns so much that it needs more than [`MAX_PIECES`] pieces
    TooLong { pieces: usize },
    /// the segment is shorter than the rounding of the arc length where it starts
    Unresolved { segment: usize, length: f64, at: f64 },
    /// a cubic without a range, or one that stops (no heading) or turns too sharply
    Cubic { segment: usize, why: CubicError },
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
            ChainError::Gap { segment, distance, over } => write!(
                f,
                "segment {segment} starts {distance:.3e} m from where segment {} ends: more \
                 than the {} m a joint may leave{}",
                segment - 1,
                Num(GAP_LIMIT),
                Over(over)
            ),
            ChainError::Kink { segment, angle, over } => write!(
                f,
                "segment {segment} starts {angle:.3e} rad off the heading segment {} ends \
                 in: more than the {} rad a joint may turn{}",
                segment - 1,
                Num(KINK_LIMIT),
                Over(over)
            ),
            ChainError::Unresolved { segment, length, at } => write!(
                f,
                "segment {segment}: length {} is below the rounding of the arc length {} where \
                 it starts",
                Num(length),
                Num(at)
            ),
            ChainError::Cubic { segment, why: CubicError::Range } => {
                write!(f, "segment {segment}: its parameter range must be finite and > 0")
            }
            ChainError::Cubic { segment, why: CubicError::Stops } => write!(
                f,
                "segment {segment}: the curve stops (its derivative vanishes, so it has no \
                 heading there) or turns too sharply to be followed"
            ),
            ChainError::Cubic { segment, why: CubicError::TooMuch } => write!(
                f,
                "segment {segment}: the path's curves need more than the {} series a path may \
                 take to be cut: they turn too sharply or too often to be followed",
                super::poly::WORK
            ),
            ChainError::TooLong { pieces } => write!(
                f,
                "the path turns too often: it needs {pieces} pieces of about a radian each, \
                 at most {MAX_PIECES}"
            ),
        }
    }
}

/// ", the largest of n joints over the limits" when there are several.
struct Over(usize);

impl fmt::Display for Over {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0 {
            0 | 1 => Ok(()),
            n => write!(
                f,
                " (the largest of {n} joints over the limits, {} m and {} rad)",
                Num(GAP_LIMIT),
                Num(KINK_LIMIT)
            ),
        }
    }
}

impl<P: Real> Chain<P> {
    /// The chain of `segments` from `start`, each joint continuous by construction.
    pub fn new(start: Pose<P>, segments: &[Segment<P>]) -> Result<Chain<P>, ChainError> {
        let legs: Vec<(Option<Pose<P>>, Geometry<P>)> =
            segments.iter().map(|s| (None, Geometry::Segment(*s))).collect();
        Self::build(start, &legs)
    }

    /// [`Chain::from_poses`] of segments and cubics, each cubic in the frame of its pose.
    pub fn from_geometries(legs: &[(Pose<P>, Geometry<P>)]) -> Result<Chain<P>, ChainError> {
        let (pose, geometry) = legs.first().ok_or(ChainError::Empty)?;
        let legs: Vec<(Option<Pose<P>>, Geometry<P>)> =
            legs.iter().map(|(p, g)| (Some(*p), g.clone())).collect();
        Self::build(geometry.start(pose), &legs)
    }

    /// The chain of segments that each carry their own start pose (as OpenDRIVE's
    /// `<geometry>` does), each placed at its pose: a joint may leave a gap up to
    /// [`GAP_LIMIT`] and turn up to [`KINK_LIMIT`]; one beyond [`POSITION_TOLERANCE`] or
    /// [`HEADING_TOLERANCE`] is a [`Discontinuity`] ([`Chain::discontinuities`]).
    pub fn from_poses(legs: &[(Pose<P>, Segment<P>)]) -> Result<Chain<P>, ChainError> {
        let first = legs.first().ok_or(ChainError::Empty)?.0;
        let legs: Vec<(Option<Pose<P>>, Geometry<P>)> =
            legs.iter().map(|(p, s)| (Some(*p), Geometry::Segment(*s))).collect();
        Self::build(first, &legs)
    }

    /// Every check looks at the values; the arithmetic is in `P`.
    fn build(
        start: Pose<P>,
        legs: &[(Option<Pose<P>>, Geometry<P>)],
    ) -> Result<Chain<P>, ChainError> {
        if legs.is_empty() {
            return Err(ChainError::Empty);
        }
        let values = |p: &Pose<P>| Pose { x: p.x.re(), y: p.y.re(), heading: p.heading.re() };
        let mut pieces_needed = 0usize;
        // each cubic's pieces, and each leg's start pose (a cubic's is its curve's start)
        let mut curves: Vec<Option<Vec<CurvePiece>>> = Vec::with_capacity(legs.len());
        // what all the cubics may take to cut, in all
        let mut work = super::poly::WORK;
        let starts_of: Vec<Option<Pose<P>>> =
            legs.iter().map(|(pose, g)| pose.as_ref().map(|p| g.start(p))).collect();
        for (k, (frame, geometry)) in legs.iter().enumerate() {
            let seg = match geometry {
                Geometry::Segment(seg) => {
                    curves.push(None);
                    seg.values()
                }
                Geometry::Cubic(cubic) => {
                    let p = frame.as_ref().map(values).unwrap_or(values(&start));
                    if !(p.x.is_finite() && p.y.is_finite() && p.heading.is_finite()) {
                        return Err(ChainError::Start { segment: k });
                    }
                    let pieces = cubic
                        .pieces(&mut work)
                        .map_err(|why| ChainError::Cubic { segment: k, why })?;
                    pieces_needed = pieces_needed.saturating_add(pieces.len());
                    let length = pieces.iter().map(|c| c.before + c.after).sum();
                    curves.push(Some(pieces));
                    Segment::line(length)
                }
            };
            let pose = starts_of[k].as_ref().map(values);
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
            if let Geometry::Segment(_) = geometry {
                pieces_needed = pieces_needed.saturating_add(Self::pieces_of(&seg));
            }
        }
        if pieces_needed > MAX_PIECES {
            return Err(ChainError::TooLong { pieces: pieces_needed });
        }
        let mut pieces = Vec::with_capacity(pieces_needed);
        let mut starts = Vec::with_capacity(pieces_needed);
        let mut table = Vec::new();
        let mut joints = Vec::with_capacity(legs.len());
        let (mut discontinuities, mut breaks) = (Vec::new(), Vec::new());
        // the largest gap and kink over their limits, and the joints over either
        let (mut gap_over, mut kink_over, mut over) = (None, None, 0);
        let zero = P::from(0.0);
        let (mut at, mut heading, mut s) = ([start.x, start.y], start.heading, zero);
        let mut end: Option<Point<P>> = None;
        for (k, ((frame, geometry), pose)) in legs.iter().zip(&starts_of).enumerate() {
            let mut broken = false;
            if let (Some(p), Some(before)) = (pose, end.filter(|_| k > 0)) {
                let gap = (p.x.re() - at[0].re()).hypot(p.y.re() - at[1].re());
                let kink = wrap_angle(p.heading.re() - heading.re());
                if gap.is_nan() || kink.is_nan() {
                    return Err(ChainError::Start { segment: k });
                }
                let larger = |worst: Option<(usize, f64)>, x: f64| match worst {
                    Some((_, w)) if w >= x => worst,
                    _ => Some((k, x)),
                };
                if gap > GAP_LIMIT {
                    gap_over = larger(gap_over, gap);
                }
                if kink.abs() > KINK_LIMIT {
                    kink_over = larger(kink_over, kink.abs());
                }
                over += usize::from(gap > GAP_LIMIT || kink.abs() > KINK_LIMIT);
                if gap > POSITION_TOLERANCE || kink.abs() > HEADING_TOLERANCE {
                    discontinuities.push(Discontinuity { segment: k, s: s.re(), gap, kink });
                    breaks.push(Break { s: s.re(), before, after: before });
                    broken = true;
                }
                (at, heading) = ([p.x, p.y], p.heading);
            }
            if k > 0 {
                joints.push(s.re());
            }
            if k == 0 {
                // a cubic's curve starts off its frame's origin
                if let Some(p) = pose {
                    (at, heading) = ([p.x, p.y], p.heading);
                }
            }
            let seg = match (geometry, curves[k].take()) {
                (Geometry::Segment(seg), _) => *seg,
                (Geometry::Cubic(_), Some(curve)) => {
                    let frame = frame.unwrap_or(start).heading;
                    let length: f64 = curve.iter().map(|c| c.before + c.after).sum();
                    let from = s.re();
                    let past = from + length;
                    if !past.is_finite() || past - from < 0.5 * length {
                        return Err(ChainError::Unresolved { segment: k, length, at: from });
                    }
                    let made = Self::cubic_pieces(frame, &curve, &mut s, &mut at, &mut table);
                    for (j, (start, piece)) in made.into_iter().enumerate() {
                        if let (true, 0, Some(b)) = (broken, j, breaks.last_mut()) {
                            b.after = piece.point(&table, P::from(start) - piece.centre);
                        }
                        starts.push(start);
                        pieces.push(piece);
                    }
                    let last = pieces.last().ok_or(ChainError::Empty)?;
                    let ahead = last.point(&table, s - last.centre);
                    (at, heading, end) = ([ahead.x, ahead.y], ahead.heading, Some(ahead));
                    continue;
                }
                (Geometry::Cubic(_), None) => return Err(ChainError::Empty),
            };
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
                    Piece::new(start + half, half, centre_heading, &[curvature, rate], &mut table);
                // the centre is the start plus the offset from -half to 0
                let back = piece.point(&table, -half);
                piece.at = [at[0] - back.x, at[1] - back.y];
                if let (true, 0, Some(b)) = (broken, j, breaks.last_mut()) {
                    b.after = piece.point(&table, -half);
                }
                let ahead = piece.point(&table, half);
                at = [ahead.x, ahead.y];
                end = Some(ahead);
                starts.push(start.re());
                pieces.push(piece);
            }
            heading += seg.curvature_start * seg.length + rate * 0.5 * seg.length * seg.length;
            s += seg.length;
        }
        if let Some((segment, distance)) = gap_over {
            return Err(ChainError::Gap { segment, distance, over });
        }
        if let Some((segment, angle)) = kink_over {
            return Err(ChainError::Kink { segment, angle, over });
        }
        let mut end = end.ok_or(ChainError::Empty)?;
        let (hs, hc) = heading.sin_cos();
        (end.tangent, end.heading) = ((hc, hs), heading);
        let first_curvature = match &legs[0].1 {
            Geometry::Segment(first) => first.curvature_start.re(),
            Geometry::Cubic(_) => {
                let first = &pieces[0];
                first.point(&table, P::from(starts[0]) - first.centre).curvature.re()
            }
        };
        let closed = (end.x.re() - start.x.re()).hypot(end.y.re() - start.y.re())
            <= POSITION_TOLERANCE
            && wrap_angle(heading.re() - start.heading.re()).abs() <= HEADING_TOLERANCE
            && (end.curvature.re() - first_curvature).abs() <= 1e-9;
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
            discontinuities,
            breaks,
            starts,
            grid,
            cells_per_metre,
            pieces,
            table,
        })
    }

    /// A cubic's pieces from arc length `s` and point `at` (both moved to its end), in the
    /// frame of heading `frame`: each with its arc length where it starts.
    fn cubic_pieces(
        frame: P,
        curve: &[CurvePiece],
        s: &mut P,
        at: &mut [P; 2],
        table: &mut Vec<[P; 4]>,
    ) -> Vec<(f64, Piece<P>)> {
        let mut made = Vec::with_capacity(curve.len());
        for c in curve {
            // the heading's terms up to the last above 2^-60 rad over the piece (Horner then
            // runs over those alone)
            let reach = c.before.max(c.after);
            let (mut scale, mut kept) = (1.0, 1);
            for (k, b) in c.heading.iter().enumerate() {
                if b.abs() * scale >= 1.0 / (1u64 << 60) as f64 {
                    kept = k + 1;
                }
                scale *= reach;
            }
            let mut series: Box<[P]> = c.heading[..kept].iter().map(|&b| P::from(b)).collect();
            series[0] += frame;
            let rates: Vec<P> =
                (1..c.heading.len()).map(|k| P::from(k as f64 * c.heading[k])).collect();
            let (before, after) = (P::from(c.before), P::from(c.after));
            let reach = P::from(c.before.max(c.after));
            let mut piece = Piece::new(*s + before, reach, series[0], &rates, table);
            piece.shape = Some(series);
            let back = piece.point(table, -before);
            piece.at = [at[0] - back.x, at[1] - back.y];
            let ahead = piece.point(table, after);
            *at = [ahead.x, ahead.y];
            made.push((s.re(), piece));
            *s += before + after;
        }
        made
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_gap_or_kink_between_posed_segments_past_the_limits_is_refused_with_where() {
        let a = (Pose::default(), Segment::line(1.0));
        let b = (Pose { x: 1.0 + 0.0125, y: 0.0, heading: 0.0 }, Segment::line(1.0));
        let err = Chain::from_poses(&[a, b]).unwrap_err();
        assert!(matches!(err, ChainError::Gap { segment: 1, over: 1, .. }), "{err}");
        assert!(err.to_string().contains("segment 1 starts 1.250e-2 m"), "{err}");
        let c = (Pose { x: 1.0, y: 0.0, heading: -0.0125 }, Segment::line(1.0));
        let err = Chain::from_poses(&[a, c]).unwrap_err();
        assert!(matches!(err, ChainError::Kink { segment: 1, .. }), "{err}");
        assert!(err.to_string().contains("segment 1 starts 1.250e-2 rad off"), "{err}");
    }

    /// Within the limits each segment starts at its own pose: the chain jumps there, and
    /// the joint is a discontinuity of that size.
    #[test]
    fn a_gap_within_the_limits_places_the_next_segment_at_its_own_pose() {
        let a = (Pose::default(), Segment::line(1.0));
        let b = (Pose { x: 1.003, y: 0.004, heading: 0.005 }, Segment::arc(2.0, 0.1));
        let chain = Chain::from_poses(&[a, b]).unwrap();
        let [d] = chain.discontinuities() else { panic!("{:?}", chain.discontinuities()) };
        assert_eq!((d.segment, d.s), (1, 1.0));
        assert!((d.gap - 5e-3).abs() < 1e-15 && (d.kink - 5e-3).abs() < 1e-15, "{d:?}");
        let (before, after) = (chain.point(1.0 - 1e-12), chain.point(1.0));
        assert!((before.x - 1.0).abs() < 1e-11 && before.y == 0.0);
        let off = (after.x - 1.003).abs() + (after.y - 0.004).abs() + (after.heading - 0.005).abs();
        assert!(off < 1e-15, "{after:?}");
        assert_eq!(chain.joints(), [1.0]);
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
}
