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
    //! Finite-difference check of every column of the H rows: perturb the truth by an error,
    //! compare the change of the residual with H times the error.
    use super::*;
    use crate::attitude::{dcm_from_euler, Euler};
    use crate::earth::Geodetic;
    use crate::filter::layout::{BG, CORE};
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

    /// [`context`] with a 20 m lever arm, so that the lever-arm terms of H stand far above the
    /// finite-difference tolerance.
    pub fn long_arm_context() -> NavContext {
        let c = context();
        NavContext { lever_arm: c.lever_arm * 10.0, ..c }
    }

    /// How a model's bias states enter its measurement: `raise(m, j, e)` is `m` measured with
    /// the true value of state `j` (>= 15) raised by `e`, or `None` when state `j` does not
    /// enter (its H column must then be exactly zero).
    pub type Raise<'a, M> = &'a dyn Fn(&M, usize, f64) -> Option<M>;

    /// Check every column of H against finite differences of the residuals: the 15 INS columns
    /// through the navigation state and the corrected rate, the columns beyond through `raise`.
    pub fn check_h<const N: usize, M: Measurement<N>>(m: &M, ctx: &NavContext, tol: f64, raise: Raise<M>) {
        check_h_neglecting(m, ctx, tol, &[], raise);
    }

    /// As [`check_h`], but the listed columns are zero in H by design: their true sensitivity
    /// must stay below the given bound.
    pub fn check_h_neglecting<const N: usize, M: Measurement<N>>(
        m: &M,
        ctx: &NavContext,
        tol: f64,
        neglected: &[(usize, f64)],
        raise: Raise<M>,
    ) {
        let mut base = ObsList::<N>::new();
        m.observe(ctx, &mut base);
        assert!(!base.is_empty());
        let eps = |j: usize| match j {
            0..3 => 1.0,
            3..6 => 1e-2,
            6..12 => 1e-4,
            12..CORE => 1e-6,
            _ => 1.0,
        };
        // None: state j enters neither the navigation state nor the measurement.
        let perturbed = |j: usize, sign: f64| {
            let mut c = *ctx;
            let mut model = None;
            if j < 9 {
                let mut dx = SVector::<f64, 9>::zeros();
                dx[j] = sign * eps(j);
                c.state = correct(&ctx.state, &(-dx)); // the estimate carries error +eps
            } else if (BG..CORE).contains(&j) {
                c.omega_ib_b[j - BG] -= sign * eps(j); // corrected rate = true - bias error
            } else if j >= CORE {
                model = Some(raise(m, j, sign * eps(j))?);
            }
            let mut out = ObsList::<N>::new();
            model.as_ref().unwrap_or(m).observe(&c, &mut out);
            assert_eq!(out.len(), base.len());
            Some(out)
        };
        for j in 0..N {
            let e = eps(j);
            // Central differences, so the check sees H and not the curvature of the model.
            let Some((plus, minus)) = perturbed(j, 1.0).zip(perturbed(j, -1.0)) else {
                assert!(base.iter().all(|a| a.h[j] == 0.0), "column {j} does not enter but H has it");
                continue;
            };
            for ((a, p), q) in base.iter().zip(plus.iter()).zip(minus.iter()) {
                // A bias state is the bias itself (measured = true + bias): z moves by h e.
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

    /// For models without bias states.
    pub fn no_bias<M>(_: &M, _: usize, _: f64) -> Option<M> {
        None
    }
}
