//! The rigid body and the trajectories against textbook results (seed ch. 2).

use archytas_math::{EulerAngles, Quaternion, UnitQuaternion, Vector3};
use archytas_sim::body::{body_acceleration, rk4_step, Loads, RigidBody, State};
use archytas_sim::trajectory::{kinematic_truth, FlightParams, Guidance, Segment, G};

fn body() -> RigidBody {
    // A lopsided body with products of inertia (kg·m²).
    RigidBody::new(2.0, [0.8, 1.3, 1.9, 0.05, -0.08, 0.03]).unwrap()
}

#[test]
fn corrected_moment_equations_match_the_tensor_form() {
    // The scalar equations of the seed notes (corrected 2.15-2.18) against I ω̇ + ω × I ω.
    let (ix, iy, iz, ixy, ixz, iyz) = (0.8, 1.3, 1.9, 0.05, -0.08, 0.03);
    let b = RigidBody::new(1.0, [ix, iy, iz, ixy, ixz, iyz]).unwrap();
    let (p, q, r) = (0.7, -1.1, 0.4);
    let (pd, qd, rd) = (0.3, 0.9, -0.6);
    let l = ix * pd - (iy - iz) * q * r + ixy * (p * r - qd) - ixz * (p * q + rd) + iyz * (r * r - q * q);
    let m = iy * qd + (ix - iz) * p * r + iyz * (p * q - rd) + ixz * (p * p - r * r) - ixy * (q * r + pd);
    let n = iz * rd - (ix - iy) * p * q - iyz * (p * r + qd) + ixz * (q * r - pd) + ixy * (q * q - p * p);
    let got = b.moments(Vector3::new(p, q, r), Vector3::new(pd, qd, rd));
    assert!(
        (got.x - l).abs() < 1e-12 && (got.y - m).abs() < 1e-12 && (got.z - n).abs() < 1e-12,
        "{got:?}"
    );
    // And the inverse.
    let wd = b.angular_acceleration(Vector3::new(p, q, r), got);
    assert!((wd - Vector3::new(pd, qd, rd)).norm() < 1e-12);
}

#[test]
fn corrected_force_terms() {
    // a = (U̇ − rV + qW, V̇ − pW + rU, Ẇ − qU + pV): the typo (−rU for −rV, −rW for −pW) fails.
    let (u, v, w, p, q, r) = (20.0, 1.5, -2.0, 0.3, 0.2, -0.5);
    let a = body_acceleration(Vector3::zeros(), Vector3::new(p, q, r), Vector3::new(u, v, w));
    assert!((a.x - (-r * v + q * w)).abs() < 1e-12);
    assert!((a.y - (-p * w + r * u)).abs() < 1e-12);
    assert!((a.z - (-q * u + p * v)).abs() < 1e-12);
    assert!((a.x - (-r * u + q * w)).abs() > 1.0, "typo form would pass");
}

#[test]
fn bad_bodies_are_refused() {
    assert!(RigidBody::new(-1.0, [1.0, 1.0, 1.0, 0.0, 0.0, 0.0]).is_err());
    assert!(RigidBody::new(1.0, [1.0, 1.0, -1.0, 0.0, 0.0, 0.0]).is_err());
    // Products of inertia too large: not positive definite.
    assert!(RigidBody::new(1.0, [1.0, 1.0, 1.0, 1.5, 0.0, 0.0]).is_err());
    assert!(RigidBody::new(f64::NAN, [1.0, 1.0, 1.0, 0.0, 0.0, 0.0]).is_err());
}

fn free(body: &RigidBody, w0: Vector3<f64>, secs: f64, dt: f64, mut each: impl FnMut(&State)) -> State {
    let mut s = State {
        pos: Vector3::zeros(),
        vel: Vector3::new(1.0, -2.0, 0.5),
        omega: w0,
        att: UnitQuaternion::identity(),
    };
    let steps = (secs / dt).round() as usize;
    for _ in 0..steps {
        s = rk4_step(body, &s, dt, |_| Loads::default());
        each(&s);
    }
    s
}

