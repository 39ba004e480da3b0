//! Tests of the output sigmas extrapolated to the end of the step.

use super::*;
use crate::ins::ImuIncrement;
use crate::navigator::bank::tests::config;
use crate::navigator::bank::Bank;
use crate::navigator::config::Mode;
use crate::navigator::{Aiding, Navigator, PvtFix};

/// The sigmas of the bank propagated exactly to now (a clone flushed).
fn exact(bank: &Bank) -> Sigmas {
    match bank.clone() {
        Bank::Loose(mut f) => {
            f.flush();
            f.sd()
        }
        Bank::Tight(mut f) => {
            f.flush();
            f.sd()
        }
    }
}

/// The largest relative difference of the output sigmas (position, velocity, attitude
/// block) from the exact ones.
fn rel_diff(a: &Sigmas, b: &Sigmas) -> f64 {
    let p = ((a.0 - b.0).abs().max()) / b.0.max();
    let v = ((a.1 - b.1).abs().max()) / b.1.max();
    let t = (a.2 - b.2).abs().max() / b.2.abs().max();
    p.max(v).max(t)
}

/// A manoeuvring IMU: turns at up to 10 deg/s, varying specific force.
fn imu(t: f64) -> ImuIncrement {
    let gyro = nalgebra::Vector3::new(0.05 * (0.3 * t).sin(), 0.02, 0.17 * (0.1 * t).cos());
    let accel = nalgebra::Vector3::new(0.5 * (0.2 * t).sin(), 2.0 * (0.1 * t).cos(), -9.8);
    ImuIncrement::from_rates(gyro, accel, 0.01)
}

/// Runs 60 s at 100 Hz in `mode` (with a 1 Hz external fix one metre off the solution in
/// the aided modes); the worst relative error of the extrapolated sigmas against the exact
/// ones, and of the sigmas of the last propagation (the old outputs).
fn worst(mode: Mode) -> (f64, f64) {
    let mut c = config(mode);
    c.init.v_ned = nalgebra::Vector3::new(60.0, 10.0, 0.0);
    let mut nav = Navigator::new(c).expect("valid configuration");
    let (mut now, mut stale) = (0.0_f64, 0.0_f64);
    for i in 0..6000 {
        let t = i as f64 * 0.01;
        let mut aiding = Aiding::default();
        if mode != Mode::FreeInertial && i % 100 == 0 {
            let s = nav.solution();
            let pos = crate::earth::Geodetic::new(s.lat + 1.5e-7, s.lon, s.alt);
            aiding.pvt = Some(PvtFix::new(pos, s.v_ned, [0.0; 3]));
        }
        nav.step(&imu(t), &aiding);
        let reference = exact(&nav.bank);
        now = now.max(rel_diff(&nav.bank.sd(), &reference));
        let last = match &nav.bank {
            Bank::Loose(f) => sigmas_of(&f.ekf().p),
            Bank::Tight(f) => sigmas_of(&f.ekf().p),
        };
        stale = stale.max(rel_diff(&last, &reference));
        if i == 3049 {
            let (p, v) = (nav.bank.sd(), last);
            eprintln!("{mode:?} at 30.5 s: pos sd now {:.4?} (last propagation {:.4?})", p.0, v.0);
            eprintln!("    vel sd now {:.5?} (last propagation {:.5?})", p.1, v.1);
        }
    }
    (now, stale)
}

#[test]
fn sigmas_describe_the_end_of_the_step_free_inertial() {
    let (now, stale) = worst(Mode::FreeInertial);
    eprintln!("free inertial: extrapolated {now:.2e}, last propagation {stale:.2e}");
    // Measured 1.6e-3: F at the interval's first step instead of its mean, over 1 s of
    // 10 deg/s turns (the interval discretization itself is 1.4e-4 off step-by-step).
    assert!(now < 3e-3, "extrapolated sigmas off the exact ones by {now:.2e}");
    assert!(stale > 1e-2, "the test must tell the stale sigmas ({stale:.2e})");
}

#[test]
fn sigmas_describe_the_end_of_the_step_aided() {
    let (now, stale) = worst(Mode::Loose);
    eprintln!("loose: extrapolated {now:.2e}, last propagation {stale:.2e}");
    // Measured 1.7e-4 (0.1 s intervals).
    assert!(now < 1e-3, "extrapolated sigmas off the exact ones by {now:.2e}");
    assert!(stale > 1e-3, "the test must tell the stale sigmas ({stale:.2e})");
}

/// With the dynamics held (an IMU at rest, so F is the same at every step), the output
/// sigmas extrapolated through a 1-s free-inertial interval are the filter's own interval
/// propagation to that instant, to rounding: every power of tau of the polynomial counts.
/// After 1 s the tau^2 terms (velocity into position, tilt into velocity through g) are a
/// tenth of the variances; with a poor gyro (0.01 rad/s/sqrt(Hz)) and millimetre initial
/// sigmas, the tau^5 term, the gyro noise reaching the position through tilt and g, is
/// nearly all of the position's.
#[test]
fn with_the_dynamics_held_the_sigmas_are_the_interval_propagation_exactly() {
    for poor_gyro in [false, true] {
        let mut c = config(Mode::FreeInertial);
        c.sensors.init_att_sd = 0.05;
        if poor_gyro {
            (c.sensors.gyro_noise, c.sensors.init_att_sd) = (1e-2, 1e-4);
            (c.sensors.init_pos_sd, c.sensors.init_vel_sd) = (1e-3, 1e-3);
        }
        let mut nav = Navigator::new(c).expect("valid configuration");
        let mut worst: f64 = 0.0;
        for _ in 0..250 {
            let inc = crate::navigator::mechanize::at_rest_increment(&nav.ins, 0.01);
            nav.step(&inc, &Aiding::default());
            worst = worst.max(rel_diff(&nav.bank.sd(), &exact(&nav.bank)));
        }
        assert!(worst < 1e-9, "poor gyro {poor_gyro}: sigmas off the exact ones by {worst:.2e}");
    }
}

