//! A chain's points, headings, joints and projections, in any scalar.

use super::*;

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

    /// The joints that are not continuous (a gap or a kink), in order of s.
    pub fn discontinuities(&self) -> &[Discontinuity] {
        &self.discontinuities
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
            curvature_jerk: T::from(0.0),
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
                curvature_jerk: T::from(0.0),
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
    /// Between two discontinuities the chain is the guess's side alone, continued past them
    /// along its tangents: the foot never jumps across a gap or kink the guess has not passed.
    #[inline(always)]
    pub fn project<T: Mixed<P>>(
        &self,
        x: T,
        y: T,
        heading: &Heading<T>,
        guess: T,
    ) -> Projection<T> {
        if self.breaks.is_empty() {
            return self.project_on(x, y, heading, guess, |s| self.point_within(s));
        }
        let (lo, after, hi, before) = self.side_of(guess.re());
        self.project_on(x, y, heading, guess, |s: T| {
            if s.re() < lo {
                (Self::along(after, s - lo), f64::NEG_INFINITY, lo)
            } else if s.re() >= hi {
                (Self::along(before, s - hi), hi, f64::INFINITY)
            } else {
                let (r, a, b) = self.point_within(s);
                (r, a.max(lo), b.min(hi))
            }
        })
    }

    /// The side of the discontinuities that arc length `s` is on: from `lo` (the start of
    /// the segment after a break, `after`) to `hi` (the end of the one before the next,
    /// `before`), over the turns of a closed chain; open ends are infinite.
    fn side_of(&self, s: f64) -> (f64, &Point<P>, f64, &Point<P>) {
        let (length, n) = (self.length.re(), self.breaks.len());
        let turn = if self.closed { (s / length).floor() * length } else { 0.0 };
        let k = self.breaks.partition_point(|b| b.s <= s - turn);
        let (first, last) = (&self.breaks[0], &self.breaks[n - 1]);
        let (lo, after) = match k.checked_sub(1).map(|k| &self.breaks[k]) {
            Some(b) => (turn + b.s, &b.after),
            None if self.closed => (turn + last.s - length, &last.after),
            None => (f64::NEG_INFINITY, &first.after),
        };
        let (hi, before) = match self.breaks.get(k) {
            Some(b) => (turn + b.s, &b.before),
            None if self.closed => (turn + length + first.s, &first.before),
            None => (f64::INFINITY, &last.before),
        };
        (lo, after, hi, before)
    }

    /// The point `w` on from `r` along the circle of r's curvature (a line for 0): a side of a
    /// break continued past it, G2 with it, so that a foot moving onto the side meets no
    /// jump of the curvature. `a = c w`: the tangent turns by a, and the point moves by
    /// `w sinc(a) t + w sin(a/2) sinc(a/2) n`.
    #[inline(always)]
    fn along<T: Mixed<P>>(r: &Point<P>, w: T) -> Point<T> {
        let sinc =
            |x: T| if x.re().abs() < 1e-4 { T::from(1.0) - x * x / 6.0 } else { x.sin_cos().0 / x };
        let a = w * r.curvature;
        let (sin, cos) = a.sin_cos();
        let half = a * 0.5;
        let (ahead, aside) = (w * sinc(a), w * half.sin_cos().0 * sinc(half));
        let (tx, ty) = (T::from(r.tangent.0), T::from(r.tangent.1));
        Point {
            x: ahead * tx - aside * ty + r.x,
            y: ahead * ty + aside * tx + r.y,
            heading: a + r.heading,
            tangent: (cos * tx - sin * ty, sin * tx + cos * ty),
            curvature: T::from(r.curvature),
            curvature_rate: T::from(0.0),
            curvature_jerk: T::from(0.0),
        }
    }

    /// [`Chain::project`] on the chain that `point` evaluates (a point, and the interval
    /// around it that is one smooth piece).
    #[inline(always)]
    fn project_on<T: Mixed<P>>(
        &self,
        x: T,
        y: T,
        heading: &Heading<T>,
        guess: T,
        point: impl Fn(T) -> (Point<T>, f64, f64),
    ) -> Projection<T> {
        let mut s = guess;
        let mut iterations = 0;
        loop {
            let (r, lo, hi) = point(s);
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
            curvature_rate: r.curvature_rate + r.curvature_jerk * w,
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

    /// Across a gap the foot stays on the side of the guess, continued past its end along
    /// the circle of its end curvature: a point in the hole between two lines projects on
    /// the first line's continuation from before the joint, on the second's from after it.
    #[test]
    fn a_projection_keeps_to_the_side_of_a_gap_its_guess_is_on() {
        let a = (Pose::default(), Segment::line(1.0));
        let b = (Pose { x: 1.005, y: 0.002, heading: 0.0 }, Segment::line(1.0));
        let chain = Chain::from_poses(&[a, b]).unwrap();
        let h = Heading::new(0.1);
        let before = chain.project(1.002, 0.5, &h, 0.99);
        assert!((before.s - 1.002).abs() < 1e-15 && (before.e_y - 0.5).abs() < 1e-15, "{before:?}");
        let after = chain.project(1.002, 0.5, &h, 1.0);
        assert!((after.s - 0.997).abs() < 1e-15 && (after.e_y - 0.498).abs() < 1e-15, "{after:?}");
        assert_eq!((before.e_theta, after.e_theta), (0.1, 0.1));
        // an arc continued by its circle: the foot of its centre's ray lies on the circle
        let r = 2.0;
        let arc = (Pose::default(), Segment::arc(1.0, 1.0 / r));
        let end = Chain::new(Pose::default(), &[arc.1]).unwrap().point(1.0);
        let next = (Pose { x: end.x, y: end.y + 0.003, heading: end.heading }, Segment::line(1.0));
        let chain = Chain::from_poses(&[arc, next]).unwrap();
        let phi = 1.05 / r;
        let (x, y) = (0.9 * r * phi.sin(), r - 0.9 * r * phi.cos());
        let p = chain.project(x, y, &Heading::new(phi), 0.99);
        assert!((p.s - 1.05).abs() < 1e-14 && (p.e_y - 0.1 * r).abs() < 1e-14, "{p:?}");
        assert_eq!((p.curvature, p.curvature_rate), (0.5, 0.0));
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
