//! # archytas-firmware-sim
//!
//! Runs the real Archytas firmware ELF (built by `crates/archytas-firmware/ci.sh`) under simavr
//! through `simavr-ffi`, with the simulated MinIMU-9 of `archytas-sensors` on its TWI bus: UART
//! capture and input, EEPROM, GPIOR0 cycle markers and the peak stack. Used by the end-to-end
//! test (`tests/e2e.rs`) and by `archytas station --sim`.
//!
//! ```no_run
//! use archytas_firmware_sim::{Mcu, Sim, F_CPU};
//! use archytas_sensors::sim::MinImu9Sim;
//!
//! // Needs the ELF: `bash crates/archytas-firmware/ci.sh`.
//! let mut sim = Sim::new(Mcu::Atmega328p, MinImu9Sim::v2(), None);
//! sim.run_until(F_CPU / 10, |_, _| {});
//! assert!(sim.text().starts_with("!BOOT:archytas"));
//! ```

mod harness;

pub use harness::{Mcu, Shared, Sim, F_CPU};

use archytas_math::{UnitQuaternion, Vector3};

/// Body-frame (FRD) specific force (m/s²) and magnetic field (µT) of a still board with
/// attitude `q` (body → NED) in the Earth field `field_ned` (µT).
pub fn body_force_field(q: &UnitQuaternion<f64>, field_ned: Vector3<f64>) -> (Vector3<f32>, Vector3<f32>) {
    let f = q.inverse_rotate(Vector3::new(0.0, 0.0, -archytas_math::STANDARD_GRAVITY));
    (f.cast(), q.inverse_rotate(field_ned).cast())
}
