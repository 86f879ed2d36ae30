//! Measurement binary: the cycles of one `archytas-quat` update on the AVR core.
//!
//! Runs ten updates of `QuatAhrs::<f32>` (default parameters, 50 Hz), alternately without and
//! with a magnetometer sample, between GPIOR0 markers 8/9 and 10/11, then idles. The filter does
//! not fit the ATmega168/328P, so `ci.sh` builds this for the ATmega2560:
//! `RUSTC_BOOTSTRAP=1 RUSTFLAGS="-C target-cpu=atmega2560" cargo build --release --bin quat_probe
//! --features quat-probe,avr-device/atmega2560 --target-dir target/atmega2560-quat`.
#![no_std]
#![no_main]

archytas_math::link_avr_libc!();

use archytas_math::{Estimator, Vector3};
use core::hint::black_box;

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    loop {
        core::hint::spin_loop();
    }
}

/// GPIOR0 (data address 0x3E): one `out`.
fn mark(id: u8) {
    // SAFETY: GPIOR0 is a general-purpose I/O register with no side effects.
    unsafe { core::ptr::write_volatile(0x3E as *mut u8, id) };
}

/// The C runtime (avr-libc's crt) calls `main`.
#[no_mangle]
pub extern "C" fn main() -> ! {
    let mut q = archytas_quat::QuatAhrs::<f32>::new(Default::default(), 0.02);
    let g = Vector3::new(0.01f32, -0.02, 0.3);
    let a = Vector3::new(0.1f32, -0.2, -9.7);
    let m = Vector3::new(0.2f32, 0.01, 0.4);
    for i in 0..10u8 {
        let mag = (i % 2 == 1).then_some(m);
        let (start, end) = if mag.is_some() { (10, 11) } else { (8, 9) };
        mark(start);
        let f = q.update(black_box(g), black_box(a), black_box(mag), black_box(0.02));
        black_box(f);
        mark(end);
    }
    black_box(q.euler());
    mark(12);
    loop {
        core::hint::spin_loop();
    }
}
