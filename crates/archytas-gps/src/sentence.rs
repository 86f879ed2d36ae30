//! GGA and RMC sentences: fields in integers (no floating point, so the parser is small on an
//! 8-bit MCU), parsed from one checked sentence.

use crate::field::{decimal, Fields};
use crate::Error;

/// Latitude or longitude in units of 10⁻⁷ degree (≈ 1.1 cm), north and east positive.
pub type DegE7 = i32;

/// Time of day, UTC: milliseconds since midnight.
pub type MillisOfDay = u32;

/// GGA fix quality (field 6).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quality {
    /// 0: no fix.
    Invalid,
    /// 1: autonomous GPS fix.
    Gps,
    /// 2: differential (DGPS/SBAS).
    Differential,
    /// 4 or 5: RTK fixed or float.
    Rtk,
    /// 6: dead reckoning (estimated, not a measurement).
    Estimated,
    /// Anything else (3 PPS, 7 manual, 8 simulator).
    Other,
}

impl Quality {
    fn from_digit(d: u32) -> Self {
        match d {
            0 => Self::Invalid,
            1 => Self::Gps,
            2 => Self::Differential,
            4 | 5 => Self::Rtk,
            6 => Self::Estimated,
            _ => Self::Other,
        }
    }
    /// Whether the position is a satellite measurement (GPS, differential or RTK).
    pub fn is_measured(self) -> bool {
        matches!(self, Self::Gps | Self::Differential | Self::Rtk)
    }
}

/// A GGA sentence: the position fix.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Gga {
    /// UTC time of the fix.
    pub time: MillisOfDay,
    /// Latitude, 10⁻⁷ °.
    pub lat: DegE7,
    /// Longitude, 10⁻⁷ °.
    pub lon: DegE7,
    /// Fix quality.
    pub quality: Quality,
    /// Satellites used.
    pub satellites: u8,
    /// Horizontal dilution of precision × 100 (`None` when empty).
    pub hdop_x100: Option<u16>,
    /// Altitude above mean sea level, mm (`None` when empty).
    pub altitude_mm: Option<i32>,
}

/// An RMC sentence: position, ground speed, course and date.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rmc {
    /// UTC time of the fix.
    pub time: MillisOfDay,
    /// Status `A` (valid); `V` (warning) gives `false`.
    pub valid: bool,
    /// Latitude, 10⁻⁷ °.
    pub lat: DegE7,
    /// Longitude, 10⁻⁷ °.
    pub lon: DegE7,
    /// Speed over ground, mm/s (from knots: 1 kn = 1852/3600 m/s).
    pub speed_mm_s: u32,
    /// Course over ground, 0.01 ° from true north (`None` when empty, as at standstill).
    pub course_cdeg: Option<u16>,
    /// Date as (day, month, two-digit year).
    pub date: (u8, u8, u8),
}

/// One parsed sentence.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sentence {
    /// `--GGA`.
    Gga(Gga),
    /// `--RMC`.
    Rmc(Rmc),
}

fn field<'a>(f: &Fields<'a>, i: usize) -> Result<&'a [u8], Error> {
    f.get(i).ok_or(Error::MissingField)
}

/// A required number.
fn num(f: &[u8], decimals: u8) -> Result<u32, Error> {
    decimal(f, decimals).ok_or(Error::BadField)
}

/// `hhmmss[.sss]` → milliseconds of the day.
#[inline(never)]
fn time(f: &[u8]) -> Result<MillisOfDay, Error> {
    let v = num(f, 3)?;
    let (hms, ms) = (v / 1000, v % 1000);
    let (h, m, s) = (hms / 10_000, hms / 100 % 100, hms % 100);
    if f.len() < 6 || h > 23 || m > 59 || s > 60 {
        return Err(Error::BadField);
    }
    Ok(((h * 60 + m) * 60 + s) * 1000 + ms)
}

/// Latitude (`ddmm.mmmmm`, N/S) and longitude (`dddmm.mmmmm`, E/W) starting at field `i`; an
/// empty position (no fix yet) is (0, 0).
#[inline(never)]
fn position(f: &Fields<'_>, i: usize) -> Result<(DegE7, DegE7), Error> {
    if field(f, i)?.is_empty() {
        return Ok((0, 0));
    }
    let mut out = [0i32; 2];
    for (k, (max_deg, pos, neg)) in [(90, b'N', b'S'), (180, b'E', b'W')].into_iter().enumerate() {
        let v = num(field(f, i + 2 * k)?, 5)?; // degrees·10⁷ + minutes·10⁵
        let (deg, min_e5) = (v / 10_000_000, v % 10_000_000);
        // minutes × 10⁵ → degrees × 10⁷: × 100 / 60.
        let e7 = (deg * 10_000_000 + min_e5 * 5 / 3) as i32;
        if min_e5 >= 6_000_000 || deg * 10_000_000 + min_e5 > max_deg * 10_000_000 {
            return Err(Error::BadField);
        }
        out[k] = match field(f, i + 2 * k + 1)? {
            [c] if *c == pos => e7,
            [c] if *c == neg => -e7,
            _ => return Err(Error::BadField),
        };
    }
    Ok((out[0], out[1]))
}

/// An optional number: `None` when the field is empty.
fn optional(f: &[u8], decimals: u8) -> Result<Option<u32>, Error> {
    if f.is_empty() {
        Ok(None)
    } else {
        num(f, decimals).map(Some)
    }
}

pub(crate) fn gga(f: &Fields<'_>) -> Result<Gga, Error> {
    let time = time(field(f, 0)?)?;
    let (lat, lon) = position(f, 1)?;
    let quality = Quality::from_digit(num(field(f, 5)?, 0)?);
    let satellites = optional(field(f, 6)?, 0)?.unwrap_or(0).min(255) as u8;
    let hdop_x100 = optional(field(f, 7)?, 2)?.map(|h| h.min(65_535) as u16);
    let alt = field(f, 8)?;
    let altitude_mm = match alt {
        [b'-', rest @ ..] => Some(-(num(rest, 3)?.min(i32::MAX as u32) as i32)),
        _ => optional(alt, 3)?.map(|a| a.min(i32::MAX as u32) as i32),
    };
    Ok(Gga {
        time,
        lat,
        lon,
        quality,
        satellites,
        hdop_x100,
        altitude_mm,
    })
}

pub(crate) fn rmc(f: &Fields<'_>) -> Result<Rmc, Error> {
    let time = time(field(f, 0)?)?;
    let valid = match field(f, 1)? {
        b"A" => true,
        b"V" => false,
        _ => return Err(Error::BadField),
    };
    let (lat, lon) = position(f, 2)?;
    // milli-knots × 1852 / 3600 = × 463 / 900 → mm/s (≤ 9 000 kn, so no overflow).
    let speed_mm_s = optional(field(f, 6)?, 3)?.unwrap_or(0).min(9_000_000) * 463 / 900;
    let course_cdeg = match optional(field(f, 7)?, 2)? {
        Some(c) if c >= 36_000 => return Err(Error::BadField),
        c => c.map(|c| c as u16),
    };
    let d = field(f, 8)?;
    let n = num(d, 0)?;
    let date = ((n / 10_000) as u8, (n / 100 % 100) as u8, (n % 100) as u8);
    if d.len() != 6 || !(1..=31).contains(&date.0) || !(1..=12).contains(&date.1) {
        return Err(Error::BadField);
    }
    Ok(Rmc {
        time,
        valid,
        lat,
        lon,
        speed_mm_s,
        course_cdeg,
        date,
    })
}
