//! A position and velocity fix of the GNSS antenna, fused as loose coupling: position with the
//! GNSS position-bias states, velocity with the lever-arm rotation term.

use super::{Batch, Fused};
use crate::earth::Geodetic;
use crate::filter::layout::{GPS_BIAS, LOOSE_N, POS, VEL};
use crate::measure::{antenna_offset, antenna_velocity, GnssPosition, GnssVelocity, NavContext};
use crate::navigator::filter::{Filter, Tally};
use nalgebra::{Matrix3, Vector3};

/// Where loosely coupled fixes come from (the position-bias model differs).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Source {
    /// The FMU's own least-squares fix from the raw channels.
    Raw,
    /// The external receiver's PVT (`gps_*`).
    External,
}

/// The Gauss-Markov model of the fix's slowly varying position error.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BiasModel {
    /// Per-axis 1-sigma, NED (m).
    pub sd: Vector3<f64>,
    /// Correlation time (s).
    pub tau: f64,
    /// Where the fixes come from: a change of source restarts the bias states.
    pub source: Source,
}

impl BiasModel {
    /// Set the filter's position-bias states to this model; restart them when the source
    /// differs from `last`, which becomes this one.
    pub fn apply(&self, f: &mut Filter<LOOSE_N>, last: &mut Option<Source>) {
        let reset = *last != Some(self.source);
        *last = Some(self.source);
        for i in 0..3 {
            f.set_gauss_markov(GPS_BIAS + i, self.sd[i], self.tau, reset);
        }
    }
}

/// One antenna fix with its white-noise covariances (NED).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LooseFix {
    /// Antenna position.
    pub pos: Geodetic,
    /// Antenna NED velocity (m/s).
    pub v_ned: Vector3<f64>,
    /// Position covariance, NED (m^2).
    pub pos_cov: Matrix3<f64>,
    /// Velocity covariance, NED (m^2/s^2).
    pub vel_cov: Matrix3<f64>,
}

impl Batch<LOOSE_N> for LooseFix {
    fn fuse(&self, f: &mut Filter<LOOSE_N>, ctx: &NavContext, gate: f64) -> Fused {
        let p = GnssPosition { pos: self.pos, cov_ned: self.pos_cov, bias_states: Some(GPS_BIAS) };
        let v = GnssVelocity { v_ned: self.v_ned, cov_ned: self.vel_cov };
        let tp = f.fuse(&p, ctx, gate);
        let tv = f.fuse(&v, ctx, gate);
        let all = Tally { accepted: tp.accepted + tv.accepted, rejected: tp.rejected + tv.rejected };
        // The watch looks at the position: it is what an overconfident filter refuses.
        Fused { all, watched: tp, used: 0 }
    }

    /// Widen position and velocity by the fix's own innovation and noise.
    fn widen(&self, f: &mut Filter<LOOSE_N>, ctx: &NavContext) {
        let dp = antenna_offset(ctx, &self.pos);
        let dv = antenna_velocity(ctx).1 - self.v_ned;
        for i in 0..3 {
            f.inflate(POS + i, dp[i] * dp[i] + self.pos_cov[(i, i)]);
            f.inflate(VEL + i, dv[i] * dv[i] + self.vel_cov[(i, i)]);
        }
    }
}
