//! Static coarse alignment in the inertial frame: the body attitude followed by the gyros
//! from the window's start (so rocking is tracked, not averaged), the specific force
//! integrated twice in that frozen body frame, and the fit of [`super::inertial_fit`] at the
//! end. The at-rest test tells rocking (bounded, zero-mean) from motion (sustained specific
//! force, a large turn, GNSS speed, or positions the fit cannot explain).

use super::inertial_fit::{fit, nav_turn, Fit, Sample};
use crate::attitude::{euler_from_dcm, quat_from_rotvec, Euler, Quat};
use crate::earth::wgs84::OMEGA_IE;
use crate::ins::ImuIncrement;
use nalgebra::{Matrix3, Vector3};

/// Interval between stored samples of the window (s).
pub const SAMPLE_INTERVAL: f64 = 0.1;
/// Length of the blocks whose mean specific force is compared (s).
const BLOCK: f64 = 2.0;
/// Largest change of a block's mean specific force (frozen body frame) from the window's mean
/// that rocking causes (m/s^2): beyond it the vehicle accelerates.
pub const MAX_SUSTAINED_FORCE: f64 = 0.2;
/// Largest turn of the body in the window that rocking causes (rad).
pub const MAX_TURN: f64 = 0.1;
/// Largest horizontal displacement the fit may leave unexplained at rest (m), beyond the
/// sensor-bias part.
pub const MAX_REST_DISPLACEMENT: f64 = 0.3;
/// GNSS horizontal speed (m/s) from which the vehicle is moving.
pub const MOVING_GNSS_SPEED: f64 = 0.5;

/// The heading error of the fit under an angle random walk, relative to the mean-rate
/// gyrocompass's N / (W cos L sqrt(T)): the least-squares t^3 coefficient of the double
/// integral of a random-walk tilt, with {1, t, t^2} free, measured 1.270 over 2000 draws of the
/// linearized fit (sqrt(8/5) = 1.265).
const ARW_FIT: f64 = 1.27;

/// Why an alignment window was refused.
#[derive(Clone, Debug, PartialEq)]
pub struct MotionDetected(pub String);

/// The window so far.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Aligner {
    /// Body now to body at the start (C_b^b0).
    q_b_b0: Quat,
    /// Specific force integrated once and twice in b0.
    v_b0: Vector3<f64>,
    p_b0: Vector3<f64>,
    time: f64,
    samples: Vec<Sample>,
    /// The current block's specific-force increment (b0) and length; the completed blocks'.
    block: (Vector3<f64>, f64),
    done_blocks: (Vector3<f64>, f64),
    /// The window was started after motion was refused (restarts stay quiet while moving).
    pub after_motion: bool,
}

impl Default for Aligner {
    fn default() -> Self {
        Aligner {
            q_b_b0: Quat::identity(),
            v_b0: Vector3::zeros(),
            p_b0: Vector3::zeros(),
            time: 0.0,
            samples: Vec::new(),
            block: (Vector3::zeros(), 0.0),
            done_blocks: (Vector3::zeros(), 0.0),
            after_motion: false,
        }
    }
}

impl Aligner {
    /// An empty window with room for `seconds` of samples (no allocation while it fills).
    pub fn with_capacity(seconds: f64, after_motion: bool) -> Self {
        let n = (seconds / SAMPLE_INTERVAL).ceil() as usize + 2;
        Aligner { samples: Vec::with_capacity(n), after_motion, ..Aligner::default() }
    }

    /// Accumulate one sample (body axes); `Err` when it shows the vehicle moving.
    pub fn add(&mut self, inc: &ImuIncrement) -> Result<(), MotionDetected> {
        // Velocity increment resolved in b0 at the step's start, with rotation compensation.
        let dv = self.q_b_b0 * (inc.dvel + 0.5 * inc.dtheta.cross(&inc.dvel));
        let v0 = self.v_b0;
        self.v_b0 += dv;
        self.p_b0 += 0.5 * (v0 + self.v_b0) * inc.dt;
        self.q_b_b0 *= quat_from_rotvec(&inc.dtheta);
        let before = self.time;
        self.time += inc.dt;
        if self.samples.is_empty()
            || (self.time / SAMPLE_INTERVAL).floor() > (before / SAMPLE_INTERVAL).floor()
        {
            if self.samples.is_empty() {
                self.samples.push((0.0, Vector3::zeros()));
            }
            self.samples.push((self.time, self.p_b0));
        }
        self.block.0 += dv;
        self.block.1 += inc.dt;
        let turn = self.q_b_b0.angle();
        if turn > MAX_TURN + OMEGA_IE * self.time {
            return Err(MotionDetected(format!("the body turned {:.1} deg", turn.to_degrees())));
        }
        if self.block.1 >= BLOCK - 1e-9 {
            let (sum, len) = std::mem::replace(&mut self.block, (Vector3::zeros(), 0.0));
            let mean = sum / len;
            if self.done_blocks.1 > 0.0 {
                let reference = self.done_blocks.0 / self.done_blocks.1;
                let change = (mean - reference).norm();
                // At rest, gravity turns with the Earth in this frozen frame: up to g W t away
                // from the mean of the blocks before (the allowance the turn test has too), or
                // a long alignment at rest would be refused as motion.
                if change > MAX_SUSTAINED_FORCE + reference.norm() * OMEGA_IE * self.time {
                    return Err(MotionDetected(format!(
                        "sustained specific force change {change:.3} m/s^2 over {BLOCK} s"
                    )));
                }
            }
            self.done_blocks.0 += sum;
            self.done_blocks.1 += len;
            self.after_motion = false;
        }
        Ok(())
    }

