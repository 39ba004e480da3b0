//! Coning and sculling through the real [`Strapdown::step`], on the classic analytic motions.
//!
//! A body at a fixed point on the Earth moves with a known attitude C_b^n(t) and NED
//! acceleration; the IMU increments are the exact integrals of its body rate and specific force
//! (Gauss-Legendre quadrature), so every error left is the algorithm's.
//!
//! First-order error of an increment algorithm over one step of length h, delta = Omega h
//! (Savage 1998, ch. 7; Titterton & Weston 2004, sec. 11.2):
//! - Coning (attitude quaternion (cos a/2, 0, sin a/2 cos Wt, sin a/2 sin Wt)): the rotation
//!   vector of the step is dtheta + beta, beta = 1/2 int(alpha x omega) along the cone axis with
//!   beta = sin^2 a (delta - sin delta) / 2. The two-sample term dtheta_{k-1} x dtheta_k / 12
//!   supplies sin^2 a sin^2(delta/2) sin delta / 3 (consecutive chords of the circle the rate
//!   traces). Without it the attitude drifts about the cone axis by beta per step; with it by the
//!   difference, sin^2 a delta^5 / 60 to leading order.
//! - Sculling (yaw angle t0 sin Wt, in-phase specific force A sin Wt along body x): the
//!   velocity increment misses 1/2 int(alpha x f + dv x omega) along body y, mean
//!   t0 A (h - sin(delta)/W) / 2 per step; the two-sample term supplies
//!   t0 A sin^2(delta/2) sin(delta) / (3 W). The east velocity drifts by the difference.
//!   The oscillation is about the vertical so that gravity, along the axis, takes no part
//!   (about a horizontal axis it adds a second-order error g t0^2 W^2 h^2 / 12 of its own).

use super::{ImuIncrement, NavState, Strapdown};
use crate::earth::{earth_rate_ned, gravity_ned, transport_rate_ned, Geodetic, GravityModel, Radii};
use crate::filter::nav_error::nav_error;
use nalgebra::{UnitQuaternion, Vector3};
use std::f64::consts::PI;

const DT: f64 = 0.01;
const STEPS: usize = 6000;
const MODEL: GravityModel = GravityModel::Normal;

/// A prescribed motion at the fixed point `POS`: attitude and body rate w.r.t. NED, and the NED
/// velocity and acceleration, at time t.
trait Motion {
    fn attitude(&self, t: f64) -> (UnitQuaternion<f64>, Vector3<f64>);
    fn velocity(&self, t: f64) -> (Vector3<f64>, Vector3<f64>);
}

fn pos() -> Geodetic {
    Geodetic::new(0.6, 0.2, 500.0)
}

/// Body rate w.r.t. inertial space and specific force, body axes, at t.
fn imu_rates(m: &impl Motion, t: f64) -> (Vector3<f64>, Vector3<f64>) {
    let p = pos();
    let (q, w_nb) = m.attitude(t);
    let (v, a) = m.velocity(t);
    let w_ie = earth_rate_ned(p.lat);
    let w_en = transport_rate_ned(p.lat, p.alt, &v, &Radii::at(p.lat));
    let c_nb = q.inverse();
    let f_n = a + (2.0 * w_ie + w_en).cross(&v) - gravity_ned(MODEL, &p);
    (w_nb + c_nb * (w_ie + w_en), c_nb * f_n)
}

/// Exact increments over [t, t + dt]: three-point Gauss-Legendre on 8 sub-intervals.
fn increment(m: &impl Motion, t: f64, dt: f64) -> ImuIncrement {
    let (mut dth, mut dv) = (Vector3::zeros(), Vector3::zeros());
    let sub = dt / 8.0;
    let nodes = [(-(0.6f64.sqrt()), 5.0 / 9.0), (0.0, 8.0 / 9.0), (0.6f64.sqrt(), 5.0 / 9.0)];
    for i in 0..8 {
        let mid = t + (i as f64 + 0.5) * sub;
        for (x, w) in nodes {
            let (g, f) = imu_rates(m, mid + 0.5 * sub * x);
            dth += g * (0.5 * sub * w);
            dv += f * (0.5 * sub * w);
        }
    }
    ImuIncrement { dtheta: dth, dvel: dv, dt }
}

fn truth(m: &impl Motion, t: f64) -> NavState {
    NavState { pos: pos(), v_ned: m.velocity(t).0, q_nb: m.attitude(t).0 }
}

/// The navigation error (nav_error layout: position, velocity, attitude) after STEPS steps.
fn fly(m: &impl Motion) -> nalgebra::SVector<f64, 9> {
    fly_steps(m, &[DT])
}

/// As [`fly`], with step lengths cycling through `pattern`, for STEPS steps.
fn fly_steps(m: &impl Motion, pattern: &[f64]) -> nalgebra::SVector<f64, 9> {
    let mut ins = Strapdown::new(truth(m, 0.0), MODEL);
    let mut t = 0.0;
    for k in 0..STEPS {
        let dt = pattern[k % pattern.len()];
        ins.step(&increment(m, t, dt));
        t += dt;
    }
    nav_error(&ins.state, &truth(m, t))
}

