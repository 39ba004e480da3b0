//! Criterion benchmarks of the navigation core, below the FMI shell: one strapdown step, the
//! covariance propagation (loose N=18, tight N=30), the GNSS updates, the least-squares fix, and
//! whole navigator steps per mode at 100 Hz IMU with 1 Hz GNSS (amortized per IMU step, the
//! step carrying the epoch, a step without GNSS).
//!
//! `cargo bench -p gpsins` runs them all; `cargo bench -p gpsins -- navigator/tc` one group.

// `criterion_group!` defines an undocumented public function.
#![allow(missing_docs)]

mod scene;

use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use gpsins::filter::layout::{CLOCK_BIAS, CLOCK_DRIFT, CORE, GPS_BIAS, LOOSE_N, PR_BIAS, TIGHT_N};
use gpsins::filter::{
    gauss_markov, ins_process_noise, Ekf, ErrorDynamics, Interval, Linearization, NoiseModel, ScalarObs,
};
use gpsins::gnss::{solve, RangeErrorModel};
use gpsins::ins::Strapdown;
use gpsins::measure::{
    GnssPosition, GnssVelocity, Measurement, NavContext, ObsList, Pseudorange, PseudorangeRate,
};
use gpsins::navigator::{Aiding, Mode, Navigator};
use nalgebra::{Matrix3, SVector, Vector3};
use scene::{DT, STEPS_PER_EPOCH};
use std::hint::black_box;
use std::time::{Duration, Instant};

/// Seconds flown before a navigator benchmark starts (the clock is initialized, the filter
/// has converged), and the length of the track it then loops over.
const WARMUP_S: usize = 30;
const TRACK_S: usize = 300;

/// One IMU step of the strapdown mechanization.
fn strapdown(c: &mut Criterion) {
    let inc = scene::imu();
    let mut ins = Strapdown::new(scene::truth(0.0), scene::GRAVITY);
    c.bench_function("ins/strapdown_step", |b| b.iter(|| ins.step(black_box(&inc))));
}

/// An N-state filter as the navigator builds it: dynamics template, process noise and initial
/// covariance, with the tight layout's clock and pseudorange-bias states when `tight`.
fn filter<const N: usize>(tight: bool) -> (Ekf<N>, ErrorDynamics<N>, SVector<f64, N>) {
    let s = scene::sensors();
    let mut p0 = SVector::<f64, N>::zeros();
    let mut diag = SVector::<f64, N>::zeros();
    let mut q = SVector::<f64, N>::zeros();
    for i in 0..3 {
        p0[i] = s.init_pos_sd.powi(2);
        p0[3 + i] = s.init_vel_sd.powi(2);
        p0[6 + i] = s.init_att_sd.powi(2);
        p0[9 + i] = s.accel_bias_sd.powi(2);
        p0[12 + i] = s.gyro_bias_sd.powi(2);
    }
    let noise = NoiseModel {
        accel_psd: s.accel_noise.powi(2),
        gyro_psd: s.gyro_noise.powi(2),
        accel_bias: (s.accel_bias_sd, s.accel_bias_tau),
        gyro_bias: (s.gyro_bias_sd, s.gyro_bias_tau),
    };
    ins_process_noise(&noise, &mut q);
    let coupling = if tight {
        p0[CLOCK_BIAS] = 1.0;
        p0[CLOCK_DRIFT] = 0.01;
        q[CLOCK_BIAS] = s.clock_bias_noise.powi(2);
        q[CLOCK_DRIFT] = s.clock_drift_noise.powi(2);
        let (rate, qb) = gauss_markov(s.pr_bias_sd, s.pr_bias_tau);
        for i in PR_BIAS..N {
            (p0[i], diag[i], q[i]) = (s.pr_bias_sd.powi(2), rate, qb);
        }
        Some((CLOCK_BIAS, CLOCK_DRIFT, 1.0))
    } else {
        let (rate, qb) = gauss_markov(s.gps_pos_bias_sd, s.gps_pos_bias_tau);
        for i in CORE..N {
            (p0[i], diag[i], q[i]) = (s.gps_pos_bias_sd.powi(2), rate, qb);
        }
        None
    };
    (Ekf::new(&p0), ErrorDynamics::new(diag, coupling), q)
}

