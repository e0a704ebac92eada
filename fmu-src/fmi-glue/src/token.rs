//! The instantiation token (FMI 2.0 `guid`, "fingerprint of xml-file content to verify that
//! xml-file and C-functions are compatible", section 2.2.1; FMI 3.0 `instantiationToken`,
//! section 2.4.1): computed at compile time from what the model description says (the model's
//! names and description, units, default experiment, every variable with its type, causality,
//! variability, unit, start, bounds and role, the interfaces' flags and the glue's version),
//! so that the library and the XML agree by construction and any change of the table changes
//! the token. A start value computed at run time (from another model's initial state) enters
//! by its kind only.

use crate::variables::{Role, Start, Variable, VariableKind};
use crate::{Model, ModelInfo};

/// FNV-1a over a stream of fields, each ended by its length, so that no two streams of
/// different fields hash alike by concatenation.
#[derive(Clone, Copy)]
struct Hash(u64);

impl Hash {
    const fn bytes(self, b: &[u8]) -> Hash {
        let mut h = self.0;
        let mut i = 0;
        while i < b.len() {
            h = (h ^ b[i] as u64).wrapping_mul(0x100_0000_01b3);
            i += 1;
        }
        Hash(h).raw(b.len() as u64)
    }
    const fn raw(self, x: u64) -> Hash {
        let b = x.to_le_bytes();
        let mut h = self.0;
        let mut i = 0;
        while i < 8 {
            h = (h ^ b[i] as u64).wrapping_mul(0x100_0000_01b3);
            i += 1;
        }
        Hash(h)
    }
    const fn text(self, s: &str) -> Hash {
        self.bytes(s.as_bytes())
    }
    const fn option(self, s: Option<&str>) -> Hash {
        match s {
            Some(s) => self.raw(1).text(s),
            None => self.raw(0),
        }
    }
    const fn flag(self, b: bool) -> Hash {
        self.raw(b as u64)
    }
}

const fn variable(h: Hash, v: &Variable) -> Hash {
    let h = h.text(v.name).text(v.description);
    let h = h.raw(v.causality as u64).raw(v.variability as u64);
    let h = match v.kind {
        VariableKind::Real { unit, start } => {
            let h = h.raw(1).option(unit);
            match start {
                Some(Start::Value(x)) => h.raw(1).raw(x.to_bits()),
                Some(Start::Computed(_)) => h.raw(2),
                None => h.raw(0),
            }
        }
        VariableKind::Integer { start, min, max } => {
            let h = h.raw(2).raw(min as u64).raw(max as u64);
            match start {
                Some(x) => h.raw(1).raw(x as u64),
                None => h.raw(0),
            }
        }
        VariableKind::Boolean { start } => match start {
            Some(b) => h.raw(3).raw(1).flag(b),
            None => h.raw(3).raw(0),
        },
        VariableKind::String { start, .. } => h.raw(4).option(start),
    };
    match v.role {
        Role::Plain => h.raw(0),
        Role::Derivative(state) => h.raw(1).text(state),
        Role::EventIndicator => h.raw(2),
        Role::Switch => h.raw(3),
    }
}

/// The fingerprint of a model's description: `{8-4-4-4-12}` lowercase hex of 128 bits.
pub const fn fingerprint(info: &ModelInfo, table: &[Variable], needs_step: bool) -> [u8; 38] {
    let mut h = Hash(0xcbf2_9ce4_8422_2325).text("fmi-glue instantiation token 1");
    h = h.text(env!("CARGO_PKG_VERSION"));
    h = h.text(info.model_name).text(info.model_identifier).text(info.description);
    h = h.text(info.author).text(info.version).text(info.generation_tool);
    let mut i = 0;
    while i < info.units.len() {
        let (u, b) = (&info.units[i], &info.units[i].base);
        h = h.text(u.name).raw(b.kg as u64).raw(b.m as u64).raw(b.s as u64).raw(b.a as u64);
        h = h.raw(b.k as u64).raw(b.mol as u64).raw(b.cd as u64).raw(b.rad as u64);
        i += 1;
    }
    let e = &info.default_experiment;
    h = h.raw(e.start_time.to_bits()).raw(e.stop_time.to_bits());
    h = h.raw(e.step_size.to_bits()).raw(e.tolerance.to_bits());
    let cs = &info.capabilities;
    h = h.flag(cs.can_handle_variable_communication_step_size).flag(cs.can_interpolate_inputs);
    h = h.raw(cs.max_output_derivative_order as u64).flag(cs.can_run_asynchronuously);
    h = h.flag(cs.can_get_and_set_fmu_state).flag(cs.can_serialize_fmu_state);
    h = h.flag(cs.provides_directional_derivative);
    h = h.flag(cs.can_be_instantiated_only_once_per_process);
    h = h.flag(cs.can_not_use_memory_management_functions);
    h = h.flag(needs_step);
    i = 0;
    while i < table.len() {
        h = variable(h, &table[i]);
        i += 1;
    }
    let (a, b) = (h.0, h.raw(0x5eed).0);
    let mut out = *b"{00000000-0000-0000-0000-000000000000}";
    let mut bits = [0u8; 16];
    let (a, b) = (a.to_be_bytes(), b.to_be_bytes());
    i = 0;
    while i < 8 {
        (bits[i], bits[8 + i]) = (a[i], b[i]);
        i += 1;
    }
    let (mut at, mut k) = (1, 0);
    while k < 16 {
        if out[at] == b'-' {
            at += 1;
        }
        let hex = b"0123456789abcdef";
        out[at] = hex[(bits[k] >> 4) as usize];
        out[at + 1] = hex[(bits[k] & 15) as usize];
        (at, k) = (at + 2, k + 1);
    }
    out
}