    /// Refuse the window when the GNSS shows a horizontal speed (m/s) of a moving vehicle.
    pub fn check_gnss_speed(&self, speed: f64) -> Result<(), MotionDetected> {
        if speed > MOVING_GNSS_SPEED {
            return Err(MotionDetected(format!("GNSS horizontal speed {speed:.2} m/s")));
        }
        Ok(())
    }

    /// Seconds accumulated.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The attitude now (body to NED) and the fit, with gravity `g_n` and Earth rate `w_ie`
    /// (NED); `gyro_bias_sd` (rad/s) sizes the residual a gyro bias leaves. Or why the window
    /// shows motion.
    pub fn solve(
        &self,
        g_n: &Vector3<f64>,
        w_ie: &Vector3<f64>,
        gyro_bias_sd: f64,
    ) -> Result<(Euler, Fit), MotionDetected> {
        let f = if self.time > 0.0 { self.v_b0.norm() / self.time } else { 0.0 };
        if !(5.0..15.0).contains(&f) {
            return Err(MotionDetected(format!("mean specific force {f:.3} m/s^2 is not gravity")));
        }
        let Some(fit) = fit(&self.samples, g_n, w_ie) else {
            return Err(MotionDetected("alignment window too short or degenerate".into()));
        };
        // A gyro bias tilts b0 at its rate: g b t^3 / 6 of unexplained horizontal position.
        let t = self.time;
        let allowed = MAX_REST_DISPLACEMENT + 3.0 * g_n.norm() * gyro_bias_sd * t.powi(3) / 6.0;
        if fit.max_residual > allowed {
            return Err(MotionDetected(format!(
                "the vehicle moved {:.2} m during the window (rocking allows {allowed:.2} m)",
                fit.max_residual
            )));
        }
        let c_b_b0: Matrix3<f64> = self.q_b_b0.to_rotation_matrix().into_inner();
        let c_bn = nav_turn(t, w_ie).transpose() * fit.c_b0_n0 * c_b_b0;
        Ok((euler_from_dcm(&c_bn), fit))
    }
}

/// Theoretical 1-sigma (rad) of an alignment at latitude `lat` over `time` seconds, tilt and
/// heading, from the accelerometer and gyro (bias, noise density), combined with the fit's own
/// scatter `fit_cov` (small rotation, rad^2). Heading: the east gyro bias over the horizontal
/// Earth rate, the north accelerometer bias times tan(lat) / g, and the angle random walk,
/// which reaches the fit's heading ARW_FIT times more than a mean rate's.
pub fn alignment_sd(
    lat: f64,
    time: f64,
    accel: (f64, f64),
    gyro: (f64, f64),
    fit_cov: &Matrix3<f64>,
) -> (f64, f64) {
    let g = 9.8;
    let t = time.max(1.0);
    let tilt = (accel.0 / g).hypot(accel.1 / (g * t.sqrt()));
    let wh = (OMEGA_IE * lat.cos()).max(1e-9);
    let yaw2 = (gyro.0 / wh).powi(2)
        + (ARW_FIT * gyro.1 / (wh * t.sqrt())).powi(2)
        + (accel.0 * lat.tan() / g).powi(2);
    let tilt = (tilt * tilt + fit_cov[(0, 0)].max(fit_cov[(1, 1)])).sqrt();
    let yaw = (yaw2 + fit_cov[(2, 2)]).sqrt();
    (tilt.min(0.5), yaw.min(std::f64::consts::PI))
}

#[cfg(test)]
#[path = "alignment_tests.rs"]
mod tests;
