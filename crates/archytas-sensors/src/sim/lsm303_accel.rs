//! Register-map model of the LSM303DLHC / LSM303DLM / LSM303DLH accelerometer.

use archytas_math::Vector3;

use super::{round_clamp, DeviceFaults, Increment, Pointer, TwiTarget};

/// Which accelerometer a [`Lsm303AccelSim`] models.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SimAccelChip {
    /// LSM303DLHC (MinIMU-9 v2): address 0x19; ODR in CTRL_REG1_A\[7:4\]; ±2/4/8/16 g; HR bit.
    Lsm303dlhc,
    /// LSM303DLM (MinIMU-9 v1): address 0x18 (SA0 low) or 0x19; PM/DR in CTRL_REG1_A; ±2/4/8 g; 12 bits.
    Lsm303dlm,
    /// LSM303DLH (MinIMU-9 v1): like the DLM.
    Lsm303dlh,
}

const CTRL_REG1_A: u8 = 0x20;
const CTRL_REG4_A: u8 = 0x23;
const CTRL_REG5_A: u8 = 0x24;
const STATUS_REG_A: u8 = 0x27;
const OUT_X_L_A: u8 = 0x28;

/// 1 g in m/s² (the chips' "mg" are standard gravity).
const G: f32 = archytas_math::STANDARD_GRAVITY as f32;

/// Simulated LSM303 accelerometer: sub-address auto-increment on bit 7, 12-bit left-justified little-endian
/// outputs (big-endian with CTRL_REG4_A.BLE), sensitivity from CTRL_REG4_A.FS (DLHC 1/2/4/12 mg per digit for
/// ±2/4/8/16 g; DLM/DLH 1/2/3.9 mg for ±2/4/8 g, FS = 11 for ±8 g), STATUS_REG_A data-available and overrun
/// bits, power-down and per-axis enables from CTRL_REG1_A, reboot via CTRL_REG5_A.BOOT (DLHC).
///
/// On the DLHC the resolution follows the mode: 12 bits with CTRL_REG4_A.HR, 10 bits in normal mode, 8 bits
/// in low-power mode (CTRL_REG1_A.LPen): the low bits of the left-justified value read zero. The DLM/DLH
/// always give 12 bits. Samples are latched as for [`L3gSim`](super::L3gSim).
#[derive(Clone, Debug)]
pub struct Lsm303AccelSim {
    chip: SimAccelChip,
    address: u8,
    regs: [u8; 0x40],
    pointer: Pointer,
    force: [f32; 3],
    out: [i16; 3],
    raw_override: Option<[i16; 3]>,
    status: u8,
    faults: DeviceFaults,
    samples: u32,
}

impl Lsm303AccelSim {
    /// A chip at 7-bit `address`, with power-on register values (powered down, CTRL_REG1_A = 0x07).
    pub fn new(chip: SimAccelChip, address: u8) -> Self {
        let mut s = Self {
            chip,
            address,
            regs: [0; 0x40],
            pointer: Pointer::new(Increment::Bit7),
            force: [0.0; 3],
            out: [0; 3],
            raw_override: None,
            status: 0,
            faults: DeviceFaults::default(),
            samples: 0,
        };
        s.reboot();
        s
    }

    /// An LSM303DLHC accelerometer at 0x19.
    pub fn lsm303dlhc() -> Self {
        Self::new(SimAccelChip::Lsm303dlhc, 0x19)
    }

    /// An LSM303DLM accelerometer at 0x18 (SA0 low, as Pololu's DLM boards are wired).
    pub fn lsm303dlm() -> Self {
        Self::new(SimAccelChip::Lsm303dlm, 0x18)
    }

    /// An LSM303DLH accelerometer at 0x18.
    pub fn lsm303dlh() -> Self {
        Self::new(SimAccelChip::Lsm303dlh, 0x18)
    }

    fn reboot(&mut self) {
        self.regs = [0; 0x40];
        self.regs[CTRL_REG1_A as usize] = 0x07;
    }

    /// The modelled chip.
    pub fn chip(&self) -> SimAccelChip {
        self.chip
    }

