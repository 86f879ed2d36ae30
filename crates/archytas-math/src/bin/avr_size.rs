//! (Feature `avr-size`, internal.) A minimal AVR program that links every math function the filters use on the firmware's path
//! (f32), so `avr-size.sh` can report the flash and RAM the math core costs on an ATmega.
//! On any other target it is an empty program.

#![cfg_attr(target_arch = "avr", no_std, no_main)]

#[cfg(target_arch = "avr")]
mod avr {
    use archytas_math::{tilt_compensated_heading, wrap_pi, EulerAngles, Matrix3, UnitQuaternion, Vector3};
    use core::ptr::{read_volatile, write_volatile};

    archytas_math::link_avr_libc!();

    #[panic_handler]
    fn panic(_: &core::panic::PanicInfo) -> ! {
        loop {}
    }

    static mut INPUT: [f32; 9] = [0.0; 9];
    static mut OUTPUT: [f32; 6] = [0.0; 6];

    #[no_mangle]
    pub extern "C" fn main() -> ! {
        let mut q = UnitQuaternion::<f32>::identity();
        let mut r = Matrix3::<f32>::identity();
        loop {
            // SAFETY: single-threaded; volatile so the work is not optimised away.
            let v = unsafe { read_volatile(&raw const INPUT) };
            let g = Vector3::new(v[0], v[1], v[2]);
            let m = Vector3::new(v[6], v[7], v[8]);
            q = q.integrate_seed(g, 0.02);
            r = r.integrate_seed(g, 0.02).renormalize_seed();
            let e: EulerAngles<f32> = q.euler_angles();
            let d = r.euler_angles();
            let h = tilt_compensated_heading(m, d.roll, d.pitch).unwrap_or(0.0);
            let out = [
                e.roll,
                e.pitch,
                wrap_pi(e.yaw),
                h,
                d.yaw,
                UnitQuaternion::from_rotation_matrix(&r).map_or(0.0, |u| u.quaternion().w),
            ];
            // SAFETY: as above.
            unsafe { write_volatile(&raw mut OUTPUT, out) };
        }
    }
}

#[cfg(not(target_arch = "avr"))]
fn main() {}
