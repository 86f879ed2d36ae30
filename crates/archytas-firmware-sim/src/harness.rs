//! A small simavr harness over `simavr-ffi`: loads the firmware ELF, connects the UART (capture and
//! input), the TWI bus (a simulated MinIMU-9 from `archytas-sensors`), the EEPROM, a write hook on
//! GPIOR0 (cycle markers) and tracks the stack pointer after every instruction (peak stack).

use archytas_sensors::sim::{simavr as twi, MinImu9Sim};
use simavr_ffi as ffi;
use std::ffi::{c_void, CString};
use std::path::PathBuf;

/// 16 MHz, as the Arduino.
pub const F_CPU: u64 = 16_000_000;
/// GPIOR0 in data space.
const GPIOR0: u16 = 0x3E;

const fn ioctl(a: u8, b: u8, c: u8, d: u8) -> u32 {
    ((a as u32) << 24) | ((b as u32) << 16) | ((c as u32) << 8) | d as u32
}

/// The MCUs the firmware is built for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mcu {
    /// Arduino Duemilanove.
    Atmega168,
    /// Arduino Uno.
    Atmega328p,
    /// Arduino Mega: only for the `quat_probe` measurement binary (too large for the others).
    Atmega2560,
}

impl Mcu {
    /// The simavr / avr-gcc name.
    pub fn name(self) -> &'static str {
        match self {
            Mcu::Atmega168 => "atmega168",
            Mcu::Atmega328p => "atmega328p",
            Mcu::Atmega2560 => "atmega2560",
        }
    }
    /// The last RAM address.
    pub fn ramend(self) -> u16 {
        match self {
            Mcu::Atmega168 => 0x04FF,
            Mcu::Atmega328p => 0x08FF,
            Mcu::Atmega2560 => 0x21FF,
        }
    }
    /// The ELF `crates/archytas-firmware/ci.sh` builds.
    pub fn elf(self) -> PathBuf {
        let base = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../archytas-firmware/target");
        match self {
            Mcu::Atmega2560 => base.join("atmega2560-quat/avr-none/release/quat_probe.elf"),
            _ => base.join(self.name()).join("avr-none/release/archytas-firmware.elf"),
        }
    }
    /// The ELF, or a failure telling how to build it.
    pub fn require_elf(self) -> PathBuf {
        let p = self.elf();
        assert!(
            p.exists(),
            "firmware ELF missing: {}\nBuild it first: `bash crates/archytas-firmware/ci.sh` (or, in \
             crates/archytas-firmware, `RUSTC_BOOTSTRAP=1 RUSTFLAGS=\"-C target-cpu={}\" cargo build --release \
             --features {} --target-dir target/{}`)",
            p.display(),
            self.name(),
            self.name(),
            self.name()
        );
        p
    }
}

/// State shared with the C callbacks.
#[allow(dead_code)]
pub struct Shared {
    /// Bytes the firmware sent.
    pub uart_out: Vec<u8>,
    /// Bytes waiting for the firmware's UART input.
    pub uart_in: std::collections::VecDeque<u8>,
    xon: bool,
    /// (marker id, cycle) for each GPIOR0 write.
    pub marks: Vec<(u8, u64)>,
    /// The simulated MinIMU-9.
    pub board: MinImu9Sim,
    /// While true the whole bus is dead (no device answers).
    pub bus_dead: bool,
    /// While true the bus is stuck (a line held low): TWCR's TWINT never rises, so every TWI wait
    /// of the firmware runs into its timeout.
    pub bus_stuck: bool,
    twi_in: *mut ffi::avr_irq_t,
    avr: *mut ffi::avr_t,
    /// TWI packets seen.
    pub twi_packets: u64,
}

/// A firmware ELF running under simavr.
pub struct Sim {
    /// The MCU simulated.
    pub mcu: Mcu,
    avr: *mut ffi::avr_t,
    uart_in_irq: *mut ffi::avr_irq_t,
    /// State shared with the callbacks.
    pub s: Box<Shared>,
    /// Lowest stack pointer seen.
    pub min_sp: u16,
    last_sp: u16,
    /// Program counter (byte address) when the lowest SP was seen.
    pub min_sp_pc: u32,
    /// Cycles spent per PC inside the filter step (marker 3 → 4), when enabled.
    pub profile: Option<std::collections::HashMap<u32, u64>>,
    /// The stack bytes at the peak (with `profile`).
    pub peak_stack_dump: Vec<u8>,
    _fw: Box<ffi::elf_firmware_t>,
}

