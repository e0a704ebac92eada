//! Get and Set of every variable type (FMI 2.0 section 2.1.7, FMI 3.0 section 2.2.6): the
//! value reference's type and causality checked, every value checked before any is stored.

use model_description::Causality;

use super::{refused, Instance};
use crate::state::{Func, Standard};
use crate::status::Fault;
use crate::variables::Variable;
use crate::Model;

/// For each value reference, the number of Real variables from it on without a gap.
pub(super) fn real_runs(variables: &[Variable]) -> Box<[u32]> {
    let mut runs = vec![0u32; variables.len()];
    for i in (0..variables.len()).rev() {
        if variables[i].is_real() {
            runs[i] = 1 + runs.get(i + 1).copied().unwrap_or(0);
        }
    }
    runs.into_boxed_slice()
}

/// How many of `vrs` from the first on are consecutive (first, first + 1, ...), at most
/// `max`: eight at a time by a branch-free test, then one by one in the eight with the gap.
fn run_length(vrs: &[u32], max: usize) -> usize {
    let Some(&first) = vrs.first() else { return 0 };
    let vrs = &vrs[..max.min(vrs.len())];
    let offset = |at: usize, i: usize| first.wrapping_add((at + i) as u32);
    let mut at = 0;
    for chunk in vrs.chunks_exact(8) {
        let gaps = (0..8).fold(0, |acc, i| acc | (chunk[i] ^ offset(at, i)));
        if gaps != 0 {
            break;
        }
        at += 8;
    }
    let rest = &vrs[at..];
    at + rest.iter().enumerate().position(|(i, vr)| *vr != offset(at, i)).unwrap_or(rest.len())
}

impl<M: Model> Instance<M> {
    /// The independent variable's value reference under FMI 3.0 (section 2.4.7.4: `time`,
    /// after the model's variables); FMI 2.0 has none.
    pub const TIME: u32 = M::VARIABLES.len() as u32;

