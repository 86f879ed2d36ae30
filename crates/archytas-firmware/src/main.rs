#![no_std]
#![no_main]
#![feature(abi_avr_interrupt)]

archytas_math::link_avr_libc!();

#[cfg(feature = "atmega168")]
use avr_device::atmega168 as pac;
#[cfg(feature = "atmega328p")]
use avr_device::atmega328p as pac;

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    loop {}
}

#[avr_device::entry]
fn main() -> ! {
    let dp = pac::Peripherals::take().unwrap();
    let _ = dp;
    loop {}
}
