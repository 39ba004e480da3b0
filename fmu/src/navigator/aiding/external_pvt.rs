//! The external receiver's PVT (`gps_*` inputs): white noise and bias model from the
//! parameters.

use super::{BiasModel, LooseFix, Source};
use crate::navigator::config::SensorModel;
use crate::navigator::inputs::{PvtFix, Velocity};
use nalgebra::{Matrix3, Vector3};

/// The loose-coupling fix and bias model of an external PVT fix under the sensor model `s`.
/// The receiver's own sigmas of the fix are used where it gives them (non-zero).
pub fn external_fix(pvt: &PvtFix, s: &SensorModel) -> (LooseFix, BiasModel) {
    let or = |reported: f64, parameter: f64| if reported > 0.0 { reported } else { parameter };
    let h = or(pvt.sd[0], s.gps_pos_sd);
    let v = or(pvt.sd[1], s.gps_alt_sd);
    let pos_cov = Matrix3::from_diagonal(&Vector3::new(h.powi(2), h.powi(2), v.powi(2)));
    let vel_cov = Matrix3::identity() * or(pvt.sd[2], s.gps_vel_sd).powi(2);
    // The bias is as much larger vertically as the white error is.
    let ratio = s.gps_alt_sd / s.gps_pos_sd;
    let sd = Vector3::new(s.gps_pos_bias_sd, s.gps_pos_bias_sd, s.gps_pos_bias_sd * ratio);
    let has_velocity = pvt.velocity == Velocity::Measured;
    let fix = LooseFix { pos: pvt.pos, v_ned: pvt.v_ned, pos_cov, vel_cov, has_velocity };
    (fix, BiasModel { sd, tau: s.gps_pos_bias_tau, source: Source::External })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::earth::Geodetic;

    #[test]
    fn reported_sigmas_replace_the_parameters_one_by_one() {
        let mut s = crate::navigator::bank::tests::sensors();
        (s.gps_pos_sd, s.gps_alt_sd, s.gps_vel_sd) = (3.0, 5.0, 0.1);
        let pvt = |sd| PvtFix::new(Geodetic::new(0.5, 0.2, 10.0), Vector3::zeros(), sd);
        let (f, _) = external_fix(&pvt([0.0; 3]), &s);
        assert_eq!(f.pos_cov.diagonal(), Vector3::new(9.0, 9.0, 25.0));
        assert!((f.vel_cov.diagonal() - Vector3::repeat(0.01)).norm() < 1e-15);
        let (f, bias) = external_fix(&pvt([0.02, 0.0, 0.5]), &s);
        assert!((f.pos_cov.diagonal() - Vector3::new(4e-4, 4e-4, 25.0)).norm() < 1e-15);
        assert_eq!(f.vel_cov.diagonal(), Vector3::new(0.25, 0.25, 0.25));
        assert_eq!(bias.source, Source::External);
        assert!(pvt([-1.0, 0.0, 0.0]).problem().is_some() && pvt([f64::NAN, 0.0, 0.0]).problem().is_some());
    }

    /// The GNSS position bias is as much larger vertically as the white error: 2 m
    /// horizontally with a 3 m / 5 m white error is 2 x 5 / 3 = 3.33 m vertically.
    #[test]
    fn the_position_bias_scales_vertically_with_the_white_error() {
        let mut s = crate::navigator::bank::tests::sensors();
        (s.gps_pos_sd, s.gps_alt_sd, s.gps_pos_bias_sd) = (3.0, 5.0, 2.0);
        let pvt = PvtFix::new(Geodetic::new(0.5, 0.2, 10.0), Vector3::zeros(), [0.0; 3]);
        let (_, bias) = external_fix(&pvt, &s);
        assert!((bias.sd - Vector3::new(2.0, 2.0, 10.0 / 3.0)).norm() < 1e-15, "{}", bias.sd);
        assert_eq!(bias.tau, s.gps_pos_bias_tau);
    }
}
