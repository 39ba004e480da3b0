//! The receiver's model of pseudorange errors: a white part (thermal noise, fast multipath)
//! constant with elevation, and a slowly varying per-satellite part (ionosphere and
//! troposphere residuals) that grows with the slant path, scaled by the IS-GPS-200 obliquity
//! factor.

/// Pseudorange error model: 1-sigma at the zenith of each part.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RangeErrorModel {
    /// White pseudorange noise 1-sigma (m).
    pub white: f64,
    /// Correlated (bias-like) pseudorange error 1-sigma at the zenith (m).
    pub correlated: f64,
    /// White pseudorange-rate noise 1-sigma (m/s).
    pub rate: f64,
}

/// IS-GPS-200 single-layer obliquity factor 1 + 16 (0.53 - E)^3, E in semicircles (>= 0).
pub fn obliquity(elevation: f64) -> f64 {
    let e = elevation.max(0.0) / std::f64::consts::PI;
    1.0 + 16.0 * (0.53 - e).powi(3)
}

impl RangeErrorModel {
    /// 1-sigma of the correlated part at `elevation` (rad).
    pub fn correlated_at(&self, elevation: f64) -> f64 {
        self.correlated * obliquity(elevation)
    }

    /// Total pseudorange variance at `elevation` (m^2).
    pub fn total_var(&self, elevation: f64) -> f64 {
        self.white.powi(2) + self.correlated_at(elevation).powi(2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn total_variance_adds_white_and_elevation_scaled_correlated_parts() {
        let m = RangeErrorModel { white: 0.7, correlated: 2.0, rate: 0.05 };
        for el in [0.2, 0.6, std::f64::consts::FRAC_PI_2] {
            let expect = 0.49 + (2.0 * obliquity(el)).powi(2);
            assert!((m.total_var(el) - expect).abs() < 1e-12, "{el}: {}", m.total_var(el));
        }
    }

    #[test]
    fn obliquity_is_one_at_zenith_and_about_three_at_the_horizon() {
        assert!((obliquity(std::f64::consts::FRAC_PI_2) - (1.0 + 16.0 * 0.03f64.powi(3))).abs() < 1e-12);
        assert!((obliquity(0.0) - 3.3819).abs() < 1e-3);
        assert!(obliquity(0.2) > obliquity(0.5));
    }
}
