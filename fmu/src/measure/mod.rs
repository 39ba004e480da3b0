//! Measurement models. Each one turns a measurement and the current navigation state into
//! scalar observations (residual predicted-minus-measured, sensitivity row, variance) of the
//! error state, through the one [`Measurement`] trait, so adding a sensor touches one file.

mod gnss_position;
mod gnss_velocity;
mod nhc;
mod obs_list;
mod pseudorange;
mod pseudorange_rate;
mod zupt;

pub use gnss_position::{antenna_offset, GnssPosition};
pub use gnss_velocity::{antenna_velocity, GnssVelocity};
pub use nhc::NonHolonomic;
pub use obs_list::ObsList;
pub use pseudorange::Pseudorange;
pub use pseudorange_rate::PseudorangeRate;
pub use zupt::{ZeroRate, ZeroVelocity};

use crate::ins::NavState;
use nalgebra::Vector3;

/// What a measurement model may use of the navigator at the measurement time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NavContext {
    /// The navigation state (corrected, in closed loop).
    pub state: NavState,
    /// GNSS antenna position in the body frame from the IMU (m).
    pub lever_arm: Vector3<f64>,
    /// Bias-corrected angular rate w.r.t. inertial space, body (rad/s).
    pub omega_ib_b: Vector3<f64>,
}

/// A measurement model for an N-state filter.
pub trait Measurement<const N: usize> {
    /// Append this measurement's scalar observations for `ctx` to `out`.
    fn observe(&self, ctx: &NavContext, out: &mut ObsList<N>);
}

#[cfg(test)]
pub(crate) mod testing {
    //! Finite-difference check of H rows: perturb the truth by an error, compare the change of
    //! the residual with H times the error.
    use super::*;
    use crate::attitude::{dcm_from_euler, Euler};
    use crate::earth::Geodetic;
    use crate::filter::layout::BG;
    use crate::filter::nav_error::correct;
    use nalgebra::{Rotation3, SVector, UnitQuaternion};

    /// A moving, banked, climbing aircraft with a 2 m lever arm.
    pub fn context() -> NavContext {
        let e = Euler { roll: 0.3, pitch: 0.1, yaw: -2.2 };
        let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(dcm_from_euler(&e)));
        NavContext {
            state: NavState {
                pos: Geodetic::new(0.55, 0.23, 1500.0),
                v_ned: Vector3::new(45.0, -20.0, -3.0),
                q_nb: q,
            },
            lever_arm: Vector3::new(1.5, -0.4, -1.2),
            omega_ib_b: Vector3::new(0.05, -0.02, 0.3),
        }
    }

    /// Check every core column of H against finite differences of the residuals.
    pub fn check_h<const N: usize>(m: &impl Measurement<N>, ctx: &NavContext, tol: f64) {
        check_h_neglecting(m, ctx, tol, &[]);
    }

    /// As [`check_h`], but the listed columns are zero in H by design: their true sensitivity
    /// must stay below the given bound.
    pub fn check_h_neglecting<const N: usize>(
        m: &impl Measurement<N>,
        ctx: &NavContext,
        tol: f64,
        neglected: &[(usize, f64)],
    ) {
        let mut base = ObsList::<N>::new();
        m.observe(ctx, &mut base);
        assert!(!base.is_empty());
        let eps = [1.0, 1.0, 1.0, 1e-2, 1e-2, 1e-2, 1e-4, 1e-4, 1e-4, 1e-4, 1e-4, 1e-4, 1e-6, 1e-6, 1e-6];
        let perturbed = |j: usize, sign: f64| {
            let mut dx = SVector::<f64, 9>::zeros();
            let mut c = *ctx;
            if j < 9 {
                dx[j] = sign * eps[j];
                c.state = correct(&ctx.state, &(-dx)); // the estimate carries error +eps
            } else if j >= BG {
                c.omega_ib_b[j - BG] -= sign * eps[j]; // corrected rate = true - bias error
            }
            let mut out = ObsList::<N>::new();
            m.observe(&c, &mut out);
            out
        };
        for (j, e) in eps.iter().enumerate() {
            // Central differences, so the check sees H and not the curvature of the model.
            let (plus, minus) = (perturbed(j, 1.0), perturbed(j, -1.0));
            for ((a, p), q) in base.iter().zip(plus.iter()).zip(minus.iter()) {
                let fd = (p.z - q.z) / (2.0 * e);
                let h = a.h[j];
                if let Some((_, bound)) = neglected.iter().find(|(c, _)| *c == j) {
                    assert!(h == 0.0 && fd.abs() < *bound, "neglected column {j}: H {h}, true {fd}");
                    continue;
                }
                assert!(
                    (fd - h).abs() <= tol * (1.0 + h.abs()),
                    "column {j}: finite difference {fd} vs H {h}"
                );
            }
        }
    }
}
