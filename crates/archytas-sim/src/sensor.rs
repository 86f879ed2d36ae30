//! The error model of one three-axis sensor, after Table 1 of the seed (§4): every term per
//! axis, every term switchable ([`Terms`]).
//!
//! Pipeline for a true input `u` (sensor axes, SI: rad/s, m/s² or µT):
//! 1. band limit: first-order low-pass at `bandwidth_hz`, run at the dynamics rate;
//! 2. misalignment / non-orthogonality: `T u`, `T = I + off-diagonal angles`;
//! 3. scale factor: `(1 + s_i + s_T,i (T − T_ref))` per axis;
//! 4. bias: constant (fixed + turn-on draw), first-order Gauss–Markov bias instability (σ,
//!    correlation time τ_c), rate random walk, temperature shift `b_T,i (T − T_ref)`, and for the
//!    gyro the g and g² sensitivity `g₁ f_i + g₂ f_i²` (f the specific force on that axis);
//! 5. white noise of density N (unit/√Hz): σ = N √f_s at output rate f_s (Allan σ(τ) = N/√τ);
//! 6. saturation at ±range, then quantisation to the LSB.

use crate::rng::Rng;
use archytas_math::{Matrix3, Vector3};

bitflags::bitflags! {
    /// Which error terms are on (all by default). Names as in scenario files' `disable` lists.
    #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
    pub struct Terms: u16 {
        /// Constant bias (fixed and turn-on draw).
        const BIAS = 1 << 0;
        /// Gauss–Markov bias instability.
        const BIAS_INSTABILITY = 1 << 1;
        /// Rate random walk.
        const RANDOM_WALK = 1 << 2;
        /// White noise.
        const WHITE_NOISE = 1 << 3;
        /// Scale factor error.
        const SCALE = 1 << 4;
        /// Misalignment / non-orthogonality.
        const MISALIGNMENT = 1 << 5;
        /// g and g² sensitivity (gyro).
        const G_SENSITIVITY = 1 << 6;
        /// Range saturation.
        const SATURATION = 1 << 7;
        /// Quantisation to the LSB.
        const QUANTISATION = 1 << 8;
        /// Band limit (low-pass).
        const BANDWIDTH = 1 << 9;
        /// Temperature dependence of bias and scale.
        const TEMPERATURE = 1 << 10;
    }
}

impl Terms {
    /// The term called `name` (snake case, e.g. `white_noise`).
    pub fn from_term_name(name: &str) -> Option<Self> {
        Some(match name {
            "bias" => Self::BIAS,
            "bias_instability" => Self::BIAS_INSTABILITY,
            "random_walk" => Self::RANDOM_WALK,
            "white_noise" => Self::WHITE_NOISE,
            "scale" => Self::SCALE,
            "misalignment" => Self::MISALIGNMENT,
            "g_sensitivity" => Self::G_SENSITIVITY,
            "saturation" => Self::SATURATION,
            "quantisation" => Self::QUANTISATION,
            "bandwidth" => Self::BANDWIDTH,
            "temperature" => Self::TEMPERATURE,
            _ => return None,
        })
    }
}

/// The error parameters of one three-axis sensor, in its SI unit `u` (rad/s, m/s² or µT).
/// Zero disables a term as well as clearing its [`Terms`] bit.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ErrorTerms {
    /// Fixed constant bias per axis, u.
    pub bias: [f64; 3],
    /// Turn-on (run-to-run) bias σ, drawn per axis and run, u.
    pub bias_sigma: f64,
    /// Gauss–Markov bias instability σ (Table 1 "short-term bias stability"), u.
    pub bias_instability: f64,
    /// Its correlation time τ_c, s (Table 1: 300 s).
    pub correlation_time_s: f64,
    /// Rate random walk K, u/√s.
    pub random_walk: f64,
    /// White-noise density N, u/√Hz (Table 1 gives N² as the PSD).
    pub noise_density: f64,
    /// Fixed scale-factor error per axis (fraction: 150 ppm = 1.5e-4).
    pub scale: [f64; 3],
    /// Scale-factor error σ, drawn per axis and run.
    pub scale_sigma: f64,
    /// Fixed misalignment / non-orthogonality, rad: `[xy, xz, yx, yz, zx, zy]`, the off-diagonal
    /// entries of `T` (`T[0][1] = xy`, …).
    pub misalignment: [f64; 6],
    /// Misalignment σ per entry, drawn per run, rad.
    pub misalignment_sigma: f64,
    /// g sensitivity, u per m/s² of specific force on the same axis (gyro).
    pub g_sensitivity: f64,
    /// g² sensitivity, u per (m/s²)² (gyro).
    pub g2_sensitivity: f64,
    /// Full-scale range ±, u (0: unlimited).
    pub range: f64,
    /// Quantisation step (LSB), u (0: none).
    pub lsb: f64,
    /// Bandwidth of the first-order low-pass, Hz (0: none).
    pub bandwidth_hz: f64,
    /// Bias temperature coefficient per axis, u/°C.
    pub bias_temp: [f64; 3],
    /// Scale-factor temperature coefficient per axis, 1/°C.
    pub scale_temp: [f64; 3],
    /// Reference temperature of the coefficients, °C (Table 1: 25 °C).
    pub temp_ref_c: f64,
}

