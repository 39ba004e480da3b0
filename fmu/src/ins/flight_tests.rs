//! Whole flights through [`Strapdown::step`] whose answer is known without the mechanization:
//! a parallel of latitude flown level, and the order of convergence with the step length.

use super::{ImuIncrement, NavState, Strapdown};
use crate::earth::{earth_rate_ned, gravity_ned, transport_rate_ned, Geodetic, GravityModel, Radii};
use crate::filter::nav_error::nav_error;
use nalgebra::{UnitQuaternion, Vector3};
use std::f64::consts::PI;

const DT: f64 = 0.01;
const STEPS: usize = 6000;
const MODEL: GravityModel = GravityModel::Normal;

/// Velocity and position error (m/s, m) after 60 s of a turning, accelerating flight with
/// constant IMU rates at step `dt`, against the same flight at `dt / 32`.
fn convergence_error(dt: f64) -> (f64, f64) {
    let run = |h: f64| {
        let start = NavState {
            pos: Geodetic::new(0.6, 0.2, 1000.0),
            v_ned: Vector3::new(100.0, 20.0, -1.0),
            q_nb: UnitQuaternion::from_euler_angles(0.1, 0.05, 0.3),
        };
        let mut ins = Strapdown::new(start, MODEL);
        let inc = ImuIncrement::from_rates(Vector3::new(0.02, -0.01, 0.05), Vector3::new(2.0, 0.5, -9.9), h);
        for _ in 0..(60.0 / h).round() as usize {
            ins.step(&inc);
        }
        ins.state
    };
    let (a, b) = (run(dt), run(dt / 32.0));
    let e = nav_error(&a, &b);
    (e.fixed_rows::<3>(3).norm(), e.fixed_rows::<3>(0).norm())
}

#[test]
fn the_mechanization_converges_at_second_order() {
    // Constant rates and specific force make the two-sample terms exact, so what is left is the
    // midpoint treatment of gravity, Coriolis and the frame rotation: second order, the error
    // falls by four when the step halves. A first-order slip (a midpoint taken at the start of
    // the step, a missing half) halves it only.
    let (v1, p1) = convergence_error(0.04);
    let (v2, p2) = convergence_error(0.02);
    eprintln!("convergence: velocity {v1:e} -> {v2:e}, position {p1:e} -> {p2:e}");
    assert!((3.0..5.0).contains(&(v1 / v2)), "velocity order {}", (v1 / v2).log2());
    assert!((3.0..5.0).contains(&(p1 / p2)), "position order {}", (p1 / p2).log2());
}

#[test]
fn flying_east_along_a_parallel_keeps_latitude_speed_and_heading() {
    // Level, heading east at 100 m/s at latitude 0.6 and 1000 m: the NED frame turns with
    // omega_en = (v / (R_N + h), 0, -v tan(lat) / (R_N + h)); the body holds its NED attitude, so
    // the gyros see omega_ie + omega_en and the accelerometers (2 omega_ie + omega_en) x v - g.
    let (lat, alt, v) = (0.6, 1000.0, Vector3::new(0.0, 100.0, 0.0));
    let p = Geodetic::new(lat, 0.2, alt);
    let q = UnitQuaternion::from_euler_angles(0.0, 0.0, PI / 2.0);
    let w_ie = earth_rate_ned(lat);
    let w_en = transport_rate_ned(lat, alt, &v, &Radii::at(lat));
    let c_nb = q.inverse();
    let f = c_nb * ((2.0 * w_ie + w_en).cross(&v) - gravity_ned(MODEL, &p));
    let inc = ImuIncrement::from_rates(c_nb * (w_ie + w_en), f, DT);
    let mut ins = Strapdown::new(NavState { pos: p, v_ned: v, q_nb: q }, MODEL);
    for _ in 0..STEPS {
        ins.step(&inc);
    }
    let s = ins.state;
    let rn = Radii::at(lat).transverse + alt;
    let lon = 0.2 + v.y * STEPS as f64 * DT / (rn * lat.cos());
    assert!((s.pos.lat - lat).abs() * rn < 0.01 && (s.pos.alt - alt).abs() < 0.01, "{:?}", s.pos);
    assert!(
        (s.pos.lon - lon).abs() * rn * lat.cos() < 0.01,
        "along track {} m",
        (s.pos.lon - lon) * rn * lat.cos()
    );
    assert!((s.v_ned - v).norm() < 1e-4, "{:?}", s.v_ned - v);
    assert!(s.q_nb.angle_to(&q) < 1e-8, "heading {}", s.q_nb.angle_to(&q));
}

#[test]
fn flying_north_along_a_meridian_follows_the_meridian_radius() {
    // Level, heading north at 150 m/s and 10 km: latitude runs at v / (R_M(lat) + h), so the
    // height in the meridian radius matters (2 h / R_M = 0.3 % of the latitude change, 30 m
    // here). The body holds its NED attitude; each step's increments are the rates at the true
    // midpoint of the step (NED turns at omega_ie + omega_en, the accelerometers see
    // (2 omega_ie + omega_en) x v - g); the truth's latitude is integrated by RK4.
    let (alt, v) = (10_000.0, Vector3::new(150.0, 0.0, 0.0));
    let lat_rate = |lat: f64| v.x / (Radii::at(lat).meridian + alt);
    let q = UnitQuaternion::identity();
    let start = Geodetic::new(0.6, 0.2, alt);
    let mut ins = Strapdown::new(NavState { pos: start, v_ned: v, q_nb: q }, MODEL);
    let mut lat = start.lat;
    for _ in 0..STEPS {
        let k1 = lat_rate(lat);
        let k2 = lat_rate(lat + 0.5 * DT * k1);
        let k3 = lat_rate(lat + 0.5 * DT * k2);
        let k4 = lat_rate(lat + DT * k3);
        let mid = lat + 0.5 * DT * k2;
        let p = Geodetic::new(mid, 0.2, alt);
        let (w_ie, w_en) = (earth_rate_ned(mid), transport_rate_ned(mid, alt, &v, &Radii::at(mid)));
        let f = (2.0 * w_ie + w_en).cross(&v) - gravity_ned(MODEL, &p);
        ins.step(&ImuIncrement::from_rates(w_ie + w_en, f, DT));
        lat += DT / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    let s = ins.state;
    let rm = Radii::at(lat).meridian + alt;
    assert!((s.pos.lat - lat).abs() * rm < 0.05, "along track {} m", (s.pos.lat - lat) * rm);
    assert!((s.pos.alt - alt).abs() < 0.05 && (s.pos.lon - 0.2).abs() * rm < 0.05, "{:?}", s.pos);
    assert!((s.v_ned - v).norm() < 1e-3, "{:?}", s.v_ned - v);
}
