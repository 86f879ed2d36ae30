//! # archytas-gps
//!
//! GPS input for small boards: a `no_std`, allocation-free parser of the two NMEA 0183 sentences
//! an AHRS needs, GGA (position, quality, HDOP, altitude) and RMC (position, ground speed, course,
//! date), from any talker (`GP`, `GN`, `GL`, `GA`, `BD`…), with the checksum checked. Every field is
//! an integer (10⁻⁷ °, mm/s, 0.01 °, ms), so the parser needs no floating point and fits an 8-bit
//! MCU; [`Fix`] gives SI values for the filters. Bad bytes are refused with a typed [`Error`],
//! never a panic, and the stream reader resynchronises on the next `$`.
//!
//! ```
//! use archytas_gps::{FixAssembler, Gate, LineReader};
//!
//! let stream = b"$GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W*6A\r\n\
//!                $GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47\r\n";
//! let (mut reader, mut fixes) = (LineReader::new(), FixAssembler::new());
//! let mut last = None;
//! for &b in stream {
//!     if let Some(Ok(sentence)) = reader.push(b) {
//!         last = fixes.push(sentence).or(last);
//!     }
//! }
//! let fix = last.unwrap();
//! assert!(fix.is_usable(&Gate::default()));
//! assert_eq!(fix.lat, 481_173_000); // 48°07.038′ N in 10⁻⁷ °
//! assert!((fix.speed_m_s().unwrap() - 11.52).abs() < 0.01); // 22.4 kn
//! ```
//!
//! The host reads the full set of sentences (GGA, RMC, VTG, GSA) with the `nmea` crate; this one
//! is for firmware. Its flash cost is measured by `avr-size.sh` (reader, parser, fix assembler and
//! gate linked together): 6 666 B on the ATmega328P today, against a budget of 1.5 KB that a
//! byte-at-a-time parser (fields accumulated as they arrive, no line buffer) should meet.

#![no_std]
#![deny(missing_docs)]
#![forbid(unsafe_code)]

mod field;
mod fix;
mod sentence;

pub use fix::{Fix, FixAssembler, Gate};
pub use sentence::{DegE7, Gga, MillisOfDay, Quality, Rmc, Sentence};

/// The longest line accepted, bytes from `$` to the checksum (NMEA 0183 allows 82 with the
/// CR LF; a little more is tolerated for receivers that pad).
pub const MAX_LINE: usize = 96;

/// Why a line was refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Error {
    /// The line does not start with `$`.
    NoStart,
    /// No `*hh` checksum at the end.
    MissingChecksum,
    /// The checksum does not match the line.
    Checksum,
    /// Longer than [`MAX_LINE`].
    TooLong,
    /// A sentence other than GGA or RMC (not an error of the stream, just not used).
    Unsupported,
    /// A field is malformed or out of range.
    BadField,
    /// The sentence has fewer fields than its type needs.
    MissingField,
    /// A line was cut (a `$` before its end, as after a reset of the sender).
    Cut,
}

fn hex(b: u8) -> Option<u8> {
    match b {
        b'0'..=b'9' => Some(b - b'0'),
        b'A'..=b'F' => Some(b - b'A' + 10),
        b'a'..=b'f' => Some(b - b'a' + 10),
        _ => None,
    }
}

/// Parses one line (`$…*hh`, with or without the trailing CR LF).
pub fn parse(line: &[u8]) -> Result<Sentence, Error> {
    let mut line = line;
    while let [rest @ .., b'\r' | b'\n'] = line {
        line = rest;
    }
    if line.len() > MAX_LINE {
        return Err(Error::TooLong);
    }
    let body = match line {
        [b'$', body @ ..] => body,
        _ => return Err(Error::NoStart),
    };
    let (payload, sum) = match body {
        [payload @ .., b'*', h, l] => (payload, hex(*h).zip(hex(*l)).ok_or(Error::MissingChecksum)?),
        _ => return Err(Error::MissingChecksum),
    };
    if payload.iter().fold(0, |x, b| x ^ b) != (sum.0 << 4 | sum.1) {
        return Err(Error::Checksum);
    }
    match payload {
        [_, _, b'G', b'G', b'A', b',', f @ ..] => sentence::gga(&field::Fields::new(f)).map(Sentence::Gga),
        [_, _, b'R', b'M', b'C', b',', f @ ..] => sentence::rmc(&field::Fields::new(f)).map(Sentence::Rmc),
        _ => Err(Error::Unsupported),
    }
}

/// Splits a byte stream into lines in a fixed buffer of [`MAX_LINE`] bytes and parses each.
///
/// Bytes outside a line (before a `$`) are skipped; a line longer than the buffer is refused
/// once (`TooLong`) and the reader waits for the next `$`.
#[derive(Clone, Debug)]
pub struct LineReader {
    buf: [u8; MAX_LINE],
    len: u8,
    state: ReaderState,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum ReaderState {
    Idle,
    InLine,
    Overlong,
}

impl Default for LineReader {
    fn default() -> Self {
        Self::new()
    }
}

impl LineReader {
    /// An empty reader.
    pub const fn new() -> Self {
        Self {
            buf: [0; MAX_LINE],
            len: 0,
            state: ReaderState::Idle,
        }
    }

    /// Takes one byte; returns the result of a line when this byte ended one.
    pub fn push(&mut self, b: u8) -> Option<Result<Sentence, Error>> {
        match (b, self.state) {
            (b'$', state) => {
                let cut = state == ReaderState::InLine;
                self.buf[0] = b'$';
                self.len = 1;
                self.state = ReaderState::InLine;
                cut.then_some(Err(Error::Cut))
            }
            (b'\n', ReaderState::InLine) => {
                self.state = ReaderState::Idle;
                Some(parse(&self.buf[..usize::from(self.len)]))
            }
            (b'\n', ReaderState::Overlong) => {
                self.state = ReaderState::Idle;
                None
            }
            (_, ReaderState::InLine) => {
                if usize::from(self.len) < MAX_LINE {
                    self.buf[usize::from(self.len)] = b;
                    self.len += 1;
                    None
                } else if b == b'\r' {
                    None
                } else {
                    self.state = ReaderState::Overlong;
                    Some(Err(Error::TooLong))
                }
            }
            _ => None,
        }
    }
}