/// One sensor's model with its state (turn-on draws, bias processes, filter) and RNG stream.
#[derive(Clone, Debug)]
pub struct SensorModel {
    p: ErrorTerms,
    on: Terms,
    bias: [f64; 3],
    scale: [f64; 3],
    mis: Matrix3<f64>,
    gm: [f64; 3],
    rw: [f64; 3],
    lpf: Option<[f64; 3]>,
    rng: Rng,
}

impl SensorModel {
    /// A sensor with parameters `p`, terms `on`, drawing from `rng` (its own stream).
    pub fn new(p: ErrorTerms, on: Terms, mut rng: Rng) -> Self {
        let draw = |rng: &mut Rng, s: f64| rng.normal() * s;
        let bias = core::array::from_fn(|i| p.bias[i] + draw(&mut rng, p.bias_sigma));
        let scale = core::array::from_fn(|i| p.scale[i] + draw(&mut rng, p.scale_sigma));
        let m: [f64; 6] = core::array::from_fn(|i| p.misalignment[i] + draw(&mut rng, p.misalignment_sigma));
        let gm = core::array::from_fn(|_| draw(&mut rng, p.bias_instability));
        Self {
            p,
            on,
            bias,
            scale,
            mis: Matrix3::from_rows_array([[1.0, m[0], m[1]], [m[2], 1.0, m[3]], [m[4], m[5], 1.0]]),
            gm,
            rw: [0.0; 3],
            lpf: None,
            rng,
        }
    }

    /// The parameters.
    pub fn params(&self) -> &ErrorTerms {
        &self.p
    }
    /// This run's constant bias per axis (fixed + turn-on draw), u.
    pub fn constant_bias(&self) -> [f64; 3] {
        self.bias
    }
    /// This run's scale error per axis.
    pub fn scale_error(&self) -> [f64; 3] {
        self.scale
    }
    /// This run's misalignment matrix `T`.
    pub fn misalignment(&self) -> Matrix3<f64> {
        self.mis
    }

    /// Feeds the true input `u` through the band limit (call at every dynamics step of `dt` s).
    #[inline]
    pub fn filter(&mut self, u: Vector3<f64>, dt: f64) {
        let u = u.to_array();
        let bw = self.p.bandwidth_hz;
        match &mut self.lpf {
            Some(y) if self.on.contains(Terms::BANDWIDTH) && bw > 0.0 => {
                let a = 1.0 - libm::exp(-core::f64::consts::TAU * bw * dt);
                for i in 0..3 {
                    y[i] += a * (u[i] - y[i]);
                }
            }
            y => *y = Some(u),
        }
    }

    /// One output sample: the band-limited input with every enabled error, given the specific
    /// force `f` (m/s², sensor axes; for the g sensitivity), the temperature (°C) and the
    /// output period `dt` (s).
    pub fn sample(&mut self, f: Vector3<f64>, temp_c: f64, dt: f64) -> Vector3<f64> {
        let p = self.p;
        let on = self.on;
        let u = Vector3::from(self.lpf.unwrap_or([0.0; 3]));
        let u = if on.contains(Terms::MISALIGNMENT) {
            self.mis * u
        } else {
            u
        };
        let dtemp = if on.contains(Terms::TEMPERATURE) {
            temp_c - p.temp_ref_c
        } else {
            0.0
        };
        // Bias processes advance first so the first sample already carries its GM draw.
        if on.contains(Terms::BIAS_INSTABILITY) && p.bias_instability > 0.0 && p.correlation_time_s > 0.0 {
            let phi = libm::exp(-dt / p.correlation_time_s);
            let s = p.bias_instability * libm::sqrt(1.0 - phi * phi);
            for g in &mut self.gm {
                *g = phi * *g + s * self.rng.normal();
            }
        }
        if on.contains(Terms::RANDOM_WALK) && p.random_walk > 0.0 {
            let s = p.random_walk * libm::sqrt(dt);
            for r in &mut self.rw {
                *r += s * self.rng.normal();
            }
        }
        let sigma_w = p.noise_density * libm::sqrt(1.0 / dt);
        let f = f.to_array();
        let mut out = [0.0; 3];
        for (i, o) in out.iter_mut().enumerate() {
            let mut k = 1.0;
            if on.contains(Terms::SCALE) {
                k += self.scale[i];
            }
            k += p.scale_temp[i] * dtemp;
            let mut y = u[i] * k;
            if on.contains(Terms::BIAS) {
                y += self.bias[i];
            }
            if on.contains(Terms::BIAS_INSTABILITY) {
                y += self.gm[i];
            }
            if on.contains(Terms::RANDOM_WALK) {
                y += self.rw[i];
            }
            y += p.bias_temp[i] * dtemp;
            if on.contains(Terms::G_SENSITIVITY) {
                y += p.g_sensitivity * f[i] + p.g2_sensitivity * f[i] * f[i];
            }
            if on.contains(Terms::WHITE_NOISE) && sigma_w > 0.0 {
                y += sigma_w * self.rng.normal();
            }
            if on.contains(Terms::SATURATION) && p.range > 0.0 {
                y = y.clamp(-p.range, p.range);
            }
            if on.contains(Terms::QUANTISATION) && p.lsb > 0.0 {
                y = libm::round(y / p.lsb) * p.lsb;
            }
            *o = y;
        }
        Vector3::from(out)
    }
}

