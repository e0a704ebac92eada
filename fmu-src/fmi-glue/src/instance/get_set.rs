//! Get and Set of every variable type (FMI 2.0 section 2.1.7, FMI 3.0 section 2.2.6): the
//! value reference's type and causality checked, every value checked before any is stored.

use model_description::Causality;

use super::{refused, Instance};
use crate::state::{Func, Interface, Standard, State};
use crate::status::Fault;
use crate::values::{string_position, ValueStore};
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
        let store = self.fmu.values.reals();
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
        self.get_typed(Func::GetInteger, "Integer", vrs, values, |s, vr| s.integers()[vr])
    }

    /// fmi2GetBoolean and fmi3GetBoolean: true (1) or false (0), as C's int (FMI 2.0) or
    /// bool (FMI 3.0, one byte).
    pub fn get_boolean<B: From<bool>>(
        &mut self,
        vrs: &[u32],
        values: &mut [B],
    ) -> Result<(), Fault> {
        self.get_typed(Func::GetBoolean, "Boolean", vrs, values, |s, vr| B::from(s.booleans()[vr]))
    }

    /// fmi2GetString and fmi3GetString: copies of the values.
    pub fn get_string(&mut self, vrs: &[u32], values: &mut [String]) -> Result<(), Fault> {
        self.get_typed(Func::GetString, "String", vrs, values, |s, vr| {
            s.strings()[string_position(M::VARIABLES, vr)].clone()
        })
    }

    /// fmi2GetString and fmi3GetString through the C ABI: pointers to C strings the instance
    /// keeps until the next GetString or its freeing (FMI 2.0 section 2.1.7; FMI 3.0 section
    /// 2.2.6.2: valid until the next call for the instance).
    pub fn get_string_pointers(
        &mut self,
        vrs: &[u32],
        out: &mut [*const std::ffi::c_char],
    ) -> Result<(), Fault> {
        let mut values = vec![String::new(); vrs.len()];
        self.get_string(vrs, &mut values)?;
        // a stored String holds no NUL: SetString takes C strings, a state's are checked
        let strings = values.into_iter().map(|s| std::ffi::CString::new(s).unwrap_or_default());
        self.returned_strings = strings.collect();
        for (o, s) in out.iter_mut().zip(&self.returned_strings) {
            *o = s.as_ptr();
        }
        Ok(())
    }

    /// A Get of a type other than Real: each value of `type_name`, as `read` takes it from
    /// the store by value reference.
    fn get_typed<T>(
        &mut self,
        func: Func,
        type_name: &str,
        vrs: &[u32],
        values: &mut [T],
        read: impl Fn(&M::Values, usize) -> T,
    ) -> Result<(), Fault> {
        self.require(func)?;
        self.refresh()?;
        for (vr, out) in vrs.iter().zip(values.iter_mut()) {
            self.variable(*vr, type_name)?;
            *out = read(&self.fmu.values, *vr as usize);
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

    /// Checks that `vr` names a variable of `type_name` settable now.
    fn settable(&self, vr: u32, type_name: &str) -> Result<&'static Variable, Fault> {
        let v = self.variable(vr, type_name)?;
        if !v.settable_in(self.fmu.state) && !self.sets_a_state(vr) {
            return Err(refused(format!(
                "{} ({:?}, {:?}) cannot be set in state {}",
                v.name,
                v.causality,
                v.variability,
                self.fmu.state.name(self.fmu.standard)
            )));
        }
        Ok(v)
    }

    /// Model Exchange: a continuous-time state may be set by its value reference in
    /// continuous-time mode (FMI 2.0.5 section 3.2.3, fmi2SetReal condition 5; FMI 3.0.2
    /// section 3.2.1) and, under FMI 3.0, in Event Mode (section 2.3.5: states with reinit
    /// false).
    fn sets_a_state(&self, vr: u32) -> bool {
        let when = match self.fmu.state {
            State::ContinuousTimeMode => true,
            State::EventMode => self.fmu.standard == Standard::Fmi3,
            _ => false,
        };
        when && self.fmu.interface == Interface::ModelExchange && self.state_vrs.contains(&vr)
    }

    /// The continuous states among `vrs` take their `values` into the model's state
    /// vector, as fmi2SetContinuousStates would (the values were checked and stored).
    fn set_states_by_reference(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), Fault> {
        if self.fmu.interface == Interface::CoSimulation {
            return Ok(()); // no state is settable there
        }
        let nx = self.state_vrs.len();
        let mut x: Option<Vec<f64>> = None;
        for (vr, value) in vrs.iter().zip(values) {
            if let Some(k) = self.state_vrs.iter().position(|s| s == vr) {
                let state = self.fmu.model.continuous_state();
                let x = x.get_or_insert_with(|| state[..nx.min(state.len())].to_vec());
                if let Some(slot) = x.get_mut(k) {
                    *slot = *value;
                }
            }
        }
        if let Some(x) = x {
            self.fmu.model.set_continuous_state(&x).map_err(refused)?;
            self.fmu.dirty = true;
        }
        Ok(())
    }

    /// A Set of any type: every value reference settable now and every value within its
    /// variable's rule (`check`) before `write` stores any. While stepping, a tunable
    /// parameter the model refuses is rolled back with the others of the call, and the
    /// call refused.
    fn set_typed<T: Copy>(
        &mut self,
        (func, type_name): (Func, &str),
        vrs: &[u32],
        values: &[T],
        check: fn(&Variable, T) -> Result<(), String>,
        write: fn(&mut M::Values, usize, T),
    ) -> Result<(), Fault> {
        self.require(func)?;
        let mut tunes = false;
        for (vr, x) in vrs.iter().zip(values) {
            let v = self.settable(*vr, type_name)?;
            check(v, *x).map_err(refused)?;
            tunes |= v.causality == Causality::Parameter;
        }
        let before = (tunes && self.fmu.initialized)
            .then(|| (self.fmu.model.clone(), self.fmu.values.clone()));
        for (vr, x) in vrs.iter().zip(values) {
            write(&mut self.fmu.values, *vr as usize, *x);
            self.fmu.dirty = true;
        }
        if let Some((model, values)) = before {
            if let Err(rule) = self.fmu.update() {
                (self.fmu.model, self.fmu.values) = (model, values);
                return Err(refused(format!("{rule}; the values were not applied")));
            }
            self.fmu.dirty = false;
        }
        Ok(())
    }

    /// fmi2SetReal: all values are checked before any is stored.
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), Fault> {
        let write = |s: &mut M::Values, vr: usize, x: f64| s.reals_mut()[vr] = x;
        self.set_typed((Func::SetReal, "Real"), vrs, values, Variable::check_real, write)?;
        self.set_states_by_reference(vrs, values)
    }

    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), Fault> {
        let write = |s: &mut M::Values, vr: usize, x: i32| s.integers_mut()[vr] = x;
        self.set_typed((Func::SetInteger, "Integer"), vrs, values, Variable::check_integer, write)
    }

    /// fmi2SetBoolean and fmi3SetBoolean: any nonzero value is true, as in C (an FMI 3.0
    /// bool is read as its byte, so a forged one is no undefined behaviour).
    pub fn set_boolean<B: Copy + Into<i32>>(
        &mut self,
        vrs: &[u32],
        values: &[B],
    ) -> Result<(), Fault> {
        let write = |s: &mut M::Values, vr: usize, b: B| s.booleans_mut()[vr] = b.into() != 0;
        self.set_typed((Func::SetBoolean, "Boolean"), vrs, values, |_, _| Ok(()), write)
    }

    /// fmi2SetString and fmi3SetString: the FMU keeps copies of the values.
    pub fn set_string(&mut self, vrs: &[u32], values: &[&str]) -> Result<(), Fault> {
        let write = |s: &mut M::Values, vr: usize, x: &str| {
            s.strings_mut()[string_position(M::VARIABLES, vr)] = x.to_string()
        };
        self.set_typed((Func::SetString, "String"), vrs, values, |_, _| Ok(()), write)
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
