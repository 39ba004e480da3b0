//! What the navigator reports after each step: the solution at the end of the step, its
//! sigmas, the estimates, the status and the counters.

use super::bank::Bank;
use super::engine::Navigator;
use super::phase::Phase;
use crate::filter::layout::{CLOCK_BIAS, CLOCK_DRIFT};
use crate::filter::nav_error::correct;
use crate::gnss::Fix;
use crate::ins::NavState;
use nalgebra::{Matrix3, Vector3};

/// Aiding older than this makes the status "coasting" (s).
pub const COAST_AFTER: f64 = 2.0;

/// The `nav_status` values.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// 0: aligning or initializing.
    Initializing = 0,
    /// 1: aided within the last 2 s.
    Aided = 1,
    /// 2: no aiding for longer than 2 s.
    Coasting = 2,
    /// 3: an input was refused or the filter diverged.
    Fault = 3,
}

/// The GNSS-only solution of the last epoch (held when an epoch gives no fix).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GnssOutput {
    /// A fix was computed at the last epoch.
    pub valid: bool,
    /// Antenna latitude, longitude (rad), height (m).
    pub lat: f64,
    /// Longitude (rad).
    pub lon: f64,
    /// Height (m).
    pub alt: f64,
    /// Antenna NED velocity (m/s).
    pub v_ned: Vector3<f64>,
    /// PDOP, HDOP, VDOP.
    pub dop: [f64; 3],
    /// Satellites in the fix.
    pub sats: i32,
}

impl GnssOutput {
    /// Record the outcome of an epoch.
    pub fn record(&mut self, fix: Option<&Fix>) {
        match fix {
            Some(f) => {
                *self = GnssOutput {
                    valid: true,
                    lat: f.pos.lat,
                    lon: f.pos.lon,
                    alt: f.pos.alt,
                    v_ned: f.v_ned,
                    dop: f.dop,
                    sats: f.n_sats as i32,
                }
            }
            None => self.valid = false,
        }
    }
}

/// The navigation solution and its bookkeeping, in SI units (angles in radians).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Solution {
    /// Latitude (rad) of the IMU.
    pub lat: f64,
    /// Longitude (rad).
    pub lon: f64,
    /// Ellipsoidal height (m).
    pub alt: f64,
    /// NED velocity (m/s).
    pub v_ned: Vector3<f64>,
    /// Roll, pitch, yaw (rad).
    pub rpy: Vector3<f64>,
    /// 1-sigma NED position error (m).
    pub pos_sd: Vector3<f64>,
    /// 1-sigma NED velocity error (m/s).
    pub vel_sd: Vector3<f64>,
    /// 1-sigma roll, pitch, yaw error (rad).
    pub att_sd: Vector3<f64>,
    /// Estimated gyro bias (rad/s).
    pub gyro_bias: Vector3<f64>,
    /// Estimated accelerometer bias (m/s^2).
    pub accel_bias: Vector3<f64>,
    /// Receiver clock bias (m) and drift (m/s).
    pub clock: [f64; 2],
    /// Navigation status.
    pub status: Status,
    /// Satellites fused in the last tightly coupled update.
    pub sats_used: i32,
    /// Cumulative scalar measurements fused.
    pub meas_accepted: i32,
    /// Cumulative scalar measurements refused (gate or invalid).
    pub meas_rejected: i32,
    /// Cumulative IMU samples refused as non-finite or impossible.
    pub imu_refused: i32,
    /// GNSS-only solution of the last epoch.
    pub gnss: GnssOutput,
}

impl Navigator {
    /// The current solution: the INS corrected by the filter's estimate (zero in closed loop).
    pub fn solution(&self) -> Solution {
        let (nav, ba, bg) = self.bank.ins_error();
        let s = correct(&self.ins.state, &nav);
        let e = s.euler();
        let (pos_sd, vel_sd, att_cov) = self.bank.sd();
        let status = if self.fault {
            Status::Fault
        } else if matches!(self.phase, Phase::Aligning(_)) {
            Status::Initializing
        } else if self.last_aided.is_some_and(|t| self.time - t <= COAST_AFTER) {
            Status::Aided
        } else {
            Status::Coasting
        };
        let clock = match &self.bank {
            Bank::Tight(f) if self.clock_ready => {
                let x = f.state_now();
                [x[CLOCK_BIAS], x[CLOCK_DRIFT]]
            }
            _ => [0.0, 0.0],
        };
        Solution {
            lat: s.pos.lat,
            lon: s.pos.lon,
            alt: s.pos.alt,
            v_ned: s.v_ned,
            rpy: Vector3::new(e.roll, e.pitch, e.yaw),
            pos_sd,
            vel_sd,
            att_sd: euler_sd(&s, &att_cov),
            gyro_bias: self.bias.gyro - bg,
            accel_bias: self.bias.accel - ba,
            clock,
            status,
            sats_used: self.sats_used,
            meas_accepted: self.meas_accepted,
            meas_rejected: self.meas_rejected,
            imu_refused: self.imu.refused(),
            gnss: self.gnss,
        }
    }
}

/// 1-sigma of roll, pitch, yaw from the covariance of phi: Euler error = -W C^T phi, with W the
/// body-rate-to-Euler-rate matrix.
fn euler_sd(s: &NavState, att_cov: &Matrix3<f64>) -> Vector3<f64> {
    let e = s.euler();
    let (sr, cr) = e.roll.sin_cos();
    let cp = e.pitch.cos().max(1e-6);
    let tp = e.pitch.sin() / cp;
    let w = Matrix3::new(1.0, sr * tp, cr * tp, 0.0, cr, -sr, 0.0, sr / cp, cr / cp);
    let m = w * s.q_nb.inverse().to_rotation_matrix().into_inner();
    let cov = m * att_cov * m.transpose();
    Vector3::new(cov[(0, 0)].max(0.0).sqrt(), cov[(1, 1)].max(0.0).sqrt(), cov[(2, 2)].max(0.0).sqrt())
}
