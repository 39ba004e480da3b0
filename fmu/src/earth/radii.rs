//! Meridian and prime-vertical radii of curvature of the WGS84 ellipsoid.

use super::wgs84::{A, E2};

/// Radii of curvature at a geodetic latitude.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Radii {
    /// Meridian (north-south) radius of curvature R_M (m).
    pub meridian: f64,
    /// Prime-vertical (east-west) radius of curvature R_N (m).
    pub transverse: f64,
}

impl Radii {
    /// Radii at geodetic latitude `lat` (rad).
    pub fn at(lat: f64) -> Self {
        Radii::from_sin_lat(lat.sin())
    }

    /// Radii from the sine of the geodetic latitude (when the caller has it already).
    pub fn from_sin_lat(s: f64) -> Self {
        let w2 = 1.0 - E2 * s * s;
        let w = w2.sqrt();
        Radii { meridian: A * (1.0 - E2) / (w2 * w), transverse: A / w }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equator_and_pole_values() {
        let eq = Radii::at(0.0);
        assert!((eq.transverse - A).abs() < 1e-6);
        assert!((eq.meridian - 6_335_439.327).abs() < 1e-3);
        let pole = Radii::at(std::f64::consts::FRAC_PI_2);
        // At the pole both radii equal a^2/b.
        let c = A * A / super::super::wgs84::B;
        assert!((pole.transverse - c).abs() < 1e-3);
        assert!((pole.meridian - c).abs() < 1e-3);
        assert!((c - 6_399_593.626).abs() < 1e-3);
    }

    #[test]
    fn meridian_radius_is_derivative_of_meridian_arc() {
        // Independent check: R_M = d(arc length along the meridian)/d(lat), arc from ECEF.
        use crate::earth::{geodetic_to_ecef, Geodetic};
        let lat = 0.7;
        let d = 1e-6;
        let p0 = geodetic_to_ecef(&Geodetic::new(lat - d, 0.0, 0.0));
        let p1 = geodetic_to_ecef(&Geodetic::new(lat + d, 0.0, 0.0));
        let arc = (p1 - p0).norm() / (2.0 * d);
        assert!((arc - Radii::at(lat).meridian).abs() < 1e-2, "{arc}");
    }
}
