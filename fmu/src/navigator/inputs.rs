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
