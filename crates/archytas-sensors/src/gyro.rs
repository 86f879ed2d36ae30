//! L3G-family gyroscope: chips, settings, register encoding and measurements (the bus methods are on
//! [`L3g`](crate::L3g)).

use archytas_math::Vector3;

/// Register addresses of the L3G family.
pub mod reg {
    /// WHO_AM_I: 0xD4 (L3GD20), 0xD7 (L3GD20H), 0xD3 (L3G4200D, I3G4250D).
    pub const WHO_AM_I: u8 = 0x0F;
    /// CTRL_REG1: DR\[7:6\], BW\[5:4\], PD, Zen, Yen, Xen.
    pub const CTRL_REG1: u8 = 0x20;
    /// CTRL_REG4: BDU, BLE, FS\[5:4\], SIM.
    pub const CTRL_REG4: u8 = 0x23;
    /// OUT_TEMP: −1 digit per °C, unspecified offset.
    pub const OUT_TEMP: u8 = 0x26;
    /// STATUS_REG: ZYXOR ZOR YOR XOR ZYXDA ZDA YDA XDA.
    pub const STATUS_REG: u8 = 0x27;
    /// OUT_X_L; the six output bytes follow (X, Y, Z little-endian).
    pub const OUT_X_L: u8 = 0x28;
    /// Sub-address bit 7: auto-increment.
    pub const AUTO_INCREMENT: u8 = 0x80;
}

/// 7-bit addresses of the L3G chips (SA0 high / low).
pub mod address {
    /// L3GD20 / L3GD20H, SA0 high (MinIMU-9 v2, v3).
    pub const L3GD20_SA0_HIGH: u8 = 0x6B;
    /// L3GD20 / L3GD20H, SA0 low.
    pub const L3GD20_SA0_LOW: u8 = 0x6A;
    /// L3G4200D / I3G4250D, SA0 high (MinIMU-9 v1).
    pub const L3G4200D_SA0_HIGH: u8 = 0x69;
    /// L3G4200D / I3G4250D, SA0 low.
    pub const L3G4200D_SA0_LOW: u8 = 0x68;
    /// The order [`MinImu9`](crate::MinImu9) probes them in.
    pub const PROBE_ORDER: [u8; 4] = [L3GD20_SA0_HIGH, L3GD20_SA0_LOW, L3G4200D_SA0_HIGH, L3G4200D_SA0_LOW];
}

/// Which L3G-family chip answered (from WHO_AM_I).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum GyroChip {
    /// L3GD20, WHO_AM_I 0xD4 (MinIMU-9 v2, STM32F3 Discovery).
    L3gd20,
    /// L3GD20H, WHO_AM_I 0xD7 (MinIMU-9 v3).
    L3gd20h,
    /// L3G4200D (MinIMU-9 v1) or I3G4250D (newer STM32F3 Discovery): both answer 0xD3 and share the
    /// register map and sensitivities used here.
    L3g4200d,
}

impl GyroChip {
    /// The chip answering `who_am_i`, if known.
    pub const fn from_who_am_i(who_am_i: u8) -> Option<Self> {
        match who_am_i {
            0xD4 => Some(GyroChip::L3gd20),
            0xD7 => Some(GyroChip::L3gd20h),
            0xD3 => Some(GyroChip::L3g4200d),
            _ => None,
        }
    }

    /// The WHO_AM_I value of this chip.
    pub const fn who_am_i(self) -> u8 {
        match self {
            GyroChip::L3gd20 => 0xD4,
            GyroChip::L3gd20h => 0xD7,
            GyroChip::L3g4200d => 0xD3,
        }
    }
}

/// Output data rate (CTRL_REG1.DR). Named by the L3G4200D's rates; the L3GD20(H) run at 95/190/380/760 Hz
/// ([`hz`](Self::hz)).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum GyroOdr {
    /// DR = 00: 100 Hz (L3GD20: 95 Hz).
    Hz100,
    /// DR = 01: 200 Hz (190 Hz).
    Hz200,
    /// DR = 10: 400 Hz (380 Hz).
    Hz400,
    /// DR = 11: 800 Hz (760 Hz).
    Hz800,
}

impl GyroOdr {
    /// The rate in Hz on `chip`.
    pub const fn hz(self, chip: GyroChip) -> f32 {
        let st = matches!(chip, GyroChip::L3gd20 | GyroChip::L3gd20h);
        match (self, st) {
            (GyroOdr::Hz100, false) => 100.0,
            (GyroOdr::Hz200, false) => 200.0,
            (GyroOdr::Hz400, false) => 400.0,
            (GyroOdr::Hz800, false) => 800.0,
            (GyroOdr::Hz100, true) => 95.0,
            (GyroOdr::Hz200, true) => 190.0,
            (GyroOdr::Hz400, true) => 380.0,
            (GyroOdr::Hz800, true) => 760.0,
        }
    }

