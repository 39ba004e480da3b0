//! The external receiver's PVT (`gps_*` inputs): white noise and bias model from the
//! parameters.

use super::{BiasModel, LooseFix, Source};
use crate::navigator::config::SensorModel;
use crate::navigator::inputs::PvtFix;
use nalgebra::{Matrix3, Vector3};

/// The loose-coupling fix and bias model of an external PVT fix under the sensor model `s`.
pub fn external_fix(pvt: &PvtFix, s: &SensorModel) -> (LooseFix, BiasModel) {
    let pos_cov = Matrix3::from_diagonal(&Vector3::new(
        s.gps_pos_sd.powi(2),
        s.gps_pos_sd.powi(2),
        s.gps_alt_sd.powi(2),
    ));
    let vel_cov = Matrix3::identity() * s.gps_vel_sd.powi(2);
    // The bias is as much larger vertically as the white error is.
    let ratio = s.gps_alt_sd / s.gps_pos_sd;
    let sd = Vector3::new(s.gps_pos_bias_sd, s.gps_pos_bias_sd, s.gps_pos_bias_sd * ratio);
    let fix = LooseFix { pos: pvt.pos, v_ned: pvt.v_ned, pos_cov, vel_cov };
    (fix, BiasModel { sd, tau: s.gps_pos_bias_tau, source: Source::External })
}
