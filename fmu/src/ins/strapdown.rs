//! The strapdown mechanization in NED.
//!
//! Attitude: rotation-vector update with the two-sample ("one plus previous") coning correction
//! `phi = dtheta_k + dtheta_{k-1} x dtheta_k / 12`, and the navigation-frame rotation
//! `zeta = (omega_ie + omega_en) dt` at the interval midpoint.
//! Velocity: rotation compensation `dtheta x dv / 2` plus the two-sample sculling correction
//! `(dtheta_{k-1} x dv_k + dv_{k-1} x dtheta_k) / 12`, resolved with `(I - [zeta x]/2) C_b^n`,
//! and gravity / Coriolis at the midpoint.
//! Position: trapezoidal integration of the velocity.
//!
//! Why this scheme: a co-simulation step delivers one increment pair per step, so the
//! one-plus-previous-sample algorithms (Savage; Shin) give second-order coning and sculling
//! accuracy without needing sub-samples, and they are exact for rates and specific forces varying
//! linearly over two steps. Midpoint quantities are extrapolated from the change over the last
//! step rather than stored history, so a filter correction of the state needs no bookkeeping.

use super::state::{ImuIncrement, NavState};
use crate::attitude::quat_from_rotvec;
use crate::earth::{
    earth_rate_ned_with, gravity_ned_with_sin, transport_rate_ned_with, Geodetic, GravityModel, Radii,
};
use nalgebra::{Matrix3, Vector3};

/// Kinematic by-products of one step, which the error-state filter needs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepKinematics {
    /// Mean specific force over the step, NED (m/s^2).
    pub f_ned: Vector3<f64>,
    /// Mean angular rate w.r.t. inertial space, body axes (rad/s).
    pub omega_ib_b: Vector3<f64>,
    /// Body-to-NED attitude matrix at the start of the step.
    pub c_bn: Matrix3<f64>,
    /// Length of the step (s).
    pub dt: f64,
}

/// Change of the state over the last step, used to extrapolate midpoint values.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
struct Trend {
    dlat: f64,
    dalt: f64,
    dv: Vector3<f64>,
    dt: f64,
}

/// The strapdown integrator: the state plus what the next step needs from the last.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Strapdown {
    /// The current navigation state.
    pub state: NavState,
    gravity: GravityModel,
    prev: Option<ImuIncrement>,
    trend: Option<Trend>,
}

impl Strapdown {
    /// An integrator starting at `state`, using `gravity` for the gravity vector.
    pub fn new(state: NavState, gravity: GravityModel) -> Self {
        Strapdown { state, gravity, prev: None, trend: None }
    }

    /// The gravity model in use.
    pub fn gravity_model(&self) -> GravityModel {
        self.gravity
    }

    /// Advance the state over one IMU interval. `inc.dt` must be positive and finite.
    pub fn step(&mut self, inc: &ImuIncrement) -> StepKinematics {
        let dt = inc.dt;
        let inv_dt = 1.0 / dt;
        let s = self.state;
        let (dth, dv) = (inc.dtheta, inc.dvel);

        // Previous increments rescaled to this interval's length (equal in the usual case).
        let (pth, pdv) = match self.prev {
            Some(p) if p.dt == dt => (p.dtheta, p.dvel),
            Some(p) if p.dt > 0.0 => (p.dtheta * (dt / p.dt), p.dvel * (dt / p.dt)),
            _ => (Vector3::zeros(), Vector3::zeros()),
        };

        // Midpoint extrapolation of latitude, height and velocity.
        let (lat_m, alt_m, v_m) = match self.trend {
            Some(t) => {
                let k = 0.5 * dt / t.dt;
                (s.pos.lat + k * t.dlat, s.pos.alt + k * t.dalt, s.v_ned + k * t.dv)
            }
            None => (s.pos.lat, s.pos.alt, s.v_ned),
        };
        // One sine and cosine of the latitude serve the radii, the rates and gravity.
        let (sin_m, cos_m) = lat_m.sin_cos();
        let radii = Radii::from_sin_lat(sin_m);
        let w_ie = earth_rate_ned_with(sin_m, cos_m);
        let w_en = transport_rate_ned_with(sin_m / cos_m, alt_m, &v_m, &radii);
        let g = gravity_ned_with_sin(self.gravity, &Geodetic::new(lat_m, s.pos.lon, alt_m), sin_m);
        let zeta = (w_ie + w_en) * dt;

        // Velocity.
        let rotation = 0.5 * dth.cross(&dv);
        let sculling = (pth.cross(&dv) + pdv.cross(&dth)) * (1.0 / 12.0);
        let c_bn = s.q_nb.to_rotation_matrix().into_inner();
        // (I - [zeta x] / 2) C_b^n dv_b, as C dv - zeta x (C dv) / 2 (two products, not three).
        let dv_n = c_bn * (dv + rotation + sculling);
        let dv_f_n = dv_n - 0.5 * zeta.cross(&dv_n);
        let dv_g = (g - (2.0 * w_ie + w_en).cross(&v_m)) * dt;
        let v_new = s.v_ned + dv_f_n + dv_g;

        // Position (trapezoidal).
        let alt_new = s.pos.alt - 0.5 * (s.v_ned.z + v_new.z) * dt;
        let alt_mid = 0.5 * (s.pos.alt + alt_new);
        let lat_new = s.pos.lat + 0.5 * (s.v_ned.x + v_new.x) / (radii.meridian + alt_mid) * dt;
        let lat_mid: f64 = 0.5 * (s.pos.lat + lat_new);
        // cos(lat_mid) from cos(lat_m): they differ by the extrapolation error of the midpoint,
        // at most a step's change of latitude (< 1e-5 rad), where the series through d^3 is
        // exact to double precision.
        let d = lat_mid - lat_m;
        let cos_mid = if d.abs() < 1e-4 {
            cos_m * (1.0 - 0.5 * d * d) - sin_m * d * (1.0 - d * d * (1.0 / 6.0))
        } else {
            lat_mid.cos()
        };
        let lon_new = s.pos.lon + 0.5 * (s.v_ned.y + v_new.y) / ((radii.transverse + alt_mid) * cos_mid) * dt;

        // Attitude.
        let phi = dth + pth.cross(&dth) * (1.0 / 12.0);
        let q_new = quat_from_rotvec(&-zeta) * s.q_nb * quat_from_rotvec(&phi);

        self.state = NavState {
            pos: Geodetic::new(lat_new, wrap_lon(lon_new), alt_new),
            v_ned: v_new,
            q_nb: nalgebra::UnitQuaternion::new_normalize(q_new.into_inner()),
        };
        self.trend =
            Some(Trend { dlat: lat_new - s.pos.lat, dalt: alt_new - s.pos.alt, dv: v_new - s.v_ned, dt });
        self.prev = Some(*inc);
        StepKinematics { f_ned: dv_f_n * inv_dt, omega_ib_b: dth * inv_dt, c_bn, dt }
    }
}

