//! Reference paths and the path-following error posture of eq. (17) and (20).
//!
//! The error posture is taken at the projection R of P on the path (so `e_x = 0`, Section 3):
//! `e_y` is the signed distance from R to P along the path's left normal (towards the centre of
//! a counter-clockwise circle), `e_theta = theta - theta_r` wrapped to (-pi, pi].

use std::f64::consts::PI;
use std::sync::Arc;

use crate::{Invalid, Num, Quantity, Real, Rule};

pub mod chain;
pub mod file;
pub mod shapes;

pub use chain::{Chain, ChainError, Pose, Segment};

/// A smooth planar reference path, parameterised by arc length s (s = 0 at the start point).
#[derive(Clone, Debug, Default, PartialEq)]
pub enum Path<T = f64> {
    /// Counter-clockwise circle centred at the origin; s = 0 at (radius, 0), heading +y.
    Circle { radius: T },
    /// Straight line along the x axis, s = 0 at the origin, heading +x.
    #[default]
    Line,
    /// Lines, arcs and clothoids ([`Chain`]), shared by the instances that follow it.
    Chain(Arc<Chain>),
}

/// How a path's projection is followed continuously: the unit vector from the circle's
/// centre to the projection point (it turns at omega_r of eq. 20), and the projection's arc
/// length, the starting point of a chain's projection.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Track<T = f64> {
    pub branch: (T, T),
    pub s: T,
}

/// The parameters that choose a built-in path ([`Path::from_parameters`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathParameters {
    /// 0 circle, 1 line, 2 lane change, 3 figure-eight, 4 rounded rectangle
    pub path_type: i32,
    /// the circle's radius, the least radius of the other shapes' curves
    pub radius: f64,
    /// the lane change's lateral offset
    pub lane_width: f64,
    /// the straights of the lane change and the rounded rectangle
    pub length: f64,
}

/// Where P stands relative to the path (eq. 17 with e_x = 0) and the geometry at R.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Projection<T = f64> {
    pub e_y: T,
    pub e_theta: T,
    /// sin and cos of e_theta
    pub sin_e: T,
    pub cos_e: T,
    /// curvature c_r at R (eq. 20), positive for a left turn
    pub curvature: T,
    /// its rate along the path, c_r' = dc_r/ds (0 on lines and arcs)
    pub curvature_rate: T,
    /// the arc length of R: the foot point for the line and the chains, the tracked value
    /// for the circle
    pub s: T,
}

impl<T: Real> Projection<T> {
    /// `1 - c_r e_y`, the denominator of eq. (20); > 0 while P is before the centre of curvature.
    #[inline(always)]
    pub fn clearance(&self) -> T {
        T::from(1.0) - self.curvature * self.e_y
    }

    /// This projection if P is before the centre of curvature (eq. 20 defined), else where
    /// it is.
    #[inline(always)]
    pub fn checked(self) -> Result<Self, Singular> {
        if self.clearance().re() > 0.0 {
            Ok(self)
        } else {
            Err(Singular { e_y: self.e_y.re(), curvature: self.curvature.re() })
        }
    }
}

/// The clearance `1 - c_r e_y` below which a run with an ODE solver of the importer's
/// (Model Exchange) ends. Near the centre of curvature eq. (20) grows as
/// 1 / (1 - c_r e_y) and the control law as its square: CVode (rtol 1e-10) aiming a robot
/// at the centre stops with too many steps at a clearance of 6e-5.
pub const LEAST_CLEARANCE: f64 = 1e-3;

/// P at or past the centre of curvature: the projection, and so eq. (20), is undefined.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Singular {
    pub e_y: f64,
    pub curvature: f64,
}

impl std::fmt::Display for Singular {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "the robot is at or past the path's centre of curvature: 1 - c_r e_y = {} <= 0 \
             (e_y = {} m, c_r = {} 1/m), eq. (20) is singular",
            Num(1.0 - self.curvature * self.e_y),
            Num(self.e_y),
            Num(self.curvature)
        )
    }
}

