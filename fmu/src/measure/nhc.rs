//! The land-vehicle (non-holonomic) constraint: a wheeled vehicle neither slips sideways nor
//! leaves the road, so its body-frame velocity has no lateral and no vertical component. Taken
//! at the IMU: the lateral velocity a turn gives an IMU ahead of the rear axle is part of the
//! constraint's 1-sigma. The constraint holds in the vehicle's frame: the body's unless the
//! vehicle-from-body rotation is given (a mounting whose boresight was estimated, `nhc` = 2).

use super::{Measurement, NavContext, ObsList};
use crate::attitude::skew;
use crate::filter::layout::{ATT, VEL};
use crate::filter::ScalarObs;
use nalgebra::{Matrix3, SVector};

/// Zero lateral (vehicle y) and vertical (vehicle z) velocity, each with 1-sigma `sd` (m/s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NonHolonomic {
    /// 1-sigma of the constraint (m/s).
    pub sd: f64,
    /// C_vb, the vehicle frame from the body frame; `None`: the body is the vehicle frame.
    pub c_vb: Option<Matrix3<f64>>,
}

impl<const N: usize> Measurement<N> for NonHolonomic {
    fn observe(&self, ctx: &NavContext, out: &mut ObsList<N>) {
        let s = &ctx.state;
        let c_bn = s.q_nb.inverse().to_rotation_matrix().into_inner();
        // NED to the frame of the constraint.
        let c_nb = match self.c_vb {
            Some(c_vb) => c_vb * c_bn,
            None => c_bn,
        };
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
        check_h::<18, _>(&NonHolonomic { sd: 0.1, c_vb: None }, &ctx, 1e-6, &no_bias);
        let mut out = ObsList::<29>::new();
        NonHolonomic { sd: 0.2, c_vb: None }.observe(&ctx, &mut out);
        let v_b = ctx.state.q_nb.inverse() * ctx.state.v_ned;
        let z: Vec<f64> = out.iter().map(|o| o.z).collect();
        assert_eq!(z, vec![v_b.y, v_b.z]);
        assert!(out.iter().all(|o| (o.r - 0.04).abs() < 1e-15));
    }

    #[test]
    fn in_a_vehicle_frame_the_residual_is_the_vehicle_velocity() {
        let ctx = context();
        let c_vb = *nalgebra::Rotation3::from_euler_angles(0.0, -0.1, 0.08).matrix();
        let m = NonHolonomic { sd: 0.1, c_vb: Some(c_vb) };
        check_h::<18, _>(&m, &ctx, 1e-6, &no_bias);
        let mut out = ObsList::<18>::new();
        m.observe(&ctx, &mut out);
        let v_v = c_vb * (ctx.state.q_nb.inverse() * ctx.state.v_ned);
        let z: Vec<f64> = out.iter().map(|o| o.z).collect();
        assert!((z[0] - v_v.y).abs() < 1e-12 && (z[1] - v_v.z).abs() < 1e-12, "{z:?} vs {v_v:?}");
        let v_b = ctx.state.q_nb.inverse() * ctx.state.v_ned;
        assert!((z[0] - v_b.y).abs() > 1e-3, "the rotation must matter: {} vs {}", z[0], v_b.y);
    }
}
