//! The vehicle frame learned from the aided velocity (`nhc` = 2): a mounting's boresight.
//!
//! The land-vehicle constraint says the vehicle, not the IMU, moves along its own x axis. An IMU
//! mounted a few degrees off the vehicle (the `imu_mount_*` given as the nominal 180/90 deg turns,
//! not the installed angles) turns the constraint into a false one: at 10 m/s a 5 deg yaw error
//! is a 0.9 m/s lateral "velocity" the filter then forces onto its attitude. While GNSS aids the
//! filter and its heading is known, the direction of the velocity in the body frame is the
//! vehicle's x axis: its pitch and yaw relative to the body, averaged over the distance driven on
//! straight stretches (reversing counts, folded forward), are the boresight (the roll about that
//! axis leaves both constrained components zero, so it does not matter). The constraint is fused
//! only once the frame is learned from `LEARN_DISTANCE`, and the average keeps learning while
//! aided.

use crate::attitude::{dcm_from_euler, Euler};
use nalgebra::{Matrix3, Vector3};

/// Slower than this (m/s) the velocity direction is too noisy to learn from.
pub const LEARN_MIN_SPEED: f64 = 3.0;
/// Turning faster than this (rad/s, about 3 deg/s) a car slips sideways: not learned from.
pub const LEARN_MAX_TURN: f64 = 0.05;
/// The heading 1-sigma (rad, 2 deg) the filter must have reached: the learned yaw is the
/// velocity's direction against the filter's heading, no better than that heading.
pub const LEARN_MAX_HEADING_SD: f64 = 0.035;
/// Distance (m) learned from before the constraint is fused.
pub const LEARN_DISTANCE: f64 = 200.0;
/// Distance (m) over which old directions fade, so that a long drive follows its own data.
pub const FORGET_DISTANCE: f64 = 2000.0;

/// The vehicle's x axis in the body frame, a distance-weighted average of the velocity direction.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct VehicleFrame {
    /// Distance-weighted sum of the unit velocity in the body frame (faded over `FORGET_DISTANCE`).
    sum: Vector3<f64>,
    /// Distance learned from (m, not faded).
    learned: f64,
}

impl VehicleFrame {
    /// Learn from the body-frame velocity `v_b` (m/s) held for `dt` (> 0) s at body yaw rate
    /// `yaw_rate` (rad/s), when the filter is aided and its heading is known; true when this
    /// sample reaches `LEARN_DISTANCE` (the constraint may be fused from now on) or doubles the
    /// distance learned since (400, 800, ... m): a milestone worth reporting. Each direction
    /// weighs the distance it was driven.
    pub fn learn(&mut self, v_b: &Vector3<f64>, yaw_rate: f64, dt: f64) -> bool {
        let speed = v_b.norm();
        if !(speed > LEARN_MIN_SPEED && yaw_rate.abs() < LEARN_MAX_TURN) {
            return false;
        }
        let was = milestone(self.learned);
        let d = speed * dt;
        // Reversing is driving along the same axis: the direction is folded forward.
        let u = if v_b.x < 0.0 { -v_b / speed } else { v_b / speed };
        self.sum = self.sum * (-d / FORGET_DISTANCE).exp() + u * d;
        self.learned += d;
        milestone(self.learned) != was
    }

    /// Learned from enough distance to be used.
    pub fn is_learned(&self) -> bool {
        self.learned >= LEARN_DISTANCE
    }

    /// Pitch and yaw (rad) of the vehicle's x axis relative to the body, once learned.
    pub fn angles(&self) -> Option<(f64, f64)> {
        self.is_learned().then(|| {
            let u = self.sum;
            (f64::atan2(-u.z, u.x.hypot(u.y)), f64::atan2(u.y, u.x))
        })
    }

    /// C_vb, the vehicle frame from the body frame (C_bv = Rz(yaw) Ry(pitch), no roll: the
    /// Z-Y-X convention of the mounting), once learned.
    pub fn c_vb(&self) -> Option<Matrix3<f64>> {
        self.angles().map(|(pitch, yaw)| dcm_from_euler(&Euler { roll: 0.0, pitch, yaw }).transpose())
    }

    /// Distance learned from (m).
    pub fn learned(&self) -> f64 {
        self.learned
    }
}

