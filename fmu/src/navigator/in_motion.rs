//! In-motion alignment (`align=2`) for IMUs that cannot gyrocompass.
//!
//! The gyros carry an attitude whose heading is arbitrary; while the vehicle is at rest it is
//! leveled every [`LEVEL_BLOCK`] seconds by the block's mean specific force (rocking averages
//! out within a block, rotations are followed by the gyros). Once the GNSS horizontal speed
//! reaches `align_speed`, the heading is the GNSS track (a land vehicle moves along its body
//! x axis, up to a sideslip), position and velocity are the GNSS fix's, and the navigator
//! starts mechanizing. The heading's 1-sigma is the track's (velocity noise over speed) with a
//! sideslip allowance; the filter refines it from there.

use crate::attitude::{dcm_from_euler, euler_from_dcm, quat_from_rotvec, Euler, Quat};
use crate::ins::ImuIncrement;
use nalgebra::{Rotation3, Vector3};

/// Leveling block at rest (s).
pub const LEVEL_BLOCK: f64 = 1.0;
/// 1-sigma allowance for the angle between the body x axis and the velocity (rad) of a land
/// vehicle (the `nhc` constraint is on): a car's sideslip in ordinary driving stays within a
/// degree or two.
pub const SIDESLIP_SD: f64 = 0.026;
/// The same allowance for a body the constraint does not hold (rad): an aircraft crabbing in
/// wind, a handheld or carried IMU (a walker's phone points 10-30 deg off the walking course);
/// the filter refines the heading from the accelerations from there.
pub const FREE_BODY_SIDESLIP_SD: f64 = 0.35;
/// Largest change of the block mean specific force from gravity at rest (m/s^2).
const REST_FORCE: f64 = 0.3;
/// Largest mean angular rate of a block at rest (rad/s).
const REST_RATE: f64 = 0.02;

/// The in-motion alignment under way.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct InMotion {
    /// Body to a level frame of arbitrary heading, carried by the gyros.
    q_bl: Quat,
    /// The block's specific-force increment in the level frame, angle, length.
    block: (Vector3<f64>, Vector3<f64>, f64),
    /// Seconds since the last leveling at rest (`None`: never leveled).
    since_level: Option<f64>,
    /// Specific-force increment (level frame) and time since the last GNSS fix.
    since_fix: (Vector3<f64>, f64),
    /// The last GNSS velocity.
    last_fix: Option<Vector3<f64>>,
    /// Over the last interval between two fixes: the mean specific force (level frame), the
    /// GNSS acceleration (NED) and the interval's length.
    between_fixes: Option<(Vector3<f64>, Vector3<f64>, f64)>,
}

impl Default for InMotion {
    fn default() -> Self {
        InMotion {
            q_bl: Quat::identity(),
            block: (Vector3::zeros(), Vector3::zeros(), 0.0),
            since_level: None,
            since_fix: (Vector3::zeros(), 0.0),
            last_fix: None,
            between_fixes: None,
        }
    }
}

impl InMotion {
    /// Carry the attitude over one sample; level it at the end of a block at rest. `moving`:
    /// the GNSS says the vehicle moves.
    pub fn add(&mut self, inc: &ImuIncrement, moving: bool) {
        let dv = self.q_bl * (inc.dvel + 0.5 * inc.dtheta.cross(&inc.dvel));
        self.q_bl *= quat_from_rotvec(&inc.dtheta);
        self.since_fix.0 += dv;
        self.since_fix.1 += inc.dt;
        self.block.0 += dv;
        self.block.1 += inc.dtheta;
        self.block.2 += inc.dt;
        if let Some(s) = self.since_level.as_mut() {
            *s += inc.dt;
        }
        if moving {
            self.block = (Vector3::zeros(), Vector3::zeros(), 0.0);
            return;
        }
        if self.block.2 < LEVEL_BLOCK - 1e-9 {
            return;
        }
        let (sum, angle, len) = std::mem::replace(&mut self.block, (Vector3::zeros(), Vector3::zeros(), 0.0));
        let f = sum / len;
        let at_rest = (f.norm() - 9.8).abs() < REST_FORCE && angle.norm() / len < REST_RATE;
        // Leveled from rest, or, never at rest so far, from the mean specific force anyway
        // (its acceleration part errs the tilt, which the handover's sigma allows for).
        if at_rest || self.since_level.is_none() {
            // The rotation that turns f onto the level frame's up (-z).
            let up = Vector3::new(0.0, 0.0, -1.0);
            let axis = f.normalize().cross(&up);
            let angle = axis.norm().atan2(f.normalize().dot(&up));
            if axis.norm() > 0.0 {
                self.q_bl = quat_from_rotvec(&(axis.normalize() * angle)) * self.q_bl;
            }
            self.since_level = at_rest.then_some(0.0).or(self.since_level);
        }
    }