    /// The rate in mHz on `chip` (integer, for timing without float math).
    pub const fn millihertz(self, chip: GyroChip) -> u32 {
        let st = matches!(chip, GyroChip::L3gd20 | GyroChip::L3gd20h);
        let base = 100_000 << (self as u32);
        if st {
            base / 100 * 95
        } else {
            base
        }
    }

    const fn bits(self) -> u8 {
        self as u8
    }

    const fn from_bits(b: u8) -> Self {
        match b & 3 {
            0 => GyroOdr::Hz100,
            1 => GyroOdr::Hz200,
            2 => GyroOdr::Hz400,
            _ => GyroOdr::Hz800,
        }
    }
}

/// Low-pass bandwidth selection (CTRL_REG1.BW); the cut-off depends on the data rate
/// ([`cutoff_hz`](Self::cutoff_hz)).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum GyroBandwidth {
    /// BW = 00 (narrowest).
    Bw0,
    /// BW = 01.
    Bw1,
    /// BW = 10.
    Bw2,
    /// BW = 11 (widest).
    Bw3,
}

impl GyroBandwidth {
    /// Cut-off frequency in Hz at `odr` on `chip` (datasheet DR/BW tables).
    pub const fn cutoff_hz(self, odr: GyroOdr, chip: GyroChip) -> f32 {
        let widest = match chip {
            GyroChip::L3g4200d => 110.0,
            _ => 100.0,
        };
        let row: [f32; 4] = match odr {
            GyroOdr::Hz100 => [12.5, 25.0, 25.0, 25.0],
            GyroOdr::Hz200 => [12.5, 25.0, 50.0, 70.0],
            GyroOdr::Hz400 => [20.0, 25.0, 50.0, widest],
            GyroOdr::Hz800 => [30.0, 35.0, 50.0, widest],
        };
        row[self as usize]
    }

    const fn from_bits(b: u8) -> Self {
        match b & 3 {
            0 => GyroBandwidth::Bw0,
            1 => GyroBandwidth::Bw1,
            2 => GyroBandwidth::Bw2,
            _ => GyroBandwidth::Bw3,
        }
    }
}

/// Full scale (CTRL_REG4.FS) and its sensitivity.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum GyroFullScale {
    /// ±250 dps, 8.75 mdps per digit.
    Dps250,
    /// ±500 dps, 17.5 mdps per digit.
    Dps500,
    /// ±2000 dps, 70 mdps per digit (the seed's setting).
    Dps2000,
}

impl GyroFullScale {
    /// Sensitivity, millidegrees per second per digit.
    pub const fn mdps_per_digit(self) -> f32 {
        match self {
            GyroFullScale::Dps250 => 8.75,
            GyroFullScale::Dps500 => 17.5,
            GyroFullScale::Dps2000 => 70.0,
        }
    }

    /// Sensitivity in rad/s per digit (seed §5: raw·0.07·π/180 at 2000 dps).
    pub fn rad_per_s_per_digit(self) -> f32 {
        self.mdps_per_digit() * 1e-3 * (core::f32::consts::PI / 180.0)
    }

    /// The range, degrees per second.
    pub const fn dps(self) -> f32 {
        match self {
            GyroFullScale::Dps250 => 250.0,
            GyroFullScale::Dps500 => 500.0,
            GyroFullScale::Dps2000 => 2000.0,
        }
    }

    const fn bits(self) -> u8 {
        match self {
            GyroFullScale::Dps250 => 0,
            GyroFullScale::Dps500 => 1,
            GyroFullScale::Dps2000 => 2,
        }
    }

    const fn from_bits(b: u8) -> Self {
        match b & 3 {
            0 => GyroFullScale::Dps250,
            1 => GyroFullScale::Dps500,
            _ => GyroFullScale::Dps2000,
        }
    }
}

/// Power mode (CTRL_REG1.PD and the axis enables).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum GyroPower {
    /// PD = 0: powered down (the power-on state).
    PowerDown,
    /// PD = 1 with all axes disabled: sleep (fast wake-up, no outputs).
    Sleep,
    /// PD = 1, all three axes measuring.
    Normal,
}

