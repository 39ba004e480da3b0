//! Channel bookkeeping of tight coupling: which satellite each channel holds. A new PRN in a
//! channel starts a fresh pseudorange-bias state; every bias state follows the slant-path
//! growth of the correlated error with its satellite's elevation.

use crate::filter::layout::{PR_BIAS, PR_CHANNELS, TIGHT_N};
use crate::gnss::{line_of_sight, RangeErrorModel, RawEpoch, MAX_CHANNELS};
use crate::navigator::filter::Filter;
use nalgebra::Vector3;

const _: () = assert!(PR_CHANNELS == MAX_CHANNELS);

/// The PRN each channel held at the last epoch (0: empty).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Channels {
    prn: [i32; MAX_CHANNELS],
}

impl Channels {
    /// Update the channels to `epoch` seen from the antenna at `r_ant` (ECEF) with local down
    /// `down` (ECEF unit vector): set each bias state's model for its elevation, restarting it
    /// where the satellite changed. The elevations (rad, NaN for empty channels).
    pub fn update(
        &mut self,
        f: &mut Filter<TIGHT_N>,
        epoch: &RawEpoch,
        r_ant: &Vector3<f64>,
        down: &Vector3<f64>,
        model: &RangeErrorModel,
        tau: f64,
    ) -> [f64; MAX_CHANNELS] {
        let mut elevations = [f64::NAN; MAX_CHANNELS];
        for (k, el_k) in elevations.iter_mut().enumerate() {
            let Some(sat) = epoch.channels[k] else {
                self.prn[k] = 0;
                continue;
            };
            let e = line_of_sight(&sat, r_ant, &Vector3::zeros()).e;
            let el = (-e.dot(down)).clamp(-1.0, 1.0).asin();
            *el_k = el;
            f.set_gauss_markov(PR_BIAS + k, model.correlated_at(el), tau, sat.prn != self.prn[k]);
            self.prn[k] = sat.prn;
        }
        elevations
    }
}
