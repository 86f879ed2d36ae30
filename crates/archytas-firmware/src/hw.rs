//! Register glue over `avr-device`.

use archytas_firmware_app::{Clock, Probe, Serial, Sink, Storage};
use core::cell::UnsafeCell;
use embedded_hal::i2c::{ErrorKind, ErrorType, I2c, NoAcknowledgeSource, Operation};

#[cfg(feature = "atmega168")]
pub use avr_device::atmega168 as pac;
#[cfg(all(feature = "atmega328p", not(feature = "atmega168")))]
pub use avr_device::atmega328p as pac;

/// CPU clock, Hz.
pub const F_CPU: u32 = 16_000_000;

fn dp() -> pac::Peripherals {
    // SAFETY: each driver touches only its own peripheral's registers; main owns all drivers.
    unsafe { pac::Peripherals::steal() }
}

// ---------------------------------------------------------------- GPIOR0 cycle markers

/// Cycle markers: one `out` to GPIOR0 (I/O 0x1E, data 0x3E) per mark.
pub struct Gpior0;

impl Probe for Gpior0 {
    #[inline(always)]
    fn mark(&mut self, id: u8) {
        dp().CPU.gpior0().write(|w| unsafe { w.bits(id) });
    }
}

// ---------------------------------------------------------------- Timer1 clock

/// Timer1 free-running at clk/64 (4 µs per tick), extended in software to 32 bits; `now_us` must
/// be called at least every 262 ms (the main loop calls it continuously).
pub struct Timer1Clock {
    last: u16,
    acc: u32,
}

impl Timer1Clock {
    pub fn new() -> Self {
        let tc = dp().TC1;
        tc.tccr1a().write(|w| unsafe { w.bits(0) });
        tc.tccr1b().write(|w| unsafe { w.bits(0x03) });
        Timer1Clock { last: 0, acc: 0 }
    }
}

impl Clock for Timer1Clock {
    fn now_us(&mut self) -> u32 {
        let t = dp().TC1.tcnt1().read().bits();
        self.acc = self.acc.wrapping_add(t.wrapping_sub(self.last) as u32);
        self.last = t;
        self.acc.wrapping_mul(4)
    }
}

// ---------------------------------------------------------------- EEPROM

/// The on-chip EEPROM (unchanged bytes are not rewritten).
pub struct Eeprom;

impl Eeprom {
    fn wait() {
        while dp().EEPROM.eecr().read().bits() & 0x02 != 0 {}
    }
    fn read_byte(addr: u16) -> u8 {
        let e = dp().EEPROM;
        Self::wait();
        e.eear().write(|w| unsafe { w.bits(addr) });
        e.eecr().write(|w| unsafe { w.bits(0x01) });
        e.eedr().read().bits()
    }
}

impl Storage for Eeprom {
    fn read(&mut self, addr: u16, buf: &mut [u8]) {
        for (i, b) in buf.iter_mut().enumerate() {
            *b = Self::read_byte(addr + i as u16);
        }
    }
    fn write(&mut self, addr: u16, data: &[u8]) {
        for (i, &b) in data.iter().enumerate() {
            let a = addr + i as u16;
            if Self::read_byte(a) == b {
                continue;
            }
            let e = dp().EEPROM;
            e.eedr().write(|w| unsafe { w.bits(b) });
            avr_device::interrupt::free(|_| {
                // EEMPE then EEPE within four cycles.
                e.eecr().write(|w| unsafe { w.bits(0x04) });
                e.eecr().write(|w| unsafe { w.bits(0x06) });
            });
        }
        Self::wait();
    }
}

// ---------------------------------------------------------------- USART with TX ring

const TX_LEN: usize = 32; // power of two: holds a whole `!ANG:` line (≤ 31 bytes) without waiting
const RX_LEN: usize = 4; // power of two

struct Rings {
    tx: [u8; TX_LEN],
    tx_head: u8, // written by main
    tx_tail: u8, // written by the UDRE interrupt
    rx: [u8; RX_LEN],
    rx_head: u8, // written by the RX interrupt
    rx_tail: u8, // written by main
}

struct Shared(UnsafeCell<Rings>);
// SAFETY: single core; each index has one writer (main or one ISR) and is accessed volatilely.
unsafe impl Sync for Shared {}

