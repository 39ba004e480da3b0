//! Earth rotation and transport rates resolved in the local NED frame.

use super::radii::Radii;
use super::wgs84::OMEGA_IE;
use nalgebra::Vector3;

/// Earth rate w.r.t. inertial space, in NED, at geodetic latitude `lat` (rad/s).
pub fn earth_rate_ned(lat: f64) -> Vector3<f64> {
    let (s, c) = lat.sin_cos();
    earth_rate_ned_with(s, c)
}

/// [`earth_rate_ned`] given the sine and cosine of the latitude.
pub fn earth_rate_ned_with(sin_lat: f64, cos_lat: f64) -> Vector3<f64> {
    Vector3::new(OMEGA_IE * cos_lat, 0.0, -OMEGA_IE * sin_lat)
}

/// Transport rate (rotation of NED w.r.t. the Earth) for NED velocity `v` at latitude `lat`
/// and height `h` (rad/s).
pub fn transport_rate_ned(lat: f64, h: f64, v: &Vector3<f64>, radii: &Radii) -> Vector3<f64> {
    transport_rate_ned_with(lat.tan(), h, v, radii)
}

/// [`transport_rate_ned`] given the tangent of the latitude.
pub fn transport_rate_ned_with(tan_lat: f64, h: f64, v: &Vector3<f64>, radii: &Radii) -> Vector3<f64> {
    let rn = radii.transverse + h;
    let rm = radii.meridian + h;
    Vector3::new(v.y / rn, -v.x / rm, -v.y * tan_lat / rn)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn earth_rate_magnitude_and_direction() {
        let w = earth_rate_ned(0.5);
        assert!((w.norm() - OMEGA_IE).abs() < 1e-18);
        assert!(w.y == 0.0 && w.z < 0.0 && w.x > 0.0);
    }

    #[test]
    fn transport_rate_matches_position_rates() {
        // Moving east at the equator, the frame turns about north at v/(R_N+h).
        let r = Radii::at(0.0);
        let w = transport_rate_ned(0.0, 1000.0, &Vector3::new(0.0, 100.0, 0.0), &r);
        assert!((w.x - 100.0 / (r.transverse + 1000.0)).abs() < 1e-15);
        assert!(w.y.abs() < 1e-18 && w.z.abs() < 1e-18);
        // Moving north, it turns about -east at v/(R_M+h).
        let w = transport_rate_ned(0.3, 0.0, &Vector3::new(50.0, 0.0, 0.0), &Radii::at(0.3));
        assert!((w.y + 50.0 / Radii::at(0.3).meridian).abs() < 1e-15);
    }
}
