//! The map between two navigation states and the INS part of the error state, and the
//! closed-loop correction of a state by an estimated error.

use super::layout::{ATT, POS, VEL};
use crate::attitude::{quat_from_rotvec, rotvec_from_quat};
use crate::earth::{Geodetic, Radii};
use crate::ins::NavState;
use nalgebra::{SVector, UnitQuaternion, Vector3};

/// Position, velocity and attitude error of `est` w.r.t. `truth`, in the layout's units.
pub fn nav_error(est: &NavState, truth: &NavState) -> SVector<f64, 9> {
    let r = Radii::at(truth.pos.lat);
    let h = truth.pos.alt;
    let mut x = SVector::<f64, 9>::zeros();
    x[POS] = (est.pos.lat - truth.pos.lat) * (r.meridian + h);
    x[POS + 1] = (est.pos.lon - truth.pos.lon) * (r.transverse + h) * truth.pos.lat.cos();
    x[POS + 2] = -(est.pos.alt - truth.pos.alt);
    x.fixed_rows_mut::<3>(VEL).copy_from(&(est.v_ned - truth.v_ned));
    // C_est C_true^T = exp(-[phi x]).
    let phi = -rotvec_from_quat(&(est.q_nb * truth.q_nb.inverse()));
    x.fixed_rows_mut::<3>(ATT).copy_from(&phi);
    x
}

/// The state with the estimated error `dx` (position, velocity, attitude) removed.
pub fn correct(est: &NavState, dx: &SVector<f64, 9>) -> NavState {
    let r = Radii::at(est.pos.lat);
    let h = est.pos.alt;
    let pos = Geodetic::new(
        est.pos.lat - dx[POS] / (r.meridian + h),
        est.pos.lon - dx[POS + 1] / ((r.transverse + h) * est.pos.lat.cos()),
        est.pos.alt + dx[POS + 2],
    );
    let phi = Vector3::new(dx[ATT], dx[ATT + 1], dx[ATT + 2]);
    let q = quat_from_rotvec(&phi) * est.q_nb;
    NavState {
        pos,
        v_ned: est.v_ned - Vector3::new(dx[VEL], dx[VEL + 1], dx[VEL + 2]),
        q_nb: UnitQuaternion::new_normalize(q.into_inner()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::attitude::{dcm_from_euler, Euler};
    use crate::earth::GravityModel;
    use crate::filter::layout::{BA, BG, CORE};
    use crate::filter::ErrorDynamics;
    use crate::ins::{ImuIncrement, Strapdown};
    use nalgebra::{Rotation3, SMatrix};

    fn nominal() -> NavState {
        let e = Euler { roll: 0.2, pitch: 0.05, yaw: 2.0 };
        let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(dcm_from_euler(&e)));
        NavState { pos: Geodetic::new(0.6, 0.2, 1200.0), v_ned: Vector3::new(40.0, -30.0, -2.0), q_nb: q }
    }

    #[test]
    fn correct_undoes_nav_error() {
        let t = nominal();
        let mut dx = SVector::<f64, 9>::zeros();
        dx.copy_from_slice(&[12.0, -7.0, 3.0, 0.1, -0.2, 0.05, 1e-3, -2e-3, 5e-3]);
        let est = correct(&t, &(-dx)); // est = truth + dx (to first order)
        let back = nav_error(&est, &t);
        assert!((back - dx).norm() < 1e-5 * dx.norm(), "{:?}", back - dx);
        let again = correct(&est, &back);
        // Exact up to the second-order terms of the linear maps, O(|dx|^2 / R).
        assert!(nav_error(&again, &t).norm() < 1e-4);
    }

    /// Finite-difference test of the INS block of F: propagate a nominal and a perturbed state
    /// through the real mechanization and compare the error growth with the filter's
    /// discrete propagation prod(I + F dt + (F dt)^2 / 2) (second order here, so that the
    /// test sees F and not the first-order discretization of the filter).
    #[test]
    fn error_dynamics_match_the_mechanization() {
        let dt = 0.01;
        let steps = 100;
        let gyro = Vector3::new(0.02, -0.01, 0.06);
        let accel = Vector3::new(0.8, 1.5, -9.6);
        let eps: [f64; CORE] =
            [20.0, 20.0, 5.0, 0.2, 0.2, 0.2, 2e-3, 2e-3, 2e-3, 2e-3, 2e-3, 2e-3, 2e-5, 2e-5, 2e-5];
        // Nominal trajectory and the F along it.
        let mut nom = Strapdown::new(nominal(), GravityModel::Normal);
        let mut phi = SMatrix::<f64, CORE, CORE>::identity();
        let mut f = ErrorDynamics::<CORE>::new(SVector::zeros(), None);
        for _ in 0..steps {
            let s = nom.state;
            let k = nom.step(&ImuIncrement::from_rates(gyro, accel, dt));
            f.set_ins(&crate::filter::Linearization::at(&s, &k), 0.0, 0.0);
            let fphi = f.mul(&phi) * dt;
            phi += fphi + f.mul(&fphi) * (0.5 * dt);
        }
        for j in 0..CORE {
            let mut dx0 = SVector::<f64, CORE>::zeros();
            dx0[j] = eps[j];
            let start = correct(&nominal(), &(-dx0.fixed_rows::<9>(0).into_owned()));
            let mut pert = Strapdown::new(start, GravityModel::Normal);
            // The perturbed INS sees the bias error: corrected = true - error.
            let ba = Vector3::new(dx0[BA], dx0[BA + 1], dx0[BA + 2]);
            let bg = Vector3::new(dx0[BG], dx0[BG + 1], dx0[BG + 2]);
            for _ in 0..steps {
                pert.step(&ImuIncrement::from_rates(gyro - bg, accel - ba, dt));
            }
            let measured = nav_error(&pert.state, &nom.state);
            let predicted = (phi * dx0).fixed_rows::<9>(0).into_owned();
            // 1 % of the predicted value plus a floor per quantity (m, m/s, rad) well below
            // every coupling that matters (e.g. the gravity gradient, 1.5e-5 m/s here).
            let floors = [1e-4, 1e-4, 1e-4, 2e-6, 2e-6, 2e-6, 1e-8, 1e-8, 1e-8];
            for i in 0..9 {
                let tol = 0.01 * predicted[i].abs() + floors[i];
                assert!(
                    (measured[i] - predicted[i]).abs() < tol,
                    "error state {j} -> {i}: mechanization {} vs F {}",
                    measured[i],
                    predicted[i]
                );
            }
        }
    }
}
