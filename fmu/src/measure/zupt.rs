//! Zero-velocity update (the vehicle is at rest) and zero angular-rate update (it does not
//! turn w.r.t. the Earth, so the gyros see Earth rate only).

use super::{Measurement, NavContext, ObsList};
use crate::attitude::skew;
use crate::earth::earth_rate_ned;
use crate::filter::layout::{ATT, BG, VEL};
use crate::filter::ScalarObs;
use nalgebra::SVector;

/// Velocity is zero, with 1-sigma `sd` (m/s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ZeroVelocity {
    /// 1-sigma of the residual motion (m/s).
    pub sd: f64,
}

/// Angular rate w.r.t. the Earth is zero, with 1-sigma `sd` (rad/s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ZeroRate {
    /// 1-sigma of the residual rotation (rad/s).
    pub sd: f64,
}

impl<const N: usize> Measurement<N> for ZeroVelocity {
    fn observe(&self, ctx: &NavContext, out: &mut ObsList<N>) {
        for i in 0..3 {
            let mut h = SVector::<f64, N>::zeros();
            h[VEL + i] = 1.0;
            out.push(ScalarObs { z: ctx.state.v_ned[i], h, r: self.sd * self.sd });
        }
    }
}

impl<const N: usize> Measurement<N> for ZeroRate {
    fn observe(&self, ctx: &NavContext, out: &mut ObsList<N>) {
        let s = &ctx.state;
        let w_ie = earth_rate_ned(s.pos.lat);
        let w_eb = ctx.omega_ib_b - s.q_nb.inverse() * w_ie;
        // C_est^T = C^T (I + [phi x]), so the Earth-rate projection moves by C^T [w_ie x] phi.
        let h_att = s.q_nb.inverse().to_rotation_matrix().into_inner() * skew(&w_ie);
        for i in 0..3 {
            let mut h = SVector::<f64, N>::zeros();
            h[BG + i] = -1.0; // corrected rate = true - bias error
            for j in 0..3 {
                h[ATT + j] = h_att[(i, j)];
            }
            out.push(ScalarObs { z: w_eb[i], h, r: self.sd * self.sd });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::measure::testing::{check_h, context, no_bias};

    #[test]
    fn zupt_and_zaru_rows_match_finite_differences() {
        let ctx = context();
        check_h::<18, _>(&ZeroVelocity { sd: 0.01 }, &ctx, 1e-6, &no_bias);
        check_h::<18, _>(&ZeroRate { sd: 1e-4 }, &ctx, 1e-6, &no_bias);
    }

    #[test]
    fn zupt_and_zaru_residuals_and_variances() {
        let ctx = context();
        let mut out = ObsList::<18>::new();
        ZeroVelocity { sd: 0.5 }.observe(&ctx, &mut out);
        let z: Vec<f64> = out.iter().map(|o| o.z).collect();
        assert_eq!(z, [45.0, -20.0, -3.0]);
        assert!(out.iter().all(|o| o.r == 0.25));
        // At rest on the Earth the gyros see Earth rate only: the residual is zero.
        let c_nb = ctx.state.q_nb.inverse();
        let still = NavContext { omega_ib_b: c_nb * earth_rate_ned(ctx.state.pos.lat), ..ctx };
        let mut out = ObsList::<18>::new();
        ZeroRate { sd: 0.5 }.observe(&still, &mut out);
        assert!(
            out.iter().all(|o| o.z.abs() < 1e-18 && o.r == 0.25),
            "{:?}",
            out.iter().map(|o| o.z).collect::<Vec<_>>()
        );
    }
}
