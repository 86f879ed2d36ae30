//! Reading text one bounded line at a time, and showing a short prefix of a bad one.
//!
//! [`BoundedLines`] never holds more than [`MAX_LINE_BYTES`] of a line: a longer one (a gzip
//! of NUL bytes, a line of commas) is an error at its line number as soon as the bound is
//! passed, without reading the rest of it.

use std::io::{self, BufRead};

/// The longest line accepted, bytes (without its `\n`): 64 KiB. A log row is ~150 bytes.
pub const MAX_LINE_BYTES: usize = 64 * 1024;

/// The most characters of a bad line or field echoed in an error message.
pub const MAX_SHOWN_CHARS: usize = 40;

/// Why a line could not be read.
#[derive(Debug)]
pub enum LineError {
    /// The line (1-based number) passed the length bound; `fields` counts the commas seen + 1.
    TooLong {
        /// 1-based line number.
        line: u64,
        /// The field the bound was passed in (1-based).
        field: usize,
    },
    /// The underlying reader failed (a truncated or corrupt gzip, an I/O error) while reading
    /// this line (1-based).
    Io {
        /// 1-based line number.
        line: u64,
        /// The error.
        error: io::Error,
    },
}

/// Lines of a [`BufRead`], each at most `max` bytes, with their 1-based numbers.
#[derive(Debug)]
pub struct BoundedLines<R> {
    inner: R,
    line: u64,
    max: usize,
}

impl<R: BufRead> BoundedLines<R> {
    /// Lines of `inner`, each at most [`MAX_LINE_BYTES`].
    pub fn new(inner: R) -> Self {
        Self::with_max(inner, MAX_LINE_BYTES)
    }

    /// Lines of `inner`, each at most `max` bytes.
    pub fn with_max(inner: R, max: usize) -> Self {
        Self { inner, line: 0, max }
    }

    /// The number of the last line returned (0 before the first).
    pub fn line(&self) -> u64 {
        self.line
    }

    /// Reads the next line into `buf` (replacing its content; without the `\n` and a `\r` before
    /// it). `Ok(false)` at the end of the input.
    pub fn next_line(&mut self, buf: &mut Vec<u8>) -> Result<bool, LineError> {
        buf.clear();
        let mut any = false;
        loop {
            let avail = match self.inner.fill_buf() {
                Ok(b) => b,
                Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
                Err(error) => {
                    return Err(LineError::Io {
                        line: self.line + 1,
                        error,
                    })
                }
            };
            if avail.is_empty() {
                if !any {
                    return Ok(false);
                }
                break;
            }
            any = true;
            let (take, done) = match avail.iter().position(|&b| b == b'\n') {
                Some(i) => (i, true),
                None => (avail.len(), false),
            };
            if buf.len() + take > self.max {
                let room = self.max - buf.len();
                buf.extend_from_slice(&avail[..room]);
                let field = buf.iter().filter(|&&b| b == b',').count() + 1;
                return Err(LineError::TooLong {
                    line: self.line + 1,
                    field,
                });
            }
            buf.extend_from_slice(&avail[..take]);
            self.inner.consume(if done { take + 1 } else { take });
            if done {
                break;
            }
        }
        if buf.last() == Some(&b'\r') {
            buf.pop();
        }
        self.line += 1;
        Ok(true)
    }
}

/// `x` in at most ~25 characters: plain for 1e-4 ≤ |x| < 1e9 and 0, else in exponent form.
pub fn num(x: f64) -> String {
    if x == 0.0 || (1e-4..1e9).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// At most [`MAX_SHOWN_CHARS`] characters of `bytes` (invalid UTF-8 replaced, control
/// characters escaped), with `…` when cut: what an error message may echo of its input.
pub fn shown(bytes: &[u8]) -> String {
    let cut = bytes.len().min(4 * MAX_SHOWN_CHARS);
    let text = String::from_utf8_lossy(&bytes[..cut]);
    let mut out = String::new();
    let mut chars = text.chars();
    for c in chars.by_ref().take(MAX_SHOWN_CHARS) {
        if c.is_control() {
            out.extend(c.escape_debug());
        } else {
            out.push(c);
        }
    }
    if chars.next().is_some() || cut < bytes.len() {
        out.push('…');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lines(text: &[u8], max: usize) -> Vec<Result<Vec<u8>, String>> {
        let mut l = BoundedLines::with_max(text, max);
        let mut out = Vec::new();
        let mut buf = Vec::new();
        loop {
            match l.next_line(&mut buf) {
                Ok(true) => out.push(Ok(buf.clone())),
                Ok(false) => break,
                Err(LineError::TooLong { line, field }) => {
                    out.push(Err(format!("{line}:{field}")));
                    break;
                }
                Err(LineError::Io { .. }) => unreachable!(),
            }
        }
        out
    }

    #[test]
    fn splits_lf_crlf_and_a_last_line_without_newline() {
        let got = lines(b"a,b\r\n\ncd\nlast", 8);
        let want: Vec<Result<Vec<u8>, String>> = vec![
            Ok(b"a,b".to_vec()),
            Ok(vec![]),
            Ok(b"cd".to_vec()),
            Ok(b"last".to_vec()),
        ];
        assert_eq!(got, want);
    }

    #[test]
    fn a_line_over_the_bound_is_an_error_at_its_number_and_field() {
        // Exactly `max` bytes pass; one more fails in its field.
        assert_eq!(lines(b"12345678\n", 8), vec![Ok(b"12345678".to_vec())]);
        assert_eq!(
            lines(b"ok\n,,,,,,,,,,,,", 8),
            vec![Ok(b"ok".to_vec()), Err("2:9".to_string())]
        );
    }

    #[test]
    fn shown_is_short_and_escaped() {
        assert_eq!(shown(b"abc"), "abc");
        assert_eq!(shown(&[0u8; 100]).chars().count(), MAX_SHOWN_CHARS * 2 + 1);
        assert!(shown(&[0u8; 100]).starts_with("\\0\\0"));
        assert_eq!(shown(b"\xff1"), "\u{fffd}1");
        assert_eq!(shown(b"\"a\"\t"), "\"a\"\\t");
        assert_eq!(
            (num(0.0), num(-0.01), num(1e-300), num(1e300)),
            ("0".into(), "-0.01".into(), "1e-300".into(), "1e300".into())
        );
        assert_eq!(shown("é".repeat(50).as_bytes()), format!("{}…", "é".repeat(40)));
    }
}
