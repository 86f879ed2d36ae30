//! Raw reads of the MinIMU-9 v2 (L3GD20 + LSM303DLHC) over any `embedded_hal::i2c::I2c`, with
//! the seed's register settings (seed §5). Counts only: scaling and signs live in [`crate::app`].

use embedded_hal::i2c::I2c;

/// L3GD20 address (SA0 high).
pub const GYRO_ADDR: u8 = 0x6B;
/// LSM303DLHC accelerometer address.
pub const ACC_ADDR: u8 = 0x19;
/// LSM303DLHC magnetometer address.
pub const MAG_ADDR: u8 = 0x1E;
/// L3GD20 WHO_AM_I value.
pub const L3GD20_ID: u8 = 0xD4;

/// Which chip failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Chip {
    /// The L3GD20 gyroscope.
    Gyro,
    /// The LSM303DLHC accelerometer.
    Accel,
    /// The LSM303DLHC magnetometer.
    Mag,
}

/// Writes the seed's configuration (gyro 100 Hz / 2000 dps, accel 50 Hz ±8 g high resolution,
/// magnetometer continuous) and checks the gyro's WHO_AM_I.
pub fn init<I: I2c>(i2c: &mut I) -> Result<(), Chip> {
    let mut id = [0u8];
    i2c.write_read(GYRO_ADDR, &[0x0F], &mut id).map_err(|_| Chip::Gyro)?;
    if id[0] != L3GD20_ID {
        return Err(Chip::Gyro);
    }
    i2c.write(GYRO_ADDR, &[0x20, 0x0F]).map_err(|_| Chip::Gyro)?;
    i2c.write(GYRO_ADDR, &[0x23, 0x20]).map_err(|_| Chip::Gyro)?;
    i2c.write(ACC_ADDR, &[0x20, 0x47]).map_err(|_| Chip::Accel)?;
    i2c.write(ACC_ADDR, &[0x23, 0x28]).map_err(|_| Chip::Accel)?;
    i2c.write(MAG_ADDR, &[0x02, 0x00]).map_err(|_| Chip::Mag)?;
    Ok(())
}

/// Gyro counts (x, y, z; 70 mdps/count at 2000 dps).
pub fn read_gyro<I: I2c>(i2c: &mut I) -> Result<[i16; 3], Chip> {
    let mut b = [0u8; 6];
    i2c.write_read(GYRO_ADDR, &[0x28 | 0x80], &mut b)
        .map_err(|_| Chip::Gyro)?;
    Ok(le3(&b, 0))
}

/// Accelerometer counts (x, y, z), 12-bit right-justified (4 mg/count at ±8 g).
pub fn read_accel<I: I2c>(i2c: &mut I) -> Result<[i16; 3], Chip> {
    let mut b = [0u8; 6];
    i2c.write_read(ACC_ADDR, &[0x28 | 0x80], &mut b)
        .map_err(|_| Chip::Accel)?;
    let v = le3(&b, 0);
    Ok([v[0] >> 4, v[1] >> 4, v[2] >> 4])
}

/// Magnetometer counts (x, y, z) from the DLHC's X, Z, Y big-endian registers.
pub fn read_mag<I: I2c>(i2c: &mut I) -> Result<[i16; 3], Chip> {
    let mut b = [0u8; 6];
    i2c.write_read(MAG_ADDR, &[0x03], &mut b).map_err(|_| Chip::Mag)?;
    let be = |o: usize| i16::from_be_bytes([b[o], b[o + 1]]);
    Ok([be(0), be(4), be(2)])
}

fn le3(b: &[u8; 6], o: usize) -> [i16; 3] {
    let le = |k: usize| i16::from_le_bytes([b[o + k], b[o + k + 1]]);
    [le(0), le(2), le(4)]
}
