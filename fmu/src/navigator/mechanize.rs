//! Mechanization of one step: the IMU sample checked (a refused one replaced by the last good
//! one), the sensor-bias estimates removed, the strapdown advanced.

use crate::earth::{earth_rate_ned, gravity_ned};
use crate::ins::{ImuIncrement, NavState, StepKinematics, Strapdown};
use nalgebra::Vector3;

/// Largest angular rate accepted from the IMU (rad/s); beyond it a sample is refused.
pub const MAX_ANGULAR_RATE: f64 = 100.0;
/// Largest specific force accepted from the IMU (m/s^2), about 200 g.
pub const MAX_SPECIFIC_FORCE: f64 = 2000.0;

/// The last usable IMU sample and how many were refused.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ImuGuard {
    last_good: Option<ImuIncrement>,
    refused: i32,
}

impl ImuGuard {
    /// `imu` if it is usable; otherwise the last good sample rescaled to this interval (or,
    /// before any, `at_rest`'s), with the reason pushed to `refused`.
    pub fn checked(
        &mut self,
        imu: &ImuIncrement,
        at_rest: impl FnOnce() -> ImuIncrement,
        refused: &mut Vec<String>,
    ) -> ImuIncrement {
        match check_imu(imu) {
            Ok(()) => {
                self.last_good = Some(*imu);
                *imu
            }
            Err(why) => {
                refused.push(why);
                self.refused = self.refused.saturating_add(1);
                match self.last_good {
                    Some(g) => ImuIncrement {
                        dtheta: g.dtheta * (imu.dt / g.dt),
                        dvel: g.dvel * (imu.dt / g.dt),
                        dt: imu.dt,
                    },
                    None => at_rest(),
                }
            }
        }
    }

    /// IMU samples refused so far.
    pub fn refused(&self) -> i32 {
        self.refused
    }
}

/// Estimated sensor biases, removed from the raw increments (closed loop).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SensorBias {
    /// Accelerometer bias, body (m/s^2).
    pub accel: Vector3<f64>,
    /// Gyro bias, body (rad/s).
    pub gyro: Vector3<f64>,
}

impl SensorBias {
    /// `inc` with the biases removed.
    pub fn correct(&self, inc: &ImuIncrement) -> ImuIncrement {
        ImuIncrement {
            dtheta: inc.dtheta - self.gyro * inc.dt,
            dvel: inc.dvel - self.accel * inc.dt,
            dt: inc.dt,
        }
    }
}

/// Advance `ins` over the corrected increment `inc`: the state before the step (the filter's
/// linearization point) and the step's kinematics.
pub fn mechanize(ins: &mut Strapdown, inc: &ImuIncrement) -> (NavState, StepKinematics) {
    let before = ins.state;
    let k = ins.step(inc);
    (before, k)
}

/// Increments of an IMU at rest in `ins`'s current attitude: the fallback when the very first
/// sample is unusable.
pub fn at_rest_increment(ins: &Strapdown, dt: f64) -> ImuIncrement {
    let s = &ins.state;
    let c_nb = s.q_nb.inverse();
    let g = gravity_ned(ins.gravity_model(), &s.pos);
    ImuIncrement { dtheta: c_nb * earth_rate_ned(s.pos.lat) * dt, dvel: -(c_nb * g) * dt, dt }
}

/// Refuse a sample that is non-finite or beyond what any IMU measures.
pub fn check_imu(imu: &ImuIncrement) -> Result<(), String> {
    if !imu.is_finite() {
        return Err("non-finite IMU sample".into());
    }
    // Squared norms against squared limits: no root or division on the usual path.
    let (w_max, f_max) = (MAX_ANGULAR_RATE * imu.dt, MAX_SPECIFIC_FORCE * imu.dt);
    if imu.dtheta.norm_squared() > w_max * w_max {
        let w = imu.dtheta.norm() / imu.dt;
        return Err(format!("angular rate {w:.3e} rad/s exceeds {MAX_ANGULAR_RATE} rad/s"));
    }
    if imu.dvel.norm_squared() > f_max * f_max {
        let f = imu.dvel.norm() / imu.dt;
        return Err(format!("specific force {f:.3e} m/s^2 exceeds {MAX_SPECIFIC_FORCE} m/s^2"));
    }
    Ok(())
}