/// Gyroscope settings; encodes to CTRL_REG1 and CTRL_REG4.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct GyroConfig {
    /// Output data rate.
    pub odr: GyroOdr,
    /// Low-pass bandwidth.
    pub bandwidth: GyroBandwidth,
    /// Full scale.
    pub full_scale: GyroFullScale,
    /// Power mode.
    pub power: GyroPower,
    /// Block data update: outputs are not updated between reading the low and the high byte.
    pub block_data_update: bool,
}

impl GyroConfig {
    /// The chip's power-on state (CTRL_REG1 = 0x07, CTRL_REG4 = 0x00).
    pub const POWER_ON: Self = Self {
        odr: GyroOdr::Hz100,
        bandwidth: GyroBandwidth::Bw0,
        full_scale: GyroFullScale::Dps250,
        power: GyroPower::PowerDown,
        block_data_update: false,
    };

    /// The seed's setting (seed §5): CTRL_REG1 = 0x0F (normal mode, x/y/z on, 100 Hz / 95 Hz, BW 00),
    /// CTRL_REG4 = 0x20 (±2000 dps, 70 mdps per digit).
    pub const SEED: Self = Self {
        odr: GyroOdr::Hz100,
        bandwidth: GyroBandwidth::Bw0,
        full_scale: GyroFullScale::Dps2000,
        power: GyroPower::Normal,
        block_data_update: false,
    };

    /// CTRL_REG1 value.
    pub const fn ctrl_reg1(&self) -> u8 {
        let power = match self.power {
            GyroPower::PowerDown => 0x07,
            GyroPower::Sleep => 0x08,
            GyroPower::Normal => 0x0F,
        };
        (self.odr.bits() << 6) | ((self.bandwidth as u8) << 4) | power
    }

    /// CTRL_REG4 value (little-endian outputs, 4-wire SPI bit clear).
    pub const fn ctrl_reg4(&self) -> u8 {
        ((self.block_data_update as u8) << 7) | (self.full_scale.bits() << 4)
    }

    /// Settings from register values (axis enables other than all/none read as `Normal`).
    pub const fn from_registers(ctrl_reg1: u8, ctrl_reg4: u8) -> Self {
        let power = if ctrl_reg1 & 0x08 == 0 {
            GyroPower::PowerDown
        } else if ctrl_reg1 & 0x07 == 0 {
            GyroPower::Sleep
        } else {
            GyroPower::Normal
        };
        Self {
            odr: GyroOdr::from_bits(ctrl_reg1 >> 6),
            bandwidth: GyroBandwidth::from_bits(ctrl_reg1 >> 4),
            full_scale: GyroFullScale::from_bits(ctrl_reg4 >> 4),
            power,
            block_data_update: ctrl_reg4 & 0x80 != 0,
        }
    }
}

impl Default for GyroConfig {
    /// The power-on state.
    fn default() -> Self {
        Self::POWER_ON
    }
}

/// One angular-rate measurement: raw counts (chip axes) and the full scale they were taken at.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct AngularRate {
    raw: [i16; 3],
    full_scale: GyroFullScale,
}

impl AngularRate {
    /// A measurement from raw counts.
    pub const fn new(raw: [i16; 3], full_scale: GyroFullScale) -> Self {
        Self { raw, full_scale }
    }

    /// Decodes the six output bytes (OUT_X_L..OUT_Z_H, little-endian).
    pub const fn from_bytes(b: [u8; 6], full_scale: GyroFullScale) -> Self {
        Self::new(
            [
                i16::from_le_bytes([b[0], b[1]]),
                i16::from_le_bytes([b[2], b[3]]),
                i16::from_le_bytes([b[4], b[5]]),
            ],
            full_scale,
        )
    }

    /// Raw counts X, Y, Z.
    pub const fn raw(&self) -> [i16; 3] {
        self.raw
    }

    /// The full scale.
    pub const fn full_scale(&self) -> GyroFullScale {
        self.full_scale
    }

    /// Angular rate in rad/s, chip axes.
    pub fn rad_per_s(&self) -> Vector3<f32> {
        let k = self.full_scale.rad_per_s_per_digit();
        Vector3::new(self.raw[0] as f32 * k, self.raw[1] as f32 * k, self.raw[2] as f32 * k)
    }

    /// Angular rate in degrees per second, chip axes.
    pub fn deg_per_s(&self) -> Vector3<f32> {
        let k = self.full_scale.mdps_per_digit() * 1e-3;
        Vector3::new(self.raw[0] as f32 * k, self.raw[1] as f32 * k, self.raw[2] as f32 * k)
    }

    /// Whether any axis is at the end of the range (−32768 or 32767).
    pub fn is_saturated(&self) -> bool {
        self.raw.iter().any(|&c| c == i16::MIN || c == i16::MAX)
    }
}

