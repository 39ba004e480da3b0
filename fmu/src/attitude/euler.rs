//! Z-Y-X Euler angles (roll, pitch, yaw) and the body-to-NED direction cosine matrix.

use nalgebra::Matrix3;

/// Roll, pitch and yaw (rad) of the body (FRD) w.r.t. NED, Z-Y-X sequence.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Euler {
    /// Rotation about the body x axis (rad).
    pub roll: f64,
    /// Rotation about the intermediate y axis (rad), in [-pi/2, pi/2].
    pub pitch: f64,
    /// Rotation about the NED z (down) axis (rad), in (-pi, pi].
    pub yaw: f64,
}

/// C_b^n from Euler angles (written out, independent of any library convention).
pub fn dcm_from_euler(e: &Euler) -> Matrix3<f64> {
    let (sr, cr) = e.roll.sin_cos();
    let (sp, cp) = e.pitch.sin_cos();
    let (sy, cy) = e.yaw.sin_cos();
    Matrix3::new(
        cp * cy,
        sr * sp * cy - cr * sy,
        cr * sp * cy + sr * sy,
        cp * sy,
        sr * sp * sy + cr * cy,
        cr * sp * sy - sr * cy,
        -sp,
        sr * cp,
        cr * cp,
    )
}

/// Euler angles from C_b^n. Yaw is wrapped to (-pi, pi].
pub fn euler_from_dcm(c: &Matrix3<f64>) -> Euler {
    let pitch = (-c[(2, 0)]).clamp(-1.0, 1.0).asin();
    let roll = c[(2, 1)].atan2(c[(2, 2)]);
    let mut yaw = c[(1, 0)].atan2(c[(0, 0)]);
    if yaw <= -std::f64::consts::PI {
        yaw += 2.0 * std::f64::consts::PI;
    }
    Euler { roll, pitch, yaw }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::attitude::Quat;

    #[test]
    fn round_trip_and_agreement_with_quaternion_composition() {
        for &(r, p, y) in &[(0.0, 0.0, 0.0), (0.1, -0.2, 0.3), (-3.0, 1.4, -2.9), (1.0, -1.5, 3.1)] {
            let e = Euler { roll: r, pitch: p, yaw: y };
            let c = dcm_from_euler(&e);
            let back = euler_from_dcm(&c);
            assert!((back.roll - r).abs() < 1e-12 && (back.pitch - p).abs() < 1e-12);
            assert!((back.yaw - y).abs() < 1e-12);
            // Z-Y-X: yaw about z, then pitch about the new y, then roll about the new x.
            let q = Quat::from_axis_angle(&nalgebra::Vector3::z_axis(), y)
                * Quat::from_axis_angle(&nalgebra::Vector3::y_axis(), p)
                * Quat::from_axis_angle(&nalgebra::Vector3::x_axis(), r);
            assert!((q.to_rotation_matrix().matrix() - c).norm() < 1e-14);
        }
    }

    #[test]
    fn nose_up_points_forward_axis_up() {
        let c = dcm_from_euler(&Euler { roll: 0.0, pitch: 0.3, yaw: 0.0 });
        let fwd = c * nalgebra::Vector3::x();
        assert!(fwd.z < 0.0, "positive pitch raises the nose (NED z is down)");
    }

    #[test]
    fn heading_exactly_south_is_plus_pi() {
        // atan2(-0, -1) = -pi: the wrap keeps yaw in (-pi, pi].
        let c = Matrix3::new(-1.0, 0.0, 0.0, -0.0, -1.0, 0.0, 0.0, 0.0, 1.0);
        assert_eq!(euler_from_dcm(&c).yaw, std::f64::consts::PI);
    }
}