/// Classic coning: the body x axis sweeps a cone of half-angle `a` at `w` rad/s.
struct Coning {
    a: f64,
    w: f64,
}

impl Motion for Coning {
    fn attitude(&self, t: f64) -> (UnitQuaternion<f64>, Vector3<f64>) {
        let (s, c) = (0.5 * self.a).sin_cos();
        let (sw, cw) = (self.w * t).sin_cos();
        let q = UnitQuaternion::new_normalize(nalgebra::Quaternion::new(c, 0.0, s * cw, s * sw));
        // omega = 2 q^-1 dq/dt.
        let k = self.w * self.a.sin();
        (q, Vector3::new(-2.0 * self.w * s * s, -k * sw, k * cw))
    }
    fn velocity(&self, _t: f64) -> (Vector3<f64>, Vector3<f64>) {
        (Vector3::zeros(), Vector3::zeros())
    }
}

/// Sculling: yaw oscillation `t0 sin wt` with an in-phase north acceleration `acc sin wt`.
struct Sculling {
    t0: f64,
    acc: f64,
    w: f64,
}

impl Motion for Sculling {
    fn attitude(&self, t: f64) -> (UnitQuaternion<f64>, Vector3<f64>) {
        let (sw, cw) = (self.w * t).sin_cos();
        let q = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), self.t0 * sw);
        (q, Vector3::new(0.0, 0.0, self.t0 * self.w * cw))
    }
    fn velocity(&self, t: f64) -> (Vector3<f64>, Vector3<f64>) {
        let (sw, cw) = (self.w * t).sin_cos();
        (Vector3::new(-self.acc / self.w * cw, 0.0, 0.0), Vector3::new(self.acc * sw, 0.0, 0.0))
    }
}

/// (uncorrected, two-sample residual) coning drift per step about the cone axis (rad).
fn coning_per_step(a: f64, d: f64) -> (f64, f64) {
    let s2 = a.sin().powi(2);
    let exact = 0.5 * s2 * (d - d.sin());
    (exact, exact - s2 * (0.5 * d).sin().powi(2) * d.sin() / 3.0)
}

#[test]
fn coning_drift_is_removed_by_the_two_sample_term() {
    let (a, w) = (0.02, 2.0 * PI * 4.0);
    let m = Coning { a, w };
    let err = fly(&m).fixed_rows::<3>(6).into_owned();
    let (without, residual) = coning_per_step(a, w * DT);
    // The drift is about the body x axis, whose mean direction over the cone is cos(a) x_ned.
    let n = STEPS as f64 * a.cos();
    let (without, residual) = (without * n, residual * n);
    eprintln!("coning: attitude error {err:?}, closed form {residual:e} (uncorrected {without:e})");
    assert!(residual < without / 50.0, "the closed forms: the correction removes most of it");
    // The two-sample algorithm leaves its own residual, on the axis, and nothing else.
    assert!((err.x - residual).abs() < 0.1 * residual, "drift {} vs closed form {residual}", err.x);
    assert!(err.fixed_rows::<2>(1).norm() < 0.1 * residual, "off-axis {err:?}");
}

#[test]
fn sculling_error_is_removed_by_the_two_sample_term() {
    let (t0, acc, w) = (0.02, 5.0, 2.0 * PI * 4.0);
    let m = Sculling { t0, acc, w };
    let err = fly(&m);
    let amp = t0 * acc;
    let d = w * DT;
    let without = 0.5 * amp * (1.0 - d.sin() / d);
    let residual = without - amp * (0.5 * d).sin().powi(2) * d.sin() / (3.0 * d);
    let (without, residual) = (without * STEPS as f64 * DT, residual * STEPS as f64 * DT);
    let v = [err[3], err[4], err[5]];
    eprintln!("sculling: velocity error {v:?}, closed form -{residual:e} (uncorrected -{without:e})");
    assert!(residual < without / 50.0);
    // The east velocity falls short by the residual rectification.
    assert!((v[1] + residual).abs() < 0.15 * residual, "east {} vs closed form -{residual}", v[1]);
    assert!(v[0].hypot(v[2]) < 0.15 * residual, "north and down {v:?}");
}

#[test]
fn increments_reproduce_the_prescribed_attitude() {
    // The test's own truth: composing many exact sub-increments gives back the coning attitude.
    let m = Coning { a: 0.02, w: 2.0 * PI * 4.0 };
    let mut q = m.attitude(0.0).0;
    let n = 2000;
    for k in 0..n {
        let t = k as f64 * DT / n as f64 * 25.0;
        let h = DT / n as f64 * 25.0;
        let (_, w_nb) = m.attitude(t + 0.5 * h);
        q *= crate::attitude::quat_from_rotvec(&(w_nb * h));
    }
    let back = m.attitude(25.0 * DT).0;
    assert!(q.angle_to(&back) < 1e-8, "{}", q.angle_to(&back));
}

