//! Exact decimal output for the serial protocol: `f32` with two decimals, integers, and a small
//! fixed line buffer. `ufmt` prints no floats and `core::fmt` is too large for the ATmega168.
//!
//! [`write_f32_2`] prints the value of the `f32` correctly rounded to two decimals (ties to even,
//! as C's `printf("%.2f")` and Rust's `{:.2}` do), computed in integer arithmetic from the bits,
//! so that no float operation can add error.

/// A byte sink (the serial port, or a buffer in tests).
pub trait Sink {
    /// Queues `bytes` for output (may block until there is room).
    fn write_bytes(&mut self, bytes: &[u8]);
}

/// Writes a `u32` in decimal.
pub fn write_u32<S: Sink + ?Sized>(s: &mut S, mut v: u32) {
    let mut buf = [0u8; 10];
    let mut i = buf.len();
    loop {
        i -= 1;
        buf[i] = b'0' + (v % 10) as u8;
        v /= 10;
        if v == 0 {
            break;
        }
    }
    s.write_bytes(&buf[i..]);
}

/// Writes an `i32` in decimal.
pub fn write_i32<S: Sink + ?Sized>(s: &mut S, v: i32) {
    if v < 0 {
        s.write_bytes(b"-");
    }
    write_u32(s, v.unsigned_abs());
}

/// `|x|·100` correctly rounded to an integer (ties to even), or `None` when it does not fit a
/// `u32` (|x| ≥ 42 949 672.95) or `x` is not finite.
pub fn hundredths(x: f32) -> Option<u32> {
    let bits = x.to_bits() & 0x7fff_ffff;
    let exp = (bits >> 23) as i32;
    if exp == 0xff {
        return None;
    }
    let frac = bits & 0x007f_ffff;
    // |x| = m · 2^e with m < 2^24.
    let (m, e) = if exp == 0 {
        (frac, -149)
    } else {
        (frac | 0x0080_0000, exp - 150)
    };
    if m == 0 {
        return Some(0);
    }
    let n = m * 100; // < 2^31: exact.
    if e >= 0 {
        // n << e fits a u32 iff n has at least e leading zeros.
        return if (n.leading_zeros() as i32) >= e {
            Some(n << e)
        } else {
            None
        };
    }
    let s = (-e) as u32;
    if s >= 32 {
        // n < 2^31 ≤ 2^(s−1): below one half.
        return Some(0);
    }
    let q = n >> s;
    let rem = n & ((1u32 << s) - 1);
    let half = 1u32 << (s - 1);
    if rem > half || (rem == half && q & 1 == 1) {
        Some(q + 1)
    } else {
        Some(q)
    }
}

/// Writes `x` with exactly two decimals (`-12.35`, `0.00`); `nan`, `inf`, `-inf` and `ovf`
/// (|x| ≥ 42 949 672.95) for values that have no such form. A value that rounds to zero is
/// printed without a sign.
pub fn write_f32_2<S: Sink + ?Sized>(s: &mut S, x: f32) {
    if x.is_nan() {
        s.write_bytes(b"nan");
        return;
    }
    let neg = x.is_sign_negative();
    match hundredths(x) {
        None => {
            if neg {
                s.write_bytes(b"-");
            }
            s.write_bytes(if x.is_infinite() { b"inf" } else { b"ovf" });
        }
        Some(h) => {
            if neg && h != 0 {
                s.write_bytes(b"-");
            }
            write_u32(s, h / 100);
            let r = (h % 100) as u8;
            s.write_bytes(&[b'.', b'0' + r / 10, b'0' + r % 10]);
        }
    }
}

/// A fixed-capacity byte buffer implementing [`Sink`] (bytes past the capacity are dropped and
/// counted); used by host tests and to assemble lines.
#[derive(Clone, Debug)]
pub struct LineBuf<const N: usize> {
    buf: [u8; N],
    len: usize,
    dropped: usize,
}

