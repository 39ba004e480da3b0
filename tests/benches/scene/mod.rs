//! The C-ABI benchmark's scene, computed here with the FMU crate's WGS84 constants but its own
//! formulas (normal gravity, light time with the Earth-rotation correction): a level aircraft flying east at
//! 50 m/s along the parallel of the paper's route (32.9 N, 1219 m), its exact 100 Hz IMU
//! increments, and exact raw GNSS channels of up to 12 satellites ~21,000 km away along fixed
//! azimuth/elevation directions, with a drifting receiver clock.

use gpsins::earth::wgs84::{A, B, C_LIGHT, E2, F, GAMMA_E, GM, OMEGA_IE as OMEGA, SOMIGLIANA_K};

/// IMU interval (s).
pub const DT: f64 = 0.01;
#[path = "../../../fmu/benches/scene/flight.rs"]
mod flight;
pub use flight::{ALT, LAT_DEG, LON_DEG, SPEED};
use flight::{CLOCK_BIAS, CLOCK_DRIFT, SKY};
/// Number of channels.
pub use gpsins::fmi2::variables::CHANNELS;

type V3 = [f64; 3];

fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn scale(a: V3, k: f64) -> V3 {
    [a[0] * k, a[1] * k, a[2] * k]
}
fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: V3, b: V3) -> V3 {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
fn norm(a: V3) -> f64 {
    dot(a, a).sqrt()
}
/// Rotation about the Earth axis by `angle` (a vector given in a frame turned by `angle`).
fn rot_z(a: V3, angle: f64) -> V3 {
    let (s, c) = angle.sin_cos();
    [c * a[0] + s * a[1], -s * a[0] + c * a[1], a[2]]
}

fn lat() -> f64 {
    LAT_DEG.to_radians()
}

fn prime_vertical() -> f64 {
    A / (1.0 - E2 * lat().sin().powi(2)).sqrt()
}

/// Longitude (rad) at time `t`.
fn lon(t: f64) -> f64 {
    LON_DEG.to_radians() + SPEED * t / ((prime_vertical() + ALT) * lat().cos())
}

/// Latitude and longitude (deg) of the aircraft at time `t` (the truth a PVT receiver reports;
/// the antenna is at the IMU).
#[allow(dead_code)] // used by the master-pattern benchmark only
pub fn geodetic_deg(t: f64) -> (f64, f64) {
    (LAT_DEG, lon(t).to_degrees())
}

/// NED unit vectors (north, east, down) in ECEF at longitude `lon`.
fn ned_axes(lon: f64) -> [V3; 3] {
    let (sl, cl) = lat().sin_cos();
    let (so, co) = lon.sin_cos();
    [[-sl * co, -sl * so, cl], [-so, co, 0.0], [-cl * co, -cl * so, -sl]]
}

fn ned_to_ecef(v: V3, lon: f64) -> V3 {
    let [n, e, d] = ned_axes(lon);
    add(add(scale(n, v[0]), scale(e, v[1])), scale(d, v[2]))
}

fn ecef(lon: f64) -> V3 {
    let (sl, cl) = lat().sin_cos();
    let (so, co) = lon.sin_cos();
    let rn = prime_vertical();
    [(rn + ALT) * cl * co, (rn + ALT) * cl * so, (rn * (1.0 - E2) + ALT) * sl]
}

/// WGS84 normal gravity with the second-order height correction (the FMU's gravity_model 0).
fn normal_gravity() -> f64 {
    let s2 = lat().sin().powi(2);
    let m = OMEGA * OMEGA * A * A * B / GM;
    let g0 = GAMMA_E * (1.0 + SOMIGLIANA_K * s2) / (1.0 - E2 * s2).sqrt();
    g0 * (1.0 - 2.0 / A * (1.0 + F + m - 2.0 * F * s2) * ALT + 3.0 * ALT * ALT / (A * A))
}

/// The exact increments (the same every step), body FRD with the body heading east, level:
/// x_body = east, y_body = south, z_body = down. Returns dtheta, dvel.
pub fn imu() -> [f64; 6] {
    let (sl, cl) = lat().sin_cos();
    let w_ie = [OMEGA * cl, 0.0, -OMEGA * sl];
    let rn = prime_vertical() + ALT;
    // Transport rate of a purely eastward velocity (no north component).
    let w_en = [SPEED / rn, 0.0, -SPEED * sl / cl / rn];
    let v = [0.0, SPEED, 0.0];
    let f = sub(cross(add(scale(w_ie, 2.0), w_en), v), [0.0, 0.0, normal_gravity()]);
    let w = add(w_ie, w_en);
    // NED -> body for yaw 90 deg: x_b = e, y_b = -n, z_b = d.
    let body = |a: V3| [a[1], -a[0], a[2]];
    let (th, dv) = (scale(body(w), DT), scale(body(f), DT));
    [th[0], th[1], th[2], dv[0], dv[1], dv[2]]
}

/// Receiver clock bias (m) and drift (m/s) at `t`.
fn clock(t: f64) -> (f64, f64) {
    (CLOCK_BIAS + CLOCK_DRIFT * t, CLOCK_DRIFT)
}

/// One epoch's channel inputs in the FMU's order (`svK_pr, prr, x, y, z, vx, vy, vz` for
/// K = 1..12), the PRNs and the valid flags; channels past `n` are empty.
pub struct Epoch {
    /// 8 Real inputs per channel.
    pub reals: [f64; 8 * CHANNELS],
    /// `svK_prn`.
    pub prn: [i32; CHANNELS],
    /// `svK_valid`.
    pub valid: [i32; CHANNELS],
}

/// The exact raw epoch at time `t` with the first `n` satellites of the sky.
pub fn epoch(t: f64, n: usize) -> Epoch {
    let r0 = ecef(LON_DEG.to_radians());
    let axes0 = ned_axes(LON_DEG.to_radians());
    let r = ecef(lon(t));
    let v = ned_to_ecef([0.0, SPEED, 0.0], lon(t));
    let w = [0.0, 0.0, OMEGA];
    let (bias, drift) = clock(t);
    let mut e = Epoch { reals: [0.0; 8 * CHANNELS], prn: [0; CHANNELS], valid: [0; CHANNELS] };
    for (k, (az, el)) in SKY.iter().take(n).enumerate() {
        let (az, el) = (az.to_radians(), el.to_radians());
        let u = [el.cos() * az.cos(), el.cos() * az.sin(), -el.sin()];
        let u = add(add(scale(axes0[0], u[0]), scale(axes0[1], u[1])), scale(axes0[2], u[2]));
        // The satellite at reception, in ECEF at the reception time; its ECEF velocity.
        let p = add(r0, scale(u, 2.1e7));
        let vs = scale([-p[1], p[0], 0.3 * p[2]], 3000.0 / norm([-p[1], p[0], 0.3 * p[2]]));
        let tau = norm(sub(p, r)) / C_LIGHT;
        // As transmitted: ECEF at the transmission time, which the Earth has turned back from.
        let pos = rot_z(p, -OMEGA * tau);
        let d = sub(p, r);
        let range = norm(d);
        let los = scale(d, 1.0 / range);
        let v_sat = rot_z(add(vs, cross(w, pos)), OMEGA * tau);
        let sat_rate = dot(los, v_sat);
        let rate = (sat_rate - dot(los, add(v, cross(w, r)))) / (1.0 + sat_rate / C_LIGHT);
        let ch = &mut e.reals[8 * k..8 * k + 8];
        ch.copy_from_slice(&[range + bias, rate + drift, pos[0], pos[1], pos[2], vs[0], vs[1], vs[2]]);
        e.prn[k] = k as i32 + 1;
        e.valid[k] = 1;
    }
    e
}

/// Parameter values by name.
pub type Named<T> = Vec<(&'static str, T)>;

/// The FMU parameters of the scene for `mode` (the paper study's "low" level): the Real and the
/// Integer ones.
pub fn params(mode: i32) -> (Named<f64>, Named<i32>) {
    let reals = vec![
        ("init_lat", LAT_DEG),
        ("init_lon", LON_DEG),
        ("init_alt", ALT),
        ("init_vn", 0.0),
        ("init_ve", SPEED),
        ("init_vd", 0.0),
        ("init_roll", 0.0),
        ("init_pitch", 0.0),
        ("init_yaw", 90.0),
        ("init_pos_sd", 5.0),
        ("init_vel_sd", 0.1),
        ("init_att_sd", 0.1),
        ("init_yaw_sd", 0.5),
        ("imu_gyro_noise", 1.45e-6),
        ("imu_accel_noise", 8.3e-5),
        ("imu_gyro_bias_sd", 7.3e-8),
        ("imu_accel_bias_sd", 4.9e-4),
        ("imu_gyro_bias_tau", 10_800.0),
        ("imu_accel_bias_tau", 10_800.0),
        ("gnss_pr_sd", 0.72),
        ("gnss_prr_sd", 0.05),
        ("gnss_pr_bias_sd", 2.0),
        ("gnss_pr_bias_tau", 1800.0),
        ("clock_bias_noise", 0.095),
        ("clock_drift_noise", 0.19),
        ("elevation_mask", 10.0),
        ("gate_sigma", 5.0),
    ];
    (reals, vec![("mode", mode), ("gravity_model", 0)])
}