/// STATUS_REG of a gyroscope or accelerometer (same layout on both).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct DataStatus(pub u8);

impl DataStatus {
    /// ZYXDA: new data on all three axes.
    pub const fn xyz_new_data(&self) -> bool {
        self.0 & 0x08 != 0
    }

    /// XDA, YDA, ZDA.
    pub const fn new_data(&self) -> [bool; 3] {
        [self.0 & 0x01 != 0, self.0 & 0x02 != 0, self.0 & 0x04 != 0]
    }

    /// ZYXOR: a sample was overwritten before it was read, on some axis.
    pub const fn xyz_overrun(&self) -> bool {
        self.0 & 0x80 != 0
    }

    /// XOR, YOR, ZOR.
    pub const fn overrun(&self) -> [bool; 3] {
        [self.0 & 0x10 != 0, self.0 & 0x20 != 0, self.0 & 0x40 != 0]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seed_registers() {
        assert_eq!(GyroConfig::SEED.ctrl_reg1(), 0x0F);
        assert_eq!(GyroConfig::SEED.ctrl_reg4(), 0x20);
        assert_eq!(GyroConfig::POWER_ON.ctrl_reg1(), 0x07);
        assert_eq!(GyroConfig::POWER_ON.ctrl_reg4(), 0x00);
        assert_eq!(GyroConfig::from_registers(0x0F, 0x20), GyroConfig::SEED);
    }

    #[test]
    fn every_config_round_trips_through_registers() {
        use GyroBandwidth::*;
        use GyroOdr::*;
        for odr in [Hz100, Hz200, Hz400, Hz800] {
            for bandwidth in [Bw0, Bw1, Bw2, Bw3] {
                for full_scale in [GyroFullScale::Dps250, GyroFullScale::Dps500, GyroFullScale::Dps2000] {
                    for power in [GyroPower::PowerDown, GyroPower::Sleep, GyroPower::Normal] {
                        for block_data_update in [false, true] {
                            let c = GyroConfig {
                                odr,
                                bandwidth,
                                full_scale,
                                power,
                                block_data_update,
                            };
                            assert_eq!(GyroConfig::from_registers(c.ctrl_reg1(), c.ctrl_reg4()), c);
                        }
                    }
                }
            }
        }
        let c = GyroConfig {
            odr: Hz800,
            bandwidth: Bw3,
            block_data_update: true,
            ..GyroConfig::SEED
        };
        assert_eq!(c.ctrl_reg1(), 0xFF);
        assert_eq!(c.ctrl_reg4(), 0xA0);
    }

    #[test]
    fn sensitivities_and_conversion() {
        let r = AngularRate::from_bytes([100, 0, 0xF6, 0xFF, 0xE8, 0x03], GyroFullScale::Dps2000);
        assert_eq!(r.raw(), [100, -10, 1000]);
        let d = r.deg_per_s();
        assert!((d.x - 7.0).abs() < 1e-5 && (d.y + 0.7).abs() < 1e-6 && (d.z - 70.0).abs() < 1e-4);
        let w = r.rad_per_s();
        assert!((w.z - 70.0f32.to_radians()).abs() < 1e-6);
        assert!((GyroFullScale::Dps250.rad_per_s_per_digit() - 8.75e-3 * core::f32::consts::PI / 180.0).abs() < 1e-12);
        assert!(AngularRate::new([i16::MIN, 0, 0], GyroFullScale::Dps250).is_saturated());
        assert!(!r.is_saturated());
    }

    #[test]
    fn chips_and_rates() {
        for id in [0xD4, 0xD7, 0xD3] {
            assert_eq!(GyroChip::from_who_am_i(id).map(GyroChip::who_am_i), Some(id));
        }
        assert_eq!(GyroChip::from_who_am_i(0xD5), None);
        assert_eq!(GyroOdr::Hz100.hz(GyroChip::L3gd20), 95.0);
        for b in 0..4 {
            let odr = GyroOdr::from_bits(b);
            for chip in [GyroChip::L3gd20, GyroChip::L3gd20h, GyroChip::L3g4200d] {
                assert_eq!((odr.hz(chip) * 1000.0) as u32, odr.millihertz(chip));
            }
        }
        assert_eq!(GyroOdr::Hz800.hz(GyroChip::L3g4200d), 800.0);
        assert_eq!(GyroBandwidth::Bw3.cutoff_hz(GyroOdr::Hz800, GyroChip::L3g4200d), 110.0);
        assert_eq!(GyroBandwidth::Bw3.cutoff_hz(GyroOdr::Hz200, GyroChip::L3gd20), 70.0);
    }
}
