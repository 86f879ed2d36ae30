//! The 6-DOF rigid body of the seed's chapter 2 over a flat, non-rotating earth (NED), its
//! equations of motion and a fixed-step RK4 integrator.
//!
//! State: position in NED (m), velocity in body axes `(U, V, W)` (m/s), body rates `(p, q, r)`
//! (rad/s) and the attitude quaternion body → NED. Equations:
//! - forces, eq. 2.12 with the corrected acceleration terms (the seed's 2.5/2.8 print −ru for
//!   −rV and −rw for −pW): `m(U̇ − rV + qW) = X`, `m(V̇ − pW + rU) = Y`, `m(Ẇ − qU + pV) = Z`,
//!   i.e. `m(v̇ + ω × v) = F`;
//! - moments with the full inertia tensor, eq. 2.15–2.18 in their corrected form,
//!   `M = I ω̇ + ω × I ω` with `I = [[Ix, −Ixy, −Ixz], [−Ixy, Iy, −Iyz], [−Ixz, −Iyz, Iz]]`,
//!   which expands to `L = Ix ṗ − (Iy − Iz) q r + Ixy (p r − q̇) − Ixz (p q + ṙ) + Iyz (r² − q²)`
//!   and likewise for M and N (seed notes §2);
//! - attitude `q̇ = ½ q ⊗ (0, ω)` (eq. 3.26 without the normalisation term: the quaternion is
//!   renormalised after each step instead), so loops pass through θ = ±90°;
//! - position `ṗ = R(q) v`.

use archytas_math::{Matrix3, Quaternion, UnitQuaternion, Vector3};

/// Mass and inertia of a rigid body.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidBody {
    /// Mass, kg.
    pub mass: f64,
    /// Inertia tensor about the CG in body axes, kg·m² (symmetric, positive definite).
    pub inertia: Matrix3<f64>,
    inertia_inv: Matrix3<f64>,
}

/// Why a body was refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BodyError {
    /// Mass not finite and positive.
    Mass,
    /// Inertia tensor not finite, symmetric and positive definite.
    Inertia,
}

impl RigidBody {
    /// A body from its mass (kg) and the products of inertia of the seed's notation (kg·m²):
    /// `[Ix, Iy, Iz, Ixy, Ixz, Iyz]`, tensor `[[Ix, −Ixy, −Ixz], [−Ixy, Iy, −Iyz], [−Ixz, −Iyz, Iz]]`.
    pub fn new(mass: f64, i: [f64; 6]) -> Result<Self, BodyError> {
        let [ix, iy, iz, ixy, ixz, iyz] = i;
        Self::from_tensor(
            mass,
            Matrix3::from_rows_array([[ix, -ixy, -ixz], [-ixy, iy, -iyz], [-ixz, -iyz, iz]]),
        )
    }

    /// A body from its mass (kg) and inertia tensor (kg·m²).
    pub fn from_tensor(mass: f64, inertia: Matrix3<f64>) -> Result<Self, BodyError> {
        if !(mass.is_finite() && mass > 0.0) {
            return Err(BodyError::Mass);
        }
        let m = inertia.m;
        let symmetric = (0..3).all(|i| (0..3).all(|j| m[i][j] == m[j][i]));
        // Sylvester's criterion: leading principal minors positive.
        let d1 = m[0][0];
        let d2 = m[0][0] * m[1][1] - m[0][1] * m[1][0];
        let d3 = inertia.determinant();
        if !(inertia.is_finite() && symmetric && d1 > 0.0 && d2 > 0.0 && d3 > 0.0) {
            return Err(BodyError::Inertia);
        }
        Ok(Self {
            mass,
            inertia,
            inertia_inv: inverse(&inertia, d3),
        })
    }

    /// The moments (N·m, body axes) that give angular acceleration `wdot` at rates `w`:
    /// `I ω̇ + ω × I ω` (eq. 2.15–2.18, corrected).
    pub fn moments(&self, w: Vector3<f64>, wdot: Vector3<f64>) -> Vector3<f64> {
        self.inertia * wdot + w.cross(self.inertia * w)
    }

    /// The angular acceleration (rad/s²) under moments `m` at rates `w`: `I⁻¹ (M − ω × I ω)`.
    pub fn angular_acceleration(&self, w: Vector3<f64>, m: Vector3<f64>) -> Vector3<f64> {
        self.inertia_inv * (m - w.cross(self.inertia * w))
    }

    /// Rotational kinetic energy `½ ωᵀ I ω`, J.
    pub fn rotational_energy(&self, w: Vector3<f64>) -> f64 {
        0.5 * w.dot(self.inertia * w)
    }
}