unsafe extern "C" fn on_uart_out(_: *mut ffi::avr_irq_t, value: u32, p: *mut c_void) {
    let s = unsafe { &mut *(p as *mut Shared) };
    s.uart_out.push(value as u8);
}
unsafe extern "C" fn on_xon(_: *mut ffi::avr_irq_t, _: u32, p: *mut c_void) {
    unsafe { (*(p as *mut Shared)).xon = true };
}
unsafe extern "C" fn on_xoff(_: *mut ffi::avr_irq_t, _: u32, p: *mut c_void) {
    unsafe { (*(p as *mut Shared)).xon = false };
}
unsafe extern "C" fn on_twi(_: *mut ffi::avr_irq_t, value: u32, p: *mut c_void) {
    let s = unsafe { &mut *(p as *mut Shared) };
    s.twi_packets += 1;
    let [_, msg, addr, data] = value.to_le_bytes();
    if s.bus_dead {
        return;
    }
    let reply = match twi::respond(&mut s.board, msg, addr, data) {
        Some(twi::TwiResponse::Ack) => u32::from_le_bytes([0, ffi::TWI_COND_ACK as u8, addr, 1]),
        Some(twi::TwiResponse::Data(b)) => u32::from_le_bytes([0, ffi::TWI_COND_READ as u8, addr, b]),
        None => return,
    };
    unsafe { ffi::avr_raise_irq(s.twi_in, reply) };
}
unsafe extern "C" fn on_gpior0(avr: *mut ffi::avr_t, addr: ffi::avr_io_addr_t, v: u8, p: *mut c_void) {
    let s = unsafe { &mut *(p as *mut Shared) };
    unsafe {
        *(*avr).data.add(addr as usize) = v;
        s.marks.push((v, (*avr).cycle));
    }
}

impl Sim {
    /// Loads the ELF for `mcu` with `eeprom` (None: erased) and the simulated board.
    pub fn new(mcu: Mcu, board: MinImu9Sim, eeprom: Option<&[u8]>) -> Sim {
        let elf = mcu.require_elf();
        unsafe {
            let name = CString::new(mcu.name()).unwrap();
            let avr = ffi::avr_make_mcu_by_name(name.as_ptr());
            assert!(!avr.is_null(), "simavr knows no {}", mcu.name());
            assert_eq!(ffi::avr_init(avr), 0);
            (*avr).frequency = F_CPU as u32;
            let mut fw: Box<ffi::elf_firmware_t> = Box::new(std::mem::zeroed());
            fw.frequency = F_CPU as u32;
            for (d, c) in fw.mmcu.iter_mut().zip(mcu.name().bytes()) {
                *d = c as _;
            }
            let path = CString::new(elf.to_str().unwrap()).unwrap();
            let prog = CString::new("archytas-firmware").unwrap();
            ffi::sim_setup_firmware(path.as_ptr(), 0, &mut *fw, prog.as_ptr());
            ffi::avr_load_firmware(avr, &mut *fw);

            let twi_in = ffi::avr_io_getirq(avr, ioctl(b't', b'w', b'i', 0), ffi::TWI_IRQ_INPUT as i32);
            let twi_out = ffi::avr_io_getirq(avr, ioctl(b't', b'w', b'i', 0), ffi::TWI_IRQ_OUTPUT as i32);
            assert!(!twi_in.is_null() && !twi_out.is_null());
            let mut s = Box::new(Shared {
                uart_out: Vec::new(),
                uart_in: Default::default(),
                xon: false,
                marks: Vec::new(),
                board,
                bus_dead: false,
                bus_stuck: false,
                twi_in,
                avr,
                twi_packets: 0,
            });
            let sp = &mut *s as *mut Shared as *mut c_void;
            ffi::avr_irq_register_notify(twi_out, Some(on_twi), sp);

            let mut flags: u32 = 0;
            ffi::avr_ioctl(
                avr,
                ioctl(b'u', b'a', b'g', b'0'),
                &mut flags as *mut u32 as *mut c_void,
            );
            flags &= !ffi::AVR_UART_FLAG_STDIO;
            ffi::avr_ioctl(
                avr,
                ioctl(b'u', b'a', b's', b'0'),
                &mut flags as *mut u32 as *mut c_void,
            );
            let uart = |i: u32| ffi::avr_io_getirq(avr, ioctl(b'u', b'a', b'r', b'0'), i as i32);
            ffi::avr_irq_register_notify(uart(ffi::UART_IRQ_OUTPUT), Some(on_uart_out), sp);
            ffi::avr_irq_register_notify(uart(ffi::UART_IRQ_OUT_XON), Some(on_xon), sp);
            ffi::avr_irq_register_notify(uart(ffi::UART_IRQ_OUT_XOFF), Some(on_xoff), sp);
            let uart_in_irq = uart(ffi::UART_IRQ_INPUT);

            ffi::avr_register_io_write(avr, GPIOR0, Some(on_gpior0), sp);

            if let Some(ee) = eeprom {
                let mut buf = ee.to_vec();
                let mut desc = ffi::avr_eeprom_desc_t {
                    ee: buf.as_mut_ptr(),
                    offset: 0,
                    size: buf.len() as u32,
                };
                let r = ffi::avr_ioctl(avr, ioctl(b'e', b'e', b's', b'p'), &mut desc as *mut _ as *mut c_void);
                assert_eq!(r, 0, "EEPROM preload failed");
            }
            Sim {
                mcu,
                avr,
                uart_in_irq,
                s,
                min_sp: u16::MAX,
                last_sp: 0,
                min_sp_pc: 0,
                profile: std::env::var_os("ARCHYTAS_FW_PROFILE").map(|_| Default::default()),
                peak_stack_dump: Vec::new(),
                _fw: fw,
            }
        }
    }

