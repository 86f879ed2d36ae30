//! Accelerometer calibration from still orientations: the 12-parameter linear model
//! `raw = C·a + b` (a = the true specific force, `C` scale + misalignment, `b` offset), solved by
//! least squares over the faces seen, and applied as `a = M·(raw − b)` with `M = C⁻¹`.
//!
//! Each still orientation is classified by the axis that reads the most gravity (within 30°):
//! face `2k` means axis `k` pointed up (reads +g, specific force), `2k + 1` that it pointed down.
//! Face means are weighted equally, whatever the number of samples per face.

use crate::{CalibError, CalibrationSource, SensorCalibration};
use archytas_math::{Matrix3, Real, Vector3};
use nalgebra::{Matrix3x4, Matrix4, Vector4};

/// Six-face accumulator: per-face sums of still readings (allocation-free).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SixFace {
    sum: [[f64; 3]; 6],
    n: [u32; 6],
    unclassified: u32,
}

/// Result of [`SixFace::fit`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AccelFit {
    /// `b` (input units) and `M = C⁻¹` (m/s² per input unit).
    pub calibration: SensorCalibration<f64>,
    /// RMS over the faces of the model misfit `|raw − (C·a + b)|`, input units.
    pub residual_rms: f64,
    /// Per face: `|M(raw̄ − b)| − g`, m/s² (NaN-free: 0 for faces not seen).
    pub gravity_error: [f64; 6],
    /// Bitmask of the faces seen.
    pub faces: u8,
}

impl SixFace {
    /// Empty.
    pub const fn new() -> Self {
        Self {
            sum: [[0.0; 3]; 6],
            n: [0; 6],
            unclassified: 0,
        }
    }
    /// The face of a reading: the dominant axis with its sign, if within 30° of it.
    pub fn face_of<T: Real>(raw: Vector3<T>) -> Option<usize> {
        let r = raw.cast::<f64>();
        let n = r.norm();
        if !(n > 0.0) || !n.is_finite() {
            return None;
        }
        let k = (0..3).max_by(|&a, &b| r[a].abs().total_cmp(&r[b].abs()))?;
        if r[k].abs() < libm::cos(30f64.to_radians()) * n {
            return None;
        }
        Some(2 * k + usize::from(r[k] < 0.0))
    }
    /// Adds a still reading (a sample or a still-window mean). Returns its face, or `None` if it
    /// is not within 30° of an axis (or not finite): counted as unclassified.
    pub fn push<T: Real>(&mut self, raw: Vector3<T>) -> Option<usize> {
        let f = Self::face_of(raw);
        match f {
            Some(f) => {
                let r = raw.cast::<f64>();
                for i in 0..3 {
                    self.sum[f][i] += r[i];
                }
                self.n[f] = self.n[f].saturating_add(1);
            }
            None => self.unclassified = self.unclassified.saturating_add(1),
        }
        f
    }
    /// Bitmask of the faces seen.
    pub fn faces(&self) -> u8 {
        (0..6).filter(|&f| self.n[f] > 0).fold(0, |m, f| m | (1 << f))
    }
    /// Readings that fitted no face.
    pub fn unclassified(&self) -> u32 {
        self.unclassified
    }
    /// The fit; `gravity` in m/s² (e.g. 9.80665 or the local value). Needs at least four faces
    /// not all around one axis; six give residuals with 6 degrees of freedom.
    pub fn fit(&self, gravity: f64) -> Result<AccelFit, CalibError> {
        let faces = self.faces();
        let seen = faces.count_ones();
        if seen < 4 {
            return Err(CalibError::MissingOrientations { seen: faces });
        }
        let mut hh = Matrix4::<f64>::zeros();
        let mut rh = Matrix3x4::<f64>::zeros();
        let mut means = [[0.0; 3]; 6];
        for (f, mean) in means.iter_mut().enumerate() {
            if self.n[f] == 0 {
                continue;
            }
            let m = self.sum[f].map(|s| s / self.n[f] as f64);
            *mean = m;
            let h = face_vector(f, gravity);
            hh += h * h.transpose();
            rh += nalgebra::Vector3::from(m) * h.transpose();
        }
        if !(hh.iter().all(|x| x.is_finite()) && rh.iter().all(|x| x.is_finite())) {
            return Err(CalibError::NonFinite);
        }
        let x = rh
            * hh.try_inverse()
                .ok_or(CalibError::MissingOrientations { seen: faces })?;
        let c = x.fixed_view::<3, 3>(0, 0).into_owned();
        let b = x.column(3).into_owned();
        let m = c.try_inverse().ok_or(CalibError::Degenerate)?;
        let mut sq = 0.0;
        let mut gravity_error = [0.0; 6];
        for (f, mean) in means.iter().enumerate() {
            if self.n[f] == 0 {
                continue;
            }
            let r = nalgebra::Vector3::from(*mean);
            sq += (r - x * face_vector(f, gravity)).norm_squared();
            gravity_error[f] = (m * (r - b)).norm() - gravity;
        }
        let residual_rms = libm::sqrt(sq / seen as f64);
        let cal = SensorCalibration {
            offset: Vector3::new(b[0], b[1], b[2]),
            matrix: Matrix3::from_rows_array([
                [m[(0, 0)], m[(0, 1)], m[(0, 2)]],
                [m[(1, 0)], m[(1, 1)], m[(1, 2)]],
                [m[(2, 0)], m[(2, 1)], m[(2, 2)]],
            ]),
            source: CalibrationSource::SixFace,
        };
        if !(cal.is_finite() && residual_rms.is_finite() && gravity_error.iter().all(|g| g.is_finite())) {
            return Err(CalibError::NonFinite);
        }
        Ok(AccelFit {
            calibration: cal,
            residual_rms,
            gravity_error,
            faces,
        })
    }
}

