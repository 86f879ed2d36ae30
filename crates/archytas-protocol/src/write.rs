//! Writing whole [`Line`]s and [`Command`]s, byte for byte as the firmware does (the firmware
//! itself writes field by field with the same [`fmt`](crate::fmt) functions and [`text`]
//! constants, to keep its flash small).

use crate::fmt::{put_hundredths, write_i16, write_u16, Sink};
use crate::line::{Ang, Cal, Dec2, Fault, Line, MagCal, MagProfile};
use crate::text;

/// Writes `d` as the firmware prints it (`-12.35`, `nan`, `ovf`, `-ovf`).
pub fn write_dec2<S: Sink + ?Sized>(s: &mut S, d: Dec2) {
    match d {
        Dec2::Hundredths(h) => {
            if h < 0 {
                s.write_byte(b'-');
            }
            put_hundredths(s, h.unsigned_abs().min(0xFFFF) as u16);
        }
        Dec2::Nan => s.write_bytes(b"nan"),
        Dec2::Overflow => s.write_bytes(b"ovf"),
        Dec2::NegOverflow => s.write_bytes(b"-ovf"),
    }
}

fn list<S: Sink + ?Sized, T: Copy>(s: &mut S, v: &[T], mut f: impl FnMut(&mut S, T)) {
    for (i, x) in v.iter().enumerate() {
        if i > 0 {
            s.write_byte(b',');
        }
        f(s, *x);
    }
}

/// Writes an `!ANG:` line with its `\r\n`.
pub fn write_ang<S: Sink + ?Sized>(s: &mut S, a: &Ang) {
    s.write_bytes(text::ANG);
    list(s, &a.rpy, write_dec2);
    if let Some(r) = &a.raw {
        s.write_bytes(text::AN);
        list(s, &r.counts, write_i16);
        s.write_bytes(text::DT);
        write_u16(s, r.dt_us);
    }
    if let Some(m) = &a.dcm {
        s.write_bytes(text::DCM);
        list(s, m, write_dec2);
    }
    if let Some(st) = a.status {
        s.write_bytes(text::ST);
        write_u16(s, st.0 as u16);
    }
    s.write_bytes(text::EOL);
}

/// Writes any line with its `\r\n`.
pub fn write_line<S: Sink + ?Sized>(s: &mut S, line: &Line) {
    let fixed = |s: &mut S, m: &[u8]| s.write_bytes(m);
    match line {
        Line::Ang(a) => write_ang(s, a),
        Line::Boot => fixed(s, text::BOOT),
        Line::Mag(MagProfile::Loaded) => fixed(s, text::MAG_LOADED),
        Line::Mag(MagProfile::None) => fixed(s, text::MAG_NONE),
        Line::Mag(MagProfile::Corrupt) => fixed(s, text::MAG_CORRUPT),
        Line::Cal(Cal::Start) => fixed(s, text::CAL_START),
        Line::Cal(Cal::Ok(o)) => {
            s.write_bytes(text::CAL_OK);
            list(s, o, write_i16);
            s.write_bytes(text::EOL);
        }
        Line::Err(Fault::NoAnswer(a)) => {
            s.write_bytes(text::ERR_NO_ANSWER);
            write_u16(s, *a);
            s.write_bytes(text::EOL);
        }
        Line::Err(Fault::ReadFailed) => fixed(s, text::ERR_READ_CAL),
        Line::Err(Fault::Moved) => fixed(s, text::ERR_MOVED),
        Line::Err(Fault::NotLevel) => fixed(s, text::ERR_NOT_LEVEL),
        Line::MagCal(MagCal::Start) => fixed(s, text::MAGCAL_START),
        Line::MagCal(MagCal::Aborted) => fixed(s, text::MAGCAL_ABORTED),
        Line::MagCal(MagCal::Rejected) => fixed(s, text::MAGCAL_REJECTED),
        Line::MagCal(MagCal::Saved { min, max }) => {
            s.write_bytes(text::MAGCAL_SAVED);
            list(s, min, write_i16);
            s.write_bytes(text::MAGCAL_MAX);
            list(s, max, write_i16);
            s.write_bytes(text::EOL);
        }
    }
}

/// The one-byte commands the board understands.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Command {
    /// `a`: toggles AN mode (raw channels and loop period on each `!ANG:` line).
    ToggleAn,
    /// `d`: toggles DCM mode (the nine matrix entries on each line).
    ToggleDcm,
    /// `c`: starts the magnetometer calibration, or finishes (and stores) a running one.
    MagCal,
    /// `x`: aborts a running magnetometer calibration.
    MagCalAbort,
}

impl Command {
    /// Every command.
    pub const ALL: [Command; 4] = [
        Command::ToggleAn,
        Command::ToggleDcm,
        Command::MagCal,
        Command::MagCalAbort,
    ];
    /// The byte sent to the board.
    pub const fn byte(self) -> u8 {
        match self {
            Command::ToggleAn => crate::cmd::TOGGLE_AN,
            Command::ToggleDcm => crate::cmd::TOGGLE_DCM,
            Command::MagCal => crate::cmd::MAGCAL,
            Command::MagCalAbort => crate::cmd::MAGCAL_ABORT,
        }
    }
    /// The command of byte `b`.
    pub fn from_byte(b: u8) -> Option<Command> {
        Command::ALL.into_iter().find(|c| c.byte() == b)
    }
}