/// The polynomial of `p` under `f` and `q` expanded densely, with the sum of the absolute
/// values of each coefficient's terms (its rounding scale): Phi_n = E + tau F_n +
/// tau^2 (F^2)_n / 2 and X = P + tau Q/2 as polynomials of matrices, coefficient m = the sum
/// over a + b + c = m of Phi_a X_c Phi_b^T (plus Q_n/2 at m = 1).
type Nav = nalgebra::SMatrix<f64, NAV, NAV>;
fn dense_expansion<const N: usize>(
    p: &SMatrix<f64, N, N>,
    f: &ErrorDynamics<N>,
    q: &SVector<f64, N>,
) -> ([Nav; DEGREE + 1], [Nav; DEGREE + 1]) {
    let fd = f.core;
    let e = SMatrix::<f64, NAV, CORE>::identity();
    let phi = [e, fd.fixed_rows::<NAV>(0).into_owned(), (fd * fd).fixed_rows::<NAV>(0) * 0.5];
    let x = [
        p.fixed_view::<CORE, CORE>(0, 0).into_owned(),
        SMatrix::from_diagonal(&(q.fixed_rows::<CORE>(0) * 0.5)),
    ];
    let (mut want, mut scale) = ([Nav::zeros(); DEGREE + 1], [Nav::zeros(); DEGREE + 1]);
    for (a, b, c) in (0..3).flat_map(|a| (0..3).flat_map(move |b| (0..2).map(move |c| (a, b, c)))) {
        want[a + b + c] += phi[a] * x[c] * phi[b].transpose();
        scale[a + b + c] += phi[a].abs() * x[c].abs() * phi[b].abs().transpose();
    }
    want[1] += x[1].fixed_view::<NAV, NAV>(0, 0);
    scale[1] += x[1].fixed_view::<NAV, NAV>(0, 0);
    (want, scale)
}

/// The coefficients of `SigmaPolynomial::new` against the dense expansion: each agrees to
/// 1e-12 of its rounding scale, for a random positive definite P and random Q, under the
/// realistic F of a manoeuvre with Gauss-Markov biases (and with a random-constant
/// accelerometer bias), and under F's pattern filled with random values of order one (so
/// that no term is small beside the others).
#[test]
fn coefficients_are_the_dense_expansion_of_the_polynomial() {
    use crate::filter::Linearization;
    use nalgebra::Rotation3;
    const N: usize = 18;
    let mut seed = 0x2545_f491_4f6c_dd1d_u64;
    let mut rnd = move || {
        seed = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let l = SMatrix::<f64, N, N>::from_fn(|_, _| rnd());
    let p = l * l.transpose() + SMatrix::<f64, N, N>::identity();
    let q = SVector::<f64, N>::from_fn(|_, _| 0.5 + rnd().abs());
    let mut f = ErrorDynamics::<N>::new(SVector::from_element(-0.01), None);
    let c_bn = Rotation3::from_euler_angles(0.2, -0.1, 2.0).into_inner();
    let v_ned = nalgebra::Vector3::new(40.0, -30.0, -2.0);
    let f_ned = nalgebra::Vector3::new(0.8, 1.5, -9.6);
    let point = Linearization { lat: 0.6, alt: 1200.0, v_ned, c_bn, f_ned };
    let mut constant_accel_bias = f;
    constant_accel_bias.set_ins(&point, 0.0, -1.0 / 100.0);
    f.set_ins(&point, -1.0 / 300.0, -1.0 / 100.0);
    let mut scrambled = f;
    scrambled.core.iter_mut().filter(|v| **v != 0.0).for_each(|v| *v = rnd());
    for f in [f, constant_accel_bias, scrambled] {
        let (want, scale) = dense_expansion(&p, &f, &q);
        let got = SigmaPolynomial::new(&p, &f, &q);
        // The AVX2 build `new` chose (on a CPU with it) gives the baseline build's bits.
        let baseline = SigmaPolynomial::kernel(&p, &f, &q);
        let bits = |s: &SigmaPolynomial| s.coef.map(|c| c.map(f64::to_bits));
        assert_eq!(bits(&got), bits(&baseline), "AVX2 and baseline builds differ");
        let mut worst: f64 = 0.0;
        for (c, &(i, j)) in got.coef.iter().zip(&ENTRIES) {
            for m in 0..=DEGREE {
                let err = (c[m] - want[m][(i, j)]).abs() / scale[m][(i, j)];
                assert!(
                    err < 1e-12,
                    "entry ({i}, {j}) tau^{m}: {} against {} ({err:.1e})",
                    c[m],
                    want[m][(i, j)]
                );
                worst = worst.max(err);
            }
        }
        eprintln!("worst coefficient error {worst:.1e} of the rounding scale");
    }
}