/// The filter after one second of prediction along the scene (a dense covariance), with its
/// dynamics linearized there.
fn propagated<const N: usize>(tight: bool) -> (Ekf<N>, ErrorDynamics<N>, SVector<f64, N>) {
    let (mut ekf, mut f, q) = filter::<N>(tight);
    let mut ins = Strapdown::new(scene::truth(0.0), scene::GRAVITY);
    let inc = scene::imu();
    let mut interval = Interval::default();
    for k in 0..STEPS_PER_EPOCH {
        let before = ins.state;
        let kin = ins.step(&inc);
        interval.add(&Linearization::at(&before, &kin), DT);
        if k % 10 == 9 {
            f.set_ins(&interval.mean().unwrap(), BIAS_RATE, BIAS_RATE);
            ekf.propagate(&f, &q, interval.duration());
            interval.clear();
        }
    }
    (ekf, f, q)
}

/// Gauss-Markov rate of the sensor biases in these benchmarks (1/s).
const BIAS_RATE: f64 = -1.0 / 10_800.0;

fn covariance_n<const N: usize>(c: &mut Criterion, tight: bool) {
    let mut g = c.benchmark_group(format!("covariance/{N}"));
    let (ekf, f, q) = propagated::<N>(tight);
    // One covariance interval (0.1 s): F at the mean point, then Phi (P + Q/2) Phi^T + Q/2.
    let s = scene::truth(0.0);
    let kin = Strapdown::new(s, scene::GRAVITY).step(&scene::imu());
    let point = Linearization::at(&s, &kin);
    g.bench_function("propagate", |b| {
        b.iter_batched_ref(
            || (ekf.clone(), f),
            |(e, f)| {
                f.set_ins(black_box(&point), BIAS_RATE, BIAS_RATE);
                e.propagate(f, &q, 0.1)
            },
            BatchSize::LargeInput,
        )
    });
    // What the navigator pays per IMU step: add the step to the interval, propagate every tenth.
    g.bench_function("per_imu_step", |b| {
        b.iter_custom(|iters| {
            let (mut e, mut f, mut interval) = (ekf.clone(), f, Interval::default());
            let t0 = Instant::now();
            for k in 0..iters {
                interval.add(black_box(&point), DT);
                if k % 10 == 9 {
                    f.set_ins(&interval.mean().unwrap(), BIAS_RATE, BIAS_RATE);
                    e.propagate(&f, &q, interval.duration());
                    interval.clear();
                }
            }
            t0.elapsed()
        })
    });
    g.finish();
}

fn covariance(c: &mut Criterion) {
    let s = scene::truth(0.0);
    let kin = Strapdown::new(s, scene::GRAVITY).step(&scene::imu());
    let point = Linearization::at(&s, &kin);
    let (_, mut f, _) = filter::<LOOSE_N>(false);
    c.bench_function("covariance/set_ins", |b| b.iter(|| f.set_ins(black_box(&point), BIAS_RATE, BIAS_RATE)));
    covariance_n::<LOOSE_N>(c, false);
    covariance_n::<TIGHT_N>(c, true);
}

/// Fuse every scalar of `m` as the navigator does (observe, then one Joseph update each).
fn fuse<const N: usize>(ekf: &mut Ekf<N>, m: &impl Measurement<N>, ctx: &NavContext) {
    let mut obs = ObsList::<N>::new();
    m.observe(ctx, &mut obs);
    for o in obs.iter() {
        black_box(ekf.update(o, 5.0));
    }
}

fn context(t: f64) -> NavContext {
    let state = scene::truth(t);
    NavContext { state, lever_arm: Vector3::zeros(), omega_ib_b: scene::imu().dtheta / DT }
}

