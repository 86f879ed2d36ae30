//! Stillness detection and start-up offsets taken only while still.
//!
//! The seed averages 32 start-up samples assuming the board is still (seed §5); here the samples
//! are grouped into windows, and a window counts only if the standard deviation of every gyro
//! and accelerometer axis over it is below thresholds in physical units.

use crate::seed::{DownAxis, Offsets, StartupOffsets};
use crate::CalibError;
use archytas_math::{Real, Vector3};

/// Thresholds of the stillness detector, physical units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StillnessConfig<T> {
    /// Samples per window (at least 2).
    pub window: u32,
    /// Largest per-axis gyro standard deviation over a still window, rad/s.
    pub gyro_std_max: T,
    /// Largest per-axis accelerometer standard deviation over a still window, m/s².
    pub accel_std_max: T,
    /// Largest norm of the mean gyro reading over a still window, rad/s: the bound on the gyro
    /// bias. A turn at constant rate has no variance; only this tells it from a bias.
    pub gyro_mean_max: T,
    /// Physical units per input unit of the gyro (1 for rad/s input; 0.07·π/180 for L3GD20
    /// counts at 2000 dps).
    pub gyro_scale: T,
    /// Physical units per input unit of the accelerometer (1 for m/s²; 9.81/256 for the seed).
    pub accel_scale: T,
}

impl<T: Real> StillnessConfig<T> {
    /// Defaults for SI input: windows of `window` samples, gyro σ < 0.01 rad/s (0.57 °/s), accel
    /// σ < 0.1 m/s² — well above the noise of MEMS parts (Table 1 noise PSD (0.1/60)² (°/s)²/Hz,
    /// consumer parts ~0.1–0.3 °/s at 50–100 Hz) and well below hand-held motion; mean gyro
    /// below 0.1 rad/s (5.7 °/s; raise it for parts with a larger zero-rate level, e.g. the
    /// L3GD20 at 2000 dps full scale).
    pub fn si(window: u32) -> Self {
        Self {
            window,
            gyro_std_max: T::lit(0.01),
            accel_std_max: T::lit(0.1),
            gyro_mean_max: T::lit(0.1),
            gyro_scale: T::ONE,
            accel_scale: T::ONE,
        }
    }
}

/// Per-axis running mean and sum of squared deviations (Welford).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Welford3<T> {
    mean: Vector3<T>,
    m2: Vector3<T>,
}

impl<T: Real> Welford3<T> {
    fn push(&mut self, n: u32, v: Vector3<T>) {
        let d = v - self.mean;
        self.mean += d / T::lit(n as f64);
        self.m2 += d.component_mul(v - self.mean);
    }
    fn max_std(&self, n: u32) -> T {
        let var = self.m2.amax() / T::lit((n.max(2) - 1) as f64);
        var.max(T::ZERO).sqrt()
    }
}

/// The verdict on one completed window.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WindowStats<T> {
    /// Both standard deviations below their thresholds.
    pub still: bool,
    /// Largest per-axis gyro standard deviation, rad/s.
    pub gyro_std: T,
    /// Largest per-axis accelerometer standard deviation, m/s².
    pub accel_std: T,
    /// Mean gyro reading over the window, input units.
    pub gyro_mean: Vector3<T>,
    /// Mean accelerometer reading over the window, input units.
    pub accel_mean: Vector3<T>,
}

/// Windowed stillness detector: non-overlapping windows, no sample buffer (allocation-free).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StillnessDetector<T> {
    cfg: StillnessConfig<T>,
    n: u32,
    gyro: Welford3<T>,
    accel: Welford3<T>,
}