/// `[a; 1]` for a face: +g on the axis that points up (specific force).
fn face_vector(f: usize, g: f64) -> Vector4<f64> {
    let mut h = Vector4::new(0.0, 0.0, 0.0, 1.0);
    h[f / 2] = if f % 2 == 0 { g } else { -g };
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    const G: f64 = 9.80665;

    fn sensor() -> (nalgebra::Matrix3<f64>, nalgebra::Vector3<f64>) {
        // 256 counts per g ± 3 %, misalignment ~1 %, offsets of a few counts.
        let c = nalgebra::Matrix3::new(26.9, 0.2, -0.3, 0.25, 25.3, 0.1, -0.15, 0.3, 26.4);
        (c, nalgebra::Vector3::new(4.0, -7.0, 12.0))
    }

    #[test]
    fn six_faces_recover_the_model() {
        let (c, b) = sensor();
        let mut s = SixFace::new();
        for f in 0..6 {
            let a = face_vector(f, G).fixed_rows::<3>(0).into_owned();
            for k in 0..50 {
                let noise = if k % 2 == 0 { 0.5 } else { -0.5 };
                let raw = c * a + b + nalgebra::Vector3::new(noise, -noise, noise);
                assert_eq!(s.push(Vector3::new(raw[0], raw[1], raw[2])), Some(f));
            }
        }
        assert_eq!(s.faces(), 0b11_1111);
        let fit = s.fit(G).unwrap();
        assert!((fit.calibration.offset - Vector3::new(4.0, -7.0, 12.0)).norm() < 1e-9);
        let m = c.try_inverse().unwrap();
        for i in 0..3 {
            for j in 0..3 {
                assert!((fit.calibration.matrix.m[i][j] - m[(i, j)]).abs() < 1e-12);
            }
        }
        assert!(fit.residual_rms < 1e-9 && fit.gravity_error.iter().all(|e| e.abs() < 1e-9));
        // A reading of face 0 corrects to +g on x.
        let raw = c * nalgebra::Vector3::new(G, 0.0, 0.0) + b;
        let a = fit.calibration.apply(Vector3::new(raw[0], raw[1], raw[2]));
        assert!((a - Vector3::new(G, 0.0, 0.0)).norm() < 1e-9);
    }

    #[test]
    fn a_nonlinear_face_shows_in_the_residuals() {
        let (c, b) = sensor();
        let mut s = SixFace::new();
        for f in 0..6 {
            let a = face_vector(f, G).fixed_rows::<3>(0).into_owned();
            let extra = if f == 5 {
                nalgebra::Vector3::new(0.0, 0.0, 6.0)
            } else {
                nalgebra::Vector3::zeros()
            };
            let raw = c * a + b + extra;
            s.push(Vector3::new(raw[0], raw[1], raw[2]));
        }
        let fit = s.fit(G).unwrap();
        // 6 counts on one face: the LS spreads it, residual > 1 count, that face's gravity error largest.
        assert!(fit.residual_rms > 1.0, "{}", fit.residual_rms);
        let worst = (0..6).max_by(|&a, &b| fit.gravity_error[a].abs().total_cmp(&fit.gravity_error[b].abs()));
        assert!(matches!(worst, Some(4) | Some(5)));
    }

    #[test]
    fn missing_faces_and_tilted_readings() {
        let mut s = SixFace::new();
        s.push(Vector3::new(0.0, 0.0, 256.0));
        s.push(Vector3::new(0.0, 0.0, -256.0));
        s.push(Vector3::new(256.0, 0.0, 0.0));
        assert_eq!(s.fit(G), Err(CalibError::MissingOrientations { seen: 0b11_0001 }));
        assert_eq!(s.push(Vector3::new(181.0, 0.0, 181.0)), None);
        assert_eq!(s.push(Vector3::new(f64::NAN, 0.0, 1.0)), None);
        assert_eq!(s.unclassified(), 2);
        // Four faces: x±, z±, but y unseen: the y column is undetermined.
        s.push(Vector3::new(-256.0, 0.0, 0.0));
        assert!(s.fit(G).is_err());
    }
}