#[test]
fn torque_free_body_conserves_energy_and_angular_momentum_for_10_min() {
    // 10 simulated minutes at 1 kHz. Tolerance: relative drift of energy and of the earth-frame
    // angular momentum below 1e-9 (RK4 at ω dt ≈ 1.5e-3 has a local error of order (ω dt)⁵).
    let b = body();
    let w0 = Vector3::new(0.9, -0.6, 1.2);
    let e0 = b.rotational_energy(w0);
    let h0 = b.inertia * w0;
    let mut worst = (0.0f64, 0.0f64);
    let s = free(&b, w0, 600.0, 1e-3, |s| {
        let e = b.rotational_energy(s.omega);
        let h = s.att.rotate(b.inertia * s.omega);
        worst.0 = worst.0.max((e / e0 - 1.0).abs());
        worst.1 = worst.1.max((h - h0).norm() / h0.norm());
    });
    assert!(
        worst.0 < 1e-9 && worst.1 < 1e-9,
        "energy {:.2e}, momentum {:.2e}",
        worst.0,
        worst.1
    );
    // Free translation: position = v t in earth axes follows the body's rotation.
    assert!(s.vel.norm() - Vector3::new(1.0, -2.0, 0.5).norm() < 1e-9);
}

#[test]
fn intermediate_axis_is_unstable_and_the_others_are_not() {
    let b = RigidBody::new(1.0, [1.0, 2.0, 3.0, 0.0, 0.0, 0.0]).unwrap();
    let eps = 1e-4;
    for (axis, unstable) in [(0usize, false), (1, true), (2, false)] {
        let mut w0 = [eps, eps, eps];
        w0[axis] = 1.0;
        let mut min_along = f64::INFINITY;
        free(&b, Vector3::from(w0), 60.0, 1e-3, |s| {
            min_along = min_along.min(s.omega[axis])
        });
        if unstable {
            // The spin about y flips (Dzhanibekov effect).
            assert!(min_along < -0.9, "y spin did not flip: {min_along}");
        } else {
            assert!(min_along > 0.999, "axis {axis} spin not stable: {min_along}");
        }
    }
}

fn fly(seg: Segment, fp: FlightParams, secs: f64) -> (Guidance, State, archytas_sim::trajectory::Truth) {
    let g = Guidance {
        body: body(),
        params: fp,
    };
    let mut s = g.initial_state();
    let dt = 1e-3;
    let mut tr = None;
    for k in 0..(secs / dt) as usize {
        let (n, t) = g.step(&seg, &s, (k + 1) as f64 * dt, dt);
        s = n;
        tr = Some(t);
    }
    (g, s, tr.unwrap())
}

#[test]
fn steady_level_turn_load_factor_is_one_over_cos_bank() {
    for bank in [15.0f64, 30.0, 45.0, 60.0] {
        let fp = FlightParams::default();
        let (_, s, tr) = fly(
            Segment::Turn {
                duration: 60.0,
                bank_deg: bank,
            },
            fp,
            30.0,
        );
        let phi = bank.to_radians();
        // Load factor n = −f_z / g in body axes; side force zero (coordinated); level.
        let n = -tr.specific_force.z / G;
        assert!((n - 1.0 / phi.cos()).abs() < 1e-4, "bank {bank}: n = {n}");
        assert!(tr.specific_force.y.abs() < 1e-4 * G && tr.specific_force.x.abs() < 1e-4 * G);
        assert!(tr.vel.z.abs() < 1e-3, "climb rate {}", tr.vel.z);
        // Turn rate g tan φ / V.
        let psi_dot = s.att.rotate(s.omega).z;
        assert!((psi_dot - G * phi.tan() / fp.speed_mps).abs() < 1e-5);
        assert!((tr.att.euler_angles().roll - phi).abs() < 1e-4);
    }
}