    /// A GNSS fix with velocity `v_ned` (NED, m/s) at the start of this step.
    pub fn on_fix(&mut self, v_ned: &Vector3<f64>) {
        let (sum, len) = std::mem::replace(&mut self.since_fix, (Vector3::zeros(), 0.0));
        if let Some(last) = self.last_fix.filter(|_| len > 0.0) {
            self.between_fixes = Some((sum / len, (v_ned - last) / len, len));
        }
        self.last_fix = Some(*v_ned);
    }

    /// True when roll and pitch are known: leveled at rest, or specific force and GNSS
    /// acceleration seen over an interval between two fixes.
    pub fn can_level(&self) -> bool {
        self.since_level.is_some() || self.between_fixes.is_some()
    }

    /// The body attitude (body to NED) whose heading is the GNSS track `v_ned`. Never at rest,
    /// the tilt is corrected so the mean specific force between the last two fixes matches
    /// the GNSS acceleration minus gravity `g_n`.
    pub fn attitude(&self, v_ned: &Vector3<f64>, g_n: &Vector3<f64>) -> Quat {
        let c_bl = self.q_bl.to_rotation_matrix().into_inner();
        let e = euler_from_dcm(&c_bl);
        let track = v_ned.y.atan2(v_ned.x);
        let mut c = dcm_from_euler(&Euler { yaw: track, ..e });
        if let (None, Some((f_l, a_n, _))) = (self.since_level, self.between_fixes) {
            let f_b = c_bl.transpose() * f_l;
            let expected = (a_n - g_n).normalize();
            // Turn the tilt onto the expected specific force, keeping the track's heading:
            // each pass's heading change is second order, a few passes converge.
            for _ in 0..10 {
                let measured = (c * f_b).normalize();
                let axis = measured.cross(&expected);
                if axis.norm() == 0.0 {
                    break;
                }
                let angle = axis.norm().atan2(measured.dot(&expected));
                c = quat_from_rotvec(&(axis.normalize() * angle)).to_rotation_matrix().into_inner() * c;
                c = dcm_from_euler(&Euler { yaw: track, ..euler_from_dcm(&c) });
            }
        }
        Quat::from_rotation_matrix(&Rotation3::from_matrix_unchecked(c))
    }

    /// The interval (s) between the two fixes that leveled the attitude in motion, if they did.
    pub fn leveled_in_motion(&self) -> Option<f64> {
        self.between_fixes.filter(|_| self.since_level.is_none()).map(|b| b.2)
    }

    /// Seconds since the last leveling at rest, `None` if it never was at rest.
    pub fn since_level(&self) -> Option<f64> {
        self.since_level
    }
}

#[cfg(test)]
#[path = "in_motion_tests.rs"]
mod motion_tests;

/// 1-sigma (rad) of the heading taken from the track of a velocity `v_ned` with per-axis
/// 1-sigma `vel_sd`, for a body whose x axis may be `sideslip_sd` (rad, 1-sigma) off its track.
pub fn track_sd(v_ned: &Vector3<f64>, vel_sd: f64, sideslip_sd: f64) -> f64 {
    let speed = v_ned.xy().norm().max(1e-3);
    (vel_sd / speed).hypot(sideslip_sd).min(std::f64::consts::PI)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn track_heading_and_its_sigma() {
        let m = InMotion::default();
        let v = Vector3::new(-3.0, 3.0, 0.0);
        let e =
            euler_from_dcm(&m.attitude(&v, &Vector3::new(0.0, 0.0, 9.8)).to_rotation_matrix().into_inner());
        assert!((e.yaw - 135f64.to_radians()).abs() < 1e-12);
        let sd = track_sd(&v, 0.1, SIDESLIP_SD);
        // A body that need not follow its track (no land-vehicle constraint) is told so.
        assert!((track_sd(&v, 0.1, FREE_BODY_SIDESLIP_SD) - FREE_BODY_SIDESLIP_SD).abs() < 1e-3);
        assert!((sd - (0.1 / 18f64.sqrt()).hypot(SIDESLIP_SD)).abs() < 1e-15);
    }

    #[test]
    fn leveling_at_rest_finds_roll_and_pitch_through_rocking() {
        let e = Euler { roll: 0.05, pitch: -0.08, yaw: 2.0 };
        let c_nb = dcm_from_euler(&e).transpose();
        let mut m = InMotion::default();
        let dt = 0.01;
        for k in 0..500 {
            let t = k as f64 * dt;
            let shake = Vector3::new(0.3 * (7.0 * t).sin(), 0.2 * (13.0 * t).cos(), 0.3 * (9.0 * t).sin());
            let f = c_nb * (shake - Vector3::new(0.0, 0.0, 9.80));
            m.add(&ImuIncrement::from_rates(Vector3::zeros(), f, dt), false);
        }
        let g = Vector3::new(0.0, 0.0, 9.8);
        let got =
            euler_from_dcm(&m.attitude(&Vector3::new(1.0, 0.0, 0.0), &g).to_rotation_matrix().into_inner());
        assert!((got.roll - e.roll).abs() < 5e-3 && (got.pitch - e.pitch).abs() < 5e-3, "{got:?}");
        assert_eq!(m.since_level(), Some(0.0));
    }
}
