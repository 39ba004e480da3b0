//! The aiding a step may carry (what the host gave at the communication point), and its
//! validation.

use crate::earth::Geodetic;
use crate::gnss::RawEpoch;
use nalgebra::Vector3;

/// What a fix says of the antenna's velocity.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Velocity {
    /// The receiver measured it (`gps_vel_valid` true): fused with the position.
    #[default]
    Measured,
    /// A position-only fix whose velocity the navigator took from the displacement since the
    /// previous fix (see `aiding::PositionRate`): a mean over that interval, for the alignment
    /// and the standstill detection only, never fused (it is the positions again).
    FromPositions,
    /// A position-only fix without a usable previous one: no velocity at all.
    Absent,
}

/// A PVT fix from an external receiver (antenna position and velocity).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PvtFix {
    /// Antenna position.
    pub pos: Geodetic,
    /// Antenna NED velocity (m/s); meaningless when `velocity` is `Absent`.
    pub v_ned: Vector3<f64>,
    /// The receiver's own 1-sigma of this fix: horizontal per axis (m), vertical (m), velocity
    /// per axis (m/s); 0 = use the parameters. (A velocity from the positions carries its own
    /// 1-sigma here, see `aiding::PositionRate`.)
    pub sd: [f64; 3],
    /// Where `v_ned` comes from.
    pub velocity: Velocity,
}

impl PvtFix {
    /// A fix with a measured velocity.
    pub fn new(pos: Geodetic, v_ned: Vector3<f64>, sd: [f64; 3]) -> Self {
        PvtFix { pos, v_ned, sd, velocity: Velocity::Measured }
    }

    /// The velocity, when the fix has one (measured or from the positions).
    pub fn any_velocity(&self) -> Option<&Vector3<f64>> {
        (self.velocity != Velocity::Absent).then_some(&self.v_ned)
    }

    /// Scalars the filter fuses of this fix: 3 position, and 3 velocity when measured.
    pub fn scalars(&self) -> i32 {
        if self.velocity == Velocity::Measured {
            6
        } else {
            3
        }
    }

    /// Why this fix cannot be used, if it cannot. A position-only fix's velocity inputs are
    /// not looked at.
    pub fn problem(&self) -> Option<String> {
        let p = &self.pos;
        let v = self.any_velocity().copied().unwrap_or_else(Vector3::zeros);
        let finite = [p.lat, p.lon, p.alt].iter().chain(v.iter()).all(|v| v.is_finite());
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
        } else if v.norm() > 1.2e4 {
            Some(format!("GNSS PVT speed {:.3e} m/s is impossible", v.norm()))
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
        PvtFix::new(Geodetic::new(lat, lon, 100.0), Vector3::new(v_north, 0.0, 0.0), [0.0; 3])
    }

    /// A position-only fix is checked without its velocity inputs (NaN or impossible there is
    /// no fault) and offers 3 scalars; a measured velocity is checked and offers 6.
    #[test]
    fn a_position_only_fix_is_checked_without_its_velocity() {
        let only = |mut f: PvtFix| {
            f.velocity = Velocity::Absent;
            f
        };
        assert_eq!(only(fix(0.7, 0.1, f64::NAN)).problem(), None);
        assert_eq!(only(fix(0.7, 0.1, 2.0e4)).problem(), None);
        assert!(only(fix(f64::NAN, 0.1, 1.0)).problem().is_some_and(|w| w.contains("non-finite")));
        assert!(fix(0.7, 0.1, f64::NAN).problem().is_some_and(|w| w.contains("non-finite")));
        let derived = PvtFix { velocity: Velocity::FromPositions, ..fix(0.7, 0.1, 2.0e4) };
        assert!(derived.problem().is_some_and(|w| w.contains("impossible")), "a derived velocity is checked");
        assert_eq!(
            (fix(0.7, 0.1, 1.0).scalars(), only(fix(0.7, 0.1, 1.0)).scalars(), derived.scalars()),
            (6, 3, 3)
        );
        assert_eq!(only(fix(0.7, 0.1, 1.0)).any_velocity(), None);
        assert_eq!(derived.any_velocity(), Some(&Vector3::new(2.0e4, 0.0, 0.0)));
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