#[test]
fn symmetric_pull_up_load_factor() {
    // At the bottom of a loop of radius R: n = 1 + V²/(g R). Sample once the rate loop has
    // settled (0.5 s; pitch is then 0.5·V/R rad and n = cos θ + V²/(gR)).
    let fp = FlightParams::default();
    let r = 80.0;
    let (_, s, tr) = fly(Segment::Loop { radius_m: r }, fp, 0.5);
    let theta = s.att.euler_angles().pitch;
    let n = -tr.specific_force.z / G;
    let want = theta.cos() + fp.speed_mps.powi(2) / (G * r);
    assert!((n - want).abs() < 2e-3, "n {n} want {want}");
    assert!((1.0 + fp.speed_mps.powi(2) / (G * r) - n).abs() < 0.02);
}

#[test]
fn loop_passes_through_vertical() {
    // The quaternion attitude goes through θ = 90° and comes back level, with positive lift.
    let fp = FlightParams::default();
    let seg = Segment::Loop { radius_m: 60.0 };
    let g = Guidance {
        body: body(),
        params: fp,
    };
    let mut s = g.initial_state();
    let dt = 1e-3;
    let (mut max_pitch, mut min_n) = (0.0f64, f64::INFINITY);
    for k in 0..(seg.duration(&fp) / dt) as usize {
        let (n, t) = g.step(&seg, &s, (k + 1) as f64 * dt, dt);
        s = n;
        max_pitch = max_pitch.max(s.att.euler_angles().pitch);
        min_n = min_n.min(-t.specific_force.z / G);
        assert!(s.att.quaternion().is_finite());
    }
    assert!(max_pitch.to_degrees() > 89.9, "{max_pitch}");
    // Over the top n = V²/(gR) − 1 > 0 here.
    let top = fp.speed_mps.powi(2) / (G * 60.0) - 1.0;
    assert!((min_n - top).abs() < 0.05, "{min_n} vs {top}");
    // Back near level and the height regained within the lag of the rate loop.
    let e = s.att.euler_angles();
    assert!(
        e.pitch.abs().to_degrees() < 5.0 && s.pos.z.abs() < 5.0,
        "{e:?} {:?}",
        s.pos
    );
}

#[test]
fn body_rates_of_a_prescribed_euler_trajectory_match_finite_differences() {
    // archytas-math's eq. 2.19-2.22 (used by the kinematic mode) against ω from central
    // differences of the attitude: ω = 2 vec(q(t)* ⊗ q̇(t)).
    let seg = Segment::Handheld {
        duration: 20.0,
        amplitude_deg: 35.0,
        frequency_hz: 0.6,
        translation_m: 0.2,
    };
    let q0 = EulerAngles::new(0.2, -0.1, 1.0).to_quaternion();
    let p0 = Vector3::zeros();
    let h = 1e-5;
    let mut worst = 0.0f64;
    let mut peak = 0.0f64;
    for k in 1..400 {
        let t = k as f64 * 0.05;
        let a = kinematic_truth(&seg, t - h, q0, p0).att.quaternion();
        let b = kinematic_truth(&seg, t + h, q0, p0).att.quaternion();
        let c = kinematic_truth(&seg, t, q0, p0);
        let qd = (b - a).scale(1.0 / (2.0 * h));
        let w: Quaternion<f64> = (c.att.quaternion().conjugate() * qd).scale(2.0);
        let fd = Vector3::new(w.x, w.y, w.z);
        worst = worst.max((fd - c.omega).norm());
        peak = peak.max(c.omega.norm());
        // Velocity as the derivative of position, too.
        let pa = kinematic_truth(&seg, t - h, q0, p0).pos;
        let pb = kinematic_truth(&seg, t + h, q0, p0).pos;
        assert!(((pb - pa) * (1.0 / (2.0 * h)) - c.vel).norm() < 1e-6);
    }
    assert!(peak > 1.0, "motion too tame: {peak}");
    assert!(worst < 1e-6, "worst |ω − ω_fd| = {worst:.2e} rad/s");
}
