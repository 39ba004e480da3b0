//! The velocity of a position-only receiver, for what needs one besides the filter.
//!
//! A fix without a velocity (`gps_vel_valid` false: NMEA GGA, RTKLIB without its velocity
//! output) is fused as a position only. The in-motion alignment still needs a track and the
//! standstill detection a GNSS speed, so such a fix is given the mean velocity since the
//! previous one: the displacement (the ECEF difference turned into the NED frame of the newer
//! fix) over the time between them. It is the velocity of the interval's middle, half an
//! interval old, with the 1-sigma of two independent positions' difference over that interval,
//! sqrt(h0^2 + h1^2) / dt per axis (h the horizontal 1-sigma of each fix). The filter never
//! fuses it: it is the same positions again.

use crate::earth::{geodetic_to_ecef, ned_to_ecef_matrix, Geodetic};
use crate::navigator::inputs::{PvtFix, Velocity};

/// Longest time between two fixes whose displacement still gives a velocity (s).
pub const MAX_FIX_GAP: f64 = 2.5;

/// The last position-only fix.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PositionRate {
    /// Time (s), position and horizontal 1-sigma (m) of the last position-only fix.
    last: Option<(f64, Geodetic, f64)>,
}

impl PositionRate {
    /// Give the position-only fix `pvt`, received at `t`, the velocity since the previous one
    /// (`FromPositions`), or mark it `Absent` when there is none less than [`MAX_FIX_GAP`]
    /// before. `gps_pos_sd` stands in for a fix's horizontal sigma when it reports none. A fix
    /// with a measured velocity is left alone; the caller passes valid fixes only.
    pub fn complete(&mut self, pvt: &mut PvtFix, t: f64, gps_pos_sd: f64) {
        if pvt.velocity == Velocity::Measured {
            return;
        }
        let sd_h = if pvt.sd[0] > 0.0 { pvt.sd[0] } else { gps_pos_sd };
        match self.last.replace((t, pvt.pos, sd_h)) {
            Some((t0, p0, sd0)) if t > t0 && t - t0 <= MAX_FIX_GAP => {
                let dt = t - t0;
                let d_ecef = geodetic_to_ecef(&pvt.pos) - geodetic_to_ecef(&p0);
                pvt.v_ned = ned_to_ecef_matrix(pvt.pos.lat, pvt.pos.lon).transpose() * d_ecef / dt;
                pvt.sd[2] = (sd0 * sd0 + sd_h * sd_h).sqrt() / dt;
                pvt.velocity = Velocity::FromPositions;
            }
            _ => pvt.velocity = Velocity::Absent,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::earth::Radii;
    use nalgebra::Vector3;

    fn position_only(lat: f64, lon: f64, alt: f64, sd_h: f64) -> PvtFix {
        PvtFix {
            velocity: Velocity::Absent,
            ..PvtFix::new(Geodetic::new(lat, lon, alt), Vector3::zeros(), [sd_h, 0.0, 0.0])
        }
    }

    /// 12 m north, 5 m east and 2 m up over 0.5 s is (24, 10, -4) m/s, with the sigma of two
    /// 3 cm and 4 cm positions' difference over 0.5 s, 0.1 m/s; the first fix has none.
    #[test]
    fn the_velocity_is_the_displacement_over_the_time_between_fixes() {
        let (lat, lon, alt) = (0.7, -1.8, 1600.0);
        let r = Radii::at(lat);
        let mut rate = PositionRate::default();
        let mut first = position_only(lat, lon, alt, 0.03);
        rate.complete(&mut first, 10.0, 5.0);
        assert_eq!(first.velocity, Velocity::Absent);
        let dlat = 12.0 / (r.meridian + alt);
        let dlon = 5.0 / ((r.transverse + alt) * lat.cos());
        let mut second = position_only(lat + dlat, lon + dlon, alt + 2.0, 0.04);
        rate.complete(&mut second, 10.5, 5.0);
        assert_eq!(second.velocity, Velocity::FromPositions);
        let want = Vector3::new(24.0, 10.0, -4.0);
        assert!((second.v_ned - want).norm() < 1e-3, "{}", second.v_ned);
        assert!((second.sd[2] - 0.1).abs() < 1e-12, "{}", second.sd[2]);
    }

    /// A fix without its own sigma takes `gps_pos_sd`: 3 m and 4 m over 1 s are 5 m/s.
    #[test]
    fn a_fix_without_a_sigma_takes_the_parameter() {
        let mut rate = PositionRate::default();
        rate.complete(&mut position_only(0.7, 0.1, 0.0, 3.0), 1.0, 4.0);
        let mut next = position_only(0.7, 0.1, 0.0, 0.0);
        rate.complete(&mut next, 2.0, 4.0);
        assert!((next.sd[2] - 5.0).abs() < 1e-12, "{}", next.sd[2]);
    }

    /// Across the antimeridian the displacement is the short way: 10 m east in 1 s.
    #[test]
    fn across_the_antimeridian_the_displacement_is_the_short_way() {
        let lat = 0.3;
        let r = Radii::at(lat);
        let dlon = 10.0 / (r.transverse * lat.cos());
        let mut rate = PositionRate::default();
        rate.complete(&mut position_only(lat, std::f64::consts::PI - dlon / 2.0, 0.0, 1.0), 0.0, 1.0);
        let mut next = position_only(lat, -std::f64::consts::PI + dlon / 2.0, 0.0, 1.0);
        rate.complete(&mut next, 1.0, 1.0);
        assert!((next.v_ned - Vector3::new(0.0, 10.0, 0.0)).norm() < 1e-3, "{}", next.v_ned);
    }

    /// Fixes more than 2.5 s apart, or not after the previous one, give no velocity; 2.5 s
    /// apart still do. A measured velocity is left as it is.
    #[test]
    fn a_gap_or_a_repeated_time_gives_no_velocity_and_a_measured_one_is_kept() {
        let mut rate = PositionRate::default();
        let fix = |rate: &mut PositionRate, t: f64| {
            let mut p = position_only(0.7, 0.1, 0.0, 1.0);
            rate.complete(&mut p, t, 1.0);
            p.velocity
        };
        assert_eq!(fix(&mut rate, 0.0), Velocity::Absent);
        assert_eq!(fix(&mut rate, 2.5), Velocity::FromPositions);
        assert_eq!(fix(&mut rate, 2.5), Velocity::Absent, "the same time again");
        assert_eq!(fix(&mut rate, 5.0001), Velocity::Absent, "2.5001 s later");
        assert_eq!(fix(&mut rate, 6.0), Velocity::FromPositions);
        let mut measured = PvtFix::new(Geodetic::new(0.7, 0.1, 0.0), Vector3::new(1.0, 2.0, 3.0), [0.0; 3]);
        rate.complete(&mut measured, 7.0, 1.0);
        assert_eq!((measured.velocity, measured.v_ned), (Velocity::Measured, Vector3::new(1.0, 2.0, 3.0)));
        assert_eq!(fix(&mut rate, 7.5), Velocity::FromPositions, "measured fixes do not break the chain");
    }
}
