//! Strings kept in program memory on the AVR (a Harvard machine copies ordinary constants to its
//! 1 KB of RAM). [`pstr!`](crate::pstr) places a byte string in `.progmem.data` on AVR and reads
//! it back with `lpm`; elsewhere it is an ordinary static.

/// A byte string in program memory (AVR) or ordinary memory (elsewhere).
#[derive(Clone, Copy)]
pub struct PStr {
    ptr: *const u8,
    len: u8,
}

// SAFETY: points to an immutable static.
unsafe impl Sync for PStr {}

impl PStr {
    /// Wraps a static; use [`pstr!`](crate::pstr), which puts it in program memory.
    ///
    /// # Safety
    /// `ptr..ptr+len` must be an immutable `'static` byte array, in program memory on AVR.
    pub const unsafe fn new(ptr: *const u8, len: u8) -> Self {
        PStr { ptr, len }
    }
    /// Length in bytes.
    pub fn len(&self) -> usize {
        self.len as usize
    }
    /// Whether the string is empty.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
    /// Byte `i` (`i < len`).
    #[inline]
    pub fn byte(&self, i: usize) -> u8 {
        // SAFETY: in bounds of the static by the caller's loop (see `bytes`), and `new`'s contract.
        unsafe { read(self.ptr.add(i)) }
    }
    /// Calls `f` for each byte.
    #[inline]
    pub fn for_each(&self, mut f: impl FnMut(u8)) {
        for i in 0..self.len() {
            f(self.byte(i));
        }
    }
}

#[cfg(target_arch = "avr")]
#[inline(always)]
unsafe fn read(p: *const u8) -> u8 {
    let b: u8;
    // SAFETY: `lpm` reads program memory at Z; no side effects.
    unsafe { core::arch::asm!("lpm {0}, Z", out(reg) b, in("Z") p, options(pure, readonly, nostack, preserves_flags)) };
    b
}

#[cfg(not(target_arch = "avr"))]
#[inline(always)]
unsafe fn read(p: *const u8) -> u8 {
    // SAFETY: see `PStr::new`.
    unsafe { *p }
}

/// A [`PStr`] for a constant byte string (a literal or a `&[u8]` constant such as those of
/// [`text`](crate::text); at most 255 bytes), in program memory on AVR.
#[macro_export]
macro_rules! pstr {
    ($s:expr) => {{
        const B: &[u8] = $s;
        const N: usize = B.len();
        #[cfg_attr(target_arch = "avr", link_section = ".progmem.data")]
        static S: [u8; N] = {
            let mut a = [0u8; N];
            let mut i = 0;
            while i < N {
                a[i] = B[i];
                i += 1;
            }
            a
        };
        // SAFETY: `S` is an immutable static (in program memory on AVR); N ≤ 255 by the assert.
        const _: () = assert!(N <= 255);
        unsafe { $crate::pgm::PStr::new(S.as_ptr(), N as u8) }
    }};
}

#[cfg(test)]
mod tests {
    #[test]
    fn reads_back() {
        let p = crate::pstr!(b"!BOOT\r\n");
        let q = crate::pstr!(crate::text::BOOT);
        assert_eq!(q.len(), crate::text::BOOT.len());
        let mut v = [0u8; 7];
        let mut i = 0;
        p.for_each(|b| {
            v[i] = b;
            i += 1;
        });
        assert_eq!(&v, b"!BOOT\r\n");
        assert_eq!(p.len(), 7);
    }
}