/// The largest circle radius: the projection squares coordinates of about R (eq. 17), which
/// overflow f64 beyond 1.3e154. (Past 1e7 m a circle is a line to within a micrometre over
/// ten metres of path.)
pub const MAX_RADIUS: f64 = 1e150;
const OVERFLOW: &str =
    "x^2 + y^2 of the projection, eq. (17), overflows beyond; a line is path_type = 1";

/// Wraps an angle to (-pi, pi].
pub fn wrap_angle<T: Real>(a: T) -> T {
    let w = a - ((a + PI) / (2.0 * PI)).floor() * (2.0 * PI);
    if w.re() <= -PI {
        w + 2.0 * PI
    } else {
        w
    }
}

impl Path {
    /// The path the parameters choose: `path_type` 0 circle of radius R, 1 line, or a
    /// built-in chain ([`shapes`]) sized by R and the lane width and straight length.
    pub fn from_parameters(p: &PathParameters) -> Result<Path, Invalid> {
        let chain = |built: Result<Chain, ChainError>| {
            // the shapes are built from checked numbers: a failure is an extreme size, that
            // of the largest of the sizes the shape takes
            built.map(|c| Path::Chain(Arc::new(c))).map_err(|_| {
                let mut sizes =
                    vec![(Quantity::PathRadius, p.radius), (Quantity::PathLength, p.length)];
                if p.path_type == 2 {
                    sizes.push((Quantity::LaneWidth, p.lane_width));
                }
                let largest =
                    |a: &(Quantity, f64), b: &(Quantity, f64)| a.1.abs().total_cmp(&b.1.abs());
                let (q, x) =
                    sizes.into_iter().max_by(largest).unwrap_or((Quantity::PathRadius, p.radius));
                Invalid::new(q, x, Rule::Overflows("the path's pieces"))
            })
        };
        let positive = |q, x| Invalid::check(q, x, Rule::FiniteAndPositive);
        let path = match p.path_type {
            0 => Path::Circle { radius: p.radius },
            1 => Path::Line,
            2..=4 => {
                positive(Quantity::PathRadius, p.radius)?;
                positive(Quantity::PathLength, p.length)?;
                if p.path_type == 2 {
                    Invalid::check(Quantity::LaneWidth, p.lane_width, Rule::Finite)?;
                    if p.lane_width == 0.0 {
                        let rule = Rule::OneOf("non-zero (a lane change to the left if > 0)");
                        return Err(Invalid::new(Quantity::LaneWidth, 0.0, rule));
                    }
                }
                chain(shape(p.path_type, p.radius, p.lane_width, p.length))?
            }
            k => {
                let rule = Rule::OneOf(
                    "0 (circle), 1 (line), 2 (lane change), 3 (figure-eight), 4 (rounded rectangle) or 5 (a path file)",
                );
                return Err(Invalid::new(Quantity::PathType, k as f64, rule));
            }
        };
        path.validate()?;
        Ok(path)
    }

    pub fn validate(&self) -> Result<(), Invalid> {
        match *self {
            Path::Circle { radius } => {
                Invalid::check(Quantity::PathRadius, radius, Rule::FiniteAndPositive)?;
                Invalid::check(
                    Quantity::PathRadius,
                    radius,
                    Rule::AtMost { bound: MAX_RADIUS, why: OVERFLOW },
                )
            }
            Path::Line | Path::Chain(_) => Ok(()),
        }
    }

    /// Changes sign at each joint of a chain ([`Chain::joint_indicator`]); 1 on the circle
    /// and the line, which have none.
    pub fn joint_indicator(&self, s: f64) -> f64 {
        match self {
            Path::Chain(c) => c.joint_indicator(s),
            Path::Circle { .. } | Path::Line => 1.0,
        }
    }

