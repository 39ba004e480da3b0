//! The land-vehicle (non-holonomic) constraint: a wheeled vehicle neither slips sideways nor
//! leaves the road, so its body-frame velocity has no lateral and no vertical component. Taken
//! at the IMU: the lateral velocity a turn gives an IMU ahead of the rear axle is part of the
//! constraint's 1-sigma.

use super::{Measurement, NavContext, ObsList};
use crate::attitude::skew;
use crate::filter::layout::{ATT, VEL};
use crate::filter::ScalarObs;
use nalgebra::SVector;

/// Zero lateral (body y) and vertical (body z) velocity, each with 1-sigma `sd` (m/s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NonHolonomic {
    /// 1-sigma of the constraint (m/s).
    pub sd: f64,
}

impl<const N: usize> Measurement<N> for NonHolonomic {
    fn observe(&self, ctx: &NavContext, out: &mut ObsList<N>) {
        let s = &ctx.state;
        let c_nb = s.q_nb.inverse().to_rotation_matrix().into_inner();
        let v_b = c_nb * s.v_ned;
        // C_nb(est) = C_nb (I + [phi x]): v_b(est) = v_b + C_nb dv - C_nb [v x] phi.
        let h_att = -(c_nb * skew(&s.v_ned));
        for i in 1..3 {
            let mut h = SVector::<f64, N>::zeros();
            for j in 0..3 {
                h[VEL + j] = c_nb[(i, j)];
                h[ATT + j] = h_att[(i, j)];
            }
            out.push(ScalarObs { z: v_b[i], h, r: self.sd * self.sd });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::measure::testing::{check_h, context, no_bias};

    #[test]
    fn rows_match_finite_differences_and_the_residual_is_the_body_velocity() {
        let ctx = context();
        check_h::<18, _>(&NonHolonomic { sd: 0.1 }, &ctx, 1e-6, &no_bias);
        let mut out = ObsList::<29>::new();
        NonHolonomic { sd: 0.2 }.observe(&ctx, &mut out);
        let v_b = ctx.state.q_nb.inverse() * ctx.state.v_ned;
        let z: Vec<f64> = out.iter().map(|o| o.z).collect();
        assert_eq!(z, vec![v_b.y, v_b.z]);
        assert!(out.iter().all(|o| (o.r - 0.04).abs() < 1e-15));
    }
}
