//! A parameter or initial condition outside the model's physical range, named by the
//! paper's quantity: a binding turns it into a message with its own variable name.

use std::fmt;

use crate::path::Singular;

/// The quantities of the model a user chooses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    Mass,
    Inertia,
    WheelBase,
    WheelRadius,
    CentreOfMassOffset,
    /// a field of a [`parameters!`](crate::parameters) struct, by its name (which the
    /// bindings give the variable that sets it)
    Parameter(&'static str),
    PathRadius,
    PathType,
    LaneWidth,
    PathLength,
    InitialLateralError,
    InitialHeadingError,
    InitialRateError,
    InitialSpeed,
    InitialEstimate,
    GammaBeta,
    GammaMu,
    NominalMass,
    InitialCouplingEstimate,
    InitialMassOffsetEstimate,
}

impl Quantity {
    /// The paper's symbol.
    pub fn symbol(self) -> &'static str {
        match self {
            Quantity::Mass => "m",
            Quantity::Inertia => "J",
            Quantity::WheelBase => "b",
            Quantity::WheelRadius => "r",
            Quantity::CentreOfMassOffset => "c",
            Quantity::Parameter(name) => name,
            Quantity::PathRadius => "R",
            Quantity::PathType => "the path type",
            Quantity::LaneWidth => "the lane width",
            Quantity::PathLength => "the straight length",
            Quantity::InitialLateralError => "e_y(0)",
            Quantity::InitialHeadingError => "e_theta(0)",
            Quantity::InitialRateError => "e_omega(0)",
            Quantity::InitialSpeed => "v(0)",
            Quantity::InitialEstimate => "a_hat(0)",
            Quantity::GammaBeta => "gamma_beta",
            Quantity::GammaMu => "gamma_mu",
            Quantity::NominalMass => "m_nom",
            Quantity::InitialCouplingEstimate => "beta_hat(0)",
            Quantity::InitialMassOffsetEstimate => "mu_hat(0)",
        }
    }
}

/// The rule a value breaks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Rule {
    Finite,
    FiniteAndPositive,
    FiniteAndNonNegative,
    /// at least `bound`, which is the value of the expression `what`
    AtLeast {
        what: &'static str,
        bound: f64,
        why: &'static str,
    },
    /// one of the listed choices
    OneOf(&'static str),
    /// the start pose is at or past the centre of curvature (eq. 20)
    PastTheCentre(Singular),
    /// the inertia matrix M of eq. (13) cannot be inverted
    SingularInertia,
    /// with the other parameters, the value makes the named expression overflow f64
    Overflows(&'static str),
    /// at most `bound` (`why`)
    AtMost {
        bound: f64,
        why: &'static str,
    },
}

/// A number in a message: in exponent notation when it is large or small, so that 1e308
/// is not 309 digits.
pub struct Num(pub f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let a = self.0.abs();
        if a.is_finite() && a != 0.0 && !(1e-4..1e7).contains(&a) {
            write!(f, "{:e}", self.0)
        } else {
            write!(f, "{}", self.0)
        }
    }
}

impl fmt::Display for Rule {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Rule::Finite => write!(f, "must be finite"),
            Rule::FiniteAndPositive => write!(f, "must be finite and > 0"),
            Rule::FiniteAndNonNegative => write!(f, "must be finite and >= 0"),
            Rule::AtLeast { what, bound, why } => {
                write!(f, "must be at least {what} = {} ({why})", Num(*bound))
            }
            Rule::OneOf(choices) => write!(f, "must be {choices}"),
            Rule::PastTheCentre(s) => write!(f, "puts the start pose past the centre: {s}"),
            Rule::SingularInertia => write!(f, "makes the inertia matrix M of eq. (13) singular"),
            Rule::Overflows(what) => write!(f, "makes {what} overflow"),
            Rule::AtMost { bound, why } => write!(f, "must be at most {} ({why})", Num(*bound)),
        }
    }
}

/// `quantity = value` breaks `rule`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Invalid {
    pub quantity: Quantity,
    pub value: f64,
    pub rule: Rule,
}

impl Invalid {
    pub fn new(quantity: Quantity, value: f64, rule: Rule) -> Self {
        Invalid { quantity, value, rule }
    }

    /// Checks `value` against `rule` (the numeric rules only).
    pub fn check(quantity: Quantity, value: f64, rule: Rule) -> Result<(), Invalid> {
        let ok = match rule {
            Rule::Finite => value.is_finite(),
            Rule::FiniteAndPositive => value.is_finite() && value > 0.0,
            Rule::FiniteAndNonNegative => value.is_finite() && value >= 0.0,
            Rule::AtLeast { bound, .. } => value >= bound,
            Rule::AtMost { bound, .. } => value <= bound,
            _ => false,
        };
        if ok {
            Ok(())
        } else {
            Err(Invalid { quantity, value, rule })
        }
    }

    /// `rule` blamed on the one of `among` furthest from 1 in order of magnitude (the
    /// quantity that makes an expression of them overflow or vanish); zeros are skipped.
    pub fn culprit(among: &[(Quantity, f64)], rule: Rule) -> Invalid {
        let magnitude = |x: f64| if x == 0.0 { -1.0 } else { x.abs().log2().abs() };
        let (quantity, value) = among
            .iter()
            .copied()
            .max_by(|a, b| magnitude(a.1).total_cmp(&magnitude(b.1)))
            .unwrap_or((Quantity::Mass, f64::NAN));
        Invalid { quantity, value, rule }
    }

    /// The message with the quantity called `name` (a binding's variable name).
    pub fn message(&self, name: &str) -> String {
        format!("{name} = {} {}", Num(self.value), self.rule)
    }
}

impl fmt::Display for Invalid {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message(self.quantity.symbol()))
    }
}
