//! Tests of the filter bank (`bank.rs`), and the sensor model and config the navigator's other
//! unit tests share.

use super::*;
use crate::attitude::{Euler, Quat};
use crate::earth::{Geodetic, GravityModel};
use crate::filter::layout::CORE;
use crate::navigator::config::{Alignment, ImuInput, InitialState, Mode};
use nalgebra::Vector3;

#[path = "bank_tight_tests.rs"]
mod tight;

/// A sensor model for the navigator's unit tests.
pub fn sensors() -> SensorModel {
    SensorModel {
        init_pos_sd: 5.0,
        init_vel_sd: 0.5,
        init_att_sd: 0.01,
        init_yaw_sd: 0.02,
        gyro_noise: 1e-5,
        accel_noise: 1e-3,
        gyro_bias_sd: 5e-6,
        accel_bias_sd: 1e-3,
        gyro_bias_tau: 0.0,
        accel_bias_tau: 0.0,
        gps_pos_sd: 3.0,
        gps_alt_sd: 5.0,
        gps_vel_sd: 0.1,
        gps_pos_bias_sd: 2.0,
        gps_pos_bias_tau: 600.0,
        pr_sd: 1.0,
        prr_sd: 0.05,
        pr_bias_sd: 2.0,
        pr_bias_tau: 600.0,
        clock_bias_noise: 0.1,
        clock_drift_noise: 0.2,
        isb_sd: 30.0,
        isb_noise: 0.01,
    }
}

/// A configuration for `mode` at rest, level, heading north.
pub fn config(mode: Mode) -> NavConfig {
    let s = sensors();
    let init = InitialState {
        pos: Geodetic::new(0.5, 0.2, 100.0),
        v_ned: Vector3::zeros(),
        euler: Euler { roll: 0.0, pitch: 0.0, yaw: 0.0 },
    };
    NavConfig {
        mode,
        imu_input: ImuInput::Increments,
        gravity: GravityModel::Normal,
        init,
        align: Alignment::None,
        align_speed: 3.0,
        imu_mount: Euler { roll: 0.0, pitch: 0.0, yaw: 0.0 },
        imu_time_offset: 0.0,
        gps_vel_latency: 0.0,
        zupt_auto: false,
        nhc_sd: None,
        nhc_learn_frame: false,
        align_time: 60.0,
        sensors: s,
        elevation_mask: 0.17,
        lever_arm: Vector3::zeros(),
        gate_sigma: 5.0,
    }
}

#[test]
fn an_alignment_sets_the_attitude_variances_and_clears_their_correlations() {
    for mode in [Mode::Loose, Mode::Tight] {
        let mut b = Bank::new(&config(mode));
        b.set_attitude_sd(2e-3, 3e-2);
        let (_, _, att) = b.sd();
        assert!((att[(0, 0)] - 4e-6).abs() < 1e-18 && (att[(1, 1)] - 4e-6).abs() < 1e-18, "{att}");
        assert!((att[(2, 2)] - 9e-4).abs() < 1e-16, "{att}");
        assert!(att[(0, 1)] == 0.0 && att[(0, 2)] == 0.0 && att[(1, 2)] == 0.0);
    }
}

/// Closed-loop feedback takes the estimate out of the filter: what `take_ins_error`
/// returns is the error the filter held, and after it the filter holds none.
#[test]
fn taking_the_ins_error_empties_the_filter() {
    for mode in [Mode::Loose, Mode::Tight] {
        let mut b = Bank::new(&config(mode));
        assert_eq!(b.take_ins_error(), None, "{mode:?}: nothing to take at the start");
        let set = |f: &mut [f64]| {
            f[POS] = 3.0;
            f[VEL + 1] = -0.2;
            f[BA + 2] = 1e-3;
        };
        match &mut b {
            Bank::Loose(f) => set(f.ekf.x.as_mut_slice()),
            Bank::Tight(f) => set(f.ekf.x.as_mut_slice()),
        }
        let (nav, ba, _) = b.take_ins_error().expect("an estimate");
        assert_eq!((nav[POS], nav[VEL + 1], ba[2]), (3.0, -0.2, 1e-3), "{mode:?}");
        assert_eq!(b.take_ins_error(), None, "{mode:?}: taken");
        assert!(b.ins_error().0.iter().all(|v| *v == 0.0));
    }
}

/// Healthy: finite, and no position variance absurd (1-sigma over 1e7 m) on any axis.
#[test]
fn health_is_finiteness_and_a_plausible_position_variance_on_every_axis() {
    for mode in [Mode::Loose, Mode::Tight] {
        let mut b = Bank::new(&config(mode));
        assert!(b.healthy(), "{mode:?} at the start");
        for axis in 0..3 {
            fn poke<const N: usize>(f: &mut Filter<N>, i: usize, v: f64) {
                f.ekf.p[(i, i)] = v;
            }
            match &mut b {
                Bank::Loose(f) => poke(f, POS + axis, 1e15),
                Bank::Tight(f) => poke(f, POS + axis, 1e15),
            }
            assert!(!b.healthy(), "{mode:?}: axis {axis} absurd");
            match &mut b {
                Bank::Loose(f) => poke(f, POS + axis, 1.0),
                Bank::Tight(f) => poke(f, POS + axis, 1.0),
            }
            assert!(b.healthy(), "{mode:?}: axis {axis} back");
        }
        match &mut b {
            Bank::Loose(f) => f.ekf.x[VEL] = f64::NAN,
            Bank::Tight(f) => f.ekf.x[VEL] = f64::NAN,
        }
        assert!(!b.healthy(), "{mode:?}: a NaN state");
    }
}

