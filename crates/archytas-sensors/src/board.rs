//! MinIMU-9 board types: settings, detection result, samples (the bus methods are on
//! [`MinImu9`](crate::MinImu9)).

use archytas_math::Vector3;

use crate::accel::{saturation_count, AccelChip, AccelConfig};
use crate::gyro::{GyroChip, GyroConfig, GyroFullScale};
use crate::mag::{MagChip, MagConfig, MagIdentity, OVERFLOW};
use crate::Mounting;

/// Standard gravity, m/s².
const G: f32 = archytas_math::STANDARD_GRAVITY as f32;

/// MinIMU-9 board version.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BoardVersion {
    /// v1: L3G4200D + LSM303DLM or LSM303DLH.
    V1,
    /// v2: L3GD20 + LSM303DLHC (also reported for an L3GD20H with an LSM303DLHC).
    V2,
}

/// Which chips were found, and where.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct BoardInfo {
    /// Board version.
    pub version: BoardVersion,
    /// The gyroscope.
    pub gyro: GyroChip,
    /// Its 7-bit address.
    pub gyro_address: u8,
    /// The accelerometer.
    pub accel: AccelChip,
    /// Its 7-bit address.
    pub accel_address: u8,
    /// The magnetometer (at 0x1E).
    pub mag: MagChip,
}

impl BoardInfo {
    /// MinIMU-9 v2 at its addresses: L3GD20 at 0x6B, LSM303DLHC at 0x19 / 0x1E.
    pub const V2: Self = Self {
        version: BoardVersion::V2,
        gyro: GyroChip::L3gd20,
        gyro_address: 0x6B,
        accel: AccelChip::Lsm303dlhc,
        accel_address: 0x19,
        mag: MagChip::Lsm303dlhc,
    };

    /// MinIMU-9 v1 with an LSM303DLM: L3G4200D at 0x69, accelerometer at 0x18.
    pub const V1_DLM: Self = Self {
        version: BoardVersion::V1,
        gyro: GyroChip::L3g4200d,
        gyro_address: 0x69,
        accel: AccelChip::Lsm303dlm,
        accel_address: 0x18,
        mag: MagChip::Lsm303dlm,
    };

    /// MinIMU-9 v1 with an LSM303DLH.
    pub const V1_DLH: Self = Self {
        accel: AccelChip::Lsm303dlh,
        mag: MagChip::Lsm303dlh,
        ..Self::V1_DLM
    };

    /// The board implied by a detection: a 0xD3 gyro (L3G4200D) means v1, whose LSM303 is a DLM if the
    /// magnetometer answers WHO_AM_I_M = 0x3C and a DLH otherwise; an L3GD20(H) means v2 with an LSM303DLHC.
    pub fn from_detection(gyro: GyroChip, gyro_address: u8, accel_address: u8, mag: MagIdentity) -> Self {
        let (version, accel, mag) = match gyro {
            GyroChip::L3g4200d if mag.answers_dlm_id() => (BoardVersion::V1, AccelChip::Lsm303dlm, MagChip::Lsm303dlm),
            GyroChip::L3g4200d => (BoardVersion::V1, AccelChip::Lsm303dlh, MagChip::Lsm303dlh),
            _ => (BoardVersion::V2, AccelChip::Lsm303dlhc, MagChip::Lsm303dlhc),
        };
        Self {
            version,
            gyro,
            gyro_address,
            accel,
            accel_address,
            mag,
        }
    }
}

/// Settings for the three chips.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Settings {
    /// Gyroscope.
    pub gyro: GyroConfig,
    /// Accelerometer.
    pub accel: AccelConfig,
    /// Magnetometer.
    pub mag: MagConfig,
}

impl Settings {
    /// The seed's settings (seed §5): gyro CTRL_REG1 0x0F / CTRL_REG4 0x20; accelerometer 0x47 / 0x28 (DLHC)
    /// or 0x27 / 0x30 (DLM/DLH); magnetometer MR_REG_M 0x00.
    pub const SEED: Self = Self {
        gyro: GyroConfig::SEED,
        accel: AccelConfig::SEED,
        mag: MagConfig::SEED,
    };
}

impl Default for Settings {
    /// The seed's settings.
    fn default() -> Self {
        Self::SEED
    }
}

/// Raw counts of one read, chip axes, as the registers hold them: gyro counts, accelerometer 12-bit counts
/// (output >> 4, as the seed uses them), magnetometer counts reordered to X, Y, Z (−4096 = overflow).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct RawSample {
    /// Gyroscope counts.
    pub gyro: [i16; 3],
    /// Accelerometer 12-bit counts.
    pub accel: [i16; 3],
    /// Magnetometer counts.
    pub mag: [i16; 3],
}

impl RawSample {
    /// The same counts in body axes (FRD) of `mounting` (axis signs applied, saturating −32768 to 32767). The
    /// accelerometer keeps its specific-force sign: the seed's extra negation is not applied (see [`Mounting`]).
    pub fn to_body(&self, mounting: Mounting) -> RawSample {
        RawSample {
            gyro: mounting.apply_counts(self.gyro),
            accel: mounting.apply_counts(self.accel),
            mag: mounting.apply_counts(self.mag),
        }
    }
}

/// Which sensors had an axis at the end of its range in a sample.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Saturation(pub u8);

impl Saturation {
    /// A gyro axis read −32768 or 32767.
    pub const GYRO: u8 = 1;
    /// An accelerometer axis read −2048 or the top of its resolution (2047 at 12 bits).
    pub const ACCEL: u8 = 2;
    /// A magnetometer axis overflowed (−4096).
    pub const MAG: u8 = 4;

