//! The Archytas AHRS firmware for the Arduino Duemilanove (ATmega168) and Uno (ATmega328P) with a
//! Pololu MinIMU-9 v2 on the TWI pins (SDA A4, SCL A5), printing the seed's `!ANG:` lines at
//! 115 200 baud. All application logic is in `archytas-firmware-app`; this file is the register
//! glue: TWI master, interrupt-driven USART, Timer1 clock, EEPROM, GPIOR0 cycle markers.
//!
//! Build (from this directory): `RUSTC_BOOTSTRAP=1 cargo build --release --features atmega328p`,
//! or see `ci.sh` for both MCUs.
#![no_std]
#![no_main]
#![feature(abi_avr_interrupt)]

archytas_math::link_avr_libc!();

mod hw;

use archytas_firmware_app::{App, Board};

/// The application, initialised from flash by the start-up code (`.data`): no construction code.
static mut APP: App<hw::Filter> = App::new(hw::Filter::new());

#[cfg(not(any(feature = "atmega168", feature = "atmega328p")))]
compile_error!("select the MCU: --features atmega168 or --features atmega328p");

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    loop {
        core::hint::spin_loop();
    }
}

#[avr_device::entry]
fn main() -> ! {
    let mut board = Board {
        i2c: hw::Twi::new(),
        clock: hw::Timer1Clock::new(),
        serial: hw::Usart::new(),
        storage: hw::Eeprom,
        probe: hw::Gpior0,
    };
    // SAFETY: the USART ring is initialised; interrupts may run from now on.
    unsafe { avr_device::interrupt::enable() };
    // SAFETY: the only reference to APP, taken once here; interrupts do not touch it.
    let app = unsafe { &mut *core::ptr::addr_of_mut!(APP) };
    app.boot(&mut board);
    loop {
        app.poll(&mut board);
    }
}
