//! The two gravity models of the `gravity_model` parameter, both giving the plumb-bob gravity
//! (gravitation plus centrifugal) in NED that an Earth-fixed accelerometer at rest cancels.

use super::ecef::{geodetic_to_ecef, ned_to_ecef_matrix, Geodetic};
use super::wgs84::{A, E2, F, GAMMA_E, GM, J2, M_RATIO, OMEGA_IE, SOMIGLIANA_K};
use nalgebra::Vector3;

/// Which gravity model the mechanization uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum GravityModel {
    /// WGS84 normal gravity: Somigliana on the ellipsoid with the second-order height
    /// correction, along the ellipsoid normal.
    Normal,
    /// WGS84 J2 gravitation plus the centrifugal term, as JSBSim computes it.
    J2,
}

/// Gravity vector in NED (m/s^2) at a geodetic position.
pub fn gravity_ned(model: GravityModel, p: &Geodetic) -> Vector3<f64> {
    gravity_ned_with_sin(model, p, p.lat.sin())
}

/// [`gravity_ned`] given the sine of the latitude (the strapdown has it already).
pub fn gravity_ned_with_sin(model: GravityModel, p: &Geodetic, sin_lat: f64) -> Vector3<f64> {
    match model {
        GravityModel::Normal => Vector3::new(0.0, 0.0, normal_gravity_with_sin(sin_lat, p.alt)),
        GravityModel::J2 => {
            let r = geodetic_to_ecef(p);
            let g_e = j2_gravitation_ecef(&r) + centrifugal_ecef(&r);
            ned_to_ecef_matrix(p.lat, p.lon).transpose() * g_e
        }
    }
}

/// Magnitude of WGS84 normal gravity at latitude `lat` (rad) and height `h` (m).
pub fn normal_gravity(lat: f64, h: f64) -> f64 {
    normal_gravity_with_sin(lat.sin(), h)
}

/// [`normal_gravity`] given the sine of the latitude.
pub fn normal_gravity_with_sin(sin_lat: f64, h: f64) -> f64 {
    let s2 = sin_lat * sin_lat;
    let g0 = GAMMA_E * (1.0 + SOMIGLIANA_K * s2) / (1.0 - E2 * s2).sqrt();
    g0 * (1.0 - 2.0 / A * (1.0 + F + M_RATIO - 2.0 * F * s2) * h + 3.0 * h * h / (A * A))
}

/// Gravitational acceleration of the J2 field at ECEF position `r` (m/s^2).
pub fn j2_gravitation_ecef(r: &Vector3<f64>) -> Vector3<f64> {
    let rn = r.norm();
    let sin2 = (r.z / rn).powi(2);
    let k = 1.5 * J2 * (A / rn).powi(2);
    let c = -GM / (rn * rn * rn);
    Vector3::new(
        c * r.x * (1.0 + k * (1.0 - 5.0 * sin2)),
        c * r.y * (1.0 + k * (1.0 - 5.0 * sin2)),
        c * r.z * (1.0 + k * (3.0 - 5.0 * sin2)),
    )
}

/// Centrifugal acceleration of an Earth-fixed point at ECEF position `r` (m/s^2).
pub fn centrifugal_ecef(r: &Vector3<f64>) -> Vector3<f64> {
    OMEGA_IE * OMEGA_IE * Vector3::new(r.x, r.y, 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_gravity_at_known_points() {
        // WGS84 (NIMA TR8350.2): equator 9.7803253359, pole 9.8321849378 m/s^2.
        assert!((normal_gravity(0.0, 0.0) - 9.780_325_335_9).abs() < 1e-9);
        assert!((normal_gravity(std::f64::consts::FRAC_PI_2, 0.0) - 9.832_184_937_8).abs() < 1e-8);
        // Free-air gradient about -3.086e-6 /s^2 per metre at mid latitudes.
        let grad = (normal_gravity(0.78, 1000.0) - normal_gravity(0.78, 0.0)) / 1000.0;
        assert!((grad + 3.086e-6).abs() < 0.01e-6, "{grad}");
    }

    #[test]
    fn j2_model_agrees_with_normal_gravity_on_the_ellipsoid() {
        // The ellipsoid is (almost) an equipotential of the J2 + centrifugal field, so on it the
        // two models agree to a few parts per million and the J2 vector is nearly along the normal.
        for lat_deg in [0.0f64, 20.0, 32.9, 45.0, 70.0, 89.0] {
            let p = Geodetic::new(lat_deg.to_radians(), 0.4, 0.0);
            let g = gravity_ned(GravityModel::J2, &p);
            let n = normal_gravity(p.lat, 0.0);
            assert!((g.z - n).abs() < 2e-4, "lat {lat_deg}: {} vs {n}", g.z);
            assert!(g.x.abs() < 2e-4 && g.y.abs() < 1e-12, "lat {lat_deg}: {g:?}");
        }
    }

    #[test]
    fn j2_reduces_to_point_mass_far_away_on_the_axis_plane() {
        let r = Vector3::new(4.0e8, 0.0, 0.0);
        let g = j2_gravitation_ecef(&r);
        let point = GM / 1.6e17;
        assert!((g.x + point).abs() / point < 1e-6);
    }

    #[test]
    fn centrifugal_is_omega_squared_times_axis_distance() {
        let c = centrifugal_ecef(&Vector3::new(3.0e6, 4.0e6, 1.0e6));
        assert!((c.norm() - OMEGA_IE * OMEGA_IE * 5.0e6).abs() < 1e-12 && c.z == 0.0);
    }
}