    /// Whether any of the `bits` are set.
    pub const fn contains(&self, bits: u8) -> bool {
        self.0 & bits != 0
    }

    /// Whether no sensor saturated.
    pub const fn is_empty(&self) -> bool {
        self.0 == 0
    }
}

/// One synchronised reading of the board, SI units, body frame (FRD) of the mounting.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImuSample {
    /// Angular rate, rad/s.
    pub gyro: Vector3<f32>,
    /// Specific force, m/s² (level and still: (0, 0, −9.81)).
    pub accel: Vector3<f32>,
    /// Magnetic field, µT.
    pub mag: Vector3<f32>,
    /// The counts it came from (chip axes).
    pub raw: RawSample,
    /// Saturated sensors; their values are the range ends (or −4096 scaled, for the magnetometer) and should
    /// not be trusted.
    pub saturation: Saturation,
}

/// How raw counts scale to SI units (what [`MinImu9`](crate::MinImu9) has cached).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scales {
    /// Gyro full scale.
    pub gyro: GyroFullScale,
    /// Accelerometer sensitivity, mg per 12-bit digit.
    pub accel_mg_per_digit: f32,
    /// Accelerometer resolution, bits (12; 10 / 8 in the DLHC's normal / low-power modes).
    pub accel_bits: u8,
    /// Magnetometer gain, LSB per gauss (X and Y, Z).
    pub mag_lsb_per_gauss: (u16, u16),
}

impl Scales {
    /// The seed's settings on a MinIMU-9 v2: 2000 dps, 4 mg per digit at 12 bits, 1100 / 980 LSB per gauss.
    pub const SEED_V2: Self = Self {
        gyro: GyroFullScale::Dps2000,
        accel_mg_per_digit: 4.0,
        accel_bits: 12,
        mag_lsb_per_gauss: (1100, 980),
    };
}

impl ImuSample {
    /// Scales raw counts (chip axes) with `scales`, then maps chip axes to body axes of `mounting`.
    pub fn from_raw(raw: RawSample, scales: Scales, mounting: Mounting) -> Self {
        let kg = scales.gyro.rad_per_s_per_digit();
        let ka = scales.accel_mg_per_digit * 1e-3 * G;
        let (xy, z) = (scales.mag_lsb_per_gauss.0 as f32, scales.mag_lsb_per_gauss.1 as f32);
        let v = |c: [i16; 3], k: [f32; 3]| Vector3::new(c[0] as f32 * k[0], c[1] as f32 * k[1], c[2] as f32 * k[2]);
        let gyro = v(raw.gyro, [kg; 3]);
        let accel = v(raw.accel, [ka; 3]);
        let mag = v(raw.mag, [100.0 / xy, 100.0 / xy, 100.0 / z]);
        let mut s = 0;
        if raw.gyro.iter().any(|&c| c == i16::MIN || c == i16::MAX) {
            s |= Saturation::GYRO;
        }
        let accel_max = saturation_count(scales.accel_bits.clamp(1, 12));
        if raw.accel.iter().any(|&c| c <= -2048 || c >= accel_max) {
            s |= Saturation::ACCEL;
        }
        if raw.mag.contains(&OVERFLOW) {
            s |= Saturation::MAG;
        }
        Self {
            gyro: mounting.apply(gyro),
            accel: mounting.apply(accel),
            mag: mounting.apply(mag),
            raw,
            saturation: Saturation(s),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seed_scaling_by_hand() {
        // Seed: raw·0.07·π/180; GRAVITY = 256 counts per g is the seed's rounding of 250 at 4 mg/digit.
        let raw = RawSample {
            gyro: [1000, -1000, 0],
            accel: [0, 0, 250],
            mag: [1100, 0, -980],
        };
        let s = ImuSample::from_raw(raw, Scales::SEED_V2, Mounting::TopSide);
        assert!((s.gyro.x - 70f32.to_radians()).abs() < 1e-6);
        assert!((s.gyro.y - 70f32.to_radians()).abs() < 1e-6);
        assert!((s.accel.z + G).abs() < 1e-5);
        assert!((s.mag.x - 100.0).abs() < 1e-4 && (s.mag.z - 100.0).abs() < 1e-4);
        assert!(s.saturation.is_empty());
        let raw = RawSample {
            gyro: [i16::MIN, 0, 0],
            accel: [2047, 0, 0],
            mag: [0, OVERFLOW, 0],
        };
        let scales = Scales {
            gyro: GyroFullScale::Dps250,
            accel_mg_per_digit: 1.0,
            ..Scales::SEED_V2
        };
        let s = ImuSample::from_raw(raw, scales, Mounting::Underside);
        assert_eq!(s.saturation.0, Saturation::GYRO | Saturation::ACCEL | Saturation::MAG);
    }

    #[test]
    fn detection_rules() {
        let dlm = MagIdentity {
            ir: *b"H43",
            who_am_i: 0x3C,
        };
        let dlh = MagIdentity {
            ir: *b"H43",
            who_am_i: 0x00,
        };
        assert_eq!(
            BoardInfo::from_detection(GyroChip::L3g4200d, 0x69, 0x18, dlm),
            BoardInfo::V1_DLM
        );
        assert_eq!(
            BoardInfo::from_detection(GyroChip::L3g4200d, 0x69, 0x18, dlh),
            BoardInfo::V1_DLH
        );
        assert_eq!(
            BoardInfo::from_detection(GyroChip::L3gd20, 0x6B, 0x19, dlm),
            BoardInfo::V2
        );
    }
}