fn inverse(a: &Matrix3<f64>, det: f64) -> Matrix3<f64> {
    let m = a.m;
    let c = |r0: usize, c0: usize, r1: usize, c1: usize| m[r0][c0] * m[r1][c1] - m[r0][c1] * m[r1][c0];
    Matrix3::from_rows_array([
        [c(1, 1, 2, 2), -c(0, 1, 2, 2), c(0, 1, 1, 2)],
        [-c(1, 0, 2, 2), c(0, 0, 2, 2), -c(0, 0, 1, 2)],
        [c(1, 0, 2, 1), -c(0, 0, 2, 1), c(0, 0, 1, 1)],
    ])
    .scale(1.0 / det)
}

/// The rigid body's state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct State {
    /// Position, NED, m.
    pub pos: Vector3<f64>,
    /// Velocity in body axes `(U, V, W)`, m/s.
    pub vel: Vector3<f64>,
    /// Body rates `(p, q, r)`, rad/s.
    pub omega: Vector3<f64>,
    /// Attitude body → NED.
    pub att: UnitQuaternion<f64>,
}

impl State {
    /// Velocity in NED, m/s.
    pub fn vel_ned(&self) -> Vector3<f64> {
        self.att.rotate(self.vel)
    }
}

/// Forces and moments on the body, both in body axes: total force (gravity included), N, and
/// moment about the CG, N·m.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Loads {
    /// Total force, body axes, N.
    pub force: Vector3<f64>,
    /// Moment, body axes, N·m.
    pub moment: Vector3<f64>,
}

/// The body-axis acceleration of eq. 2.12, `a = v̇ + ω × v`:
/// `(U̇ − rV + qW, V̇ − pW + rU, Ẇ − qU + pV)`.
#[inline]
pub fn body_acceleration(vdot: Vector3<f64>, w: Vector3<f64>, v: Vector3<f64>) -> Vector3<f64> {
    vdot + w.cross(v)
}

#[derive(Clone, Copy)]
struct Deriv {
    pos: Vector3<f64>,
    vel: Vector3<f64>,
    omega: Vector3<f64>,
    q: Quaternion<f64>,
}

fn deriv(body: &RigidBody, s: &State, q: Quaternion<f64>, loads: &Loads) -> Deriv {
    let omega_q = Quaternion::new(0.0, s.omega.x, s.omega.y, s.omega.z);
    let r = s.att.to_rotation_matrix();
    Deriv {
        pos: r * s.vel,
        // eq. 2.12: v̇ = F/m − ω × v.
        vel: loads.force * (1.0 / body.mass) - s.omega.cross(s.vel),
        omega: body.angular_acceleration(s.omega, loads.moment),
        q: (q * omega_q).scale(0.5),
    }
}

fn advance(s: &State, q: Quaternion<f64>, d: &Deriv, h: f64) -> (State, Quaternion<f64>) {
    let qn = q + d.q.scale(h);
    let att = UnitQuaternion::try_new(qn).unwrap_or(s.att);
    (
        State {
            pos: s.pos + d.pos * h,
            vel: s.vel + d.vel * h,
            omega: s.omega + d.omega * h,
            att,
        },
        qn,
    )
}

/// One classical RK4 step of `dt` seconds; `loads(state)` gives the forces and moments at an
/// intermediate state (held within the step is fine: pass a closure that ignores it).
/// The quaternion is renormalised at the end of the step.
pub fn rk4_step(body: &RigidBody, s: &State, dt: f64, mut loads: impl FnMut(&State) -> Loads) -> State {
    let q0 = s.att.quaternion();
    let k1 = deriv(body, s, q0, &loads(s));
    let (s2, q2) = advance(s, q0, &k1, 0.5 * dt);
    let k2 = deriv(body, &s2, q2, &loads(&s2));
    let (s3, q3) = advance(s, q0, &k2, 0.5 * dt);
    let k3 = deriv(body, &s3, q3, &loads(&s3));
    let (s4, q4) = advance(s, q0, &k3, dt);
    let k4 = deriv(body, &s4, q4, &loads(&s4));
    let c = dt / 6.0;
    let comb = |a: Vector3<f64>, b: Vector3<f64>, cc: Vector3<f64>, d: Vector3<f64>| (a + (b + cc) * 2.0 + d) * c;
    let q = q0 + (k1.q + (k2.q + k3.q).scale(2.0) + k4.q).scale(c);
    State {
        pos: s.pos + comb(k1.pos, k2.pos, k3.pos, k4.pos),
        vel: s.vel + comb(k1.vel, k2.vel, k3.vel, k4.vel),
        omega: s.omega + comb(k1.omega, k2.omega, k3.omega, k4.omega),
        att: UnitQuaternion::try_new(q).unwrap_or(s.att),
    }
}