/// The Allan variance of a first-order Gauss–Markov process of σ and correlation time `tc` at
/// averaging time `tau` (all s): `2σ² (tc/τ) [1 − (tc/2τ)(3 − 4e^{−τ/tc} + e^{−2τ/tc})]`; its
/// square root peaks at ≈ 0.62 σ near τ ≈ 1.9 tc.
pub fn gauss_markov_avar(sigma: f64, tc: f64, tau: f64) -> f64 {
    let x = tau / tc;
    2.0 * sigma * sigma / x * (1.0 - (3.0 - 4.0 * libm::exp(-x) + libm::exp(-2.0 * x)) / (2.0 * x))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(p: ErrorTerms, on: Terms, u: Vector3<f64>, n: usize) -> Vector3<f64> {
        let mut s = SensorModel::new(p, on, Rng::new(3, 3));
        let mut y = Vector3::zeros();
        for _ in 0..n {
            s.filter(u, 0.01);
            y = s.sample(Vector3::new(0.0, 0.0, -9.80665), 25.0, 0.01);
        }
        y
    }

    #[test]
    fn each_deterministic_term_by_hand() {
        let u = Vector3::new(1.0, -2.0, 0.5);
        let all = Terms::all();
        // No parameters: the input comes out unchanged.
        assert_eq!(run(ErrorTerms::default(), all, u, 3), u);
        let p = ErrorTerms {
            bias: [0.1, 0.0, 0.0],
            scale: [0.0, 0.01, 0.0],
            ..Default::default()
        };
        let y = run(p, all, u, 3);
        assert!((y.x - 1.1).abs() < 1e-12 && (y.y + 2.02).abs() < 1e-12 && y.z == 0.5);
        assert_eq!(run(p, all - Terms::BIAS - Terms::SCALE, u, 3), u);
        // Saturation then quantisation.
        let p = ErrorTerms {
            range: 1.5,
            lsb: 0.3,
            ..Default::default()
        };
        let y = run(p, all, u, 3);
        assert!(
            (y.x - 0.9).abs() < 1e-12 && (y.y + 1.5).abs() < 1e-12 && (y.z - 0.6).abs() < 1e-12,
            "{y:?}"
        );
        // g and g² sensitivity on z (f_z = −g).
        let p = ErrorTerms {
            g_sensitivity: 0.01,
            g2_sensitivity: 0.001,
            ..Default::default()
        };
        let y = run(p, all, Vector3::zeros(), 1);
        let g = 9.80665;
        assert!((y.z - (-0.01 * g + 0.001 * g * g)).abs() < 1e-12);
        // Misalignment: T[0][1] = 0.01 couples y into x.
        let p = ErrorTerms {
            misalignment: [0.01, 0.0, 0.0, 0.0, 0.0, 0.0],
            ..Default::default()
        };
        assert!((run(p, all, u, 1).x - (1.0 - 0.02)).abs() < 1e-12);
    }

    #[test]
    fn low_pass_has_its_time_constant() {
        // 1 Hz first-order filter at 100 Hz: after 1/(2π) s the step response is 1 − 1/e.
        let p = ErrorTerms {
            bandwidth_hz: 1.0,
            ..Default::default()
        };
        let mut s = SensorModel::new(p, Terms::all(), Rng::new(1, 1));
        s.filter(Vector3::zeros(), 0.001);
        let steps = (1000.0 / core::f64::consts::TAU).round() as usize;
        for _ in 0..steps {
            s.filter(Vector3::x_axis(), 0.001);
        }
        let y = s.sample(Vector3::zeros(), 25.0, 0.01).x;
        let t = steps as f64 * 0.001;
        assert!((y - (1.0 - libm::exp(-core::f64::consts::TAU * t))).abs() < 1e-9, "{y}");
    }

    #[test]
    fn gauss_markov_avar_limits() {
        // τ ≪ tc: like a random walk of K = σ √(2/tc): σ²(τ) ≈ K² τ / 3.
        let (s, tc) = (2.0, 100.0);
        let tau = 0.01;
        let k2 = s * s * 2.0 / tc;
        assert!((gauss_markov_avar(s, tc, tau) / (k2 * tau / 3.0) - 1.0).abs() < 1e-3);
        // τ ≫ tc: like white noise of N² = 2σ² tc: σ² ≈ N²/τ.
        let tau = 1e6;
        assert!((gauss_markov_avar(s, tc, tau) / (2.0 * s * s * tc / tau) - 1.0).abs() < 1e-3);
    }
}
