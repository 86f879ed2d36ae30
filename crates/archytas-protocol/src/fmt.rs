//! Exact decimal output for the serial protocol: `f32` with two decimals, integers, and a small
//! fixed line buffer. `ufmt` prints no floats and `core::fmt` is too large for the ATmega168.
//!
//! [`write_f32_2`] prints the value of the `f32` correctly rounded to two decimals (ties to even,
//! as C's `printf("%.2f")` and Rust's `{:.2}` do), computed in integer arithmetic from the bits,
//! so that no float operation can add error.

use crate::pgm::PStr;

/// A byte sink (the serial port, a line buffer, or any `core::fmt::Write` through [`FmtSink`]).
pub trait Sink {
    /// Queues one byte for output (may block until there is room).
    fn write_byte(&mut self, b: u8);
    /// Queues `bytes`.
    fn write_bytes(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_byte(b);
        }
    }
    /// Queues a string kept in program memory.
    fn write_pstr(&mut self, p: PStr) {
        p.for_each(|b| self.write_byte(b));
    }
}

/// The decimal digit of `v` at power `p` (v < 10·p), removed from `v` (by subtraction: the AVR
/// has no divider).
#[inline(never)]
fn digit(v: &mut u16, p: u16) -> u8 {
    let mut d = b'0';
    while *v >= p {
        *v -= p;
        d += 1;
    }
    d
}

/// Writes `v` with at least `min_digits` digits (1..=5), and a `.` before the last two digits
/// when `point` is set.
#[inline(never)]
fn put_u16<S: Sink + ?Sized>(s: &mut S, mut v: u16, min_digits: u8, point: bool) {
    let d = [
        digit(&mut v, 10_000),
        digit(&mut v, 1_000),
        digit(&mut v, 100),
        digit(&mut v, 10),
        b'0' + v as u8,
    ];
    let mut i = 0;
    while i < 5 - min_digits as usize && d[i] == b'0' {
        i += 1;
    }
    while i < 5 {
        if point && i == 3 {
            s.write_byte(b'.');
        }
        s.write_byte(d[i]);
        i += 1;
    }
}

/// Writes `h` hundredths with two decimals (`h` = 1234 → `12.34`, 5 → `0.05`).
pub fn put_hundredths<S: Sink + ?Sized>(s: &mut S, h: u16) {
    put_u16(s, h, 3, true);
}

/// Writes a `u16` in decimal.
pub fn write_u16<S: Sink + ?Sized>(s: &mut S, v: u16) {
    put_u16(s, v, 1, false);
}

/// Writes an `i16` in decimal.
#[inline(never)]
pub fn write_i16<S: Sink + ?Sized>(s: &mut S, v: i16) {
    if v < 0 {
        s.write_byte(b'-');
    }
    put_u16(s, v.unsigned_abs(), 1, false);
}

/// `|x|·100` correctly rounded to an integer (ties to even), computed exactly from the bits, or
/// `None` for |x| ≥ 2²³ (and ∞, NaN).
#[inline(never)]
pub fn hundredths(x: f32) -> Option<u32> {
    let bits = x.to_bits() & 0x7fff_ffff;
    let exp = bits >> 23;
    if exp >= 150 {
        return None;
    }
    if exp < 119 {
        // |x| < 2⁻⁸: |x|·100 < 0.391 (subnormals included).
        return Some(0);
    }
    // |x| = m · 2^(exp − 150) with m < 2²⁴, so |x|·100 = n · 2^−s exactly, n < 2³¹, 1 ≤ s ≤ 31.
    let mut n = ((bits & 0x007f_ffff) | 0x0080_0000) * 100;
    let mut s = 150 - exp;
    let (mut half, mut sticky) = (false, false);
    while s > 0 {
        sticky |= half;
        half = n & 1 != 0;
        n >>= 1;
        s -= 1;
    }
    if half && (sticky || n & 1 != 0) {
        n += 1;
    }
    Some(n)
}

/// Largest magnitude [`write_f32_2`] prints (655.35: hundredths fit 16 bits; angles in degrees
/// and DCM entries always do).
pub const F32_2_MAX: f32 = 655.35;

