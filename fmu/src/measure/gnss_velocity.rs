//! GNSS antenna velocity (loose coupling), with the lever-arm rotation term.

use super::{Measurement, NavContext, ObsList};
use crate::attitude::skew;
use crate::earth::earth_rate_ned;
use crate::filter::layout::{ATT, BG, VEL};
use nalgebra::{Matrix3, SMatrix, Vector3};

/// A measured antenna NED velocity with its covariance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GnssVelocity {
    /// Measured antenna velocity, NED (m/s).
    pub v_ned: Vector3<f64>,
    /// Measurement covariance ((m/s)^2).
    pub cov_ned: Matrix3<f64>,
}

/// Body rate w.r.t. the Earth and the antenna velocity predicted by the INS.
pub fn antenna_velocity(ctx: &NavContext) -> (Vector3<f64>, Vector3<f64>) {
    let s = &ctx.state;
    let w_eb = ctx.omega_ib_b - s.q_nb.inverse() * earth_rate_ned(s.pos.lat);
    (w_eb, s.v_ned + s.q_nb * w_eb.cross(&ctx.lever_arm))
}

/// d v_ant / d phi: the lever-arm velocity turns with the attitude, and the body rate w.r.t. the
/// Earth changes through the projection of the Earth rate (w_eb(est) = w_eb + C^T [w_ie x] phi).
pub fn antenna_velocity_attitude_jacobian(ctx: &NavContext, w_eb: &Vector3<f64>) -> Matrix3<f64> {
    let c = ctx.state.q_nb.to_rotation_matrix().into_inner();
    let w_ie = earth_rate_ned(ctx.state.pos.lat);
    skew(&(c * w_eb.cross(&ctx.lever_arm))) - c * skew(&ctx.lever_arm) * c.transpose() * skew(&w_ie)
}

impl<const N: usize> Measurement<N> for GnssVelocity {
    fn observe(&self, ctx: &NavContext, out: &mut ObsList<N>) {
        let (w_eb, v_ant) = antenna_velocity(ctx);
        let z = v_ant - self.v_ned;
        let c = ctx.state.q_nb.to_rotation_matrix().into_inner();
        let mut h = SMatrix::<f64, 3, N>::zeros();
        h.fixed_view_mut::<3, 3>(0, VEL).copy_from(&Matrix3::identity());
        h.fixed_view_mut::<3, 3>(0, ATT).copy_from(&antenna_velocity_attitude_jacobian(ctx, &w_eb));
        // The corrected rate is true - bias error: d(w x l) = -(db x l) = l x db.
        h.fixed_view_mut::<3, 3>(0, BG).copy_from(&(c * skew(&ctx.lever_arm)));
        out.push_whitened(&z, &h, &self.cov_ned);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::measure::testing::{check_h, context, long_arm_context, no_bias};

    #[test]
    fn h_matches_finite_differences() {
        for ctx in [context(), long_arm_context()] {
            let (_, v_ant) = antenna_velocity(&ctx);
            let cov = Matrix3::new(0.01, 0.002, 0.0, 0.002, 0.02, -0.001, 0.0, -0.001, 0.04);
            let m = GnssVelocity { v_ned: v_ant, cov_ned: cov };
            let mut out = ObsList::<18>::new();
            m.observe(&ctx, &mut out);
            assert!(out.iter().all(|o| o.z.abs() < 1e-9));
            check_h::<18, _>(&m, &ctx, 1e-5, &no_bias);
        }
    }
}
