//! Cutting a byte stream into lines with a bounded buffer.

use crate::line::ParseError;

/// Longest line the splitter keeps, bytes (the longest firmware line, `!ANG:` with AN, DCM and
/// ST fields, is under 200).
pub const MAX_LINE: usize = 256;

/// What [`Splitter::push`] yields for each finished line.
pub type Piece<'a> = Result<&'a [u8], ParseError>;

/// Splits a byte stream into lines at `\n`, with a fixed buffer of `N` bytes.
///
/// - a line longer than `N` is dropped and reported once as [`ParseError::Overlong`];
/// - a `!` after the start of a line starts a new one: the fragment before it is reported as
///   [`ParseError::Cut`] (a board reset mid-line — `!` never occurs inside a line);
/// - with `strict_cr`, a line not ended by `\r\n` is reported as [`ParseError::MissingCr`];
///   otherwise a bare `\n` ends a line too (hand-edited logs).
///
/// Yielded lines have no terminator.
#[derive(Clone, Debug)]
pub struct Splitter<const N: usize = MAX_LINE> {
    buf: [u8; N],
    len: usize,
    overlong: bool,
    /// Whether a line must end with `\r\n`.
    pub strict_cr: bool,
}

impl<const N: usize> Default for Splitter<N> {
    fn default() -> Self {
        Splitter {
            buf: [0; N],
            len: 0,
            overlong: false,
            strict_cr: true,
        }
    }
}

impl<const N: usize> Splitter<N> {
    /// A strict splitter (`\r\n` required).
    pub fn new() -> Self {
        Self::default()
    }
    /// Bytes of the unfinished line.
    pub fn pending(&self) -> usize {
        self.len
    }
    /// Forgets the unfinished line (e.g. the port was reopened); returns whether there was one.
    pub fn reset(&mut self) -> bool {
        let had = self.len > 0 || self.overlong;
        self.len = 0;
        self.overlong = false;
        had
    }

    /// Feeds `bytes`, calling `out` for each finished line or error.
    pub fn push(&mut self, bytes: &[u8], mut out: impl FnMut(Piece<'_>)) {
        for &b in bytes {
            match b {
                b'\n' => {
                    if self.overlong {
                        out(Err(ParseError::Overlong));
                    } else if self.strict_cr && (self.len == 0 || self.buf[self.len - 1] != b'\r') {
                        out(Err(ParseError::MissingCr));
                    } else {
                        let end = if self.len > 0 && self.buf[self.len - 1] == b'\r' {
                            self.len - 1
                        } else {
                            self.len
                        };
                        out(Ok(&self.buf[..end]));
                    }
                    self.len = 0;
                    self.overlong = false;
                }
                b'!' if self.len > 0 || self.overlong => {
                    out(Err(if self.overlong {
                        ParseError::Overlong
                    } else {
                        ParseError::Cut
                    }));
                    self.overlong = false;
                    self.buf[0] = b;
                    self.len = 1;
                }
                _ if self.overlong => {}
                _ if self.len == N => {
                    self.overlong = true;
                    self.len = 0;
                }
                _ => {
                    self.buf[self.len] = b;
                    self.len += 1;
                }
            }
        }
    }
}
