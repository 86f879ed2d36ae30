//! One fix per epoch from its GGA and RMC sentences, and the quality gate.

use crate::sentence::{DegE7, MillisOfDay, Quality, Sentence};

/// A GPS fix: what the GGA and RMC sentences of one epoch (same UTC time) say together.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Fix {
    /// UTC time of the fix.
    pub time: MillisOfDay,
    /// Latitude, 10⁻⁷ °.
    pub lat: DegE7,
    /// Longitude, 10⁻⁷ °.
    pub lon: DegE7,
    /// Altitude above mean sea level, mm (from GGA).
    pub altitude_mm: Option<i32>,
    /// Fix quality (from GGA; `None` when only RMC came).
    pub quality: Option<Quality>,
    /// Satellites used (from GGA; 0 without it).
    pub satellites: u8,
    /// HDOP × 100 (from GGA).
    pub hdop_x100: Option<u16>,
    /// Whether RMC said the fix is valid (status `A`); `None` without RMC.
    pub rmc_valid: Option<bool>,
    /// Speed over ground, mm/s (from RMC).
    pub speed_mm_s: Option<u32>,
    /// Course over ground, 0.01 ° (from RMC; `None` when the receiver gives none).
    pub course_cdeg: Option<u16>,
}

/// When a fix may be used: a measured position (GGA quality GPS, DGPS or RTK), enough
/// satellites, a small enough HDOP, and RMC not saying "warning".
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Gate {
    /// The largest HDOP × 100 accepted. Default 500 (HDOP 5: ≈ 5 × the receiver's σ).
    pub max_hdop_x100: u16,
    /// The fewest satellites accepted. Default 4 (a 3-D fix).
    pub min_satellites: u8,
}

impl Default for Gate {
    fn default() -> Self {
        Self {
            max_hdop_x100: 500,
            min_satellites: 4,
        }
    }
}

impl Fix {
    /// Whether the fix passes `gate` (a fix without GGA, hence without quality, never does).
    pub fn is_usable(&self, gate: &Gate) -> bool {
        self.quality.is_some_and(Quality::is_measured)
            && self.satellites >= gate.min_satellites
            && self.hdop_x100.is_some_and(|h| h <= gate.max_hdop_x100)
            && self.rmc_valid != Some(false)
    }
    /// Latitude and longitude, degrees.
    pub fn lat_lon_deg(&self) -> (f64, f64) {
        (f64::from(self.lat) * 1e-7, f64::from(self.lon) * 1e-7)
    }
    /// Ground speed, m/s.
    pub fn speed_m_s(&self) -> Option<f32> {
        self.speed_mm_s.map(|v| v as f32 * 1e-3)
    }
    /// Course over ground, rad from true north in [0, 2π).
    pub fn course_rad(&self) -> Option<f32> {
        self.course_cdeg.map(|c| (f32::from(c) * 0.01).to_radians())
    }
    /// North and east ground velocity, m/s, from speed and course (when both are known).
    pub fn velocity_ne(&self) -> Option<(f32, f32)> {
        let (v, c) = (self.speed_m_s()?, self.course_rad()?);
        Some((v * archytas_math::Real::cos(c), v * archytas_math::Real::sin(c)))
    }
}

/// Combines the GGA and RMC sentences of each epoch into one [`Fix`].
///
/// A fix is returned when both sentences of an epoch have arrived (in either order), or, when
/// a sentence of a new epoch arrives first, the previous epoch's partial fix.
#[derive(Clone, Copy, Debug, Default)]
pub struct FixAssembler {
    pending: Option<(Fix, bool, bool)>,
}

impl FixAssembler {
    /// An assembler with nothing pending.
    pub const fn new() -> Self {
        Self { pending: None }
    }

    /// Takes one sentence; returns a fix when one is complete.
    pub fn push(&mut self, s: Sentence) -> Option<Fix> {
        let time = match s {
            Sentence::Gga(g) => g.time,
            Sentence::Rmc(r) => r.time,
        };
        let mut out = None;
        let (mut fix, mut has_gga, mut has_rmc) = match self.pending.take() {
            Some((f, g, r)) if f.time == time => (f, g, r),
            previous => {
                out = previous.map(|(f, _, _)| f);
                (
                    Fix {
                        time,
                        lat: 0,
                        lon: 0,
                        altitude_mm: None,
                        quality: None,
                        satellites: 0,
                        hdop_x100: None,
                        rmc_valid: None,
                        speed_mm_s: None,
                        course_cdeg: None,
                    },
                    false,
                    false,
                )
            }
        };
        match s {
            Sentence::Gga(g) => {
                (fix.lat, fix.lon) = (g.lat, g.lon);
                fix.altitude_mm = g.altitude_mm;
                fix.quality = Some(g.quality);
                fix.satellites = g.satellites;
                fix.hdop_x100 = g.hdop_x100;
                has_gga = true;
            }
            Sentence::Rmc(r) => {
                if !has_gga {
                    (fix.lat, fix.lon) = (r.lat, r.lon);
                }
                fix.rmc_valid = Some(r.valid);
                fix.speed_mm_s = Some(r.speed_mm_s);
                fix.course_cdeg = r.course_cdeg;
                has_rmc = true;
            }
        }
        if has_gga && has_rmc {
            return Some(fix);
        }
        self.pending = Some((fix, has_gga, has_rmc));
        out
    }
}
