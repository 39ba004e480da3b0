//! GNSS antenna position (loose coupling): from an external receiver's PVT or from the FMU's
//! own least-squares fix, with the lever arm and, optionally, Gauss-Markov position-bias states.

use super::{Measurement, NavContext, ObsList};
use crate::attitude::skew;
use crate::earth::{Geodetic, Radii};
use crate::filter::layout::{ATT, POS};
use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

/// A measured antenna position with its NED covariance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GnssPosition {
    /// Measured antenna position.
    pub pos: Geodetic,
    /// Measurement covariance, NED (m^2).
    pub cov_ned: Matrix3<f64>,
    /// Index of the first of three GNSS position-bias states (measured = true + bias), if any.
    pub bias_states: Option<usize>,
}

/// Antenna position predicted by the INS, as a NED offset (m) from `meas` (predicted - measured).
pub fn antenna_offset(ctx: &NavContext, meas: &Geodetic) -> Vector3<f64> {
    let s = &ctx.state;
    let arm = s.q_nb * ctx.lever_arm;
    let r = Radii::at(s.pos.lat);
    let h = s.pos.alt;
    Vector3::new(
        (s.pos.lat - meas.lat) * (r.meridian + h) + arm.x,
        (s.pos.lon - meas.lon) * (r.transverse + h) * s.pos.lat.cos() + arm.y,
        -(s.pos.alt - meas.alt) + arm.z,
    )
}

impl<const N: usize> Measurement<N> for GnssPosition {
    fn observe(&self, ctx: &NavContext, out: &mut ObsList<N>) {
        let z = antenna_offset(ctx, &self.pos);
        let mut h = SMatrix::<f64, 3, N>::zeros();
        h.fixed_view_mut::<3, 3>(0, POS).copy_from(&Matrix3::identity());
        // C_est l = C l + (C l) x phi.
        h.fixed_view_mut::<3, 3>(0, ATT).copy_from(&skew(&(ctx.state.q_nb * ctx.lever_arm)));
        if let Some(b) = self.bias_states {
            h.fixed_view_mut::<3, 3>(0, b).copy_from(&(-Matrix3::identity()));
        }
        let z: SVector<f64, 3> = z;
        out.push_whitened(&z, &h, &self.cov_ned);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::measure::testing::{check_h, context, long_arm_context};

    /// The true antenna position of `ctx`.
    fn antenna(ctx: &NavContext) -> Geodetic {
        let arm = ctx.state.q_nb * ctx.lever_arm;
        let p = ctx.state.pos;
        let r = Radii::at(p.lat);
        Geodetic::new(
            p.lat + arm.x / (r.meridian + p.alt),
            p.lon + arm.y / ((r.transverse + p.alt) * p.lat.cos()),
            p.alt - arm.z,
        )
    }

    /// The measurement with its true NED bias raised by `e` along bias state `j`.
    fn raise(m: &GnssPosition, j: usize, e: f64) -> Option<GnssPosition> {
        let k = j.checked_sub(m.bias_states?).filter(|k| *k < 3)?;
        let mut d = Vector3::zeros();
        d[k] = e;
        let (p, r) = (m.pos, Radii::at(m.pos.lat));
        let pos = Geodetic::new(
            p.lat + d.x / (r.meridian + p.alt),
            p.lon + d.y / ((r.transverse + p.alt) * p.lat.cos()),
            p.alt - d.z,
        );
        Some(GnssPosition { pos, ..*m })
    }

    #[test]
    fn h_matches_finite_differences_and_residual_is_zero_at_truth() {
        let ctx = context();
        let m = GnssPosition {
            pos: antenna(&ctx),
            cov_ned: Matrix3::from_diagonal(&Vector3::new(4.0, 4.0, 9.0)),
            bias_states: Some(15),
        };
        let mut out = ObsList::<18>::new();
        m.observe(&ctx, &mut out);
        assert!(out.iter().all(|o| o.z.abs() < 1e-6));
        check_h::<18, _>(&m, &ctx, 1e-3, &raise);
        // The whitened bias columns are -1/sigma.
        assert!((out.iter().next().unwrap().h[15] + 0.5).abs() < 1e-12);
    }

    #[test]
    fn every_column_matches_finite_differences_with_and_without_bias_states() {
        for ctx in [context(), long_arm_context()] {
            // A correlated covariance, so that the whitening mixes the rows.
            let cov = Matrix3::new(4.0, 1.0, -0.5, 1.0, 3.0, 0.8, -0.5, 0.8, 9.0);
            for bias_states in [None, Some(15)] {
                let m = GnssPosition { pos: antenna(&ctx), cov_ned: cov, bias_states };
                // Without bias states `raise` is None for every column beyond 15: H must be 0.
                check_h::<18, _>(&m, &ctx, 1e-3, &raise);
            }
        }
    }
}