fn updates(c: &mut Criterion) {
    let t = 1.0;
    let ctx = context(t);
    let mut g = c.benchmark_group("update");

    // One scalar Joseph update of each size.
    let (loose, _, _) = propagated::<LOOSE_N>(false);
    let (mut tight, _, _) = propagated::<TIGHT_N>(true);
    let h = |n: usize| SVector::<f64, 30>::from_fn(|i, _| if i < n { 0.1 * (i as f64 + 1.0) } else { 0.0 });
    let obs18 = ScalarObs { z: 0.3, h: h(18).fixed_rows::<LOOSE_N>(0).into_owned(), r: 1.0 };
    let obs30 = ScalarObs { z: 0.3, h: h(30), r: 1.0 };
    g.bench_function("scalar/18", |b| {
        b.iter_batched_ref(|| loose.clone(), |e| e.update(black_box(&obs18), 5.0), BatchSize::LargeInput)
    });
    g.bench_function("scalar/30", |b| {
        b.iter_batched_ref(|| tight.clone(), |e| e.update(black_box(&obs30), 5.0), BatchSize::LargeInput)
    });

    // Loose: the GNSS position (with its three bias states) and velocity of one epoch.
    let s = scene::sensors();
    let pos = GnssPosition {
        pos: ctx.state.pos,
        cov_ned: Matrix3::from_diagonal(&Vector3::new(4.0, 4.0, 9.0)),
        bias_states: Some(GPS_BIAS),
    };
    let vel = GnssVelocity { v_ned: ctx.state.v_ned, cov_ned: Matrix3::identity() * s.gps_vel_sd.powi(2) };
    g.bench_function("loose_pos_vel", |b| {
        b.iter_batched_ref(
            || loose.clone(),
            |e| {
                fuse(e, &pos, &ctx);
                fuse(e, &vel, &ctx);
            },
            BatchSize::LargeInput,
        )
    });

    // Tight: a pseudorange and a pseudorange rate per satellite.
    let (bias, drift) = scene::clock(t);
    tight.x[CLOCK_BIAS] = bias;
    tight.x[CLOCK_DRIFT] = drift;
    for n in [8, 12] {
        let epoch = scene::epoch(t, n);
        g.bench_function(format!("tight/{n}_sats"), |b| {
            b.iter_batched_ref(
                || tight.clone(),
                |e| {
                    for (k, sat) in epoch.channels.iter().enumerate() {
                        let Some(sat) = sat else { continue };
                        fuse(e, &Pseudorange { sat: *sat, channel: k, sd: s.pr_sd }, &ctx);
                        fuse(e, &PseudorangeRate { sat: *sat, sd: s.prr_sd }, &ctx);
                    }
                },
                BatchSize::LargeInput,
            )
        });
    }
    g.finish();
}

/// The least-squares GNSS fix the navigator computes at every epoch, in every mode.
fn least_squares(c: &mut Criterion) {
    let t = 1.0;
    let s = scene::sensors();
    let model = RangeErrorModel { white: s.pr_sd, correlated: s.pr_bias_sd, rate: s.prr_sd };
    let start = gpsins::earth::geodetic_to_ecef(&scene::truth(t).pos);
    let mut g = c.benchmark_group("gnss");
    for n in [8, 12] {
        let epoch = scene::epoch(t, n);
        assert!(solve(&epoch, start, 0.17, &model).is_ok());
        g.bench_function(format!("solve/{n}_sats"), |b| {
            b.iter(|| solve(black_box(&epoch), start, 0.17, &model))
        });
    }
    g.finish();
}

/// A navigator after the warm-up, and the epochs of the track it loops over.
struct Track {
    start: Navigator,
    epochs: Vec<Aiding>,
}

impl Track {
    fn new(mode: Mode, sats: usize) -> Track {
        let aiding = |k: usize| Aiding { raw: Some(scene::epoch(k as f64, sats)), ..Default::default() };
        let mut nav = Navigator::new(scene::config(mode)).expect("valid configuration");
        let (imu, none) = (scene::imu(), Aiding::default());
        for k in 0..WARMUP_S {
            nav.step(&imu, &aiding(k));
            for _ in 1..STEPS_PER_EPOCH {
                nav.step(&imu, &none);
            }
        }
        let sol = nav.solution();
        assert_eq!(sol.meas_rejected, 0, "{mode:?}: the scene's measurements are exact");
        assert!(mode == Mode::FreeInertial || sol.meas_accepted > 0, "{mode:?}: GNSS is fused");
        Track { start: nav, epochs: (WARMUP_S..WARMUP_S + TRACK_S).map(aiding).collect() }
    }
}