    /// Sets the specific force (m/s², chip frame; level and still with z up it is (0, 0, +9.81)) and latches
    /// a new sample if the chip is measuring.
    pub fn set_specific_force(&mut self, force: Vector3<f32>) {
        self.force = [force.x, force.y, force.z];
        self.raw_override = None;
        self.sample();
    }

    /// Makes the output registers read exactly `left_justified` (X, Y, Z, as 16-bit register pairs) and
    /// latches a sample.
    pub fn set_raw(&mut self, left_justified: [i16; 3]) {
        self.raw_override = Some(left_justified);
        self.sample();
    }

    fn powered(&self) -> bool {
        let c1 = self.regs[CTRL_REG1_A as usize];
        match self.chip {
            SimAccelChip::Lsm303dlhc => c1 >> 4 != 0,
            _ => c1 >> 5 != 0,
        }
    }

    /// Sensitivity from CTRL_REG4_A.FS, mg per digit of the 12-bit value.
    pub fn sensitivity_mg(&self) -> f32 {
        let fs = (self.regs[CTRL_REG4_A as usize] >> 4) & 0x03;
        match (self.chip, fs) {
            (_, 0) => 1.0,
            (_, 1) => 2.0,
            (SimAccelChip::Lsm303dlhc, 2) => 4.0,
            (SimAccelChip::Lsm303dlhc, _) => 12.0,
            // FS = 10 is not a valid setting on the DLM/DLH; the model treats it like 11 (±8 g).
            _ => 3.9,
        }
    }

    /// Number of low bits of the 12-bit value that read zero in the current mode.
    fn dropped_bits(&self) -> u32 {
        if self.chip != SimAccelChip::Lsm303dlhc {
            return 0;
        }
        if self.regs[CTRL_REG1_A as usize] & 0x08 != 0 {
            4
        } else if self.regs[CTRL_REG4_A as usize] & 0x08 != 0 {
            0
        } else {
            2
        }
    }

    /// Latches a new sample of the current stimulus (data-ready), if powered and enabled.
    pub fn sample(&mut self) {
        if !self.powered() {
            return;
        }
        let ctrl1 = self.regs[CTRL_REG1_A as usize];
        let sens = self.sensitivity_mg();
        let drop = self.dropped_bits();
        for axis in 0..3 {
            if ctrl1 & (1 << axis) == 0 {
                continue;
            }
            self.out[axis] = match self.raw_override {
                Some(c) => c[axis],
                None => {
                    let mg = self.force[axis] / G * 1000.0;
                    let counts = round_clamp(mg / sens, -2048, 2047);
                    let counts = (counts >> drop) << drop;
                    (counts << 4) as i16
                }
            };
            if self.status & (1 << axis) != 0 {
                self.status |= 0x10 << axis;
            }
            self.status |= 1 << axis;
        }
        self.update_summary_bits();
        self.samples = self.samples.wrapping_add(1);
    }

    fn update_summary_bits(&mut self) {
        if self.status & 0x07 == 0x07 {
            self.status |= 0x08;
        } else {
            self.status &= !0x08;
        }
        if self.status & 0x70 != 0 {
            self.status |= 0x80;
        } else {
            self.status &= !0x80;
        }
    }

    /// Number of samples latched so far.
    pub fn sample_count(&self) -> u32 {
        self.samples
    }

    /// The current output registers (X, Y, Z; 16-bit left-justified).
    pub fn output(&self) -> [i16; 3] {
        self.out
    }

    /// A register's value as the master would read it, without read side effects.
    pub fn register(&self, reg: u8) -> u8 {
        let reg = reg & 0x7F;
        match reg {
            STATUS_REG_A => self.status,
            0x28..=0x2D => {
                let i = (reg - OUT_X_L_A) as usize;
                let v = self.out[i / 2];
                let big_endian = self.regs[CTRL_REG4_A as usize] & 0x40 != 0;
                if (i % 2 == 0) != big_endian {
                    v as u8
                } else {
                    (v >> 8) as u8
                }
            }
            r if (r as usize) < self.regs.len() => self.regs[r as usize],
            _ => 0,
        }
    }