#[test]
fn the_state_now_of_a_filter_with_every_state_set_is_the_propagated_one() {
    // No zero entry: the "nothing to move" shortcut must not apply, and the extrapolation
    // must be the one the next propagation applies.
    let Bank::Tight(mut f) = Bank::new(&config(Mode::Tight)) else { panic!("tight bank") };
    for i in 0..TIGHT_N {
        f.ekf.x[i] = 1e-3 * (i as f64 + 1.0) * if i % 2 == 0 { 1.0 } else { -1.0 };
    }
    let state = NavState {
        pos: Geodetic::new(0.5, 0.2, 100.0),
        v_ned: Vector3::new(30.0, -5.0, 1.0),
        q_nb: Quat::identity(),
    };
    let k = StepKinematics {
        f_ned: Vector3::new(0.5, -0.3, -9.8),
        omega_ib_b: Vector3::new(0.01, 0.0, 0.02),
        c_bn: nalgebra::Matrix3::identity(),
        dt: 0.01,
    };
    for _ in 0..7 {
        f.predict(&state, &k);
    }
    let now = f.state_now();
    let mut flushed = f.clone();
    flushed.flush();
    assert!(now != f.ekf.x, "the estimate moves over 0.07 s");
    for i in 0..TIGHT_N {
        let (a, b) = (now[i], flushed.ekf.x[i]);
        assert!((a - b).abs() <= 1e-12 * b.abs().max(1e-9), "state {i}: {a} vs {b}");
    }
}

/// The interval-averaged propagation against the step-by-step one (every IMU step its own
/// interval) along a manoeuvring flight: 60 s of turns at up to 10 deg/s with varying
/// specific force, from a covariance with every INS error present.
#[test]
fn interval_propagation_matches_step_by_step() {
    use crate::ins::{ImuIncrement, Strapdown};
    let c = config(Mode::Loose);
    let s = c.sensors;
    let run = |max_interval: f64| {
        let Bank::Loose(template) = Bank::new(&c) else { panic!("loose bank") };
        let mut f = Filter::new(
            &s,
            template.ekf.p.diagonal(),
            template.dynamics.diag,
            None,
            template.q,
            max_interval,
        );
        let start = NavState {
            pos: Geodetic::new(0.5, 0.2, 1000.0),
            v_ned: Vector3::new(60.0, 10.0, 0.0),
            q_nb: Quat::identity(),
        };
        let mut ins = Strapdown::new(start, GravityModel::Normal);
        let dt = 0.01;
        for i in 0..6000 {
            let t = i as f64 * dt;
            let gyro = Vector3::new(0.05 * (0.3 * t).sin(), 0.02, 0.17 * (0.1 * t).cos());
            let accel = Vector3::new(0.5 * (0.2 * t).sin(), 2.0 * (0.1 * t).cos(), -9.8);
            let before = ins.state;
            let k = ins.step(&ImuIncrement::from_rates(gyro, accel, dt));
            f.predict(&before, &k);
        }
        f.flush();
        f.ekf.p
    };
    let reference = run(0.0);
    for interval in [COVARIANCE_INTERVAL, FREE_INERTIAL_COVARIANCE_INTERVAL] {
        let p = run(interval);
        for i in 0..CORE {
            let rel = (p[(i, i)] - reference[(i, i)]).abs() / reference[(i, i)];
            // Measured: 1.4e-6 at 0.1 s, 1.4e-4 at 1 s; first order (no S^2 / 2) gives 2.8e-3.
            assert!(rel < 1e-3, "interval {interval}: state {i} variance off by {rel:e}");
        }
        let rel = (p - reference).norm() / reference.norm();
        assert!(rel < 3e-4, "interval {interval}: covariance off by {rel:e}");
    }
}

#[test]
fn loose_and_tight_layouts_have_the_paper_sizes() {
    assert!(matches!(Bank::new(&config(Mode::Loose)), Bank::Loose(_)));
    assert!(matches!(Bank::new(&config(Mode::Tight)), Bank::Tight(_)));
    assert_eq!((LOOSE_N, TIGHT_N, ISB), (18, 30, 29));
    // The inter-system bias: its own prior and random walk, uncorrelated at the start.
    let c = config(Mode::Tight);
    let Bank::Tight(f) = Bank::new(&c) else { panic!("tight bank") };
    assert_eq!(f.ekf.p[(ISB, ISB)], c.sensors.isb_sd.powi(2));
    assert_eq!(f.q[ISB], c.sensors.isb_noise.powi(2));
    assert_eq!((f.dynamics.diag[ISB], f.ekf.p[(ISB, CLOCK_BIAS)]), (0.0, 0.0), "a random walk");
    assert_ne!(c.sensors.isb_sd, c.sensors.pr_bias_sd, "the test tells the two apart");
}
