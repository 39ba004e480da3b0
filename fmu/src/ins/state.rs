//! The navigation state the strapdown integrates, and the IMU increments that drive it.

use crate::attitude::{euler_from_dcm, Euler, Quat};
use crate::earth::Geodetic;
use nalgebra::Vector3;

/// Position, velocity and attitude of the IMU.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct NavState {
    /// Geodetic position of the IMU.
    pub pos: Geodetic,
    /// Earth-relative velocity in NED (m/s).
    pub v_ned: Vector3<f64>,
    /// Attitude: rotation from body (FRD) to NED.
    pub q_nb: Quat,
}

impl NavState {
    /// Euler angles of the attitude.
    pub fn euler(&self) -> Euler {
        euler_from_dcm(self.q_nb.to_rotation_matrix().matrix())
    }
}

/// One IMU sample as increments over an interval of length `dt`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ImuIncrement {
    /// Angular increment of the body w.r.t. inertial space, body axes (rad).
    pub dtheta: Vector3<f64>,
    /// Specific-force (velocity) increment, body axes (m/s).
    pub dvel: Vector3<f64>,
    /// Length of the interval (s).
    pub dt: f64,
}

impl ImuIncrement {
    /// Increments from mean rates held over `dt` (angular rate rad/s, specific force m/s^2).
    pub fn from_rates(gyro: Vector3<f64>, accel: Vector3<f64>, dt: f64) -> Self {
        ImuIncrement { dtheta: gyro * dt, dvel: accel * dt, dt }
    }

    /// True when every component and the interval are finite.
    pub fn is_finite(&self) -> bool {
        let (a, v) = (&self.dtheta, &self.dvel);
        [a.x, a.y, a.z, v.x, v.y, v.z, self.dt].iter().all(|x| x.is_finite())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn increments_from_rates_and_finiteness() {
        let inc = ImuIncrement::from_rates(Vector3::new(1.0, 2.0, 3.0), Vector3::new(-4.0, 5.0, 6.0), 0.5);
        assert_eq!(inc.dtheta, Vector3::new(0.5, 1.0, 1.5));
        assert_eq!(inc.dvel, Vector3::new(-2.0, 2.5, 3.0));
        assert!(inc.is_finite());
        for k in 0..7 {
            let mut bad = inc;
            match k {
                0..3 => bad.dtheta[k] = f64::NAN,
                3..6 => bad.dvel[k - 3] = f64::INFINITY,
                _ => bad.dt = f64::NAN,
            }
            assert!(!bad.is_finite(), "component {k}");
        }
    }

    #[test]
    fn euler_of_the_state() {
        let e = Euler { roll: 0.3, pitch: -0.2, yaw: 2.5 };
        let c = crate::attitude::dcm_from_euler(&e);
        let q = Quat::from_rotation_matrix(&nalgebra::Rotation3::from_matrix_unchecked(c));
        let s = NavState { pos: Geodetic::new(0.0, 0.0, 0.0), v_ned: Vector3::zeros(), q_nb: q };
        let back = s.euler();
        assert!(
            (back.roll - 0.3).abs() < 1e-12
                && (back.pitch + 0.2).abs() < 1e-12
                && (back.yaw - 2.5).abs() < 1e-12
        );
    }
}