/// How many times `LEARN_DISTANCE` has doubled by distance `d`: 0 from 200 m, 1 from 400 m, ...
fn milestone(d: f64) -> Option<i32> {
    (d >= LEARN_DISTANCE).then(|| (d / LEARN_DISTANCE).log2().floor() as i32)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A body velocity of `speed` along a vehicle axis at `pitch`, `yaw` (rad) from the body.
    fn along(speed: f64, pitch: f64, yaw: f64) -> Vector3<f64> {
        speed * Vector3::new(pitch.cos() * yaw.cos(), pitch.cos() * yaw.sin(), -pitch.sin())
    }

    #[test]
    fn the_velocity_direction_gives_the_boresight_after_the_learning_distance() {
        let (pitch, yaw) = (-0.115, 0.093);
        let mut f = VehicleFrame::default();
        // 10 m/s for 0.1 s: 1 m a sample, learned at the 200th.
        let done: Vec<usize> = (0..300).filter(|_| f.learn(&along(10.0, pitch, yaw), 0.0, 0.1)).collect();
        assert_eq!(done.len(), 1, "{done:?}");
        assert!((199..=200).contains(&done[0]), "learned at sample {}", done[0]);
        let (p, y) = f.angles().expect("learned");
        assert!((p - pitch).abs() < 1e-12 && (y - yaw).abs() < 1e-12, "{p} {y}");
        assert!((f.learned() - 300.0).abs() < 1e-9);
        // C_vb turns the velocity onto the vehicle's x axis.
        let v_v = f.c_vb().expect("learned") * along(10.0, pitch, yaw);
        assert!((v_v - Vector3::new(10.0, 0.0, 0.0)).norm() < 1e-12, "{v_v:?}");
    }

    #[test]
    fn reversing_is_driving_along_the_same_axis() {
        let (pitch, yaw) = (0.05, -0.08);
        let mut f = VehicleFrame::default();
        for k in 0..400 {
            let v = along(8.0, pitch, yaw);
            f.learn(&if k % 4 == 0 { -v } else { v }, 0.0, 0.1);
        }
        let (p, y) = f.angles().expect("learned");
        assert!((p - pitch).abs() < 1e-12 && (y - yaw).abs() < 1e-12, "{p} {y}");
        // Forward along yaw 0.1 and backward along yaw -0.1 at the same speed and distance:
        // folded, the two directions average to yaw 0 (unfolded they would cancel to +-90 deg).
        let mut f = VehicleFrame::default();
        for _ in 0..200 {
            f.learn(&along(8.0, 0.0, 0.1), 0.0, 0.1);
            f.learn(&-along(8.0, 0.0, -0.1), 0.0, 0.1);
        }
        // (the later sample of each pair weighs a fade of 0.4 ppm more: 2e-5 rad)
        let (p, y) = f.angles().expect("learned");
        assert!(p.abs() < 1e-12 && y.abs() < 1e-4, "{p} {y}");
    }

    #[test]
    fn milestones_at_the_learning_distance_and_each_doubling() {
        let mut f = VehicleFrame::default();
        // 1 m a sample: 200, 400, 800, 1600 m.
        let at: Vec<usize> = (1..=2000).filter(|_| f.learn(&along(10.0, 0.0, 0.0), 0.0, 0.1)).collect();
        assert_eq!(at, vec![200, 400, 800, 1600]);
        assert_eq!((milestone(199.9), milestone(200.0), milestone(399.9)), (None, Some(0), Some(0)));
        assert_eq!((milestone(400.0), milestone(3200.0)), (Some(1), Some(4)));
    }

    #[test]
    fn nothing_is_used_before_the_learning_distance() {
        let mut f = VehicleFrame::default();
        for _ in 0..150 {
            assert!(!f.learn(&along(10.0, 0.1, 0.1), 0.0, 0.1));
        }
        assert!(!f.is_learned() && f.angles().is_none() && f.c_vb().is_none());
    }

    #[test]
    fn slow_or_turning_samples_are_not_learned_from() {
        let mut f = VehicleFrame::default();
        for _ in 0..1000 {
            f.learn(&along(2.9, 0.3, 0.3), 0.0, 0.1);
            f.learn(&along(LEARN_MIN_SPEED, 0.3, 0.3), 0.0, 0.1);
            f.learn(&along(10.0, 0.3, 0.3), 0.06, 0.1);
            f.learn(&along(10.0, 0.3, 0.3), -0.06, 0.1);
            f.learn(&along(10.0, 0.3, 0.3), LEARN_MAX_TURN, 0.1);
        }
        assert_eq!(f.learned(), 0.0);
        // Just inside each limit it learns.
        f.learn(&along(3.1, 0.0, 0.0), 0.049, 0.1);
        f.learn(&along(3.1, 0.0, 0.0), -0.049, 0.1);
        assert!((f.learned() - 0.62).abs() < 1e-12, "{}", f.learned());
    }

    #[test]
    fn each_direction_weighs_the_distance_driven() {
        // 100 m along yaw 0.3 at 5 m/s, 300 m along yaw 0 at 15 m/s (same time steps), then
        // 100 m along yaw 0 in steps three times as long: unit directions weighted 1 : 3 : 1.
        let mut f = VehicleFrame::default();
        for _ in 0..200 {
            f.learn(&along(5.0, 0.0, 0.3), 0.0, 0.1);
            f.learn(&along(15.0, 0.0, 0.0), 0.0, 0.1);
        }
        for _ in 0..20 {
            f.learn(&along(5.0, 0.0, 0.0), 0.0, 1.0);
        }
        assert!((f.learned() - 500.0).abs() < 1e-9, "{}", f.learned());
        // Fading over 500 of 2000 m moves the weights by a few per cent, not by factors.
        let (_, y) = f.angles().expect("learned");
        let plain = f64::atan2(0.3f64.sin(), 0.3f64.cos() + 4.0);
        assert!((y - plain).abs() < 0.1 * plain, "{y} vs {plain}");
    }

    #[test]
    fn old_directions_fade_over_the_forgetting_distance() {
        let mut f = VehicleFrame::default();
        for _ in 0..2000 {
            f.learn(&along(10.0, 0.0, 0.2), 0.0, 0.1);
        }
        for _ in 0..2000 {
            f.learn(&along(10.0, 0.0, 0.0), 0.0, 0.1);
        }
        // Equal distances: without fading the yaw would be 0.1; faded over 2 km, the older
        // half weighs e^-1 of the newer: atan of the weighted sines.
        let (_, y) = f.angles().expect("learned");
        let w_old = (-1.0f64).exp() * (1.0 - (-1.0f64).exp());
        let w_new = 1.0 - (-1.0f64).exp();
        let expected = f64::atan2(w_old * 0.2f64.sin(), w_old * 0.2f64.cos() + w_new);
        assert!((y - expected).abs() < 2e-3, "{y} vs {expected}");
        assert!(y < 0.08, "{y}");
    }
}