/// Which steps a navigator benchmark times.
#[derive(Clone, Copy)]
enum Pick {
    /// Every step, one iteration per IMU step (GNSS every 100th).
    Amortized,
    /// Only the step carrying the GNSS epoch.
    EpochStep,
    /// Only the steps without GNSS.
    ImuStep,
}

/// Time `iters` iterations of `pick` along the track, restarting it (untimed) at its end.
fn run(track: &Track, pick: Pick, iters: u64) -> Duration {
    let (imu, none) = (scene::imu(), Aiding::default());
    let mut nav = track.start.clone();
    let (mut next, mut done, mut total) = (0, 0, Duration::ZERO);
    while done < iters {
        if next == track.epochs.len() {
            nav = track.start.clone();
            next = 0;
        }
        let epoch = &track.epochs[next];
        next += 1;
        match pick {
            Pick::Amortized => {
                let t0 = Instant::now();
                black_box(nav.step(black_box(&imu), epoch));
                for _ in 1..STEPS_PER_EPOCH {
                    black_box(nav.step(black_box(&imu), &none));
                }
                total += t0.elapsed();
                done += STEPS_PER_EPOCH as u64;
            }
            Pick::EpochStep => {
                let t0 = Instant::now();
                black_box(nav.step(black_box(&imu), epoch));
                total += t0.elapsed();
                done += 1;
                for _ in 1..STEPS_PER_EPOCH {
                    nav.step(&imu, &none);
                }
            }
            Pick::ImuStep => {
                nav.step(&imu, epoch);
                let n = (iters - done).min(STEPS_PER_EPOCH as u64 - 1);
                let t0 = Instant::now();
                for _ in 0..n {
                    black_box(nav.step(black_box(&imu), &none));
                }
                total += t0.elapsed();
                done += n;
            }
        }
    }
    // Whole epochs were run: scale to the iterations asked for.
    total.mul_f64(iters as f64 / done as f64)
}

fn navigator(c: &mut Criterion) {
    for (name, mode, sats) in [
        ("ins", Mode::FreeInertial, 8),
        ("uc", Mode::Uncoupled, 8),
        ("lc", Mode::Loose, 8),
        ("tc", Mode::Tight, 8),
        ("tc12", Mode::Tight, 12),
    ] {
        let track = Track::new(mode, sats);
        let mut g = c.benchmark_group(format!("navigator/{name}"));
        // The epoch-step benchmark runs 99 untimed steps per timed one: keep its wall time short.
        g.measurement_time(Duration::from_secs(2)).sample_size(50);
        for (what, pick) in
            [("amortized", Pick::Amortized), ("epoch_step", Pick::EpochStep), ("imu_step", Pick::ImuStep)]
        {
            g.bench_function(what, |b| b.iter_custom(|iters| run(&track, pick, iters)));
        }
        // At a covariance propagation (no interval pending: the sigmas are read from P) and
        // mid-interval (0.55 s into mode 0's, 0.05 s into the aided modes'): the output sigmas
        // extrapolated over the pending interval.
        let flushed = track.start.clone();
        g.bench_function("solution_flushed", |b| b.iter(|| black_box(&flushed).solution()));
        let mut nav = track.start.clone();
        for _ in 0..55 {
            nav.step(&scene::imu(), &Aiding::default());
        }
        g.bench_function("solution", |b| b.iter(|| black_box(&nav).solution()));
        g.finish();
    }
}

criterion_group! {
    name = benches;
    // Short defaults for a 2-core machine; `-- --measurement-time 10` for steadier figures.
    config = Criterion::default().warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(3));
    targets = strapdown, covariance, updates, least_squares, navigator
}
criterion_main!(benches);
