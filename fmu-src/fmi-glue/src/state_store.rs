//! The FMU states an instance handed out (fmi2GetFMUstate, fmi2DeSerializeFMUstate): owned
//! by the instance, freed with it (section 2.1.5: fmi2FreeInstance frees all memory the
//! FMU's functions allocated), and named to the importer by a [`Handle`], a number that is
//! never an address. A foreign, freed or forged fmi2FMUstate is therefore looked up, never
//! read: it is refused with a message that says which of these it is.

use std::collections::BTreeMap;
use std::num::NonZeroUsize;
use std::sync::atomic::{AtomicUsize, Ordering};

use super::instance::FmuState;
use super::serialize::fnv1a;
use super::Model;

/// The value of an fmi2FMUstate this glue hands out. The high bits lie in the kernel's half
/// of the address space (no user-space pointer has them), then come bits of the FMU's GUID,
/// then a per-library counter.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct Handle(NonZeroUsize);

#[cfg(target_pointer_width = "64")]
mod layout {
    pub const MARK: usize = 0xFA5E << 48;
    pub const MARK_MASK: usize = 0xFFFF << 48;
    pub const SALT_SHIFT: u32 = 32;
    pub const SALT_MASK: usize = 0xFFFF << SALT_SHIFT;
    pub const COUNTER_MASK: usize = 0xFFFF_FFFF;
}

#[cfg(target_pointer_width = "32")]
mod layout {
    pub const MARK: usize = 0b11 << 30;
    pub const MARK_MASK: usize = 0b11 << 30;
    pub const SALT_SHIFT: u32 = 24;
    pub const SALT_MASK: usize = 0x3F << SALT_SHIFT;
    pub const COUNTER_MASK: usize = 0xFF_FFFF;
}

use layout::*;

/// The most FMU states one instance holds at a time (far below the counter's range, so a
/// free handle is always found).
pub const MAX_LIVE: usize = 1 << 20;

/// Counts the handles of this library (one per loaded FMU binary), across its instances.
static COUNTER: AtomicUsize = AtomicUsize::new(0);

/// The instantiation token's bits in a handle: tells this FMU's states from another's of
/// this glue. A const fn: evaluate it in a `const { }` block (it hashes the whole table).
pub const fn salt<M: Model>() -> usize {
    ((fnv1a(&crate::token::bytes::<M>()) as usize) << SALT_SHIFT) & SALT_MASK
}

impl Handle {
    /// The handle an fmi2FMUstate value stands for; `None` for NULL.
    pub fn from_address(address: usize) -> Option<Handle> {
        NonZeroUsize::new(address).map(Handle)
    }

    pub fn address(self) -> usize {
        self.0.get()
    }
}

/// The FMU states of one instance, by handle.
pub struct StateStore<M: Model> {
    states: BTreeMap<Handle, FmuState<M>>,
}

impl<M: Model> Default for StateStore<M> {
    fn default() -> Self {
        StateStore { states: BTreeMap::new() }
    }
}

impl<M: Model> StateStore<M> {
    /// Keeps `state` under a handle no other live state of this library has; refuses past
    /// [`MAX_LIVE`] live states (a leaking importer gets an error, not an abort when memory
    /// runs out).
    pub fn insert(&mut self, state: FmuState<M>) -> Result<Handle, String> {
        if self.states.len() >= MAX_LIVE {
            return Err(format!(
                "this instance holds {MAX_LIVE} FMU states: free some (FreeFMUstate)"
            ));
        }
        let base = MARK | const { salt::<M>() };
        let handle = loop {
            let n = COUNTER.fetch_add(1, Ordering::Relaxed).wrapping_add(1) & COUNTER_MASK;
            let h = Handle(NonZeroUsize::new(base | n).expect("MARK is not zero"));
            if n != 0 && !self.states.contains_key(&h) {
                break h;
            }
        };
        self.states.insert(handle, state);
        Ok(handle)
    }

    pub fn get(&self, handle: Handle) -> Result<&FmuState<M>, String> {
        self.states.get(&handle).ok_or_else(|| Self::unknown(handle))
    }

    pub fn get_mut(&mut self, handle: Handle) -> Result<&mut FmuState<M>, String> {
        self.states.get_mut(&handle).ok_or_else(|| Self::unknown(handle))
    }

    pub fn remove(&mut self, handle: Handle) -> Result<FmuState<M>, String> {
        self.states.remove(&handle).ok_or_else(|| Self::unknown(handle))
    }

    pub fn len(&self) -> usize {
        self.states.len()
    }

    pub fn is_empty(&self) -> bool {
        self.states.is_empty()
    }

    /// Why `handle` is not a state of this instance. On 32-bit platforms user-space
    /// addresses can have the handles' high bits (a 32-bit process on a 64-bit kernel has
    /// all 4 GB), so a foreign pointer cannot be told apart there: the message says so.
    #[cold]
    fn unknown(handle: Handle) -> String {
        let a = handle.address();
        let wide = usize::BITS == 64;
        let why = if a & MARK_MASK != MARK {
            "it is not an FMU state this FMU handed out (a foreign or corrupted pointer)"
        } else if a & SALT_MASK != const { salt::<M>() } {
            if wide {
                "it is an FMU state of another FMU"
            } else {
                "it is an FMU state of another FMU, or a foreign or corrupted pointer"
            }
        } else if wide {
            "it was freed, or belongs to another instance of this FMU (serializing an FMU state \
             moves a state between instances)"
        } else {
            "it was freed, or belongs to another instance of this FMU (serializing an FMU state \
             moves a state between instances), or is a foreign or corrupted pointer"
        };
        format!("FMUstate {a:#x} is not a live FMU state of this instance: {why}")
    }
}