/// The fingerprint of `M`'s description; evaluate it in a `const { }` block (it hashes the
/// whole table).
pub const fn bytes<M: Model>() -> [u8; 38] {
    fingerprint(&M::INFO, M::VARIABLES, M::NEEDS_COMPLETED_INTEGRATOR_STEP)
}

/// `M`'s instantiation token, as its model description states it.
pub fn token<M: Model>() -> &'static str {
    let b: &'static [u8; 38] = const { &bytes::<M>() };
    // ASCII by construction
    std::str::from_utf8(b).unwrap_or("{not a token}")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tests::{Dahlquist, VARIABLES};

    fn text(b: [u8; 38]) -> String {
        String::from_utf8(b.to_vec()).unwrap()
    }

    /// The token has the GUID form and is the same every time.
    #[test]
    fn the_token_is_a_guid_shaped_fingerprint() {
        let t = token::<Dahlquist>();
        assert_eq!(t.len(), 38);
        assert!(t.starts_with('{') && t.ends_with('}'));
        let groups: Vec<usize> = t[1..37].split('-').map(str::len).collect();
        assert_eq!(groups, [8, 4, 4, 4, 12]);
        assert!(t[1..37].chars().all(|c| c == '-' || c.is_ascii_hexdigit()));
        assert_eq!(t, text(bytes::<Dahlquist>()));
    }

    /// Any change to what the description says changes the token: one attribute of one
    /// variable, a variable more, the model's name, a unit, the experiment.
    #[test]
    fn any_change_of_the_description_changes_the_token() {
        let info = Dahlquist::INFO;
        let base = text(fingerprint(&info, VARIABLES, false));
        let mut changed = Vec::new();
        let mut table = VARIABLES.to_vec();
        table[0] = table[0].described("another description");
        changed.push(text(fingerprint(&info, &table, false)));
        let mut table = VARIABLES.to_vec();
        table[2] = Variable::local("x", None, "The decaying value");
        changed.push(text(fingerprint(&info, &table, false)));
        let mut table = VARIABLES.to_vec();
        table[0] = Variable::parameter("k", Some("1/s"), 2.0, "Decay rate").tunable();
        changed.push(text(fingerprint(&info, &table, false)));
        let mut table = VARIABLES.to_vec();
        table.push(Variable::output("y", None, "one more"));
        changed.push(text(fingerprint(&info, &table, false)));
        changed.push(text(fingerprint(&ModelInfo { model_name: "D", ..info }, VARIABLES, false)));
        changed.push(text(fingerprint(&ModelInfo { units: &[], ..info }, VARIABLES, false)));
        let mut e = info.default_experiment;
        e.stop_time = 2.0;
        changed.push(text(fingerprint(
            &ModelInfo { default_experiment: e, ..info },
            VARIABLES,
            false,
        )));
        changed.push(text(fingerprint(&info, VARIABLES, true)));
        for (k, t) in changed.iter().enumerate() {
            assert_ne!(*t, base, "change {k} kept the token");
        }
        let distinct: std::collections::HashSet<&String> = changed.iter().collect();
        assert_eq!(distinct.len(), changed.len());
    }
}