    fn writable(&self, reg: u8) -> bool {
        match self.chip {
            SimAccelChip::Lsm303dlhc => {
                matches!(reg, 0x20..=0x26 | 0x2E | 0x30 | 0x32..=0x34 | 0x36..=0x38 | 0x3A..=0x3D)
            }
            _ => matches!(reg, 0x20..=0x26 | 0x30 | 0x32 | 0x33 | 0x34 | 0x36 | 0x37),
        }
    }

    fn write_register(&mut self, reg: u8, value: u8) {
        if !self.writable(reg) {
            return;
        }
        if reg == CTRL_REG5_A && value & 0x80 != 0 && self.chip == SimAccelChip::Lsm303dlhc {
            self.reboot();
            return;
        }
        self.regs[reg as usize] = value;
        if reg == CTRL_REG1_A {
            self.sample();
        }
    }

    fn read_register(&mut self, reg: u8) -> u8 {
        let v = self.register(reg);
        if let 0x28..=0x2D = reg {
            let i = (reg - OUT_X_L_A) as usize;
            if i % 2 == 1 {
                let axis = i / 2;
                self.status &= !((1 << axis) | (0x10 << axis));
                self.update_summary_bits();
            }
        }
        v
    }

    /// Device faults to inject.
    pub fn faults_mut(&mut self) -> &mut DeviceFaults {
        &mut self.faults
    }
}

impl TwiTarget for Lsm303AccelSim {
    fn address(&self) -> u8 {
        self.address
    }

    fn on_start(&mut self, read: bool) -> bool {
        if !self.faults.accept_address() {
            return false;
        }
        self.pointer.start(read);
        true
    }

    fn on_write(&mut self, byte: u8) -> bool {
        if !self.faults.accept_data() {
            return false;
        }
        if let Some(reg) = self.pointer.write(byte) {
            self.write_register(reg, byte);
        }
        true
    }

    fn on_read(&mut self) -> u8 {
        let reg = self.pointer.next();
        self.read_register(reg)
    }

    fn on_stop(&mut self) {}
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(d: &mut Lsm303AccelSim, bytes: &[u8]) {
        assert!(d.on_start(false));
        for &b in bytes {
            assert!(d.on_write(b));
        }
        d.on_stop();
    }

    fn read(d: &mut Lsm303AccelSim, sub: u8, out: &mut [u8]) {
        assert!(d.on_start(false));
        assert!(d.on_write(sub));
        assert!(d.on_start(true));
        for b in out.iter_mut() {
            *b = d.on_read();
        }
        d.on_stop();
    }

    #[test]
    fn seed_dlhc_setting_one_g_on_z() {
        let mut d = Lsm303AccelSim::lsm303dlhc();
        write(&mut d, &[0x20, 0x47]);
        write(&mut d, &[0x23, 0x28]); // HR, ±8 g: 4 mg per digit
        d.set_specific_force(Vector3::new(0.0, -G * 0.5, G));
        let mut b = [0u8; 6];
        read(&mut d, 0xA8, &mut b);
        // 1000 mg / 4 = 250 -> 250 << 4 = 4000 = 0x0FA0; -125 << 4 = -2000 = 0xF830.
        assert_eq!(b, [0, 0, 0x30, 0xF8, 0xA0, 0x0F]);
    }

    #[test]
    fn dlhc_normal_mode_is_10_bit_and_dlm_fs_11_is_8g() {
        let mut d = Lsm303AccelSim::lsm303dlhc();
        write(&mut d, &[0x20, 0x47]);
        write(&mut d, &[0x23, 0x00]); // ±2 g, normal mode
        d.set_specific_force(Vector3::new(0.007 * G, 0.0, 0.0)); // 7 mg -> 7 counts -> 4 at 10 bits
        assert_eq!(d.output()[0], 4 << 4);
        let mut d = Lsm303AccelSim::lsm303dlm();
        write(&mut d, &[0x20, 0x27]);
        write(&mut d, &[0x23, 0x30]);
        d.set_specific_force(Vector3::new(0.0, 0.0, 9.0 * G)); // 9000 mg / 3.9 saturates at +2047
        assert_eq!(d.output(), [0, 0, 2047 << 4]);
    }
}
