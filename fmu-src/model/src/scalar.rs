//! The scalar the equations are written in: `f64` for values, [`Dual`] for a value with its
//! derivative along one direction (forward-mode automatic differentiation). The plant, the
//! projection, the control law and the closed loop's right-hand side are generic over
//! [`Real`], so one text gives both; with `f64` every operation is the one it was before.
//!
//! A dual number `a + b eps` (eps^2 = 0) carries `f(a) + f'(a) b eps` through every
//! operation: the derivative is exact to rounding, not a difference quotient.

use std::fmt::Debug;
use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub};

/// The arithmetic the model's equations use. Constants are `f64` (`x * 0.5`,
/// `T::from(1.0) - x`); comparisons and branches look at the value, [`Real::re`].
pub trait Real:
    Copy
    + Debug
    + Default
    + PartialEq
    + From<f64>
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
    + Div<f64, Output = Self>
    + AddAssign
    + 'static
{
    /// The value (the real part of a dual number).
    fn re(self) -> f64;
    fn sin_cos(self) -> (Self, Self);
    fn sqrt(self) -> Self;
    /// `self.atan2(x)` is the angle of (x, self), as [`f64::atan2`].
    fn atan2(self, x: Self) -> Self;
    fn abs(self) -> Self;
    /// Piecewise constant: its derivative is 0.
    fn floor(self) -> Self;
    /// The value as an independent variable: derivative 1 (f64: itself).
    fn seeded(self) -> Self;
    /// The derivative (f64: 0).
    fn tangent(self) -> f64;
    /// The value `re` with this number's derivative (f64: `re`).
    fn with_value(self, re: f64) -> Self;
}

impl Real for f64 {
    #[inline(always)]
    fn re(self) -> f64 {
        self
    }
    #[inline(always)]
    fn sin_cos(self) -> (f64, f64) {
        f64::sin_cos(self)
    }
    #[inline(always)]
    fn sqrt(self) -> f64 {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn atan2(self, x: f64) -> f64 {
        f64::atan2(self, x)
    }
    #[inline(always)]
    fn abs(self) -> f64 {
        f64::abs(self)
    }
    #[inline(always)]
    fn floor(self) -> f64 {
        f64::floor(self)
    }
    fn seeded(self) -> f64 {
        self
    }
    fn tangent(self) -> f64 {
        0.0
    }
    fn with_value(self, re: f64) -> f64 {
        re
    }
}

/// A value `re` and its derivative `du` along one direction.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Dual {
    pub re: f64,
    pub du: f64,
}

impl Dual {
    /// A value and its derivative (its seed, for an independent variable).
    pub const fn new(re: f64, du: f64) -> Dual {
        Dual { re, du }
    }
}

impl From<f64> for Dual {
    /// A constant: derivative 0.
    #[inline(always)]
    fn from(re: f64) -> Dual {
        Dual { re, du: 0.0 }
    }
}

impl Add for Dual {
    type Output = Dual;
    #[inline(always)]
    fn add(self, o: Dual) -> Dual {
        Dual { re: self.re + o.re, du: self.du + o.du }
    }
}

impl Sub for Dual {
    type Output = Dual;
    #[inline(always)]
    fn sub(self, o: Dual) -> Dual {
        Dual { re: self.re - o.re, du: self.du - o.du }
    }
}

impl Mul for Dual {
    type Output = Dual;
    #[inline(always)]
    fn mul(self, o: Dual) -> Dual {
        Dual { re: self.re * o.re, du: self.du * o.re + self.re * o.du }
    }
}

impl Div for Dual {
    type Output = Dual;
    #[inline(always)]
    fn div(self, o: Dual) -> Dual {
        let re = self.re / o.re;
        Dual { re, du: (self.du - re * o.du) / o.re }
    }
}

impl Neg for Dual {
    type Output = Dual;
    #[inline(always)]
    fn neg(self) -> Dual {
        Dual { re: -self.re, du: -self.du }
    }
}

impl Add<f64> for Dual {
    type Output = Dual;
    #[inline(always)]
    fn add(self, o: f64) -> Dual {
        Dual { re: self.re + o, du: self.du }
    }
}

