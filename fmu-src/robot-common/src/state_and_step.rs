//! A model's state vector and the adaptive solver's carried step, kept as one array.

use nalgebra::SVector;

/// A model's state vector and, after it, the step size the adaptive solver carries to the
/// next communication step (0: none yet), in one array: what [`Model::continuous_state`]
/// hands to an FMU state. `M` is the state vector's length plus one.
///
/// [`Model::continuous_state`]: fmi_glue::Model::continuous_state
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StateAndStep<const M: usize>(SVector<f64, M>);

impl<const M: usize> Default for StateAndStep<M> {
    fn default() -> Self {
        StateAndStep(SVector::zeros())
    }
}

impl<const M: usize> StateAndStep<M> {
    pub fn state<const N: usize>(&self) -> SVector<f64, N> {
        const { assert!(N + 1 == M, "a state vector of M - 1 values") };
        self.0.fixed_rows::<N>(0).into_owned()
    }

    pub fn carried_step(&self) -> f64 {
        self.0[M - 1]
    }

    pub fn keep<const N: usize>(&mut self, state: &SVector<f64, N>, carried_step: f64) {
        const { assert!(N + 1 == M, "a state vector of M - 1 values") };
        self.0.fixed_rows_mut::<N>(0).copy_from(state);
        self.0[M - 1] = carried_step;
    }

    pub fn as_slice(&self) -> &[f64] {
        self.0.as_slice()
    }

    /// [`Model::set_continuous_state`]: all `M` values (an FMU state), or the state vector
    /// alone (Model Exchange), which keeps the carried step. A carried step that is negative
    /// or not finite is refused (a forged FMU state may hold anything).
    ///
    /// [`Model::set_continuous_state`]: fmi_glue::Model::set_continuous_state
    pub fn restore(&mut self, x: &[f64], model: &str) -> Result<(), String> {
        if x.len() != M && x.len() != M - 1 {
            return Err(format!("{} state values, the {model} has {}", x.len(), M - 1));
        }
        if let Some(&h) = x.get(M - 1) {
            if !(h.is_finite() && h >= 0.0) {
                return Err(format!(
                    "the carried step size {h:?} must be finite and >= 0 (a forged state)"
                ));
            }
            self.0[M - 1] = h;
        }
        self.0.rows_mut(0, M - 1).copy_from_slice(&x[..M - 1]);
        Ok(())
    }
}