/// Longitude wrapped to (-pi, pi].
fn wrap_lon(lon: f64) -> f64 {
    use std::f64::consts::PI;
    if lon > PI {
        lon - 2.0 * PI
    } else if lon <= -PI {
        lon + 2.0 * PI
    } else {
        lon
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::attitude::{dcm_from_euler, Euler, Quat};
    use crate::earth::{earth_rate_ned, gravity_ned};
    use crate::earth::{geodetic_to_ecef, Radii};

    /// Exact increments of an IMU at rest on the Earth at `pos` with attitude `e`.
    fn at_rest(pos: &Geodetic, e: &Euler, model: GravityModel, dt: f64) -> ImuIncrement {
        let c_nb = dcm_from_euler(e).transpose();
        let w = c_nb * earth_rate_ned(pos.lat);
        let f = -(c_nb * gravity_ned(model, pos));
        ImuIncrement { dtheta: w * dt, dvel: f * dt, dt }
    }

    fn start(pos: Geodetic, v: Vector3<f64>, e: &Euler) -> NavState {
        let q = Quat::from_rotation_matrix(&nalgebra::Rotation3::from_matrix_unchecked(dcm_from_euler(e)));
        NavState { pos, v_ned: v, q_nb: q }
    }

    fn horizontal_distance(a: &Geodetic, b: &Geodetic) -> f64 {
        let d = geodetic_to_ecef(a) - geodetic_to_ecef(b);
        let c = crate::earth::ned_to_ecef_matrix(b.lat, b.lon).transpose() * d;
        c.x.hypot(c.y)
    }

    #[test]
    fn stationary_for_one_hour_stays_put() {
        for model in [GravityModel::Normal, GravityModel::J2] {
            let pos = Geodetic::new(45f64.to_radians(), 7f64.to_radians(), 300.0);
            let e = Euler { roll: 0.02, pitch: -0.01, yaw: 1.0 };
            let inc = at_rest(&pos, &e, model, 0.01);
            let mut ins = Strapdown::new(start(pos, Vector3::zeros(), &e), model);
            for _ in 0..360_000 {
                ins.step(&inc);
            }
            let s = ins.state;
            let h = horizontal_distance(&s.pos, &pos);
            assert!(h < 0.02, "{model:?}: drifted {h} m horizontally");
            assert!((s.pos.alt - pos.alt).abs() < 0.02, "{model:?}: alt {}", s.pos.alt);
            assert!(s.v_ned.norm() < 1e-4, "{model:?}: v {:?}", s.v_ned);
            let back = s.euler();
            assert!((back.yaw - e.yaw).abs() < 1e-7 && (back.roll - e.roll).abs() < 1e-7);
        }
    }

    #[test]
    fn schuler_oscillation_of_an_initial_velocity_error() {
        // 0.1 m/s north error at rest: position error oscillates with the Schuler period
        // 2 pi sqrt(R/g) (about 84.4 min) and amplitude dv / omega_s.
        let pos = Geodetic::new(30f64.to_radians(), 0.0, 0.0);
        let e = Euler { roll: 0.0, pitch: 0.0, yaw: 0.0 };
        let model = GravityModel::Normal;
        let inc = at_rest(&pos, &e, model, 0.1);
        let mut ins = Strapdown::new(start(pos, Vector3::new(0.1, 0.0, 0.0), &e), model);
        let r = Radii::at(pos.lat);
        let g = crate::earth::gravity::normal_gravity(pos.lat, 0.0);
        let omega_s = (g / (r.meridian * r.transverse).sqrt()).sqrt();
        let period = 2.0 * std::f64::consts::PI / omega_s;
        let (mut max_err, mut t) = (0.0f64, 0.0);
        let mut err_at_quarter = 0.0;
        while t < period {
            ins.step(&inc);
            t += 0.1;
            let d = horizontal_distance(&ins.state.pos, &pos);
            max_err = max_err.max(d);
            if (t - period / 4.0).abs() < 0.05 {
                err_at_quarter = d;
            }
        }
        let amplitude = 0.1 / omega_s;
        assert!((max_err - amplitude).abs() < 0.03 * amplitude, "{max_err} vs {amplitude}");
        assert!((err_at_quarter - amplitude).abs() < 0.03 * amplitude);
        let end = horizontal_distance(&ins.state.pos, &pos);
        assert!(end < 0.05 * amplitude, "back near the start after one period: {end}");
    }

    #[test]
    fn constant_velocity_east_on_the_equator_follows_the_great_circle() {
        // Flying east at 100 m/s along the equator, level and heading east: the body turns with
        // the transport rate; exact inputs must keep the state on the equator at 100 m/s.
        let model = GravityModel::J2;
        let (v, alt, dt) = (100.0, 1000.0, 0.01);
        let rn = Radii::at(0.0).transverse + alt;
        let omega_en = v / rn; // about north
        let w_n = Vector3::new(crate::earth::wgs84::OMEGA_IE + omega_en, 0.0, 0.0);
        let e = Euler { roll: 0.0, pitch: 0.0, yaw: std::f64::consts::FRAC_PI_2 };
        let c_nb = dcm_from_euler(&e).transpose();
        let mut ins =
            Strapdown::new(start(Geodetic::new(0.0, 0.0, alt), Vector3::new(0.0, v, 0.0), &e), model);
        let mut t = 0.0;
        for _ in 0..30_000 {
            // Specific force balances gravity and the centripetal/Coriolis terms of the motion.
            let g = gravity_ned(model, &ins.state.pos);
            let w_ie = earth_rate_ned(0.0);
            let acc = (2.0 * w_ie + Vector3::new(omega_en, 0.0, 0.0)).cross(&Vector3::new(0.0, v, 0.0));
            let f = c_nb * (acc - g);
            ins.step(&ImuIncrement { dtheta: c_nb * w_n * dt, dvel: f * dt, dt });
            t += dt;
        }
        let s = ins.state;
        let expected_lon = v * t / rn;
        assert!(
            (s.pos.lon - expected_lon).abs() * rn < 0.5,
            "along track {}",
            (s.pos.lon - expected_lon) * rn
        );
        assert!(s.pos.lat.abs() * rn < 0.5 && (s.pos.alt - alt).abs() < 0.5);
        assert!((s.v_ned - Vector3::new(0.0, v, 0.0)).norm() < 1e-3);
    }

    #[test]
    fn longitude_wraps_into_the_half_open_interval() {
        use std::f64::consts::PI;
        assert_eq!(wrap_lon(PI + 0.25), -PI + 0.25);
        assert_eq!(wrap_lon(-PI - 0.25), PI - 0.25);
        assert_eq!(wrap_lon(PI), PI);
        assert_eq!(wrap_lon(-PI), PI);
        assert_eq!(wrap_lon(1.0), 1.0);
    }

    #[test]
    fn step_kinematics_report_the_step() {
        let pos = Geodetic::new(0.7, -0.4, 800.0);
        let e = Euler { roll: 0.1, pitch: 0.2, yaw: -1.0 };
        let mut ins = Strapdown::new(start(pos, Vector3::new(30.0, 5.0, -1.0), &e), GravityModel::J2);
        assert_eq!(ins.gravity_model(), GravityModel::J2);
        let (gyro, accel, dt) = (Vector3::new(0.01, -0.02, 0.03), Vector3::new(0.5, -0.2, -9.7), 0.02);
        let c0 = dcm_from_euler(&e);
        let k = ins.step(&ImuIncrement::from_rates(gyro, accel, dt));
        assert_eq!(k.dt, dt);
        assert!((k.c_bn - c0).norm() < 1e-12);
        assert!((k.omega_ib_b - gyro).norm() < 1e-15);
        // The mean specific force in NED: C f, rotated by half the step's turn (< 1e-3 here).
        assert!((k.f_ned - c0 * accel).norm() < 1e-3 * accel.norm(), "{:?}", k.f_ned - c0 * accel);
    }
}
