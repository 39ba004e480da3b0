//! The aiding a step may carry (what the host gave at the communication point), and its
//! validation.

use crate::earth::Geodetic;
use crate::gnss::RawEpoch;
use nalgebra::Vector3;

/// A PVT fix from an external receiver (antenna position and velocity).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PvtFix {
    /// Antenna position.
    pub pos: Geodetic,
    /// Antenna NED velocity (m/s).
    pub v_ned: Vector3<f64>,
    /// The receiver's own 1-sigma of this fix: horizontal per axis (m), vertical (m), velocity
    /// per axis (m/s); 0 = use the parameters.
    pub sd: [f64; 3],
}

impl PvtFix {
    /// Why this fix cannot be used, if it cannot.
    pub fn problem(&self) -> Option<String> {
        let p = &self.pos;
        let finite = [p.lat, p.lon, p.alt].iter().chain(self.v_ned.iter()).all(|v| v.is_finite());
        if !finite {
            Some("non-finite GNSS PVT".into())
        } else if !self.sd.iter().all(|v| v.is_finite() && *v >= 0.0) {
            Some(format!("GNSS PVT sigmas gps_sd_h/alt/vel {:?} must be finite and not negative", self.sd))
        } else if p.lat.abs() > std::f64::consts::FRAC_PI_2 || p.lon.abs() > std::f64::consts::PI + 1e-9 {
            Some(format!(
                "GNSS PVT latitude/longitude {:.6}/{:.6} deg out of range",
                p.lat.to_degrees(),
                p.lon.to_degrees()
            ))
        } else if !(-12_000.0..=1.0e6).contains(&p.alt) {
            Some(format!("GNSS PVT height {:.1} m out of range", p.alt))
        } else if self.v_ned.norm() > 1.2e4 {
            Some(format!("GNSS PVT speed {:.3e} m/s is impossible", self.v_ned.norm()))
        } else {
            None
        }
    }
}

/// Aiding valid at the start of a step.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Aiding {
    /// The vehicle is known to be at rest.
    pub zupt: bool,
    /// A new external PVT fix.
    pub pvt: Option<PvtFix>,
    /// A new epoch of raw measurements.
    pub raw: Option<RawEpoch>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, PI};

    fn fix(lat: f64, lon: f64, v_north: f64) -> PvtFix {
        PvtFix { pos: Geodetic::new(lat, lon, 100.0), v_ned: Vector3::new(v_north, 0.0, 0.0), sd: [0.0; 3] }
    }

    /// Latitude up to the poles and longitude up to the antimeridian (either sign) are places
    /// on the Earth; beyond them, or faster than any vehicle (20 km/s), a fix is refused.
    #[test]
    fn a_pvt_fix_is_refused_off_the_earth_or_beyond_any_speed() {
        for (lat, lon) in [(FRAC_PI_2, 0.0), (-FRAC_PI_2, 1.0), (0.7, PI), (-0.7, -PI)] {
            assert_eq!(fix(lat, lon, 10.0).problem(), None, "{lat} {lon}");
        }
        for (lat, lon) in [(1.6, 0.0), (-1.6, 0.5), (0.7, 3.2), (0.7, -3.2)] {
            let why = fix(lat, lon, 10.0).problem().expect("refused");
            assert!(why.contains("out of range"), "{lat} {lon}: {why}");
        }
        assert_eq!(fix(0.7, 0.0, 8.0e3).problem(), None, "orbital speed");
        assert!(fix(0.7, 0.0, 2.0e4).problem().is_some_and(|w| w.contains("impossible")));
    }
}