impl<T: Real> StillnessDetector<T> {
    /// A detector with these thresholds (a window below 2 samples is raised to 2).
    pub fn new(mut cfg: StillnessConfig<T>) -> Self {
        cfg.window = cfg.window.max(2);
        Self {
            cfg,
            n: 0,
            gyro: Welford3::default(),
            accel: Welford3::default(),
        }
    }
    /// The configuration.
    pub fn config(&self) -> &StillnessConfig<T> {
        &self.cfg
    }
    /// Samples in the current (incomplete) window.
    pub fn pending(&self) -> u32 {
        self.n
    }
    /// Starts a new window, dropping the current one.
    pub fn restart(&mut self) {
        self.n = 0;
        self.gyro = Welford3::default();
        self.accel = Welford3::default();
    }
    /// Adds a sample (input units). A non-finite sample makes the current window "not still" and
    /// restarts it (returned as a moving window). Returns the window's verdict when it completes.
    pub fn push(&mut self, gyro: Vector3<T>, accel: Vector3<T>) -> Option<WindowStats<T>> {
        if !(gyro.is_finite() && accel.is_finite()) {
            self.restart();
            return Some(WindowStats {
                still: false,
                gyro_std: T::MAX,
                accel_std: T::MAX,
                gyro_mean: Vector3::zeros(),
                accel_mean: Vector3::zeros(),
            });
        }
        self.n += 1;
        self.gyro.push(self.n, gyro);
        self.accel.push(self.n, accel);
        if self.n < self.cfg.window {
            return None;
        }
        let gyro_std = self.gyro.max_std(self.n) * self.cfg.gyro_scale.abs();
        let accel_std = self.accel.max_std(self.n) * self.cfg.accel_scale.abs();
        let gyro_mean = self.gyro.mean.norm() * self.cfg.gyro_scale.abs();
        let still = gyro_std.is_finite()
            && accel_std.is_finite()
            && gyro_std <= self.cfg.gyro_std_max
            && accel_std <= self.cfg.accel_std_max
            && gyro_mean <= self.cfg.gyro_mean_max;
        let stats = WindowStats {
            still,
            gyro_std,
            accel_std,
            gyro_mean: self.gyro.mean,
            accel_mean: self.accel.mean,
        };
        self.restart();
        Some(stats)
    }
}

/// Progress of [`StillStartup`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StartupStatus<T> {
    /// Still collecting.
    Collecting,
    /// Enough still samples: the offsets.
    Done(Offsets<T>),
    /// `max_samples` passed without enough still windows, or the offsets failed (e.g. not level).
    Failed(CalibError),
}

/// The seed's start-up offsets, taken only from windows the [`StillnessDetector`] calls still.
/// Allocation-free.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StillStartup<T> {
    detector: StillnessDetector<T>,
    window: StartupOffsets<T>,
    committed: StartupOffsets<T>,
    needed: u32,
    max_samples: u32,
    seen: u32,
    gravity: T,
    accel_sign: [i8; 3],
    down: DownAxis,
    status: StartupStatus<T>,
}

