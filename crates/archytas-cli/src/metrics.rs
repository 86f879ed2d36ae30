//! The official BROAD error metrics.
//!
//! For every row with `moving == 1` and ground truth, the error quaternion is
//! `q_err = q_est ⊗ q_gt*` (both normalised; the error expressed in the reference frame, whose
//! z axis is vertical). Then, in degrees:
//! - total: `2 acos(clip(|w|, 0, 1))`, the whole rotation angle of `q_err`;
//! - heading: `2 atan(|z / w|)`, the part about the vertical;
//! - inclination: `2 acos(clip(√(w² + z²), 0, 1))`, the part about a horizontal axis.
//!
//! Each is reduced to an RMSE over the scored rows. No heading offset is removed. An estimate
//! that is not finite counts as a 180° error.

use crate::log::Log;

/// RMSEs of one estimate against one log's ground truth, degrees.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Metrics {
    /// Total rotation error RMSE.
    pub total_deg: f64,
    /// Heading (about the vertical) error RMSE.
    pub heading_deg: f64,
    /// Inclination (about horizontal axes) error RMSE.
    pub inclination_deg: f64,
    /// How many rows were scored.
    pub scored_rows: usize,
}

/// The three error angles (total, heading, inclination; radians) of `q_err = est ⊗ truth*`,
/// both `[w, x, y, z]`.
pub fn error_angles(est: [f64; 4], truth: [f64; 4]) -> (f64, f64, f64) {
    let n = |q: [f64; 4]| {
        let s = q.iter().map(|c| c * c).sum::<f64>().sqrt();
        q.map(|c| c / s)
    };
    let (a, b) = (n(est), n(truth));
    if !a.iter().all(|c| c.is_finite()) {
        return (std::f64::consts::PI, std::f64::consts::PI, std::f64::consts::PI);
    }
    // a ⊗ conj(b): only w and z are needed.
    let w = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
    let z = -a[0] * b[3] - a[1] * b[2] + a[2] * b[1] + a[3] * b[0];
    let total = 2.0 * w.abs().clamp(0.0, 1.0).acos();
    let heading = 2.0 * z.abs().atan2(w.abs());
    let inclination = 2.0 * (w * w + z * z).sqrt().clamp(0.0, 1.0).acos();
    (total, heading, inclination)
}

/// The BROAD metrics of `estimates` (one `[w, x, y, z]` per log row, sensor → the log's
/// reference frame) against `log`'s ground truth.
pub fn evaluate(log: &Log, estimates: &[[f64; 4]]) -> Metrics {
    let (mut st, mut sh, mut si, mut n) = (0.0, 0.0, 0.0, 0usize);
    for (row, est) in log.rows.iter().zip(estimates) {
        let (true, Some(truth)) = (row.moving, row.truth) else {
            continue;
        };
        let (t, h, i) = error_angles(*est, truth);
        st += t * t;
        sh += h * h;
        si += i * i;
        n += 1;
    }
    let rmse = |s: f64| {
        if n == 0 {
            f64::NAN
        } else {
            (s / n as f64).sqrt().to_degrees()
        }
    };
    Metrics {
        total_deg: rmse(st),
        heading_deg: rmse(sh),
        inclination_deg: rmse(si),
        scored_rows: n,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::log::{Meta, Row};
    use archytas_math::{UnitQuaternion, Vector3};

    fn q(axis: [f64; 3], deg: f64) -> [f64; 4] {
        UnitQuaternion::from_axis_angle(Vector3::from(axis), deg.to_radians())
            .unwrap()
            .to_array()
    }

    #[test]
    fn known_offsets_by_hand() {
        let truth = q([0.3, -0.2, 0.9], 47.0);
        // A pure 10° heading offset (about the reference z) applied on the left: q_err = offset.
        let mul = |a: [f64; 4], b: [f64; 4]| {
            let a = archytas_math::Quaternion::new(a[0], a[1], a[2], a[3]);
            let b = archytas_math::Quaternion::new(b[0], b[1], b[2], b[3]);
            (a * b).to_array()
        };
        let (t, h, i) = error_angles(mul(q([0.0, 0.0, 1.0], 10.0), truth), truth);
        assert!((t.to_degrees() - 10.0).abs() < 1e-9 && (h.to_degrees() - 10.0).abs() < 1e-9 && i.abs() < 1e-6);
        // A pure 5° tilt about the reference x.
        let (t, h, i) = error_angles(mul(q([1.0, 0.0, 0.0], 5.0), truth), truth);
        assert!((t.to_degrees() - 5.0).abs() < 1e-9 && h.abs() < 1e-9 && (i.to_degrees() - 5.0).abs() < 1e-9);
        // Sign of the quaternion does not matter.
        let neg = truth.map(|c| -c);
        assert!(error_angles(neg, truth).0 < 1e-7);
        // NaN estimate: 180°.
        assert_eq!(error_angles([f64::NAN; 4], truth).0, std::f64::consts::PI);
    }

    #[test]
    fn rmse_over_moving_rows_with_truth_only() {
        let truth = q([0.0, 1.0, 0.0], 20.0);
        let row = |moving, truth| Row {
            t: 0.0,
            gyr: [0.0; 3],
            acc: [0.0; 3],
            mag: [0.0; 3],
            truth,
            moving,
        };
        let log = Log {
            path: "x.csv".into(),
            name: "x".into(),
            meta: Meta::default(),
            rows: vec![
                row(true, Some(truth)),
                row(true, Some(truth)),
                row(false, Some(truth)),
                row(true, None),
            ],
        };
        // Errors of 3° and 4° about z on the two scored rows: RMSE = √((9 + 16)/2) = 3.5355°.
        let mul = |a: [f64; 4], b: [f64; 4]| {
            let a = archytas_math::Quaternion::new(a[0], a[1], a[2], a[3]);
            let b = archytas_math::Quaternion::new(b[0], b[1], b[2], b[3]);
            (a * b).to_array()
        };
        let est = vec![
            mul(q([0.0, 0.0, 1.0], 3.0), truth),
            mul(q([0.0, 0.0, 1.0], -4.0), truth),
            q([1.0, 0.0, 0.0], 90.0),
            q([1.0, 0.0, 0.0], 90.0),
        ];
        let m = evaluate(&log, &est);
        assert_eq!(m.scored_rows, 2);
        assert!((m.total_deg - 12.5_f64.sqrt()).abs() < 1e-9, "{m:?}");
        assert!((m.heading_deg - 12.5_f64.sqrt()).abs() < 1e-9);
        assert!(m.inclination_deg < 1e-5);
    }
}
