//! What the robot FMUs read alike from their values, written once: the gains field by
//! field, the robot's parameters, the path's parameters and the coupling extension's. Each
//! FMU finds the keys in its own table at compile time (`const ROBOT: RobotKeys =
//! RobotKeys::of(VARIABLES)`); a row the table lacks fails to compile.

use std::ops::Index;

use diffdrive_model::controller::{Coupling, Gains};
use diffdrive_model::dynamics::RobotParams;
use diffdrive_model::path::PathParameters;
use fmi_glue::values::{Boolean, Integer, Real, Text};
use fmi_glue::Variable;

use crate::catalogue::{
    ADAPT_COUPLING, B, C, GAMMA_BETA, GAMMA_MU, J, LANE_WIDTH, M, PATH_FILE, PATH_LENGTH,
    PATH_RADIUS, PATH_ROAD, PATH_TYPE, R,
};

/// An FMU's values, which the keys index (its `fmi_glue::Values`).
pub trait Store:
    Index<Real, Output = f64>
    + Index<Integer, Output = i32>
    + Index<Boolean, Output = bool>
    + Index<Text, Output = String>
{
}
impl<V> Store for V where
    V: Index<Real, Output = f64>
        + Index<Integer, Output = i32>
        + Index<Boolean, Output = bool>
        + Index<Text, Output = String>
{
}

/// The keys of [`Gains`]' fields in an FMU's table `table`, by name, found at compile time
/// (`const GAINS: [Option<Real>; Gains::N] = gain_keys(&VARIABLES)`).
pub const fn gain_keys(table: &[Variable]) -> [Option<Real>; Gains::N] {
    Real::named(table, Gains::NAMES)
}

/// The gains, each read by `read` at its key (`keys`, [`gain_keys`]) in scalars `T`; a
/// gain the FMU has no variable for keeps its paper value.
pub fn gains<T: From<f64>>(keys: &[Option<Real>; Gains::N], read: impl Fn(Real) -> T) -> Gains<T> {
    Gains::from_fn(|k, paper| keys[k].map_or_else(|| T::from(paper), &read))
}

/// The keys of the robot's parameters m, J, b, r and c (eq. 12-16).
#[derive(Clone, Copy, Debug)]
pub struct RobotKeys {
    pub m: Real,
    pub j: Real,
    pub b: Real,
    pub r: Real,
    pub c: Real,
}

impl RobotKeys {
    /// The keys in `table`.
    pub const fn of(table: &[Variable]) -> RobotKeys {
        RobotKeys {
            m: Real::of(table, M.name),
            j: Real::of(table, J.name),
            b: Real::of(table, B.name),
            r: Real::of(table, R.name),
            c: Real::of(table, C.name),
        }
    }

    /// The parameters, each read by `read` (the values, or dual numbers with their seeds).
    pub fn read<T>(&self, read: impl Fn(Real) -> T) -> RobotParams<T> {
        RobotParams {
            m: read(self.m),
            j: read(self.j),
            b: read(self.b),
            r: read(self.r),
            c: read(self.c),
        }
    }
}

/// The keys of the parameters that choose the path (`path_type` and its sizes, and
/// `path_file`).
#[derive(Clone, Copy, Debug)]
pub struct PathKeys {
    pub path_type: Integer,
    pub radius: Real,
    pub lane_width: Real,
    pub length: Real,
    pub file: Text,
    pub road: Text,
}

impl PathKeys {
    /// The keys in `table`.
    pub const fn of(table: &[Variable]) -> PathKeys {
        PathKeys {
            path_type: Integer::of(table, PATH_TYPE.name),
            radius: Real::of(table, PATH_RADIUS.name),
            lane_width: Real::of(table, LANE_WIDTH.name),
            length: Real::of(table, PATH_LENGTH.name),
            file: Text::of(table, PATH_FILE.name),
            road: Text::of(table, PATH_ROAD.name),
        }
    }

    /// The path's parameters in `v`, the file `path_file` names and the road `path_road`.
    pub fn read<'v>(&self, v: &'v impl Store) -> (PathParameters, &'v str, &'v str) {
        let parameters = PathParameters {
            path_type: v[self.path_type],
            radius: v[self.radius],
            lane_width: v[self.lane_width],
            length: v[self.length],
        };
        (parameters, &v[self.file], &v[self.road])
    }
}

/// The keys of the coupling extension's parameters (the book's "Beyond the paper").
#[derive(Clone, Copy, Debug)]
pub struct CouplingKeys {
    pub adapt_coupling: Boolean,
    pub gamma_beta: Real,
    pub gamma_mu: Real,
}

impl CouplingKeys {
    /// The keys in `table`.
    pub const fn of(table: &[Variable]) -> CouplingKeys {
        CouplingKeys {
            adapt_coupling: Boolean::of(table, ADAPT_COUPLING.name),
            gamma_beta: Real::of(table, GAMMA_BETA.name),
            gamma_mu: Real::of(table, GAMMA_MU.name),
        }
    }

    /// The coupling extension `v` chooses for a wheel of radius `radius`: `None`, the
    /// paper's law, unless `adapt_coupling` is set; the gains are checked either way.
    pub fn read(&self, v: &impl Store, radius: f64) -> Result<Option<Coupling>, String> {
        let coupling =
            Coupling { gamma_beta: v[self.gamma_beta], gamma_mu: v[self.gamma_mu], radius };
        coupling.validate().map_err(crate::catalogue::named)?;
        Ok(v[self.adapt_coupling].then_some(coupling))
    }

    /// The extension's gains read by `read` (dual numbers with their seeds), for a wheel of
    /// radius `radius`.
    pub fn gains<T>(&self, read: impl Fn(Real) -> T, radius: T) -> Coupling<T> {
        Coupling { gamma_beta: read(self.gamma_beta), gamma_mu: read(self.gamma_mu), radius }
    }
}