    /// Cycles run so far.
    pub fn cycle(&self) -> u64 {
        unsafe { (*self.avr).cycle }
    }

    /// Reads `n` EEPROM bytes.
    pub fn eeprom(&mut self, n: usize) -> Vec<u8> {
        let mut buf = vec![0u8; n];
        let mut desc = ffi::avr_eeprom_desc_t {
            ee: buf.as_mut_ptr(),
            offset: 0,
            size: n as u32,
        };
        let r = unsafe {
            ffi::avr_ioctl(
                self.avr,
                ioctl(b'e', b'e', b'g', b'p'),
                &mut desc as *mut _ as *mut c_void,
            )
        };
        assert_eq!(r, 0);
        buf
    }

    /// Queues bytes for the firmware's serial input.
    pub fn send(&mut self, bytes: &[u8]) {
        self.s.uart_in.extend(bytes.iter().copied());
    }

    /// Runs until the cycle counter reaches `until`, calling `each_ms(self, t_seconds)` every
    /// simulated millisecond (to move the board).
    pub fn run_until(&mut self, until: u64, mut each_ms: impl FnMut(&mut Shared, f64)) {
        let mut next_ms = (self.cycle() / 16_000 + 1) * 16_000;
        while self.cycle() < until {
            let pc_before = unsafe { (*self.avr).pc };
            let c_before = self.cycle();
            let state = unsafe { ffi::avr_run(self.avr) };
            if state == ffi::cpu_Crashed as i32 || state == ffi::cpu_Done as i32 || state == ffi::cpu_Sleeping as i32 {
                panic!("AVR stopped (state {state}) at cycle {}", self.cycle());
            }
            let data = unsafe { (*self.avr).data };
            if self.s.bus_stuck {
                // TWCR (data 0xBC on the ATmega168/328P): TWINT cleared after every instruction.
                unsafe { *data.add(0xBC) &= !0x80 };
            }
            let sp = unsafe { u16::from_le_bytes([*data.add(0x5D), *data.add(0x5E)]) };
            // A frame set-up writes SPH, then SREG, then SPL (interrupts off): in between, SP reads
            // new-high/old-low, up to 255 bytes off. Skip such readings (high byte changed, low
            // byte not) against the last accepted value.
            let glitch = (sp >> 8) != (self.last_sp >> 8) && (sp & 0xFF) == (self.last_sp & 0xFF);
            // Ignore the reset value before the runtime sets SP.
            if !glitch && sp > 0x100 {
                self.last_sp = sp;
                if sp < self.min_sp {
                    self.min_sp = sp;
                    self.min_sp_pc = unsafe { (*self.avr).pc };
                    if self.profile.is_some() {
                        let top = self.mcu.ramend() as usize;
                        self.peak_stack_dump = (sp as usize + 1..=top).map(|a| unsafe { *data.add(a) }).collect();
                    }
                }
            }
            if self.s.xon {
                if let Some(b) = self.s.uart_in.pop_front() {
                    unsafe { ffi::avr_raise_irq(self.uart_in_irq, b as u32) };
                }
            }
            let spent = self.cycle() - c_before;
            if let Some(p) = self.profile.as_mut() {
                let inside = self.s.marks.last().map(|m| m.0 == 3).unwrap_or(false);
                if inside {
                    *p.entry(pc_before).or_insert(0) += spent;
                }
            }
            if self.cycle() >= next_ms {
                next_ms += 16_000;
                let t = self.cycle() as f64 / F_CPU as f64;
                each_ms(&mut self.s, t);
            }
        }
    }

    /// Peak stack use: RAMEND − lowest SP.
    pub fn peak_stack(&self) -> u16 {
        self.mcu.ramend() - self.min_sp
    }

    /// Serial output so far.
    pub fn text(&self) -> String {
        String::from_utf8_lossy(&self.s.uart_out).into_owned()
    }
}
