//! The serialized FMU state (fmi2SerializeFMUstate, FMI 2.0 section 2.1.8;
//! fmi3SerializeFMUState, FMI 3.0 section 2.2.6.4): one versioned, self-checking
//! little-endian byte format for both standards, tagged with the one it was taken through.
//!
//! ```text
//! magic "RSFMU2ST" | version u32 | total length u64 | GUID (u32 length + bytes)
//! | interface u8 (0 ME, 1 CS) | standard u8 (2 FMI 2.0, 3 FMI 3.0) | FMI state u8 (index in State::ALL) | flags u8 (stop time defined, dirty, wants to terminate, initialized, tolerance defined)
//! | time f64 | start time f64 | stop time f64 | tolerance f64
//! | n u32 + the n settable values (parameters and inputs, table order), each by its type:
//!   Real f64, Integer i32, Boolean u8 (0 or 1), String u32 length + UTF-8 bytes
//! | m u32 + m state values f64
//! | digest u64 of the model's external data (Model::external_data; 0: none)
//! | FNV-1a 64 checksum of everything before it
//! ```
//! Values are bit copies, so a restored instance continues bit-identically.

use super::instance::FmuState;
use super::state::{Interface, Standard, State};
use super::values::{string_position, ValueStore};
use super::variables::VariableKind;
use super::Model;

const MAGIC: &[u8; 8] = b"RSFMU2ST";
/// 7: the digest of the model's external data; 6: the experiment's start time; 5: values by
/// type (4 and before: every value an f64)
const VERSION: u32 = 7;

/// FNV-1a, 64 bits: the state's checksum, and (at compile time) the GUID bits of handles.
pub(crate) const fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    let mut i = 0;
    while i < bytes.len() {
        h = (h ^ bytes[i] as u64).wrapping_mul(0x100_0000_01b3);
        i += 1;
    }
    h
}

/// The settable variables' value references (parameters and inputs), in table order.
fn settable<M: Model>() -> impl Iterator<Item = usize> {
    (0..M::VARIABLES.len()).filter(|i| M::VARIABLES[*i].is_settable())
}

/// Appends the value of variable `vr` by its type.
fn write_value<M: Model>(b: &mut Vec<u8>, values: &M::Values, vr: usize) {
    match M::VARIABLES[vr].kind {
        VariableKind::Real { .. } => b.extend_from_slice(&values.reals()[vr].to_le_bytes()),
        VariableKind::Integer { .. } => b.extend_from_slice(&values.integers()[vr].to_le_bytes()),
        VariableKind::Boolean { .. } => b.push(values.booleans()[vr] as u8),
        VariableKind::String { .. } => {
            let text = values.strings()[string_position(M::VARIABLES, vr)].as_bytes();
            b.extend_from_slice(&(text.len() as u32).to_le_bytes());
            b.extend_from_slice(text);
        }
    }
}

/// Reads the value of variable `vr` into `values`, refusing one its rule forbids.
fn read_value<M: Model>(r: &mut Reader, values: &mut M::Values, vr: usize) -> Result<(), String> {
    let v = &M::VARIABLES[vr];
    let in_state = |e: String| format!("{e} in the state");
    match v.kind {
        VariableKind::Real { .. } => {
            let x = r.f64()?;
            v.check_real(x).map_err(in_state)?;
            values.reals_mut()[vr] = x;
        }
        VariableKind::Integer { .. } => {
            let x = r.u32()? as i32;
            v.check_integer(x).map_err(in_state)?;
            values.integers_mut()[vr] = x;
        }
        VariableKind::Boolean { .. } => match r.take(1)?[0] {
            b @ (0 | 1) => values.booleans_mut()[vr] = b == 1,
            b => {
                return Err(in_state(format!("{} = {b} is neither false (0) nor true (1)", v.name)))
            }
        },
        VariableKind::String { .. } => {
            let n = r.u32()? as usize;
            let text = std::str::from_utf8(r.take(n)?)
                .map_err(|_| in_state(format!("{} is not UTF-8", v.name)))?;
            if text.contains('\0') {
                return Err(in_state(format!("{} holds a NUL character", v.name)));
            }
            values.strings_mut()[string_position(M::VARIABLES, vr)] = text.to_string();
        }
    }
    Ok(())
}

