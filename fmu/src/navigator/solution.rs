//! What the navigator reports after each step: the solution at the end of the step, its
//! sigmas, the estimates, the status and the counters.

use super::bank::Bank;
use super::engine::Navigator;
use super::phase::Phase;
use crate::attitude::euler_from_dcm;
use crate::filter::layout::{CLOCK_BIAS, CLOCK_DRIFT, ISB};
use crate::filter::nav_error::correct;
use crate::gnss::Fix;
use nalgebra::{Matrix3, Vector3};

/// Aiding older than this makes the status "coasting" (s).
pub const COAST_AFTER: f64 = 2.0;

/// What `meas_accepted` counts, in every mode.
pub const MEAS_ACCEPTED: &str = "cumulative scalar measurements fused by the filter: each component of a \
    loose fix (3 position + 3 velocity; modes 1-2, the FMU's own fix or the external PVT; 3 for a \
    position-only PVT, gps_vel_valid false), each \
    pseudorange and pseudorange rate above the elevation mask (mode 3), each ZUPT/ZARU component \
    (3 + 3; modes 1-3); mode 0 fuses nothing. A scalar refused by the gate and fused after the \
    gate watch widened the covariance counts here, once";
/// What `meas_rejected` counts, in every mode.
pub const MEAS_REJECTED: &str = "cumulative scalar measurements of those meas_accepted counts that were \
    not fused: refused by the innovation gate, numerically invalid, or carried by an input refused \
    before the filter (a bad raw channel in mode 3: its 2; a bad external PVT in modes 1-2: its 6, or 3 position-only); \
    accepted + rejected = scalars offered";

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
    /// Receiver Galileo-minus-GPS time offset, the inter-system bias (m).
    pub isb: f64,
    /// Navigation status.
    pub status: Status,
    /// Satellites fused in the last tightly coupled update.
    pub sats_used: i32,
    /// Cumulative scalar measurements fused (see [`MEAS_ACCEPTED`]).
    pub meas_accepted: i32,
    /// Cumulative scalar measurements refused (see [`MEAS_REJECTED`]).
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
        // Closed loop between updates the estimated error is zero: the INS state is the solution.
        let s = if nav.iter().all(|v| *v == 0.0) { self.ins.state } else { correct(&self.ins.state, &nav) };
        let c_bn = s.q_nb.to_rotation_matrix().into_inner();
        let e = euler_from_dcm(&c_bn);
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
        let (clock, isb) = match &self.bank {
            Bank::Tight(f) if self.clock_ready => {
                ([f.tail_now(CLOCK_BIAS), f.tail_now(CLOCK_DRIFT)], f.tail_now(ISB))
            }
            _ => ([0.0, 0.0], 0.0),
        };
        Solution {
            lat: s.pos.lat,
            lon: s.pos.lon,
            alt: s.pos.alt,
            v_ned: s.v_ned,
            rpy: Vector3::new(e.roll, e.pitch, e.yaw),
            pos_sd,
            vel_sd,
            att_sd: euler_sd(&c_bn, &att_cov),
            gyro_bias: self.bias.gyro - bg,
            accel_bias: self.bias.accel - ba,
            clock,
            isb,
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
/// body-rate-to-Euler-rate matrix, whose sines and cosines of roll and pitch are read off the
/// attitude matrix C = C_b^n (no trigonometry: this runs at every read of the outputs).
fn euler_sd(c: &Matrix3<f64>, att_cov: &Matrix3<f64>) -> Vector3<f64> {
    // cos(pitch) = |(C32, C33)|, sin(pitch) = -C31; (sin, cos)(roll) = (C32, C33) / cos(pitch).
    let norm = (c[(2, 1)] * c[(2, 1)] + c[(2, 2)] * c[(2, 2)]).sqrt();
    let (sr, cr) = if norm > 0.0 { (c[(2, 1)] / norm, c[(2, 2)] / norm) } else { (0.0, 1.0) };
    let cp = norm.max(1e-6);
    let tp = -c[(2, 0)] / cp;
    let w = Matrix3::new(1.0, sr * tp, cr * tp, 0.0, cr, -sr, 0.0, sr / cp, cr / cp);
    let m = w * c.transpose();
    // Only the diagonal of M P M^T: row i of M against P, against row i.
    let mp = m * att_cov;
    Vector3::from_fn(|i, _| mp.row(i).dot(&m.row(i)).max(0.0).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::attitude::{dcm_from_euler, quat_from_rotvec, Euler};

    /// Euler-angle 1-sigma by central differences of the angles of the perturbed attitude
    /// rot(phi) C, against the closed form, at attitudes away from and near the pitch
    /// singularity, with a correlated phi covariance.
    #[test]
    fn euler_sigmas_are_the_linearized_angle_errors() {
        let att_cov = Matrix3::new(4.0, 1.0, -0.5, 1.0, 2.0, 0.3, -0.5, 0.3, 9.0) * 1e-6;
        for (r, p, y) in [(0.3, -0.5, 2.0), (-2.5, 1.2, -0.7), (0.1, 0.02, 3.1), (1.0, -1.45, 0.4)] {
            let c = dcm_from_euler(&Euler { roll: r, pitch: p, yaw: y });
            let angles = |phi: Vector3<f64>| {
                let e = euler_from_dcm(&(quat_from_rotvec(&phi).to_rotation_matrix().into_inner() * c));
                Vector3::new(e.roll, e.pitch, e.yaw)
            };
            let h = 1e-6;
            let jac = Matrix3::from_fn(|i, j| {
                let d = Vector3::from_fn(|k, _| if k == j { h } else { 0.0 });
                let diff = angles(d) - angles(-d);
                diff[i] / (2.0 * h)
            });
            let cov = jac * att_cov * jac.transpose();
            let expect = Vector3::new(cov[(0, 0)].sqrt(), cov[(1, 1)].sqrt(), cov[(2, 2)].sqrt());
            let got = euler_sd(&c, &att_cov);
            for k in 0..3 {
                assert!((got[k] - expect[k]).abs() < 1e-6 * expect[k], "{r} {p} {y}: {got} vs {expect}");
            }
        }
    }

    /// Pitched exactly 90 deg (C31 = -1, C32 = C33 = 0: roll and yaw are one angle) the
    /// sigmas stay finite, and the pitch's is the tilt's about the east axis it turns about.
    #[test]
    fn euler_sigmas_stay_finite_pointing_straight_up() {
        let c = Matrix3::new(0.0, 0.0, 1.0, 0.0, 1.0, 0.0, -1.0, 0.0, 0.0);
        let att_cov = Matrix3::new(4.0, 1.0, -0.5, 1.0, 2.0, 0.3, -0.5, 0.3, 9.0) * 1e-6;
        let sd = euler_sd(&c, &att_cov);
        assert!(sd.iter().all(|v| v.is_finite()), "{sd}");
        assert!((sd.y - 2e-6f64.sqrt()).abs() < 1e-12, "{sd}");
    }

    /// In open loop the solution's accelerometer bias is the filter's estimate, with its sign:
    /// an IMU at rest reading 0.01 m/s^2 too much along z, aided by fixes at rest for 120 s,
    /// reports a z bias of +0.01 m/s^2.
    #[test]
    fn open_loop_accel_bias_is_reported_with_its_sign() {
        use crate::navigator::bank::tests::config;
        use crate::navigator::config::Mode;
        use crate::navigator::mechanize::at_rest_increment;
        use crate::navigator::{Aiding, PvtFix};
        let mut c = config(Mode::Uncoupled);
        c.sensors.accel_bias_sd = 0.02;
        let mut nav = Navigator::new(c).unwrap();
        let ba = Vector3::new(0.0, 0.0, 0.01);
        for k in 0..12_000 {
            let mut inc = at_rest_increment(&nav.ins, 0.01);
            inc.dvel += ba * 0.01;
            let pvt = (k % 10 == 0).then_some(PvtFix::new(c.init.pos, Vector3::zeros(), [0.0; 3]));
            nav.step(&inc, &Aiding { pvt, ..Default::default() });
        }
        let s = nav.solution();
        assert!((s.accel_bias.z - 0.01).abs() < 3e-3, "{}", s.accel_bias);
    }

    /// Likewise the gyro bias: an IMU at rest whose x gyro reads 5e-5 rad/s too much (the
    /// tilt it builds shows in the fixes through gravity), aided at rest for 120 s in open
    /// loop, reports an x bias of +5e-5 rad/s.
    #[test]
    fn open_loop_gyro_bias_is_reported_with_its_sign() {
        use crate::navigator::bank::tests::config;
        use crate::navigator::config::Mode;
        use crate::navigator::mechanize::at_rest_increment;
        use crate::navigator::{Aiding, PvtFix};
        let mut c = config(Mode::Uncoupled);
        c.sensors.gyro_bias_sd = 1e-4;
        let mut nav = Navigator::new(c).unwrap();
        let bg = Vector3::new(5e-5, 0.0, 0.0);
        // The true sample of the resting IMU, before the INS has tilted.
        let mut inc = at_rest_increment(&nav.ins, 0.01);
        inc.dtheta += bg * 0.01;
        for k in 0..12_000 {
            let pvt = (k % 10 == 0).then_some(PvtFix::new(c.init.pos, Vector3::zeros(), [0.0; 3]));
            nav.step(&inc, &Aiding { pvt, ..Default::default() });
        }
        let s = nav.solution();
        assert!((s.gyro_bias.x - 5e-5).abs() < 1e-6, "{}", s.gyro_bias);
    }
}