static RINGS: Shared = Shared(UnsafeCell::new(Rings {
    tx: [0; TX_LEN],
    tx_head: 0,
    tx_tail: 0,
    rx: [0; RX_LEN],
    rx_head: 0,
    rx_tail: 0,
}));

fn rings() -> *mut Rings {
    RINGS.0.get()
}

/// USART0 at 115 200 baud (U2X, UBRR 16), 8N1, interrupt-driven transmit ring and receive ring.
pub struct Usart;

const UDRIE: u8 = 1 << 5;
const UCSRB_BASE: u8 = (1 << 7) | (1 << 4) | (1 << 3); // RXCIE, RXEN, TXEN

impl Usart {
    pub fn new() -> Self {
        let u = dp().USART0;
        u.ucsr0a().write(|w| unsafe { w.bits(0x02) });
        u.ubrr0().write(|w| unsafe { w.bits(16) });
        u.ucsr0c().write(|w| unsafe { w.bits(0x06) });
        u.ucsr0b().write(|w| unsafe { w.bits(UCSRB_BASE) });
        Usart
    }
}

impl Sink for Usart {
    #[inline(never)]
    fn write_byte(&mut self, b: u8) {
        let r = rings();
        // SAFETY: see `Shared`; main is the only writer of tx_head and tx[head].
        unsafe {
            let head = core::ptr::read_volatile(&(*r).tx_head);
            let next = head.wrapping_add(1) & (TX_LEN as u8 - 1);
            while core::ptr::read_volatile(&(*r).tx_tail) == next {}
            core::ptr::write_volatile(&mut (*r).tx[head as usize & (TX_LEN - 1)], b);
            core::ptr::write_volatile(&mut (*r).tx_head, next);
        }
        dp().USART0.ucsr0b().write(|w| unsafe { w.bits(UCSRB_BASE | UDRIE) });
    }
}

impl Serial for Usart {
    fn read_byte(&mut self) -> Option<u8> {
        let r = rings();
        // SAFETY: see `Shared`; main is the only writer of rx_tail.
        unsafe {
            let tail = core::ptr::read_volatile(&(*r).rx_tail);
            if core::ptr::read_volatile(&(*r).rx_head) == tail {
                return None;
            }
            let b = core::ptr::read_volatile(&(*r).rx[tail as usize & (RX_LEN - 1)]);
            core::ptr::write_volatile(&mut (*r).rx_tail, tail.wrapping_add(1) & (RX_LEN as u8 - 1));
            Some(b)
        }
    }
}

#[cfg_attr(feature = "atmega168", avr_device::interrupt(atmega168))]
#[cfg_attr(
    all(feature = "atmega328p", not(feature = "atmega168")),
    avr_device::interrupt(atmega328p)
)]
fn USART_UDRE() {
    let r = rings();
    let u = dp().USART0;
    // SAFETY: see `Shared`; this ISR is the only writer of tx_tail.
    unsafe {
        let tail = core::ptr::read_volatile(&(*r).tx_tail);
        if core::ptr::read_volatile(&(*r).tx_head) == tail {
            u.ucsr0b().write(|w| w.bits(UCSRB_BASE));
            return;
        }
        u.udr0()
            .write(|w| w.bits(core::ptr::read_volatile(&(*r).tx[tail as usize & (TX_LEN - 1)])));
        core::ptr::write_volatile(&mut (*r).tx_tail, tail.wrapping_add(1) & (TX_LEN as u8 - 1));
    }
}

#[cfg_attr(feature = "atmega168", avr_device::interrupt(atmega168))]
#[cfg_attr(
    all(feature = "atmega328p", not(feature = "atmega168")),
    avr_device::interrupt(atmega328p)
)]
fn USART_RX() {
    let r = rings();
    let b = dp().USART0.udr0().read().bits();
    // SAFETY: see `Shared`; this ISR is the only writer of rx_head.
    unsafe {
        let head = core::ptr::read_volatile(&(*r).rx_head);
        let next = head.wrapping_add(1) & (RX_LEN as u8 - 1);
        if next != core::ptr::read_volatile(&(*r).rx_tail) {
            core::ptr::write_volatile(&mut (*r).rx[head as usize & (RX_LEN - 1)], b);
            core::ptr::write_volatile(&mut (*r).rx_head, next);
        }
    }
}

// ---------------------------------------------------------------- TWI master