impl<const N: usize> Default for LineBuf<N> {
    fn default() -> Self {
        Self {
            buf: [0; N],
            len: 0,
            dropped: 0,
        }
    }
}

impl<const N: usize> LineBuf<N> {
    /// The bytes written so far.
    pub fn as_bytes(&self) -> &[u8] {
        &self.buf[..self.len]
    }
    /// How many bytes did not fit.
    pub fn dropped(&self) -> usize {
        self.dropped
    }
    /// Empties the buffer.
    pub fn clear(&mut self) {
        self.len = 0;
        self.dropped = 0;
    }
}

impl<const N: usize> Sink for LineBuf<N> {
    fn write_bytes(&mut self, bytes: &[u8]) {
        for &b in bytes {
            if self.len < N {
                self.buf[self.len] = b;
                self.len += 1;
            } else {
                self.dropped += 1;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use std::format;
    use std::string::String;

    fn f2(x: f32) -> String {
        let mut b = LineBuf::<32>::default();
        write_f32_2(&mut b, x);
        String::from_utf8(b.as_bytes().to_vec()).unwrap()
    }

    #[test]
    fn hand_values() {
        assert_eq!(f2(0.0), "0.00");
        assert_eq!(f2(-0.0), "0.00");
        assert_eq!(f2(1.0), "1.00");
        assert_eq!(f2(-179.994), "-179.99");
        assert_eq!(f2(179.995_f32), "179.99"); // 179.995 as f32 is 179.994995…
        assert_eq!(f2(0.125), "0.12"); // exact tie → even
        assert_eq!(f2(0.375), "0.38"); // exact tie → even
        assert_eq!(f2(-0.004), "0.00");
        assert_eq!(f2(-0.005), "0.00"); // −0.005 as f32 is −0.00499999988…
        assert_eq!(f2(-0.0051), "-0.01");
        assert_eq!(f2(12.345_678), "12.35");
        assert_eq!(f2(f32::NAN), "nan");
        assert_eq!(f2(f32::INFINITY), "inf");
        assert_eq!(f2(f32::NEG_INFINITY), "-inf");
        assert_eq!(f2(1e10), "ovf");
        assert_eq!(f2(42_949_672.0), "42949672.00");
        assert_eq!(f2(f32::MIN_POSITIVE / 8.0), "0.00");
        assert_eq!(f2(16_777_216.0), "16777216.00");
    }

    #[test]
    fn integers() {
        let mut b = LineBuf::<64>::default();
        write_i32(&mut b, i32::MIN);
        b.write_bytes(b",");
        write_u32(&mut b, u32::MAX);
        b.write_bytes(b",");
        write_i32(&mut b, 0);
        assert_eq!(b.as_bytes(), b"-2147483648,4294967295,0");
    }

    #[test]
    fn line_buffer_counts_overflow() {
        let mut b = LineBuf::<3>::default();
        b.write_bytes(b"abcde");
        assert_eq!(b.as_bytes(), b"abc");
        assert_eq!(b.dropped(), 2);
    }

    /// Agreement with Rust's exact `{:.2}` (correct rounding, ties to even) over many bit patterns.
    #[test]
    fn matches_core_fmt_exhaustively_sampled() {
        let mut state = 0x1234_5678_u32;
        for i in 0..400_000u32 {
            // xorshift over all bit patterns, plus a dense sweep of the angle range.
            state ^= state << 13;
            state ^= state >> 17;
            state ^= state << 5;
            let x = if i % 2 == 0 {
                f32::from_bits(state)
            } else {
                (i as f32 - 200_000.0) * 0.001_7
            };
            if !x.is_finite() || x.abs() >= 42_949_672.0 {
                continue;
            }
            let mut want = format!("{x:.2}");
            if want == "-0.00" {
                want = String::from("0.00");
            }
            assert_eq!(f2(x), want, "x = {x:e} (bits {:#x})", x.to_bits());
        }
    }
}
