//! Raw reads of the MinIMU-9 v2 (L3GD20 + LSM303DLHC) over any `embedded_hal::i2c::I2c`, with
//! the seed's register settings (seed §5). Counts only: scaling lives in [`crate::app`].
//!
//! The chips are taken as mounted on the underside of the board as in the seed
//! (`archytas_sensors::Mounting::Underside`): chip axes are body axes (FRD), and the
//! accelerometer reads specific force.

use embedded_hal::i2c::I2c;

/// L3GD20 address (SA0 high).
pub const GYRO_ADDR: u8 = 0x6B;
/// LSM303DLHC accelerometer address.
pub const ACC_ADDR: u8 = 0x19;
/// LSM303DLHC magnetometer address.
pub const MAG_ADDR: u8 = 0x1E;
/// L3GD20 WHO_AM_I value.
pub const L3GD20_ID: u8 = 0xD4;

/// The seed's configuration as (address, register, value) triples, in program memory: gyro
/// CTRL_REG1 = 0x0F (normal mode, 100 Hz), CTRL_REG4 = 0x20 (2000 dps); accelerometer
/// CTRL_REG1_A = 0x47 (50 Hz), CTRL_REG4_A = 0x28 (±8 g high resolution, where the seed prints two
/// writes 0x08 and 0x20); magnetometer MR_REG_M = 0x00 (continuous). [`init`] writes it and
/// [`configured`] reads it back. Every register differs from its power-on value, so a chip that
/// lost power (or rebooted) fails [`configured`].
pub fn config() -> crate::pgm::PStr {
    crate::pstr!(b"\x6B\x20\x0F\x6B\x23\x20\x19\x20\x47\x19\x23\x28\x1E\x02\x00")
}

/// Checks the gyro's WHO_AM_I and writes the seed's configuration ([`config`]). On failure
/// returns the address of the chip that did not answer (or, for the gyro, answered with another
/// WHO_AM_I).
#[inline(never)]
pub fn init<I: I2c>(i2c: &mut I) -> Result<(), u8> {
    let mut id = [0u8];
    if i2c.write_read(GYRO_ADDR, &[0x0F], &mut id).is_err() || id[0] != L3GD20_ID {
        return Err(GYRO_ADDR);
    }
    each_config(i2c, true)
}

/// Whether every register of [`config`] reads back as written: false after a chip lost power or
/// rebooted (its registers are back at their power-on values), or when a read fails. Five
/// one-byte reads (≈ 0.6 ms at 400 kHz).
pub fn configured<I: I2c>(i2c: &mut I) -> bool {
    each_config(i2c, false).is_ok()
}

/// Writes (`write`) or reads back and compares each (address, register, value) of [`config`];
/// the address of the first that failed. One loop for both keeps the flash cost down.
#[inline(never)]
fn each_config<I: I2c>(i2c: &mut I, write: bool) -> Result<(), u8> {
    let c = config();
    let mut i = 0;
    while i < c.len() {
        let (addr, reg, val) = (c.byte(i), c.byte(i + 1), c.byte(i + 2));
        let ok = if write {
            i2c.write(addr, &[reg, val]).is_ok()
        } else {
            let mut v = [0u8];
            i2c.write_read(addr, &[reg], &mut v).is_ok() && v[0] == val
        };
        if !ok {
            return Err(addr);
        }
        i += 3;
    }
    Ok(())
}

/// Reads the three outputs of the chip at `addr` into `out` (x, y, z counts): gyro 70 mdps per
/// count; accelerometer 12-bit right-justified, 4 mg per count; magnetometer from the DLHC's
/// X, Z, Y big-endian registers. `false` if the bus transaction failed, or if the gyro's STATUS_REG
/// (read in the same transaction) says no new data since the last read (ZYXDA clear: at 100 Hz a
/// powered gyro always has one for the 50 Hz loop; a chip that lost power never does).
#[inline(never)]
pub fn read<I: I2c>(i2c: &mut I, addr: u8, out: &mut [i16]) -> bool {
    // Gyro and accelerometer: STATUS (0x27) then OUT_X_L..OUT_Z_H (auto-increment); magnetometer:
    // OUT_X_H_M..OUT_Y_L_M (0x03..0x08) then SR_REG_M.
    let mut b = [0u8; 7];
    let mag = addr == MAG_ADDR;
    let reg = if mag { 0x03 } else { 0x27 | 0x80 };
    if i2c.write_read(addr, &[reg], &mut b).is_err() {
        return false;
    }
    if addr == GYRO_ADDR && b[0] & 0x08 == 0 {
        return false;
    }
    let d = if mag {
        // X, Z, Y big-endian → X, Y, Z little-endian.
        [b[1], b[0], b[5], b[4], b[3], b[2]]
    } else {
        [b[1], b[2], b[3], b[4], b[5], b[6]]
    };
    let shift = if addr == ACC_ADDR { 4 } else { 0 };
    for (o, p) in out.iter_mut().zip(d.chunks_exact(2)) {
        *o = i16::from_le_bytes([p[0], p[1]]) >> shift;
    }
    true
}
