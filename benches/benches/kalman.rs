//! ns per predict+update step of the 6-state / 2-measurement constant-acceleration filter (state
//! `[x, y, vx, vy, ax, ay]`, position measured), f32 and f64: `archytas-kalman` next to `adskalman` on the same model
//! (dt = 1 s, white-noise-jerk Q with PSD 0.1 m²/s⁵, R = 25 m²·I₂, P₀ = diag(10⁴, 10⁴, 100, 100, 1, 1), Joseph-form
//! covariance update in all).
//!
//! - `PositionFilter`: the crate's 6-state filter (one 3-state covariance serving both axes, exact for this model);
//! - `KalmanFilter<6>`: the generic core given the full 6×6 F, Q and 2×6 H, like `adskalman`;
//! - `adskalman`: `KalmanFilterNoControl::step`.

#![allow(non_snake_case)] // adskalman's trait methods are named F, Q, H, R.

use std::hint::black_box;

use adskalman::{KalmanFilterNoControl, ObservationModel, StateAndCovariance, TransitionModelLinearNoControl};
use archytas_kalman::{
    ca_transition, position_h, white_noise_jerk_q, CaConfig, CovarianceUpdate, KalmanFilter, PositionFilter,
};
use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::{Matrix2, RealField, SMatrix, SVector, Vector2, U2, U6};
use rand::{rngs::StdRng, SeedableRng};
use rand_distr::{Distribution, Normal};

/// A fixed noisy track of 1024 positions (m): a curving path with σ = 5 m noise.
fn track<T: RealField + Copy>() -> Vec<Vector2<T>> {
    let mut rng = StdRng::seed_from_u64(7);
    let noise = Normal::new(0.0, 5.0).unwrap();
    (0..1024)
        .map(|k| {
            let t = k as f64;
            Vector2::new(
                nalgebra::convert(8.0 * t + noise.sample(&mut rng)),
                nalgebra::convert(200.0 * (t / 50.0).sin() + noise.sample(&mut rng)),
            )
        })
        .collect()
}

struct Model<T: RealField + Copy> {
    f: SMatrix<T, 6, 6>,
    ft: SMatrix<T, 6, 6>,
    q: SMatrix<T, 6, 6>,
    h: SMatrix<T, 2, 6>,
    ht: SMatrix<T, 6, 2>,
    r: Matrix2<T>,
}

impl<T: RealField + Copy> Model<T> {
    fn new() -> Self {
        let f = ca_transition(T::one());
        let h = position_h();
        Self {
            f,
            ft: f.transpose(),
            q: white_noise_jerk_q(T::one(), nalgebra::convert(0.1)),
            h,
            ht: h.transpose(),
            r: Matrix2::identity() * nalgebra::convert::<f64, T>(25.0),
        }
    }

    fn p0() -> SMatrix<T, 6, 6> {
        SMatrix::from_diagonal(&SVector::from(
            [1e4, 1e4, 100.0, 100.0, 1.0, 1.0].map(nalgebra::convert::<f64, T>),
        ))
    }
}

impl<T: RealField + Copy> TransitionModelLinearNoControl<T, U6> for Model<T> {
    fn F(&self) -> &SMatrix<T, 6, 6> {
        &self.f
    }
    fn FT(&self) -> &SMatrix<T, 6, 6> {
        &self.ft
    }
    fn Q(&self) -> &SMatrix<T, 6, 6> {
        &self.q
    }
}

impl<T: RealField + Copy> ObservationModel<T, U6, U2> for Model<T> {
    fn H(&self) -> &SMatrix<T, 2, 6> {
        &self.h
    }
    fn HT(&self) -> &SMatrix<T, 6, 2> {
        &self.ht
    }
    fn R(&self) -> &Matrix2<T> {
        &self.r
    }
}

fn bench_archytas<T: RealField + Copy>(c: &mut Criterion, name: &str) {
    let model = Model::<T>::new();
    let zs = track::<T>();
    let mut kf = KalmanFilter::new(SVector::zeros(), Model::<T>::p0()).unwrap();
    let mut i = 0;
    c.bench_function(name, |b| {
        b.iter(|| {
            let z = black_box(&zs[i & 1023]);
            i += 1;
            kf.predict(black_box(&model.f), black_box(&model.q)).unwrap();
            kf.update(z, black_box(&model.h), black_box(&model.r)).unwrap().nis
        })
    });
}

fn bench_position_filter<T: RealField + Copy>(c: &mut Criterion, name: &str) {
    let zs = track::<T>();
    let config = CaConfig {
        dt: T::one(),
        jerk_psd: nalgebra::convert(0.1),
        position_sigma: nalgebra::convert(5.0),
        initial_sigma: [100.0, 10.0, 1.0].map(nalgebra::convert::<f64, T>),
        covariance_update: CovarianceUpdate::Joseph,
    };
    let mut kf = PositionFilter::new(config).unwrap();
    assert_eq!(kf.covariance(), Model::<T>::p0());
    let mut i = 0;
    c.bench_function(name, |b| {
        b.iter(|| {
            let z = black_box(zs[i & 1023]);
            i += 1;
            kf.step(z).unwrap().nis
        })
    });
}

fn bench_adskalman<T: RealField + Copy>(c: &mut Criterion, name: &str) {
    let model = Model::<T>::new();
    let zs = track::<T>();
    let filter = KalmanFilterNoControl::new(&model, &model);
    let mut est = StateAndCovariance::new(SVector::zeros(), Model::<T>::p0());
    let mut i = 0;
    c.bench_function(name, |b| {
        b.iter(|| {
            let z = black_box(&zs[i & 1023]);
            i += 1;
            est = filter.step(black_box(&est), z).unwrap();
        })
    });
}

fn kalman(c: &mut Criterion) {
    bench_position_filter::<f32>(c, "kalman_6x2/archytas PositionFilter f32");
    bench_archytas::<f32>(c, "kalman_6x2/archytas KalmanFilter<6> f32");
    bench_adskalman::<f32>(c, "kalman_6x2/adskalman f32");
    bench_position_filter::<f64>(c, "kalman_6x2/archytas PositionFilter f64");
    bench_archytas::<f64>(c, "kalman_6x2/archytas KalmanFilter<6> f64");
    bench_adskalman::<f64>(c, "kalman_6x2/adskalman f64");
}

criterion_group!(benches, kalman);
criterion_main!(benches);