/// Writes `x` with exactly two decimals (`-12.35`, `0.00`), correctly rounded (ties to even);
/// `nan`, and `ovf` / `-ovf` for |x| that rounds above [`F32_2_MAX`] (including ±∞). A value
/// that rounds to zero is printed without a sign.
#[inline(never)]
pub fn write_f32_2<S: Sink + ?Sized>(s: &mut S, x: f32) {
    if x.is_nan() {
        s.write_pstr(crate::pstr!(b"nan"));
        return;
    }
    let h = hundredths(x);
    if x.is_sign_negative() && h != Some(0) {
        s.write_byte(b'-');
    }
    match h {
        Some(h) if h <= 0xFFFF => put_u16(s, h as u16, 3, true),
        _ => s.write_pstr(crate::pstr!(b"ovf")),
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
    fn write_byte(&mut self, b: u8) {
        if self.len < N {
            self.buf[self.len] = b;
            self.len += 1;
        } else {
            self.dropped += 1;
        }
    }
}

/// A [`Sink`] over a [`core::fmt::Write`] (bytes must form UTF-8 text: the protocol is ASCII; a
/// byte ≥ 0x80 is written as U+FFFD). The first write error is kept in [`FmtSink::error`].
pub struct FmtSink<W> {
    /// The writer.
    pub inner: W,
    /// Whether a write failed.
    pub error: bool,
}

impl<W: core::fmt::Write> FmtSink<W> {
    /// Wraps `inner`.
    pub fn new(inner: W) -> Self {
        FmtSink { inner, error: false }
    }
}

impl<W: core::fmt::Write> Sink for FmtSink<W> {
    fn write_byte(&mut self, b: u8) {
        let c = if b.is_ascii() {
            b as char
        } else {
            char::REPLACEMENT_CHARACTER
        };
        self.error |= self.inner.write_char(c).is_err();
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
        assert_eq!(f2(655.35), "655.35");
        assert_eq!(f2(655.354), "655.35");
        assert_eq!(f2(655.356), "ovf");
        assert_eq!(f2(-700.0), "-ovf");
        assert_eq!(f2(f32::NAN), "nan");
        assert_eq!(f2(f32::INFINITY), "ovf");
        assert_eq!(f2(f32::NEG_INFINITY), "-ovf");
        assert_eq!(f2(1e10), "ovf");
        assert_eq!(f2(f32::MIN_POSITIVE / 8.0), "0.00");
        // The 32-bit core of the formatter is exact beyond the printed range.
        assert_eq!(hundredths(8_388_607.5), Some(838_860_750));
        assert_eq!(hundredths(4_194_304.5), Some(419_430_450));
        assert_eq!(hundredths(0.0039), Some(0));
        assert_eq!(hundredths(0.005_000_001), Some(1));
        assert_eq!(hundredths(8_388_608.0), None);
        assert_eq!(hundredths(f32::INFINITY), None);
        assert_eq!(hundredths(f32::NAN), None);
    }

    #[test]
    fn integers_match_core_fmt() {
        for v in i16::MIN..=i16::MAX {
            let mut b = LineBuf::<8>::default();
            write_i16(&mut b, v);
            assert_eq!(b.as_bytes(), format!("{v}").as_bytes());
        }
        let mut b = LineBuf::<8>::default();
        write_u16(&mut b, u16::MAX);
        assert_eq!(b.as_bytes(), b"65535");
    }

    /// Agreement with Rust's exact `{:.2}` (correct rounding, ties to even) over many bit
    /// patterns in the printed range, and with a dense sweep of angles.
    #[test]
    fn matches_core_fmt_sampled() {
        let mut state = 0x1234_5678_u32;
        let mut checked = 0;
        for i in 0..600_000u32 {
            state ^= state << 13;
            state ^= state >> 17;
            state ^= state << 5;
            let x = if i % 2 == 0 {
                f32::from_bits(state)
            } else {
                (i as f32 - 300_000.0) * 0.000_77
            };
            if !x.is_finite() || x.abs() > 655.3 {
                continue;
            }
            checked += 1;
            let mut want = format!("{x:.2}");
            if want == "-0.00" {
                want = String::from("0.00");
            }
            assert_eq!(f2(x), want, "x = {x:e} (bits {:#x})", x.to_bits());
        }
        assert!(checked > 300_000);
    }

    #[test]
    fn line_buffer_counts_overflow() {
        let mut b = LineBuf::<3>::default();
        b.write_bytes(b"abcde");
        assert_eq!(b.as_bytes(), b"abc");
        assert_eq!(b.dropped(), 2);
    }
}
