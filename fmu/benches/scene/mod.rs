//! The benchmarks' scene, built with the crate's own models so every measurement is exact and
//! nothing is refused by the gate: a level aircraft flying east at 50 m/s along the parallel of
//! the paper's route (32.9 N, 1219 m), at 100 Hz IMU, seen by up to 12 satellites ~21,000 km
//! away along fixed azimuth/elevation directions, with a drifting receiver clock.

#![allow(dead_code)] // each bench uses a part of the scene

use gpsins::attitude::{dcm_from_euler, Euler, Quat};
use gpsins::earth::{
    earth_rate_ned, geodetic_to_ecef, gravity_ned, ned_to_ecef_matrix, transport_rate_ned, wgs84, Geodetic,
    GravityModel, Radii,
};
use gpsins::gnss::{line_of_sight, RawEpoch, SatObs};
use gpsins::ins::{ImuIncrement, NavState};
use gpsins::navigator::{Alignment, ImuInput, InitialState, Mode, NavConfig, SensorModel};
use nalgebra::{Matrix3, Rotation3, Vector3};

/// IMU interval (s): 100 Hz.
pub const DT: f64 = 0.01;
/// IMU steps per GNSS epoch: 1 Hz GNSS.
pub const STEPS_PER_EPOCH: usize = 100;
/// Gravity model of the scene and of the navigator.
pub const GRAVITY: GravityModel = GravityModel::Normal;

mod flight;
use flight::{ALT, CLOCK_BIAS, CLOCK_DRIFT, SKY, SPEED};

const LAT: f64 = flight::LAT_DEG * std::f64::consts::PI / 180.0;
const LON: f64 = flight::LON_DEG * std::f64::consts::PI / 180.0;

/// The true navigation state at time `t` (s): constant NED velocity east, level, heading east.
pub fn truth(t: f64) -> NavState {
    let rn = Radii::at(LAT).transverse + ALT;
    let lon = LON + SPEED * t / (rn * LAT.cos());
    let e = Euler { roll: 0.0, pitch: 0.0, yaw: std::f64::consts::FRAC_PI_2 };
    let q_nb = Quat::from_rotation_matrix(&Rotation3::from_matrix_unchecked(dcm_from_euler(&e)));
    NavState { pos: Geodetic::new(LAT, lon, ALT), v_ned: Vector3::new(0.0, SPEED, 0.0), q_nb }
}

/// North, east, down error (m) of a solution's position (rad, rad, m) against the truth at `t`.
pub fn ned_error(lat: f64, lon: f64, alt: f64, t: f64) -> Vector3<f64> {
    let truth = truth(t).pos;
    let r = Radii::at(truth.lat);
    Vector3::new(
        (lat - truth.lat) * (r.meridian + truth.alt),
        (lon - truth.lon) * (r.transverse + truth.alt) * truth.lat.cos(),
        truth.alt - alt,
    )
}

/// The exact increments of that flight (the same every step): the body turns with the
/// navigation frame, and the specific force balances gravity, Coriolis and transport terms.
pub fn imu() -> ImuIncrement {
    let s = truth(0.0);
    let c_nb = s.q_nb.inverse().to_rotation_matrix().into_inner();
    let w_ie = earth_rate_ned(LAT);
    let w_en = transport_rate_ned(LAT, ALT, &s.v_ned, &Radii::at(LAT));
    let f_ned = (2.0 * w_ie + w_en).cross(&s.v_ned) - gravity_ned(GRAVITY, &s.pos);
    ImuIncrement { dtheta: c_nb * (w_ie + w_en) * DT, dvel: c_nb * f_ned * DT, dt: DT }
}