impl<M: Model> FmuState<M> {
    pub fn to_bytes(&self) -> Vec<u8> {
        let guid = crate::token::token::<M>().as_bytes();
        let x = self.model.continuous_state();
        let n = settable::<M>().count();
        let mut b = Vec::with_capacity(64 + guid.len() + 8 * (n + x.len()));
        b.extend_from_slice(MAGIC);
        b.extend_from_slice(&VERSION.to_le_bytes());
        b.extend_from_slice(&0u64.to_le_bytes()); // length, patched below
        b.extend_from_slice(&(guid.len() as u32).to_le_bytes());
        b.extend_from_slice(guid);
        b.push(self.interface as u8);
        b.push(self.standard as u8);
        let code = State::ALL.iter().position(|s| *s == self.state).expect("listed");
        b.push(code as u8);
        let flags = self.stop_time.is_some() as u8
            | (self.dirty as u8) << 1
            | (self.wants_to_terminate as u8) << 2
            | (self.initialized as u8) << 3
            | (self.tolerance.is_some() as u8) << 4;
        b.push(flags);
        b.extend_from_slice(&self.time.to_le_bytes());
        b.extend_from_slice(&self.start_time.to_le_bytes());
        b.extend_from_slice(&self.stop_time.unwrap_or(0.0).to_le_bytes());
        b.extend_from_slice(&self.tolerance.unwrap_or(0.0).to_le_bytes());
        b.extend_from_slice(&(n as u32).to_le_bytes());
        for vr in settable::<M>() {
            write_value::<M>(&mut b, &self.values, vr);
        }
        b.extend_from_slice(&(x.len() as u32).to_le_bytes());
        for v in x {
            b.extend_from_slice(&v.to_le_bytes());
        }
        let digest = self.model.external_data().map_or(0, |d| d.0);
        b.extend_from_slice(&digest.to_le_bytes());
        let total = (b.len() + 8) as u64;
        b[12..20].copy_from_slice(&total.to_le_bytes());
        let sum = fnv1a(&b);
        b.extend_from_slice(&sum.to_le_bytes());
        b
    }

