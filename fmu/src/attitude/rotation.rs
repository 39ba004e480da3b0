//! Rotation vectors, quaternions and the skew-symmetric cross-product matrix.

use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};

/// The matrix `[v x]` with `[v x] w = v x w`.
pub fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// Quaternion of the rotation by rotation vector `phi` (rad). Uses the Taylor series of
/// sin(x/2)/x near zero so tiny increments keep full precision.
pub fn quat_from_rotvec(phi: &Vector3<f64>) -> UnitQuaternion<f64> {
    let a2 = phi.norm_squared();
    // Below 0.01 rad (an IMU step's rotation at up to 57 deg/s and 100 Hz) the series through
    // a^6 is exact to double precision (the next terms are a^8 / 1e7 < 1e-23), and cheaper than
    // sin_cos.
    let (c, s) = if a2 < 1e-4 {
        (
            1.0 - a2 * (1.0 / 8.0) * (1.0 - a2 * (1.0 / 48.0) * (1.0 - a2 * (1.0 / 120.0))),
            0.5 - a2 * (1.0 / 48.0) * (1.0 - a2 * (1.0 / 80.0) * (1.0 - a2 * (1.0 / 168.0))),
        )
    } else {
        let a = a2.sqrt();
        let (sh, ch) = (0.5 * a).sin_cos();
        (ch, sh / a)
    };
    // Unit to rounding by construction: c^2 + (s a)^2 = 1.
    UnitQuaternion::new_unchecked(Quaternion::new(c, s * phi.x, s * phi.y, s * phi.z))
}

/// Rotation vector (rad) of a unit quaternion, with angle in [0, pi].
pub fn rotvec_from_quat(q: &UnitQuaternion<f64>) -> Vector3<f64> {
    let q = if q.w < 0.0 { -q.into_inner() } else { q.into_inner() };
    let v = q.imag();
    let sn = v.norm();
    if sn < 1e-12 {
        return 2.0 * v / q.w;
    }
    let angle = 2.0 * sn.atan2(q.w);
    v * (angle / sn)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn skew_is_cross_product() {
        let a = Vector3::new(0.3, -1.2, 2.0);
        let b = Vector3::new(-0.7, 0.1, 0.4);
        assert!((skew(&a) * b - a.cross(&b)).norm() < 1e-15);
    }

    #[test]
    fn rotvec_round_trip_and_rotation_sense() {
        for phi in [
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(1e-9, -2e-9, 3e-10),
            Vector3::new(1e-4, 2e-4, -3e-4),
            Vector3::new(0.5, -1.0, 2.0),
            Vector3::new(0.0, 3.0, 0.0),
        ] {
            let q = quat_from_rotvec(&phi);
            assert!((rotvec_from_quat(&q) - phi).norm() < 1e-12 * (1.0 + phi.norm()));
            // The same rotation with the quaternion's sign flipped (w < 0): the same vector,
            // angle still in [0, pi].
            let minus = UnitQuaternion::new_unchecked(-q.into_inner());
            assert!((rotvec_from_quat(&minus) - phi).norm() < 1e-12 * (1.0 + phi.norm()), "{phi}");
        }
        // A right-hand rotation of 90 deg about z takes x to y.
        let q = quat_from_rotvec(&Vector3::new(0.0, 0.0, std::f64::consts::FRAC_PI_2));
        assert!((q * Vector3::x() - Vector3::y()).norm() < 1e-15);
    }

    #[test]
    fn small_angle_series_matches_closed_form_up_to_the_switch() {
        let dir = Vector3::new(0.6, -0.5, 0.4).normalize();
        for a in [1e-9, 1e-6, 1e-3, 0.00999999, 0.0100001, 0.5] {
            let phi = dir * a;
            let q = quat_from_rotvec(&phi);
            let (sh, ch) = (0.5 * a).sin_cos();
            assert!((q.w - ch).abs() <= 2.3e-16, "a {a}: w off by {:e}", q.w - ch);
            let v = q.imag();
            assert!(
                (v - dir * sh).norm() <= 2.3e-16 * sh,
                "a {a}: vector off by {:e}",
                (v - dir * sh).norm()
            );
            assert!((q.into_inner().norm() - 1.0).abs() <= 4.5e-16, "a {a}: not unit");
        }
    }
}
