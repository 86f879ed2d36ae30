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
    #[cfg(feature = "quat-probe")]
    quat_probe(&mut board.probe);
    let mut app = App::new(hw::filter());
    app.boot(&mut board);
    loop {
        app.poll(&mut board);
    }
}

/// One `archytas-quat` update at a time between markers (see the `quat-probe` feature).
#[cfg(feature = "quat-probe")]
#[inline(never)]
fn quat_probe(p: &mut hw::Gpior0) {
    use archytas_firmware_app::Probe;
    use archytas_math::{Estimator, Vector3};
    use core::hint::black_box;
    let mut q = archytas_quat::QuatAhrs::<f32>::new(Default::default(), 0.02);
    let g = Vector3::new(0.01f32, -0.02, 0.3);
    let a = Vector3::new(0.1f32, -0.2, -9.7);
    let m = Vector3::new(0.2f32, 0.01, 0.4);
    for i in 0..10u8 {
        let mag = (i % 2 == 1).then_some(m);
        let (start, end) = if mag.is_some() { (10, 11) } else { (8, 9) };
        p.mark(start);
        let f = q.update(black_box(g), black_box(a), black_box(mag), black_box(0.02));
        black_box(f);
        p.mark(end);
    }
    let e = q.euler();
    black_box(e);
}