    #[cold]
    fn variable(&self, vr: u32, type_name: &str) -> Result<&'static Variable, Fault> {
        match M::VARIABLES.get(vr as usize) {
            Some(v) if v.type_name() == type_name => Ok(v),
            Some(v) => Err(refused(format!(
                "value reference {vr} is {} {}, not {type_name}",
                v.type_name(),
                v.name
            ))),
            None if vr == Self::TIME && self.fmu.standard == Standard::Fmi3 => {
                Err(refused(format!(
                    "value reference {vr} is time, the independent variable: Float64, read only"
                )))
            }
            None => Err(refused(format!("unknown value reference {vr}"))),
        }
    }

    /// A value reference that starts no run of Real variables: under FMI 3.0 `time`, else
    /// refused with the reason.
    #[cold]
    #[inline(never)]
    fn not_a_real_run(&self, vr: u32) -> Result<f64, Fault> {
        if vr == Self::TIME && self.fmu.standard == Standard::Fmi3 {
            return Ok(self.fmu.time);
        }
        self.variable(vr, "Real").map(|_| 0.0)
    }

    /// fmi2GetReal: array reads, after the model brought derived values up to date. Each
    /// run of consecutive Real value references (as importers ask for the outputs) is one
    /// copy.
    pub fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), Fault> {
        self.require(Func::GetReal)?;
        self.refresh()?;
        let store = self.fmu.model.values();
        let n = vrs.len().min(values.len());
        let (mut vrs, mut values) = (&vrs[..n], &mut values[..n]);
        while let Some(&first) = vrs.first() {
            let start = first as usize;
            let run = self.real_runs.get(start).copied().unwrap_or(0) as usize;
            let mut len = run_length(vrs, run);
            match store.get(start..start + len) {
                Some(src) if len > 0 => values[..len].copy_from_slice(src),
                _ => (values[0], len) = (self.not_a_real_run(first)?, 1),
            }
            vrs = &vrs[len..];
            values = &mut values[len..];
        }
        Ok(())
    }

    pub fn get_integer(&mut self, vrs: &[u32], values: &mut [i32]) -> Result<(), Fault> {
        self.get_stored(Func::GetInteger, "Integer", vrs, values, |x| x as i32)
    }

    /// fmi2GetBoolean and fmi3GetBoolean: true (1) or false (0), as C's int (FMI 2.0) or
    /// bool (FMI 3.0, one byte).
    pub fn get_boolean<B: From<bool>>(
        &mut self,
        vrs: &[u32],
        values: &mut [B],
    ) -> Result<(), Fault> {
        self.get_stored(Func::GetBoolean, "Boolean", vrs, values, |x| B::from(x != 0.0))
    }

    /// An Integer or Boolean Get: each value of `type_name`, as `read` turns it into C's type.
    fn get_stored<T>(
        &mut self,
        func: Func,
        type_name: &str,
        vrs: &[u32],
        values: &mut [T],
        read: fn(f64) -> T,
    ) -> Result<(), Fault> {
        self.require(func)?;
        self.refresh()?;
        for (vr, out) in vrs.iter().zip(values.iter_mut()) {
            self.variable(*vr, type_name)?;
            *out = read(self.fmu.model.values()[*vr as usize]);
        }
        Ok(())
    }

    /// Get/Set of a type this model has no variables of.
    pub fn no_variables_of_type(
        &self,
        func: Func,
        type_name: &str,
        vrs: &[u32],
    ) -> Result<(), Fault> {
        self.require(func)?;
        match vrs.first() {
            Some(vr) => self.variable(*vr, type_name).map(|_| ()),
            None => Ok(()),
        }
    }

    /// Checks that `vr` names a variable of `type_name` settable now and `x` obeys its rule.
    fn check_set(&self, vr: u32, type_name: &str, x: f64) -> Result<&'static Variable, Fault> {
        let v = self.variable(vr, type_name)?;
        if !v.settable_in(self.fmu.state) {
            return Err(refused(format!(
                "{} ({:?}, {:?}) cannot be set in state {}",
                v.name,
                v.causality,
                v.variability,
                self.fmu.state.name(self.fmu.standard)
            )));
        }
        v.check_value(x).map_err(refused)?;
        Ok(v)
    }

    /// Stores checked values. While stepping, a tunable parameter the model refuses is
    /// rolled back with the others of the call, and the call refused.
    fn store(&mut self, pairs: impl Iterator<Item = (u32, f64)>, tunes: bool) -> Result<(), Fault> {
        let before = (tunes && self.fmu.initialized).then(|| self.fmu.model.clone());
        let store = self.fmu.model.values_mut();
        for (vr, x) in pairs {
            store[vr as usize] = x;
            self.fmu.dirty = true;
        }
        if let Some(before) = before {
            if let Err(rule) = self.fmu.update() {
                self.fmu.model = before;
                return Err(refused(format!("{rule}; the values were not applied")));
            }
            self.fmu.dirty = false;
        }
        Ok(())
    }

    /// fmi2SetReal: all values are checked before any is stored.
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), Fault> {
        self.require(Func::SetReal)?;
        let mut tunes = false;
        for (vr, x) in vrs.iter().zip(values) {
            tunes |= self.check_set(*vr, "Real", *x)?.causality == Causality::Parameter;
        }
        self.store(vrs.iter().copied().zip(values.iter().copied()), tunes)
    }

    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), Fault> {
        self.set_stored(Func::SetInteger, "Integer", vrs, values, f64::from)
    }

    /// fmi2SetBoolean and fmi3SetBoolean: any nonzero value is true, as in C (an FMI 3.0
    /// bool is read as its byte, so a forged one is no undefined behaviour).
    pub fn set_boolean<B: Copy + Into<i32>>(
        &mut self,
        vrs: &[u32],
        values: &[B],
    ) -> Result<(), Fault> {
        self.set_stored(Func::SetBoolean, "Boolean", vrs, values, |b| {
            if b.into() != 0 {
                1.0
            } else {
                0.0
            }
        })
    }

    /// An Integer or Boolean Set: all values checked, as `stored` turns them into the value
    /// array's f64, before any is stored.
    fn set_stored<T: Copy>(
        &mut self,
        func: Func,
        type_name: &str,
        vrs: &[u32],
        values: &[T],
        stored: fn(T) -> f64,
    ) -> Result<(), Fault> {
        self.require(func)?;
        let mut tunes = false;
        for (vr, x) in vrs.iter().zip(values) {
            tunes |= self.check_set(*vr, type_name, stored(*x))?.causality == Causality::Parameter;
        }
        self.store(vrs.iter().copied().zip(values.iter().map(|x| stored(*x))), tunes)
    }
}

#[cfg(test)]
mod tests {
    use super::run_length;

    /// The run ends at the first gap wherever it is (in a chunk of eight or the rest), and
    /// at `max`.
    #[test]
    fn run_length_ends_at_the_first_gap_or_at_max() {
        assert_eq!(run_length(&[], 5), 0);
        for len in 1..20usize {
            for gap in 1..=len {
                let mut vrs: Vec<u32> = (5..5 + len as u32).collect();
                if gap < len {
                    vrs[gap] += 7;
                }
                assert_eq!(run_length(&vrs, usize::MAX), gap, "len {len}, gap at {gap}");
                assert_eq!(run_length(&vrs, 3), gap.min(3), "len {len}, gap at {gap}");
            }
        }
        // wrapping arithmetic, no overflow panic (in use max is a run within the table)
        assert_eq!(run_length(&[u32::MAX, 0, 1], 3), 3);
    }
}