    /// The branch of [`Path::project`] at a point on this side of the centre of curvature:
    /// the unit vector from the centre to the point (for the line, which has none, fixed).
    pub fn branch_at(&self, x: f64, y: f64) -> Option<(f64, f64)> {
        match *self {
            Path::Circle { .. } => {
                let rho = (x * x + y * y).sqrt();
                (rho > 0.0 && rho.is_finite()).then(|| (x / rho, y / rho))
            }
            Path::Line | Path::Chain(_) => Some((0.0, 1.0)),
        }
    }

    /// This path in scalars `T` (constants: no derivative). A chain's geometry stays f64:
    /// no derivative flows through its sizes.
    pub fn lift<T: Real>(&self) -> Path<T> {
        match self {
            Path::Circle { radius } => Path::Circle { radius: T::from(*radius) },
            Path::Line => Path::Line,
            Path::Chain(c) => Path::Chain(c.clone()),
        }
    }
}

impl<T: Real> Path<T> {
    /// Start point (x, y), heading, and the unit tangent (cos, sin of the heading, exact
    /// rather than from a rounded angle) of the path at s = 0.
    pub fn start(&self) -> (T, T, T, (T, T)) {
        let (zero, one) = (T::from(0.0), T::from(1.0));
        match self {
            Path::Circle { radius } => (*radius, zero, T::from(PI / 2.0), (zero, one)),
            Path::Line => (zero, zero, zero, (one, zero)),
            Path::Chain(c) => {
                let (p, (tc, ts)) = (c.start(), c.start_tangent());
                (p.x.into(), p.y.into(), p.heading.into(), (tc.into(), ts.into()))
            }
        }
    }

    /// Curvature c_r at s = 0.
    pub fn curvature_at_start(&self) -> T {
        match self {
            Path::Circle { radius } => T::from(1.0) / *radius,
            Path::Line => T::from(0.0),
            Path::Chain(c) => c.point(0.0).curvature.into(),
        }
    }

    /// The pose (x, y, theta) whose error posture at s = 0 is (e_y, e_theta).
    pub fn pose_from_errors(&self, e_y: T, e_theta: T) -> (T, T, T) {
        let (x0, y0, heading, (c, s)) = self.start();
        // left normal of the heading is (-sin, cos)
        (x0 - e_y * s, y0 + e_y * c, heading + e_theta)
    }

    /// Unit vector from the centre of curvature to the start point: the initial branch of
    /// [`Path::project`]. (For the line, which has no centre, it is never read.)
    pub fn start_branch(&self) -> (f64, f64) {
        match *self {
            Path::Circle { .. } => (1.0, 0.0),
            Path::Line | Path::Chain(_) => (0.0, 1.0),
        }
    }

    /// Projects the pose on the path, eq. (17), on the branch `track` follows; a pose on
    /// the far side of the circle's centre from it, or where `1 - c_r e_y <= 0`, is refused.
    /// The heading comes with its sine and cosine, so no trigonometry is repeated here.
    #[inline(always)]
    pub fn project(
        &self,
        x: T,
        y: T,
        heading: &Heading<T>,
        track: Track<T>,
    ) -> Result<Projection<T>, Singular> {
        self.project_continued(x, y, heading, track).checked()
    }

    /// [`Path::project`] continued past the centre of curvature: there the path frame keeps
    /// the orientation of `branch`, so e_y = R (1 - z) and e_theta are smooth in the pose
    /// through the centre, and the clearance z = 1 - c_r e_y changes sign there (a state
    /// event indicator for an ODE solver, which may try states just past it). Only the side
    /// `clearance() > 0` is the physical projection.
    #[inline(always)]
    pub fn project_continued(
        &self,
        x: T,
        y: T,
        heading: &Heading<T>,
        track: Track<T>,
    ) -> Projection<T> {
        match self {
            Path::Circle { radius } => Circle(*radius).project_continued(x, y, heading, track),
            Path::Line => Straight.project_continued(x, y, heading, track),
            Path::Chain(c) => c.project(x, y, heading, track.s),
        }
    }
}

