//! Partial derivatives: fmi2GetDirectionalDerivative (FMI 2.0.5 section 2.1.9),
//! fmi3GetDirectionalDerivative and fmi3GetAdjointDerivative (FMI 3.0.2 section 2.2.11).
//! The glue checks the call and its value references against the roles of each variable
//! in the current state; the model gives the derivative of everything it computes along
//! one direction of the knowns ([`Model::directional`]). An adjoint product is one such
//! direction per known, summed against the seed.

use super::{refused, Instance};
use crate::state::{Func, Standard, State};
use crate::status::Fault;
use crate::values::ValueStore;
use crate::variables::Variable;
use crate::Model;
use model_description::{Causality, Variability};

/// What a variable may be in a partial derivative (bits of [`roles`]).
pub(crate) mod role {
    /// an unknown in Initialization Mode: an `<InitialUnknowns>` entry of type Real
    pub const INITIAL_UNKNOWN: u8 = 1;
    /// a known there: a Real input or parameter (initial exact)
    pub const INITIAL_KNOWN: u8 = 2;
    /// an unknown after it: a Real output or a state derivative
    pub const UNKNOWN: u8 = 4;
    /// a known after it: a continuous state, a Real input or a tunable Real parameter
    pub const KNOWN: u8 = 8;
}

/// Each variable's roles, by value reference; `states` are the continuous states' and
/// `derivatives` their derivatives' (the `<InitialUnknowns>` rule of the description's).
pub(crate) fn roles(table: &[Variable], states: &[u32], derivatives: &[u32]) -> Box<[u8]> {
    (0..table.len())
        .map(|vr| {
            let v = &table[vr];
            if !v.is_real() {
                return 0;
            }
            let of_state = states.contains(&(vr as u32)) || derivatives.contains(&(vr as u32));
            let initial_unknown = v.scalar_variable(vr as u32, table).is_initial_unknown(of_state);
            let input = v.causality == Causality::Input;
            let parameter = v.causality == Causality::Parameter;
            let tunable = parameter && v.variability == Variability::Tunable;
            let derivative = matches!(v.role, crate::variables::Role::Derivative(_));
            let mut r = 0;
            if initial_unknown {
                r |= role::INITIAL_UNKNOWN;
            }
            if input || parameter {
                r |= role::INITIAL_KNOWN;
            }
            if v.causality == Causality::Output || derivative {
                r |= role::UNKNOWN;
            }
            if input || tunable || states.contains(&(vr as u32)) {
                r |= role::KNOWN;
            }
            r
        })
        .collect()
}

impl<M: Model> Instance<M> {
    /// fmi2GetDirectionalDerivative, fmi3GetDirectionalDerivative: `sensitivity = J seed`
    /// with J the Jacobian of `unknowns` with respect to `knowns`.
    pub fn directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> Result<(), Fault> {
        let func = Func::GetDirectionalDerivative;
        self.prepare(func, unknowns, knowns, (seed.len(), knowns.len()), sensitivity.len())?;
        let tangent = self.tangent(knowns.iter().copied().zip(seed.iter().copied()))?;
        let dv: &[f64] = tangent.reals();
        // all computed before any is written: a refusal leaves sensitivity as it was
        let values = unknowns.iter().map(|&u| dv[u as usize]);
        if let Some(k) = values.clone().position(|x| !x.is_finite()) {
            return Err(self.not_finite(unknowns[k], dv[unknowns[k] as usize]));
        }
        for (out, x) in sensitivity.iter_mut().zip(values) {
            *out = x;
        }
        Ok(())
    }

    /// fmi3GetAdjointDerivative: `sensitivity = J^T seed`, one directional derivative per
    /// known (the FMUs have a dozen knowns at most), each dotted with the seed.
    pub fn adjoint_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> Result<(), Fault> {
        let func = Func::GetAdjointDerivative;
        self.prepare(func, unknowns, knowns, (seed.len(), unknowns.len()), sensitivity.len())?;
        let mut column = [0.0; 64];
        let mut staged = Vec::new();
        let columns: &mut [f64] = if knowns.len() <= column.len() {
            &mut column[..knowns.len()]
        } else {
            staged.resize(knowns.len(), 0.0);
            &mut staged
        };
        for (j, &known) in knowns.iter().enumerate() {
            let tangent = self.tangent(std::iter::once((known, 1.0)))?;
            let dv = tangent.reals();
            let dot = unknowns.iter().zip(seed).map(|(&u, w)| w * dv[u as usize]).sum::<f64>();
            if !dot.is_finite() {
                let culprit = unknowns.iter().copied().find(|&u| !dv[u as usize].is_finite());
                return Err(self.not_finite(culprit.unwrap_or(known), dot));
            }
            columns[j] = dot;
        }
        sensitivity.copy_from_slice(columns);
        Ok(())
    }

