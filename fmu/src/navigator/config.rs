//! Navigator configuration, validated before anything runs.

use crate::attitude::Euler;
use crate::earth::{Geodetic, GravityModel};
use nalgebra::Vector3;
use std::fmt;

/// Integration mode (the `mode` parameter).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Mode {
    /// 0: INS only.
    FreeInertial,
    /// 1: open loop, GNSS-estimated errors correct the output only.
    Uncoupled,
    /// 2: closed loop with GNSS position and velocity.
    Loose,
    /// 3: closed loop with pseudorange and pseudorange rate.
    Tight,
}

impl Mode {
    /// The mode of a `mode` parameter value.
    pub fn from_code(code: i32) -> Option<Mode> {
        match code {
            0 => Some(Mode::FreeInertial),
            1 => Some(Mode::Uncoupled),
            2 => Some(Mode::Loose),
            3 => Some(Mode::Tight),
            _ => None,
        }
    }
}

/// How the navigator finds its initial attitude (the `align` parameter).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Alignment {
    /// 0: start from the given initial state.
    None,
    /// 1: static coarse alignment (leveling and gyrocompassing) at rest.
    Static,
    /// 2: in motion: level at rest, heading from the GNSS track once moving (modes 1-3).
    InMotion,
}

impl Alignment {
    /// The alignment of an `align` parameter value.
    pub fn from_code(code: i32) -> Option<Alignment> {
        match code {
            0 => Some(Alignment::None),
            1 => Some(Alignment::Static),
            2 => Some(Alignment::InMotion),
            _ => None,
        }
    }
}

/// How the IMU inputs are given (the `imu_input` parameter).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum ImuInput {
    /// 0: increments over the step.
    Increments,
    /// 1: rates, held over the step.
    Rates,
}

/// The initial navigation state as given by the user.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct InitialState {
    /// Initial position of the IMU.
    pub pos: Geodetic,
    /// Initial NED velocity (m/s).
    pub v_ned: Vector3<f64>,
    /// Initial attitude.
    pub euler: Euler,
}

/// Stochastic model of the sensors and of the initial uncertainty (all 1-sigma, SI).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SensorModel {
    /// Initial position 1-sigma (m).
    pub init_pos_sd: f64,
    /// Initial velocity 1-sigma (m/s).
    pub init_vel_sd: f64,
    /// Initial roll/pitch 1-sigma (rad).
    pub init_att_sd: f64,
    /// Initial yaw 1-sigma (rad).
    pub init_yaw_sd: f64,
    /// Angular random walk density (rad/s/sqrt(Hz)).
    pub gyro_noise: f64,
    /// Velocity random walk density (m/s^2/sqrt(Hz)).
    pub accel_noise: f64,
    /// Gyro turn-on bias 1-sigma (rad/s).
    pub gyro_bias_sd: f64,
    /// Accelerometer turn-on bias 1-sigma (m/s^2).
    pub accel_bias_sd: f64,
    /// Gyro bias correlation time (s), 0 = random constant.
    pub gyro_bias_tau: f64,
    /// Accelerometer bias correlation time (s), 0 = random constant.
    pub accel_bias_tau: f64,
    /// GNSS PVT horizontal position 1-sigma (m).
    pub gps_pos_sd: f64,
    /// GNSS PVT height 1-sigma (m).
    pub gps_alt_sd: f64,
    /// GNSS PVT velocity 1-sigma (m/s).
    pub gps_vel_sd: f64,
    /// GNSS position bias 1-sigma (m).
    pub gps_pos_bias_sd: f64,
    /// GNSS position bias correlation time (s).
    pub gps_pos_bias_tau: f64,
    /// Pseudorange noise 1-sigma (m).
    pub pr_sd: f64,
    /// Pseudorange-rate noise 1-sigma (m/s).
    pub prr_sd: f64,
    /// Per-satellite pseudorange bias 1-sigma (m).
    pub pr_bias_sd: f64,
    /// Pseudorange bias correlation time (s).
    pub pr_bias_tau: f64,
    /// Receiver clock bias random-walk density (m/sqrt(s)).
    pub clock_bias_noise: f64,
    /// Receiver clock drift random-walk density (m/s/sqrt(s)).
    pub clock_drift_noise: f64,
    /// Initial 1-sigma of the receiver's Galileo-minus-GPS time offset (m).
    pub isb_sd: f64,
    /// Random-walk density of that offset (m/sqrt(s)).
    pub isb_noise: f64,
}

/// Everything the navigator needs to start.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct NavConfig {
    /// Integration mode.
    pub mode: Mode,
    /// Form of the IMU inputs.
    pub imu_input: ImuInput,
    /// Gravity model of the mechanization.
    pub gravity: GravityModel,
    /// Initial state.
    pub init: InitialState,
    /// How the initial attitude is found.
    pub align: Alignment,
    /// Length of the static alignment (s).
    pub align_time: f64,
    /// Horizontal GNSS speed from which the track gives the heading (m/s, in-motion alignment).
    pub align_speed: f64,
    /// Orientation of the IMU's sensor axes relative to the body (Z-Y-X Euler, rad): samples
    /// are rotated by C_sb = Rz(yaw) Ry(pitch) Rx(roll) before anything else.
    pub imu_mount: Euler,
    /// How late the IMU time stamps are against GNSS time (s).
    pub imu_time_offset: f64,
    /// How much older the receiver's velocity is than its position (s).
    pub gps_vel_latency: f64,
    /// Detect standstill from the IMU (and the GNSS speed) and fuse ZUPT/ZARU.
    pub zupt_auto: bool,
    /// 1-sigma of the land-vehicle constraint (m/s), when it is fused.
    pub nhc_sd: Option<f64>,
    /// Fuse that constraint in a vehicle frame learned from the aided velocity (`nhc` = 2),
    /// not in the body frame.
    pub nhc_learn_frame: bool,
    /// Sensor and initial-uncertainty model.
    pub sensors: SensorModel,
    /// Satellites below this elevation are not used (rad).
    pub elevation_mask: f64,
    /// GNSS antenna position in the body frame, from the IMU (m).
    pub lever_arm: Vector3<f64>,
    /// Innovation gate in standard deviations; 0 disables gating.
    pub gate_sigma: f64,
}

/// A configuration value that cannot be used, with the parameter's name and its valid range.
#[derive(Clone, Debug, PartialEq)]
pub struct ConfigError {
    /// Name of the offending parameter.
    pub name: &'static str,
    /// What is wrong, including the valid range.
    pub reason: String,
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "parameter {}: {}", self.name, self.reason)
    }
}

impl std::error::Error for ConfigError {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_name_the_modes_and_alignments_of_the_interface() {
        let modes = [Mode::FreeInertial, Mode::Uncoupled, Mode::Loose, Mode::Tight];
        for (code, m) in modes.iter().enumerate() {
            assert_eq!(Mode::from_code(code as i32), Some(*m));
        }
        let aligns = [Alignment::None, Alignment::Static, Alignment::InMotion];
        for (code, a) in aligns.iter().enumerate() {
            assert_eq!(Alignment::from_code(code as i32), Some(*a));
        }
        for bad in [-1, 4, 99] {
            assert_eq!(Mode::from_code(bad), None);
        }
        assert_eq!(Alignment::from_code(3), None);
    }
}