/// The projection of eq. (17) on one kind of path, past the centre of curvature too
/// ([`Path::project_continued`]). [`Path`] chooses the kind at each call; the closed loop's
/// integrators choose it once per communication step, so that each of their copies of the
/// right-hand side holds one kind's projection only.
pub trait Projector<T: Real> {
    fn project_continued(&self, x: T, y: T, heading: &Heading<T>, track: Track<T>)
        -> Projection<T>;
}

impl<T: Real> Projector<T> for Path<T> {
    #[inline(always)]
    fn project_continued(
        &self,
        x: T,
        y: T,
        heading: &Heading<T>,
        track: Track<T>,
    ) -> Projection<T> {
        Path::project_continued(self, x, y, heading, track)
    }
}

/// [`Path::Circle`] of this radius.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Circle<T>(pub T);

/// [`Path::Line`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Straight;

impl<T: Real> Projector<T> for Circle<T> {
    #[inline(always)]
    fn project_continued(
        &self,
        x: T,
        y: T,
        heading: &Heading<T>,
        track: Track<T>,
    ) -> Projection<T> {
        let radius = self.0;
        let rho = (x * x + y * y).sqrt();
        let curvature = T::from(1.0) / radius;
        // +1 on the branch's side of the centre, -1 past it (the side has no
        // derivative: it changes only through the centre)
        let (bx, by) = (track.branch.0.re(), track.branch.1.re());
        let side = if x.re() * bx + y.re() * by > 0.0 { 1.0 } else { -1.0 };
        let e_y = radius - rho * side;
        // the tangent at the radial direction (cp, sp) is t = (-sp, cp); the heading
        // h in the path frame: cos e_theta = t . h, sin e_theta = t x h (unit vectors)
        let inv_rho = T::from(side) / rho;
        let (cp, sp) = (x * inv_rho, y * inv_rho);
        let cos_e = -sp * heading.cos + cp * heading.sin;
        let sin_e = -sp * heading.sin - cp * heading.cos;
        let e_theta = sin_e.atan2(cos_e);
        let (curvature_rate, s) = (T::from(0.0), track.s);
        Projection { e_y, e_theta, sin_e, cos_e, curvature, curvature_rate, s }
    }
}

impl<T: Real> Projector<T> for Straight {
    #[inline(always)]
    fn project_continued(&self, x: T, y: T, heading: &Heading<T>, _: Track<T>) -> Projection<T> {
        Projection {
            e_y: y,
            e_theta: wrap_angle(heading.angle),
            sin_e: heading.sin,
            cos_e: heading.cos,
            curvature: T::from(0.0),
            curvature_rate: T::from(0.0),
            s: x,
        }
    }
}

impl<T: Real> Projector<T> for Chain {
    #[inline(always)]
    fn project_continued(
        &self,
        x: T,
        y: T,
        heading: &Heading<T>,
        track: Track<T>,
    ) -> Projection<T> {
        self.project(x, y, heading, track.s)
    }
}

/// The built-in chain `path_type` 2 (lane change), 3 (figure-eight) or 4 (rounded rectangle)
/// of the sizes [`PathParameters`] names, in any scalar (dual sizes: the geometry with its
/// derivatives along them); any other type is a rounded rectangle. The checks are
/// [`Path::from_parameters`]'.
pub fn shape<T: Real>(
    path_type: i32,
    radius: T,
    lane_width: T,
    length: T,
) -> Result<Chain<T>, ChainError> {
    match path_type {
        2 => shapes::lane_change(radius, lane_width, length),
        3 => shapes::figure_eight(radius),
        _ => shapes::rounded_rectangle(radius, length),
    }
}

/// A heading angle with its sine and cosine, computed once per evaluation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Heading<T = f64> {
    pub angle: T,
    pub sin: T,
    pub cos: T,
}

