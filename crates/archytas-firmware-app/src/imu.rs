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

/// Checks the gyro's WHO_AM_I and writes the seed's configuration (gyro 100 Hz / 2000 dps, accel
/// 50 Hz ±8 g high resolution, i.e. 0x28 where the seed prints two writes 0x08 and 0x20,
/// magnetometer continuous). On failure returns the address of the chip that did not answer.
#[inline(never)]
pub fn init<I: I2c>(i2c: &mut I) -> Result<(), u8> {
    let mut id = [0u8];
    if i2c.write_read(GYRO_ADDR, &[0x0F], &mut id).is_err() || id[0] != L3GD20_ID {
        return Err(GYRO_ADDR);
    }
    w(i2c, GYRO_ADDR, 0x20, 0x0F)?;
    w(i2c, GYRO_ADDR, 0x23, 0x20)?;
    w(i2c, ACC_ADDR, 0x20, 0x47)?;
    w(i2c, ACC_ADDR, 0x23, 0x28)?;
    w(i2c, MAG_ADDR, 0x02, 0x00)
}

#[inline(never)]
fn w<I: I2c>(i2c: &mut I, addr: u8, reg: u8, val: u8) -> Result<(), u8> {
    i2c.write(addr, &[reg, val]).map_err(|_| addr)
}

/// Reads the three outputs of the chip at `addr` into `out` (x, y, z counts): gyro 70 mdps per
/// count; accelerometer 12-bit right-justified, 4 mg per count; magnetometer from the DLHC's
/// X, Z, Y big-endian registers. `false` if the bus transaction failed.
#[inline(never)]
pub fn read<I: I2c>(i2c: &mut I, addr: u8, out: &mut [i16]) -> bool {
    let mut b = [0u8; 6];
    let mag = addr == MAG_ADDR;
    let reg = if mag { 0x03 } else { 0x28 | 0x80 };
    if i2c.write_read(addr, &[reg], &mut b).is_err() {
        return false;
    }
    if mag {
        // X, Z, Y big-endian → X, Y, Z little-endian.
        b = [b[1], b[0], b[5], b[4], b[3], b[2]];
    }
    let shift = if addr == ACC_ADDR { 4 } else { 0 };
    for (o, p) in out.iter_mut().zip(b.chunks_exact(2)) {
        *o = i16::from_le_bytes([p[0], p[1]]) >> shift;
    }
    true
}