impl Sub<f64> for Dual {
    type Output = Dual;
    #[inline(always)]
    fn sub(self, o: f64) -> Dual {
        Dual { re: self.re - o, du: self.du }
    }
}

impl Mul<f64> for Dual {
    type Output = Dual;
    #[inline(always)]
    fn mul(self, o: f64) -> Dual {
        Dual { re: self.re * o, du: self.du * o }
    }
}

impl Div<f64> for Dual {
    type Output = Dual;
    #[inline(always)]
    fn div(self, o: f64) -> Dual {
        Dual { re: self.re / o, du: self.du / o }
    }
}

impl AddAssign for Dual {
    #[inline(always)]
    fn add_assign(&mut self, o: Dual) {
        *self = *self + o;
    }
}

impl Real for Dual {
    #[inline(always)]
    fn re(self) -> f64 {
        self.re
    }
    #[inline(always)]
    fn sin_cos(self) -> (Dual, Dual) {
        let (s, c) = self.re.sin_cos();
        (Dual { re: s, du: c * self.du }, Dual { re: c, du: -s * self.du })
    }
    #[inline(always)]
    fn sqrt(self) -> Dual {
        let re = self.re.sqrt();
        Dual { re, du: self.du / (2.0 * re) }
    }
    #[inline(always)]
    fn atan2(self, x: Dual) -> Dual {
        // d atan2(y, x) = (x dy - y dx) / (x^2 + y^2)
        let (y, r2) = (self, x.re * x.re + self.re * self.re);
        Dual { re: y.re.atan2(x.re), du: (x.re * y.du - y.re * x.du) / r2 }
    }
    #[inline(always)]
    fn abs(self) -> Dual {
        if self.re < 0.0 {
            -self
        } else {
            self
        }
    }
    #[inline(always)]
    fn floor(self) -> Dual {
        Dual { re: self.re.floor(), du: 0.0 }
    }
    fn seeded(self) -> Dual {
        Dual { re: self.re, du: 1.0 }
    }
    fn tangent(self) -> f64 {
        self.du
    }
    fn with_value(self, re: f64) -> Dual {
        Dual { re, du: self.du }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each rule against the derivative written out by hand at one point.
    #[test]
    fn each_operation_carries_its_derivative() {
        let (x, y) = (Dual::new(0.7, 1.0), Dual::new(-1.3, 0.0));
        let close = |a: f64, b: f64| assert!((a - b).abs() <= 1e-15 * (1.0 + b.abs()), "{a} {b}");
        close((x * x).du, 2.0 * 0.7);
        close((Dual::from(1.0) / x).du, -1.0 / (0.7 * 0.7));
        close(x.sqrt().du, 0.5 / 0.7f64.sqrt());
        let (s, c) = x.sin_cos();
        close(s.du, 0.7f64.cos());
        close(c.du, -0.7f64.sin());
        // d/dx atan2(x, y) = y / (x^2 + y^2); d/dy = -x / (x^2 + y^2)
        close(x.atan2(y).du, -1.3 / (0.49 + 1.69));
        close(Dual::new(0.7, 0.0).atan2(Dual::new(-1.3, 1.0)).du, -0.7 / (0.49 + 1.69));
        close((-x).abs().du, 1.0);
        assert_eq!(x.floor(), Dual::new(0.0, 0.0));
        assert_eq!((x * 2.0 + 1.0 - 0.5).du, 2.0);
    }

    /// The value of a dual computation is the f64 computation, bit for bit.
    #[test]
    fn the_value_part_is_the_f64_result() {
        fn f<T: Real>(x: T, y: T) -> T {
            let (s, c) = (x * y).sin_cos();
            (s.atan2(c + 2.0) * x - y.abs().sqrt() / (x + 3.0)) * 0.5
        }
        for (x, y) in [(0.3, -2.1), (1e-3, 7.0), (-5.5, 0.25)] {
            assert_eq!(f(Dual::new(x, 1.0), Dual::from(y)).re, f(x, y));
        }
    }
}