#[test]
fn coning_with_alternating_steps_rescales_the_previous_increment() {
    // Steps of h and h/2 in turn. The previous increment rescaled to the current length stands
    // for an interval whose midpoint is (h_prev + h) / 2 before the current one's instead of h:
    // to leading order the correction of a long step is 3/4 of what it needs and that of a short
    // step 3/2, leaving (1 + 1/8 - 3/4 - 3/16) / (1 + 1/8) = 1/6 of the uncorrected drift (1/3
    // without the rescaling).
    let (a, w) = (0.02, 2.0 * PI * 4.0);
    let m = Coning { a, w };
    let err = fly_steps(&m, &[DT, DT / 2.0]).fixed_rows::<3>(6).into_owned();
    let pairs = (STEPS / 2) as f64 * a.cos();
    let without = (coning_per_step(a, w * DT).0 + coning_per_step(a, w * DT / 2.0).0) * pairs;
    let fraction = err.x / without;
    eprintln!("alternating steps: drift {:e}, {fraction} of the uncorrected {without:e}", err.x);
    assert!((fraction - 1.0 / 6.0).abs() < 0.03, "{fraction}");
}

#[test]
fn coning_after_a_longer_step_uses_the_rescaled_previous_increment() {
    // Body rate a + b t. Over a step of length h after one of length p the exact coning term is
    // (a x b) h^3 / 12; the previous increment rescaled by h / p gives (a x b) h^2 (h + p) / 24.
    // Steps 2h then h: the first has no previous increment and misses (a x b) (2h)^3 / 12, the
    // second over-corrects by h^3 / 24: the attitude is off by 15/24 h^3 (a x b) against a
    // reference run in 2000 small steps. Rescaling by p / h instead would leave 3/12 h^3.
    let (a, b, h) = (Vector3::new(0.5, 0.0, 0.0), Vector3::new(0.0, 2.0, 0.0), 0.01);
    let inc = |t0: f64, t1: f64| ImuIncrement {
        dtheta: a * (t1 - t0) + b * (0.5 * (t1 * t1 - t0 * t0)),
        dvel: Vector3::new(0.0, 0.0, -9.8) * (t1 - t0),
        dt: t1 - t0,
    };
    let (ins, reference) = steps_2h_then_h_against_reference(inc, h);
    // Body-frame attitude difference, computed minus reference: the missing coning term.
    let q = reference.state.q_nb.inverse() * ins.state.q_nb;
    let err = crate::attitude::rotvec_from_quat(&q);
    let expect = a.cross(&b) * (-15.0 / 24.0 * h * h * h);
    eprintln!("unequal steps: attitude error {err:?}, expected {expect:?}");
    assert!((err - expect).norm() < 0.05 * expect.norm(), "{err:?} vs {expect:?}");
}

#[test]
fn sculling_after_a_longer_step_uses_the_rescaled_previous_increment() {
    // Constant rate a, specific force c + d t (c along a, so that the second-order rotation of c
    // takes no part): the exact sculling term of a step of length h is
    // (a x d) h^3 / 12, the two-sample term with the rescaled previous increment
    // (a x d) h^2 (h + p) / 24; as for coning, steps 2h then h leave -15/24 h^3 (a x d).
    let (a, c, d, h) =
        (Vector3::new(0.0, 0.0, 1.0), Vector3::new(0.0, 0.0, -9.8), Vector3::new(5.0, 0.0, 0.0), 0.01);
    let inc = |t0: f64, t1: f64| ImuIncrement {
        dtheta: a * (t1 - t0),
        dvel: c * (t1 - t0) + d * (0.5 * (t1 * t1 - t0 * t0)),
        dt: t1 - t0,
    };
    let (ins, reference) = steps_2h_then_h_against_reference(inc, h);
    let err = ins.state.v_ned - reference.state.v_ned;
    // Resolved at the start attitude (the body turns 0.03 rad over the two steps).
    let expect = truth(&Coning { a: 0.0, w: 0.0 }, 0.0).q_nb * a.cross(&d) * (-15.0 / 24.0 * h * h * h);
    eprintln!("unequal steps: velocity error {err:?}, expected {expect:?}");
    assert!((err - expect).norm() < 0.05 * expect.norm(), "{err:?} vs {expect:?}");
}

/// The strapdown after a step of 2h then one of h over the increments `inc(t0, t1)`, and a
/// reference strapdown over the same 3h in 2000 small steps, both from rest, level.
fn steps_2h_then_h_against_reference(
    inc: impl Fn(f64, f64) -> ImuIncrement,
    h: f64,
) -> (Strapdown, Strapdown) {
    let start = truth(&Coning { a: 0.0, w: 0.0 }, 0.0);
    let mut ins = Strapdown::new(start, MODEL);
    ins.step(&inc(0.0, 2.0 * h));
    ins.step(&inc(2.0 * h, 3.0 * h));
    let mut reference = Strapdown::new(start, MODEL);
    let n = 2000;
    for k in 0..n {
        let t = 3.0 * h * k as f64 / n as f64;
        reference.step(&inc(t, t + 3.0 * h / n as f64));
    }
    (ins, reference)
}
