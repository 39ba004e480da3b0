//! The velocity of a position-only receiver, for what needs one besides the filter.
//!
//! A fix without a velocity (`gps_vel_valid` false: NMEA GGA, RTKLIB without its velocity
//! output) is fused as a position only. The in-motion alignment still needs a track and the
//! standstill detection a GNSS speed, so such a fix is given the mean velocity since the
//! previous one: the displacement (the ECEF difference turned into the NED frame of the newer
//! fix) over the time between them. It is the velocity of the interval's middle, half an
//! interval old. Its 1-sigma per axis holds the two independent positions' difference over the
//! interval, sqrt(h0^2 + h1^2) / dt (h the horizontal 1-sigma of each fix), and what the half
//! interval's age costs: half the change from the previous such velocity, which an accelerating
//! or turning vehicle makes (a car turning at 10 deg/s is 5 deg off its track at 1 Hz). The
//! filter never fuses it: it is the same positions again.

use crate::earth::{geodetic_to_ecef, ned_to_ecef_matrix, Geodetic};
use crate::navigator::inputs::{PvtFix, Velocity};
use nalgebra::Vector3;

/// Longest time between two fixes whose displacement still gives a velocity (s).
pub const MAX_FIX_GAP: f64 = 2.5;

/// The last position-only fix.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PositionRate {
    /// Time (s), position and horizontal 1-sigma (m) of the last position-only fix.
    last: Option<(f64, Geodetic, f64)>,
    /// The velocity that fix was given, if any.
    last_velocity: Option<Vector3<f64>>,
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
        let previous = self.last_velocity.take();
        match self.last.replace((t, pvt.pos, sd_h)) {
            Some((t0, p0, sd0)) if t > t0 && t - t0 <= MAX_FIX_GAP => {
                let dt = t - t0;
                let d_ecef = geodetic_to_ecef(&pvt.pos) - geodetic_to_ecef(&p0);
                let v = ned_to_ecef_matrix(pvt.pos.lat, pvt.pos.lon).transpose() * d_ecef / dt;
                let age = previous.map_or(0.0, |p| 0.5 * (v - p).norm());
                pvt.v_ned = v;
                pvt.sd[2] = ((sd0 * sd0 + sd_h * sd_h) / (dt * dt) + age * age).sqrt();
                pvt.velocity = Velocity::FromPositions;
                self.last_velocity = Some(v);
            }
            _ => pvt.velocity = Velocity::Absent,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::earth::Radii;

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

    /// Accelerating at 2 m/s^2 north from 10 m/s, 1 Hz fixes 1 cm apart in sigma: each velocity
    /// is the mean of its second (11, 13 m/s: the one of the interval's middle), and the second
    /// one's sigma holds half the 2 m/s change since the first, so it covers the 1 m/s by which
    /// the mean lags the velocity at the fix.
    #[test]
    fn an_accelerating_vehicle_widens_the_velocity_sigma_by_half_its_change() {
        let (lat, alt) = (0.7, 0.0);
        let r = Radii::at(lat);
        let north = |s: f64| lat + s / (r.meridian + alt);
        let mut rate = PositionRate::default();
        let mut fixes = [0.0, 1.0, 2.0].map(|t: f64| {
            let s = 10.0 * t + t * t; // 10 m/s and 2 m/s^2
            position_only(north(s), 0.1, alt, 0.01)
        });
        for (k, f) in fixes.iter_mut().enumerate() {
            rate.complete(f, k as f64, 1.0);
        }
        assert!((fixes[1].v_ned.x - 11.0).abs() < 1e-3 && (fixes[2].v_ned.x - 13.0).abs() < 1e-3);
        let white = 0.02f64.sqrt() / 10.0; // two 1 cm positions over 1 s
        assert!((fixes[1].sd[2] - white).abs() < 1e-12, "no change known yet: {}", fixes[1].sd[2]);
        let want = (white * white + 1.0).sqrt();
        assert!((fixes[2].sd[2] - want).abs() < 1e-3, "{} against {want}", fixes[2].sd[2]);
        // After a gap the change is unknown again.
        let mut late = position_only(north(50.0), 0.1, alt, 0.01);
        rate.complete(&mut late, 5.0, 1.0);
        assert_eq!(late.velocity, Velocity::Absent);
        let mut next = position_only(north(60.0), 0.1, alt, 0.01);
        rate.complete(&mut next, 6.0, 1.0);
        assert!((next.sd[2] - white).abs() < 1e-12, "{}", next.sd[2]);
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