/// TWI master at 400 kHz implementing `embedded_hal::i2c::I2c`. Every wait has a timeout; a
/// timeout or bus error releases the bus (nine SCL pulses and a STOP on the bare pins) and
/// re-enables the TWI, so a stuck bus or an absent device never hangs the loop. Every timeout
/// (START, address, byte or STOP) is returned as `ErrorKind::Other`: the application sees it as a
/// failed read (`ST:` bits) and re-initialises the chips once they answer again.
pub struct Twi;

/// TWBR for 400 kHz at 16 MHz: (F_CPU / f_scl − 16) / 2.
const TWBR_400K: u8 = ((F_CPU / 400_000 - 16) / 2) as u8;
/// Busy-wait iterations before a TWI step is declared stuck (~1 ms, ~40 byte times).
const TIMEOUT_LOOPS: u16 = 2_500;

const TWINT: u8 = 1 << 7;
const TWEA: u8 = 1 << 6;
const TWSTA: u8 = 1 << 5;
const TWSTO: u8 = 1 << 4;
const TWEN: u8 = 1 << 2;

impl Twi {
    pub fn new() -> Self {
        let p = dp();
        // Internal pull-ups on SDA (PC4) and SCL (PC5), as the Arduino core does.
        p.PORTC.portc().modify(|r, w| unsafe { w.bits(r.bits() | 0x30) });
        p.TWI.twsr().write(|w| unsafe { w.bits(0) });
        p.TWI.twbr().write(|w| unsafe { w.bits(TWBR_400K) });
        p.TWI.twcr().write(|w| unsafe { w.bits(TWEN) });
        Twi
    }

    /// Starts a TWI step and waits for TWINT; returns the status (TWSR & 0xF8).
    fn step(&mut self, twcr: u8) -> Result<u8, ErrorKind> {
        let t = dp().TWI;
        t.twcr().write(|w| unsafe { w.bits(twcr | TWINT | TWEN) });
        let mut n = TIMEOUT_LOOPS;
        while t.twcr().read().bits() & TWINT == 0 {
            n -= 1;
            if n == 0 {
                self.recover();
                return Err(ErrorKind::Other);
            }
        }
        Ok(t.twsr().read().bits() & 0xF8)
    }

    /// Sends a STOP and waits for it; a STOP that never completes (SCL held low) is a timeout,
    /// like any other step: the bus is recovered and the transaction reports the error.
    fn stop(&mut self) -> Result<(), ErrorKind> {
        let t = dp().TWI;
        t.twcr().write(|w| unsafe { w.bits(TWINT | TWEN | TWSTO) });
        let mut n = TIMEOUT_LOOPS;
        while t.twcr().read().bits() & TWSTO != 0 {
            n -= 1;
            if n == 0 {
                self.recover();
                return Err(ErrorKind::Other);
            }
        }
        Ok(())
    }

    /// Bus recovery: TWI off, clock SCL nine times (a slave holding SDA low finishes its byte),
    /// then a STOP, then TWI on again.
    fn recover(&mut self) {
        let p = dp();
        p.TWI.twcr().write(|w| unsafe { w.bits(0) });
        let delay = || {
            for _ in 0..10u8 {
                avr_device::asm::nop();
            }
        };
        // Open-drain by DDR: output-low pulls the line, input releases it to the pull-up.
        p.PORTC.portc().modify(|r, w| unsafe { w.bits(r.bits() & !0x30) });
        for _ in 0..9 {
            p.PORTC.ddrc().modify(|r, w| unsafe { w.bits(r.bits() | 0x20) });
            delay();
            p.PORTC.ddrc().modify(|r, w| unsafe { w.bits(r.bits() & !0x20) });
            delay();
        }
        // STOP: SDA low while SCL high, then release SDA.
        p.PORTC.ddrc().modify(|r, w| unsafe { w.bits(r.bits() | 0x10) });
        delay();
        p.PORTC.ddrc().modify(|r, w| unsafe { w.bits(r.bits() & !0x30) });
        p.PORTC.portc().modify(|r, w| unsafe { w.bits(r.bits() | 0x30) });
        p.TWI.twcr().write(|w| unsafe { w.bits(TWEN) });
    }

