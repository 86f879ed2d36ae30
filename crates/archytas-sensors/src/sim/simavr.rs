//! Glue for simavr / `avr-tester` TWI slave callbacks.
//!
//! simavr reports bus events as packets `{ msg, addr, data }`: `msg` is a bit set of the `MSG_*` flags below,
//! `addr` is the 8-bit address byte (7-bit address << 1 | R/W). `avr-tester`'s `TwiPacket` has exactly these
//! public fields. [`respond`] plays one packet on a set of [`Targets`] and says how to answer.

use super::Targets;

/// START (or repeated START) with the address byte in `addr`.
pub const MSG_START: u8 = 1 << 0;
/// STOP.
pub const MSG_STOP: u8 = 1 << 1;
/// Address phase (slave mode of the AVR; not used when the AVR is the master).
pub const MSG_ADDR: u8 = 1 << 2;
/// ACK flag.
pub const MSG_ACK: u8 = 1 << 3;
/// The master wrote `data`.
pub const MSG_WRITE: u8 = 1 << 4;
/// The master reads a byte (`MSG_ACK` set if it will ACK it, i.e. more bytes follow).
pub const MSG_READ: u8 = 1 << 5;

/// How to answer a packet (`avr-tester`: `respond_ack()` / `respond_data(byte)`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TwiResponse {
    /// ACK (address, written byte, or STOP).
    Ack,
    /// The byte the master reads.
    Data(u8),
}

/// Plays one simavr TWI packet on `targets`. `None` means "not for us / NACK": return `None` from the callback.
pub fn respond<T: Targets + ?Sized>(targets: &mut T, msg: u8, addr: u8, data: u8) -> Option<TwiResponse> {
    let device = targets.target(addr >> 1)?;
    if msg & MSG_START != 0 {
        return device.on_start(addr & 1 == 1).then_some(TwiResponse::Ack);
    }
    if msg & MSG_STOP != 0 {
        device.on_stop();
        return Some(TwiResponse::Ack);
    }
    if msg & MSG_WRITE != 0 {
        return device.on_write(data).then_some(TwiResponse::Ack);
    }
    if msg & MSG_READ != 0 {
        return Some(TwiResponse::Data(device.on_read()));
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::MinImu9Sim;

    #[test]
    fn packets_read_who_am_i() {
        let mut b = MinImu9Sim::v2();
        assert_eq!(respond(&mut b, MSG_START, 0x6B << 1, 0), Some(TwiResponse::Ack));
        assert_eq!(respond(&mut b, MSG_WRITE, 0x6B << 1, 0x0F), Some(TwiResponse::Ack));
        assert_eq!(respond(&mut b, MSG_START, (0x6B << 1) | 1, 0), Some(TwiResponse::Ack));
        assert_eq!(
            respond(&mut b, MSG_READ, (0x6B << 1) | 1, 0),
            Some(TwiResponse::Data(0xD4))
        );
        assert_eq!(respond(&mut b, MSG_STOP, (0x6B << 1) | 1, 1), Some(TwiResponse::Ack));
        assert_eq!(respond(&mut b, MSG_START, 0x50 << 1, 0), None);
        b.mag.faults_mut().nack_address = 1;
        assert_eq!(respond(&mut b, MSG_START, 0x1E << 1, 0), None);
        assert_eq!(respond(&mut b, MSG_START, 0x1E << 1, 0), Some(TwiResponse::Ack));
    }
}