impl<T: Real> StillStartup<T> {
    /// Needs `needed` still samples (the seed: 32) within `max_samples`; `gravity` is 1 g in
    /// accelerometer input units, `accel_sign` the accelerometer part of `SENSOR_SIGN`.
    pub fn new(
        cfg: StillnessConfig<T>,
        needed: u32,
        max_samples: u32,
        gravity: T,
        accel_sign: [i8; 3],
        down: DownAxis,
    ) -> Self {
        Self {
            detector: StillnessDetector::new(cfg),
            window: StartupOffsets::new(),
            committed: StartupOffsets::new(),
            needed: needed.max(1),
            max_samples,
            seen: 0,
            gravity,
            accel_sign,
            down,
            status: StartupStatus::Collecting,
        }
    }
    /// The current status.
    pub fn status(&self) -> StartupStatus<T> {
        self.status
    }
    /// Feeds one sample pair (input units); returns the status after it.
    pub fn push(&mut self, gyro: Vector3<T>, accel: Vector3<T>) -> StartupStatus<T> {
        if !matches!(self.status, StartupStatus::Collecting) {
            return self.status;
        }
        self.seen = self.seen.saturating_add(1);
        self.window.push(gyro, accel);
        if let Some(w) = self.detector.push(gyro, accel) {
            if w.still {
                self.committed.merge(&self.window);
            }
            self.window = StartupOffsets::new();
            if self.committed.count() >= self.needed {
                self.status = match self.committed.offsets(self.gravity, self.accel_sign, self.down) {
                    Ok(o) => StartupStatus::Done(o),
                    Err(e) => StartupStatus::Failed(e),
                };
                return self.status;
            }
        }
        if self.seen >= self.max_samples {
            self.status = StartupStatus::Failed(CalibError::NeverStill);
        }
        self.status
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn noisy(i: u32, amp: f64) -> f64 {
        // Deterministic ±amp square-ish pattern with zero mean over pairs.
        if i % 2 == 0 {
            amp
        } else {
            -amp
        }
    }

    #[test]
    fn window_std_in_physical_units() {
        let mut d = StillnessDetector::new(StillnessConfig::<f64>::si(10));
        let mut out = None;
        for i in 0..10 {
            out = d.push(
                Vector3::new(0.02 + noisy(i, 0.001), 0.0, 0.0),
                Vector3::new(0.0, 0.0, 9.81 + noisy(i, 0.05)),
            );
        }
        let w = out.unwrap();
        // Sample std of ±a over 10 samples: a·√(10/9).
        assert!((w.gyro_std - 0.001 * (10.0f64 / 9.0).sqrt()).abs() < 1e-12);
        assert!((w.accel_std - 0.05 * (10.0f64 / 9.0).sqrt()).abs() < 1e-12);
        assert!(w.still);
        assert!((w.gyro_mean.x - 0.02).abs() < 1e-15);
        // Counts: the same threshold applies after scaling; 0.07 °/s per count, ±10 counts → 0.0129 rad/s > 0.01.
        let mut cfg = StillnessConfig::<f64>::si(10);
        cfg.gyro_scale = 0.07f64.to_radians();
        let mut d = StillnessDetector::new(cfg);
        let w = (0..10)
            .filter_map(|i| d.push(Vector3::new(noisy(i, 10.0), 0.0, 0.0), Vector3::zeros()))
            .last();
        assert!(!w.unwrap().still);
    }

    #[test]
    fn startup_waits_for_stillness_and_reports_never_still() {
        let cfg = StillnessConfig::<f64>::si(8);
        let mut s = StillStartup::new(cfg, 32, 1000, 9.81, [1, 1, 1], DownAxis::Auto);
        // 100 samples of motion (gyro swinging ±0.5 rad/s), then stillness with bias (0.01, −0.02, 0.005).
        for i in 0..100 {
            let st = s.push(
                Vector3::new(noisy(i, 0.5), 0.3, 0.0),
                Vector3::new(noisy(i, 2.0), 0.0, 9.81),
            );
            assert_eq!(st, StartupStatus::Collecting);
        }
        let mut last = StartupStatus::Collecting;
        for i in 0..100 {
            last = s.push(
                Vector3::new(0.01 + noisy(i, 0.001), -0.02, 0.005),
                Vector3::new(0.1, -0.2, 9.81 + 0.3 + noisy(i, 0.01)),
            );
            if !matches!(last, StartupStatus::Collecting) {
                break;
            }
        }
        let StartupStatus::Done(o) = last else {
            panic!("{last:?}")
        };
        assert_eq!(o.samples, 32);
        assert!(
            (o.gyro - Vector3::new(0.01, -0.02, 0.005)).norm() < 1e-12,
            "{:?}",
            o.gyro
        );
        assert!((o.accel - Vector3::new(0.1, -0.2, 0.3)).norm() < 1e-12);

        let mut s = StillStartup::new(cfg, 32, 500, 9.81, [1, 1, 1], DownAxis::Auto);
        let mut last = StartupStatus::Collecting;
        for i in 0..600 {
            last = s.push(Vector3::new(noisy(i, 0.5), 0.0, 0.0), Vector3::new(0.0, 0.0, 9.81));
        }
        assert_eq!(last, StartupStatus::Failed(CalibError::NeverStill));
    }

    #[test]
    fn a_constant_rate_turn_is_not_still() {
        // 0.5 rad/s about z without any variance: only the mean bound rejects it.
        let mut d = StillnessDetector::new(StillnessConfig::<f64>::si(10));
        let w = (0..10)
            .filter_map(|_| d.push(Vector3::new(0.0, 0.0, 0.5), Vector3::new(0.0, 0.0, 9.81)))
            .last();
        let w = w.unwrap();
        assert!(w.gyro_std == 0.0 && !w.still);
        // A 0.05 rad/s bias passes.
        let w = (0..10)
            .filter_map(|_| d.push(Vector3::new(0.0, 0.03, 0.04), Vector3::new(0.0, 0.0, 9.81)))
            .last();
        assert!(w.unwrap().still);
    }

    #[test]
    fn nan_breaks_a_window() {
        let mut d = StillnessDetector::new(StillnessConfig::<f32>::si(4));
        d.push(Vector3::zeros(), Vector3::zeros());
        let w = d.push(Vector3::new(f32::NAN, 0.0, 0.0), Vector3::zeros()).unwrap();
        assert!(!w.still);
        assert_eq!(d.pending(), 0);
        let w = (0..4)
            .filter_map(|_| d.push(Vector3::zeros(), Vector3::zeros()))
            .last()
            .unwrap();
        assert!(w.still && w.gyro_std == 0.0);
    }
}