impl<T: Real> Heading<T> {
    #[inline(always)]
    pub fn new(angle: T) -> Self {
        let (sin, cos) = angle.sin_cos();
        Heading { angle, sin, cos }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn on(branch: (f64, f64)) -> Track {
        Track { branch, s: 0.0 }
    }

    #[test]
    fn circle_projection_matches_eq17_rotation() {
        let path = Path::Circle { radius: 2.0 };
        let (x, y, theta) = (1.2, 0.9, 2.0);
        let p = path.project(x, y, &Heading::new(theta), on((1.0, 0.0))).unwrap();
        // eq. (17) with R the radial projection and theta_r its tangent direction
        let psi = y.atan2(x);
        let (xr, yr, thr) = (2.0 * psi.cos(), 2.0 * psi.sin(), psi + PI / 2.0);
        let e_y = -thr.sin() * (x - xr) + thr.cos() * (y - yr);
        let e_x = thr.cos() * (x - xr) + thr.sin() * (y - yr);
        assert!(e_x.abs() < 1e-15);
        assert!((p.e_y - e_y).abs() < 1e-14 && e_y > 0.0, "inside the circle e_y > 0");
        assert!((p.e_theta - wrap_angle(theta - thr)).abs() < 1e-14);
        assert_eq!(p.curvature, 0.5);
    }

    #[test]
    fn start_pose_lies_on_the_normal_with_the_requested_errors() {
        let path = Path::Circle { radius: 2.0 };
        let (x, y, theta) = path.pose_from_errors(0.5, 0.2);
        assert_eq!((x, y), (1.5, 0.0), "exactly on the normal, no rounded cos(pi/2)");
        assert!((theta - (PI / 2.0 + 0.2)).abs() < 1e-15);
        let p = path.project(x, y, &Heading::new(theta), on((1.0, 0.0))).unwrap();
        assert!((p.e_y - 0.5).abs() < 1e-15 && (p.e_theta - 0.2).abs() < 1e-15);
        let line = Path::Line;
        let (x, y, theta) = line.pose_from_errors(0.5, 0.2);
        assert_eq!((x, y, theta), (0.0, 0.5, 0.2));
    }

    #[test]
    fn pose_at_or_past_the_centre_of_curvature_is_singular() {
        let path = Path::Circle { radius: 2.0 };
        let h = Heading::new(0.0);
        assert!(path.project(0.0, 0.0, &h, on((1.0, 0.0))).is_err());
        assert!(path.project(0.01, 0.0, &h, on((1.0, 0.0))).is_ok());
        // just past the centre, seen from the tracked point at s = 0
        let err = path.project(-0.01, 0.0, &h, on((1.0, 0.0))).unwrap_err();
        assert!((err.e_y - 2.01).abs() < 1e-15);
        assert!(err.to_string().contains("1 - c_r e_y"));
        // the same point is fine when the tracked point is on its side
        assert!(path.project(-0.01, 0.0, &h, on((-1.0, 0.0))).is_ok());
        assert!(Path::Line.project(0.0, 1e9, &h, on((0.0, 1.0))).is_ok());
    }

    /// Through the centre along a line, e_y and e_theta of the continued projection are
    /// smooth and the clearance changes sign at the centre.
    #[test]
    fn continued_projection_is_smooth_through_the_centre_of_curvature() {
        let path = Path::Circle { radius: 2.0 };
        let h = Heading::new(PI);
        let at = |x: f64| path.project_continued(x, 0.0, &h, on((1.0, 0.0)));
        let (before, after) = (at(1e-3), at(-1e-3));
        assert!(before.clearance() > 0.0 && after.clearance() < 0.0);
        assert!((before.clearance() - 5e-4).abs() < 1e-15);
        assert!((after.e_y - before.e_y - 2e-3).abs() < 1e-12);
        assert!((after.e_theta - before.e_theta).abs() < 1e-12);
        assert_eq!(path.project(1e-3, 0.0, &h, on((1.0, 0.0))), Ok(before));
    }

    #[test]
    fn wrap_angle_maps_to_half_open_interval() {
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(-PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(0.1 + 4.0 * PI) - 0.1).abs() < 1e-12);
    }
}
