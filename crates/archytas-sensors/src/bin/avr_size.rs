//! (Feature `avr-size`, internal.) A minimal AVR program that links the MinIMU-9 board driver (detection,
//! seed settings, one SI sample per loop) over a stand-in I2C bus, so `avr-size.sh` can report the flash and
//! RAM the drivers cost on an ATmega. On any other target it is an empty program.

#![cfg_attr(target_arch = "avr", no_std, no_main)]
#![deny(unsafe_op_in_unsafe_fn)]

#[cfg(target_arch = "avr")]
mod avr {
    use archytas_sensors::{MinImu9, Mounting};
    use core::hint::black_box;
    use embedded_hal::i2c::{ErrorKind, ErrorType, I2c, Operation};

    archytas_math::link_avr_libc!();

    #[panic_handler]
    fn panic(_: &core::panic::PanicInfo) -> ! {
        loop {}
    }

    /// Answers every read with opaque bytes (so nothing is constant-folded) and accepts every write.
    struct Bus;

    impl ErrorType for Bus {
        type Error = ErrorKind;
    }

    impl I2c for Bus {
        fn transaction(&mut self, address: u8, ops: &mut [Operation<'_>]) -> Result<(), ErrorKind> {
            for op in ops {
                match op {
                    Operation::Write(bytes) => {
                        black_box((address, bytes));
                    }
                    Operation::Read(buf) => {
                        for b in buf.iter_mut() {
                            *b = black_box(address);
                        }
                    }
                }
            }
            if black_box(false) {
                return Err(ErrorKind::Other);
            }
            Ok(())
        }
    }

    struct Delay;

    impl embedded_hal::delay::DelayNs for Delay {
        fn delay_ns(&mut self, ns: u32) {
            black_box(ns);
        }
    }

    // The C runtime calls `main`: the one `no_mangle` (which `deny(unsafe_code)` would reject) of this program.
    #[no_mangle]
    pub extern "C" fn main() -> ! {
        let mut imu = MinImu9::new(Bus, black_box(Mounting::Underside));
        let _ = black_box(imu.init(&mut Delay));
        loop {
            let _ = black_box(imu.read());
        }
    }
}

#[cfg(not(target_arch = "avr"))]
fn main() {}