    /// The checks both functions share: the state, the array lengths (FMI 3.0 passes them;
    /// `seed` as (given, wanted)), and every value reference's role in this state.
    fn prepare(
        &mut self,
        func: Func,
        unknowns: &[u32],
        knowns: &[u32],
        (n_seed, want_seed): (usize, usize),
        n_sensitivity: usize,
    ) -> Result<(), Fault> {
        self.require(func)?;
        let adjoint = func == Func::GetAdjointDerivative;
        let want_sensitivity = if adjoint { knowns.len() } else { unknowns.len() };
        if n_seed != want_seed || n_sensitivity != want_sensitivity {
            let (seed_of, sens_of) =
                if adjoint { ("nUnknowns", "nKnowns") } else { ("nKnowns", "nUnknowns") };
            return Err(refused(format!(
                "nSeed = {n_seed} must equal {seed_of} = {want_seed} and nSensitivity = \
                 {n_sensitivity} must equal {sens_of} = {want_sensitivity} (scalar variables)"
            )));
        }
        let initial = self.fmu.state == State::InitializationMode;
        let (unknown, known) = if initial {
            (role::INITIAL_UNKNOWN, role::INITIAL_KNOWN)
        } else {
            (role::UNKNOWN, role::KNOWN)
        };
        for &u in unknowns {
            self.check_role(u, unknown, initial, "unknown")?;
        }
        for &k in knowns {
            if !(k == Self::TIME && self.fmu.standard == Standard::Fmi3) {
                self.check_role(k, known, initial, "known")?;
            }
        }
        self.refresh()
    }

    #[cold]
    fn role_refusal(&self, vr: u32, initial: bool, what: &str) -> Fault {
        let Some(v) = M::VARIABLES.get(vr as usize) else {
            return refused(format!("{what}s: unknown value reference {vr}"));
        };
        let mode = if initial { "in Initialization Mode" } else { "after Initialization Mode" };
        let why = match (what, initial) {
            _ if !v.is_real() => format!("is {}, not Real", v.type_name()),
            ("unknown", true) => {
                "is not an initial unknown (ModelStructure/InitialUnknowns)".into()
            }
            ("unknown", false) => "is neither an output nor a state derivative".into(),
            (_, true) => "is neither an input nor a parameter".into(),
            _ if v.causality == Causality::Parameter => {
                "is a fixed parameter: a known in Initialization Mode only".into()
            }
            _ => "is neither a continuous state, an input nor a tunable parameter".into(),
        };
        refused(format!(
            "{what}s: {} (value reference {vr}) {why}: not a{} {what} {mode}",
            v.name,
            if what == "unknown" { "n" } else { "" }
        ))
    }

    #[inline]
    fn check_role(&self, vr: u32, wanted: u8, initial: bool, what: &str) -> Result<(), Fault> {
        let roles =
            self.roles.get_or_init(|| roles(M::VARIABLES, &self.state_vrs, &self.derivatives));
        match roles.get(vr as usize) {
            Some(r) if r & wanted != 0 => Ok(()),
            _ => Err(self.role_refusal(vr, initial, what)),
        }
    }

    /// The model's derivative of every Real along the direction `seed` (known, value)
    /// pairs, a repeated known counting twice.
    fn tangent(&self, seed: impl Iterator<Item = (u32, f64)>) -> Result<M::Values, Fault> {
        let mut direction = M::Values::default();
        let n = M::VARIABLES.len();
        for (k, dv) in seed {
            // time (FMI 3.0): the models are autonomous, no unknown depends on it
            if (k as usize) < n {
                direction.reals_mut()[k as usize] += dv;
            }
        }
        let mut tangent = M::Values::default();
        let initial = self.fmu.state == State::InitializationMode;
        let model = &self.fmu.model;
        model
            .directional(&self.fmu.values, initial, direction.reals(), tangent.reals_mut())
            .map_err(refused)?;
        Ok(tangent)
    }

    #[cold]
    fn not_finite(&self, vr: u32, x: f64) -> Fault {
        let name = M::VARIABLES.get(vr as usize).map_or("?", |v| v.name);
        refused(format!("the derivative of {name} is {x}, not finite (the model overflowed)"))
    }
}
