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
