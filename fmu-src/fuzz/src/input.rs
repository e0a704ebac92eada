//! The input of one program: bytes, and numbers made from them.

/// The rest of the input; past its end every byte is 0.
pub struct Input<'a>(pub &'a [u8]);

impl Input<'_> {
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    pub fn byte(&mut self) -> u8 {
        match self.0.split_first() {
            Some((b, rest)) => {
                self.0 = rest;
                *b
            }
            None => 0,
        }
    }

    /// Mostly meaningful values, sometimes raw bits (NaN, inf, denormals).
    pub fn f64(&mut self) -> f64 {
        match self.byte() % 8 {
            0 => f64::from_bits(self.u64()),
            1 => -(self.byte() as f64) / 16.0,
            2 => 0.0,
            _ => self.byte() as f64 / 32.0,
        }
    }

    pub fn u64(&mut self) -> u64 {
        u64::from_le_bytes(std::array::from_fn(|_| self.byte()))
    }

    /// A value reference: any variable's, or one or two past the last (`time` in FMI 3.0,
    /// then unknown).
    pub fn vr(&mut self, n_vars: u32) -> u32 {
        self.byte() as u32 % (n_vars + 2)
    }

    /// Cuts a serialized state at a random length and sometimes flips a byte: the length to
    /// hand to the deserializer.
    pub fn mangle(&mut self, buf: &mut [u8]) -> usize {
        let size = buf.len();
        let cut = if self.byte() & 1 == 0 { size } else { self.byte() as usize % (size + 1) };
        if cut > 0 && self.byte() & 1 == 0 {
            let at = self.byte() as usize % cut;
            buf[at] ^= self.byte();
        }
        cut
    }
}

/// A status of either standard: OK, Warning, Discard or Error, never Fatal (a caught panic)
/// or a value outside the enum.
pub fn check(status: i32) {
    assert!((0..=3).contains(&status), "status {status}: fatal or out of range");
}