    fn start(&mut self, addr: u8, read: bool) -> Result<(), ErrorKind> {
        match self.step(TWSTA)? {
            0x08 | 0x10 => {}
            0x38 => return Err(ErrorKind::ArbitrationLoss),
            _ => return Err(ErrorKind::Bus),
        }
        dp().TWI.twdr().write(|w| unsafe { w.bits((addr << 1) | read as u8) });
        match self.step(0)? {
            0x18 | 0x40 => Ok(()),
            0x20 | 0x48 => Err(ErrorKind::NoAcknowledge(NoAcknowledgeSource::Address)),
            0x38 => Err(ErrorKind::ArbitrationLoss),
            _ => Err(ErrorKind::Bus),
        }
    }

    /// Sends `data` (the bus is started for writing to the device already).
    fn send(&mut self, data: &[u8]) -> Result<(), ErrorKind> {
        for &b in data {
            dp().TWI.twdr().write(|w| unsafe { w.bits(b) });
            match self.step(0)? {
                0x28 => {}
                0x30 => return Err(ErrorKind::NoAcknowledge(NoAcknowledgeSource::Data)),
                0x38 => return Err(ErrorKind::ArbitrationLoss),
                _ => return Err(ErrorKind::Bus),
            }
        }
        Ok(())
    }

    /// Receives into `buf`, ACKing every byte but the last one when `last` (then NACK: end of
    /// the read).
    fn receive(&mut self, buf: &mut [u8], last: bool) -> Result<(), ErrorKind> {
        let len = buf.len();
        for (k, b) in buf.iter_mut().enumerate() {
            let nack = last && k + 1 == len;
            match self.step(if nack { 0 } else { TWEA })? {
                0x50 | 0x58 => *b = dp().TWI.twdr().read().bits(),
                0x38 => return Err(ErrorKind::ArbitrationLoss),
                _ => return Err(ErrorKind::Bus),
            }
        }
        Ok(())
    }

    /// Any sequence of operations: a (repeated) START whenever the direction changes, adjacent
    /// operations of the same kind merged (embedded-hal 1.0 semantics).
    fn run(&mut self, address: u8, ops: &mut [Operation<'_>]) -> Result<(), ErrorKind> {
        let n = ops.len();
        let mut prev_read: Option<bool> = None;
        for i in 0..n {
            let next_is_read = matches!(ops.get(i + 1), Some(Operation::Read(_)));
            match &mut ops[i] {
                Operation::Write(data) => {
                    if prev_read != Some(false) {
                        self.start(address, false)?;
                    }
                    self.send(data)?;
                    prev_read = Some(false);
                }
                Operation::Read(buf) => {
                    if prev_read != Some(true) {
                        self.start(address, true)?;
                    }
                    self.receive(buf, !next_is_read)?;
                    prev_read = Some(true);
                }
            }
        }
        Ok(())
    }

    /// The STOP (or nothing after a timeout: the bus was recovered already). A timeout anywhere,
    /// the STOP included, reaches the caller as `ErrorKind::Other`: the drivers have no timeout of
    /// their own and rely on this one (see `archytas_sensors`' bus contract).
    fn finish(&mut self, r: Result<(), ErrorKind>) -> Result<(), ErrorKind> {
        if r == Err(ErrorKind::Other) {
            return r;
        }
        let s = self.stop();
        r.and(s)
    }
}

impl ErrorType for Twi {
    type Error = ErrorKind;
}

impl I2c for Twi {
    fn transaction(&mut self, address: u8, operations: &mut [Operation<'_>]) -> Result<(), Self::Error> {
        let r = self.run(address, operations);
        self.finish(r)
    }

    // The two operations the firmware uses, without the generic operation loop.
    fn write(&mut self, address: u8, write: &[u8]) -> Result<(), Self::Error> {
        let r = self.start(address, false).and_then(|_| self.send(write));
        self.finish(r)
    }

    fn write_read(&mut self, address: u8, write: &[u8], read: &mut [u8]) -> Result<(), Self::Error> {
        let r = self
            .start(address, false)
            .and_then(|_| self.send(write))
            .and_then(|_| self.start(address, true))
            .and_then(|_| self.receive(read, true));
        self.finish(r)
    }
}

// ---------------------------------------------------------------- the filter

/// The attitude filter: the seed's DCM (`archytas_dcm::SeedDcm`) with the seed's gains, or the
/// tuned time constants with `--features tuned`.
#[cfg(not(feature = "tuned"))]
pub type Filter = archytas_dcm::SeedDcm<f32>;
/// The attitude filter with the tuned time constants.
#[cfg(feature = "tuned")]
pub type Filter = archytas_dcm::TunedGainsDcm<f32>;