    /// Reads a buffer written by [`FmuState::to_bytes`] (bytes past its length are ignored);
    /// anything else is refused with the reason. The model is given the instance's
    /// `resources` folder before the state is evaluated (a model may read files there).
    pub fn from_bytes(buffer: &[u8], resources: Option<&std::path::Path>) -> Result<Self, String> {
        if buffer.len() < 20 + 8 || &buffer[..8] != MAGIC {
            return Err("not a serialized state of this FMU (no RSFMU2ST header)".into());
        }
        let version = u32::from_le_bytes(buffer[8..12].try_into().expect("4 bytes"));
        if version != VERSION {
            return Err(format!(
                "serialization version {version}, this FMU reads {VERSION} (a state serialized \
                 by another release of this FMU: restore it with that release)"
            ));
        }
        let total = u64::from_le_bytes(buffer[12..20].try_into().expect("8 bytes"));
        if total > buffer.len() as u64 || total < 28 {
            return Err(format!(
                "buffer of {} bytes, the state says {total} (truncated or corrupted)",
                buffer.len()
            ));
        }
        let bytes = &buffer[..total as usize];
        let mut r = Reader { bytes, at: 20 };
        let (body, sum) = bytes.split_at(bytes.len() - 8);
        if fnv1a(body) != u64::from_le_bytes(sum.try_into().expect("8 bytes")) {
            return Err("checksum mismatch: the buffer is corrupted".into());
        }
        let guid_len = r.u32()? as usize;
        let guid = r.take(guid_len)?;
        if guid != crate::token::token::<M>().as_bytes() {
            return Err("the state belongs to another FMU (GUID differs)".into());
        }
        let interface = match r.take(1)?[0] {
            0 => Interface::ModelExchange,
            1 => Interface::CoSimulation,
            k => return Err(format!("invalid interface code {k}")),
        };
        let standard = match r.take(1)?[0] {
            2 => Standard::Fmi2,
            3 => Standard::Fmi3,
            k => return Err(format!("invalid FMI version code {k}")),
        };
        let code = r.take(1)?[0];
        let state = State::of(interface, standard)
            .find(|s| State::ALL.get(code as usize) == Some(s) && *s != State::Fatal)
            .ok_or_else(|| format!("invalid FMI state code {code} for {interface:?}"))?;
        let flags = r.take(1)?[0];
        let time = r.f64()?;
        let start = r.f64()?;
        let stop = r.f64()?;
        let tolerance = r.f64()?;
        if flags & 16 != 0 && !(tolerance.is_finite() && tolerance > 0.0) {
            return Err(format!("tolerance = {tolerance:?} in the state: a forged state"));
        }
        let mut restored = FmuState::<M>::fresh(interface, standard);
        restored.model.set_resources(resources);
        let (n, want) = (r.u32()? as usize, settable::<M>().count());
        if n != want {
            return Err(format!("{n} values, this FMU has {want}"));
        }
        for vr in settable::<M>() {
            read_value::<M>(&mut r, &mut restored.values, vr)?;
        }
        let x = r.list()?;
        if x.iter().any(|v| !v.is_finite()) || !time.is_finite() || !start.is_finite() {
            return Err("the state holds a non-finite number".into());
        }
        if flags & 1 != 0 && (stop.is_nan() || stop < start) {
            return Err(format!("stop time {stop:?} before the start {start:?}: a forged state"));
        }
        // the whole state: the state vector and the memory after it (Model::continuous_state)
        let whole = restored.model.continuous_state().len();
        if x.len() != whole {
            return Err(format!("{} state values, the model's state has {whole}", x.len()));
        }
        restored.model.set_continuous_state(&x)?;
        let digest = r.u64()?;
        if r.at != body.len() {
            return Err(format!("{} bytes after the state's end", body.len() - r.at));
        }
        let initialized = flags & 8 != 0;
        let before_end_of_init = matches!(state, State::Instantiated | State::InitializationMode);
        if state != State::Error && initialized == before_end_of_init {
            return Err(format!(
                "the state says {} and initialized = {initialized}: a forged state",
                state.name(standard)
            ));
        }
        restored.state = state;
        restored.time = time;
        restored.start_time = start;
        restored.stop_time = (flags & 1 != 0).then_some(stop);
        restored.tolerance = (flags & 16 != 0).then_some(tolerance);
        restored.wants_to_terminate = flags & 4 != 0;
        restored.initialized = initialized;
        // The rules of initialization and fmi2SetReal hold for what is restored: an
        // initialized state is evaluated now (a state before initialization ends is
        // checked at fmi2ExitInitializationMode, like values set then).
        if initialized && state != State::Error {
            restored.update().map_err(|e| format!("the state breaks a rule of the model: {e}"))?;
            restored.dirty = false;
            let (now, what) = restored
                .model
                .external_data()
                .unwrap_or_else(|| (0, "the model's external data".into()));
            if now != digest {
                return Err(format!(
                    "{what} differs from what the state was taken on (its digest is \
                     {now:016x}, the state's {digest:016x}): a state continues only on the data \
                     it was taken on"
                ));
            }
        } else {
            restored.dirty = true;
        }
        Ok(restored)
    }
}

/// Recomputes the checksum of a serialized state (tests forge states with it).
#[cfg(test)]
pub(crate) fn reseal(bytes: &mut [u8]) {
    let n = bytes.len() - 8;
    let sum = fnv1a(&bytes[..n]);
    bytes[n..].copy_from_slice(&sum.to_le_bytes());
}

struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        let end = self.at.checked_add(n).filter(|e| *e <= self.bytes.len() - 8);
        let end = end.ok_or("the buffer ends inside the state (truncated)")?;
        let s = &self.bytes[self.at..end];
        self.at = end;
        Ok(s)
    }
    fn u32(&mut self) -> Result<u32, String> {
        Ok(u32::from_le_bytes(self.take(4)?.try_into().expect("4 bytes")))
    }
    fn u64(&mut self) -> Result<u64, String> {
        Ok(u64::from_le_bytes(self.take(8)?.try_into().expect("8 bytes")))
    }
    fn f64(&mut self) -> Result<f64, String> {
        Ok(f64::from_bits(self.u64()?))
    }
    fn list(&mut self) -> Result<Vec<f64>, String> {
        let n = self.u32()? as usize;
        if n > (self.bytes.len() - self.at) / 8 {
            return Err("the buffer ends inside the state (truncated)".into());
        }
        (0..n).map(|_| self.f64()).collect()
    }
}