/// Satellite positions (ECEF at reception) and velocities (ECEF) of the sky.
fn satellites() -> [(Vector3<f64>, Vector3<f64>); 12] {
    let p0 = truth(0.0).pos;
    let c = ned_to_ecef_matrix(p0.lat, p0.lon);
    let r0 = geodetic_to_ecef(&p0);
    SKY.map(|(az, el): (f64, f64)| {
        let (az, el) = (az.to_radians(), el.to_radians());
        let u = c * Vector3::new(el.cos() * az.cos(), el.cos() * az.sin(), -el.sin());
        let p = r0 + u * 2.1e7;
        (p, Vector3::new(-p.y, p.x, 0.3 * p.z).normalize() * 3000.0)
    })
}

/// The raw epoch at time `t` with the first `n` satellites of the sky: exact pseudoranges and
/// rates of the true antenna (at the IMU), satellites given at transmission as a receiver does.
pub fn epoch(t: f64, n: usize) -> RawEpoch {
    let s = truth(t);
    let r = geodetic_to_ecef(&s.pos);
    let v = ned_to_ecef_matrix(s.pos.lat, s.pos.lon) * s.v_ned;
    let mut e = RawEpoch::default();
    for (k, (p, vel)) in satellites().iter().take(n).enumerate() {
        let tau = (p - r).norm() / wgs84::C_LIGHT;
        let (sn, cs) = (wgs84::OMEGA_IE * tau).sin_cos();
        let pos = Matrix3::new(cs, -sn, 0.0, sn, cs, 0.0, 0.0, 0.0, 1.0) * p;
        let obs = SatObs { system: 0, prn: k as i32 + 1, pr: 0.0, prr: 0.0, pos, vel: *vel };
        let los = line_of_sight(&obs, &r, &v);
        let (bias, drift) = clock(t);
        e.channels[k] = Some(SatObs { pr: los.range + bias, prr: los.range_rate + drift, ..obs });
    }
    e
}

/// Receiver clock bias (m) and drift (m/s) at `t`.
pub fn clock(t: f64) -> (f64, f64) {
    (CLOCK_BIAS + CLOCK_DRIFT * t, CLOCK_DRIFT)
}

/// The sensor model of the paper study's "low" Table II level (navigation-grade IMU noise).
pub fn sensors() -> SensorModel {
    SensorModel {
        init_pos_sd: 5.0,
        init_vel_sd: 0.1,
        init_att_sd: 0.1f64.to_radians(),
        init_yaw_sd: 0.5f64.to_radians(),
        gyro_noise: 1.45e-6,
        accel_noise: 8.3e-5,
        gyro_bias_sd: 7.3e-8,
        accel_bias_sd: 4.9e-4,
        gyro_bias_tau: 10_800.0,
        accel_bias_tau: 10_800.0,
        gps_pos_sd: 3.0,
        gps_alt_sd: 5.0,
        gps_vel_sd: 0.1,
        gps_pos_bias_sd: 2.0,
        gps_pos_bias_tau: 600.0,
        pr_sd: 0.72,
        prr_sd: 0.05,
        pr_bias_sd: 2.0,
        pr_bias_tau: 1800.0,
        clock_bias_noise: 0.095,
        clock_drift_noise: 0.19,
        isb_sd: 30.0,
        isb_noise: 0.01,
    }
}

/// A navigator configuration for `mode`, started at the true state.
pub fn config(mode: Mode) -> NavConfig {
    let s = truth(0.0);
    NavConfig {
        mode,
        imu_input: ImuInput::Increments,
        gravity: GRAVITY,
        init: InitialState { pos: s.pos, v_ned: s.v_ned, euler: s.euler() },
        align: Alignment::None,
        align_speed: 3.0,
        imu_mount: Euler { roll: 0.0, pitch: 0.0, yaw: 0.0 },
        imu_time_offset: 0.0,
        gps_vel_latency: 0.0,
        zupt_auto: false,
        nhc_sd: None,
        nhc_learn_frame: false,
        align_time: 60.0,
        sensors: sensors(),
        elevation_mask: 10f64.to_radians(),
        lever_arm: Vector3::zeros(),
        gate_sigma: 5.0,
    }
}
