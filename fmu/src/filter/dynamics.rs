//! The linearized INS error dynamics dx/dt = F x + G w, in the local-level NED frame
//! (Titterton & Weston ch. 12; Groves ch. 14), and the continuous process noise.
//!
//! F is kept in its sparse structure: a dense 15x15 INS block, a diagonal for the first-order
//! Gauss-Markov states beyond it, and the clock-bias/drift coupling. Multiplying by F costs
//! 15 x 15 x N instead of N^3.

use super::layout::{ATT, BA, BG, CORE, POS, VEL};
use crate::attitude::skew;
use crate::earth::wgs84::OMEGA_IE;
use crate::earth::{earth_rate_ned_with, transport_rate_ned_with, Radii};
use crate::ins::{NavState, StepKinematics};
use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

/// The point F is evaluated at: the navigation state and the step's specific force. The filter
/// averages it over a covariance interval (see `Interval`); every entry of F is linear in the
/// attitude matrix and the specific force, so their means give the interval's mean F.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Linearization {
    /// Latitude (rad).
    pub lat: f64,
    /// Height (m).
    pub alt: f64,
    /// NED velocity (m/s).
    pub v_ned: Vector3<f64>,
    /// Body-to-NED attitude matrix C_b^n.
    pub c_bn: Matrix3<f64>,
    /// Specific force, NED (m/s^2).
    pub f_ned: Vector3<f64>,
}

impl Linearization {
    /// The linearization point of one IMU step from `s` with kinematics `k`.
    pub fn at(s: &NavState, k: &StepKinematics) -> Self {
        Linearization { lat: s.pos.lat, alt: s.pos.alt, v_ned: s.v_ned, c_bn: k.c_bn, f_ned: k.f_ned }
    }

    /// All zero: the start of a sum.
    pub fn zero() -> Self {
        Linearization {
            lat: 0.0,
            alt: 0.0,
            v_ned: Vector3::zeros(),
            c_bn: Matrix3::zeros(),
            f_ned: Vector3::zeros(),
        }
    }

    /// self += w l, field by field (for time-weighted means).
    pub fn add_scaled(&mut self, l: &Linearization, w: f64) {
        self.lat += l.lat * w;
        self.alt += l.alt * w;
        self.v_ned += l.v_ned * w;
        self.c_bn += l.c_bn * w;
        self.f_ned += l.f_ned * w;
    }
}

/// Continuous-time noise of the INS error states (spectral densities, SI).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct NoiseModel {
    /// Velocity random walk PSD ((m/s^2)^2/Hz).
    pub accel_psd: f64,
    /// Angular random walk PSD ((rad/s)^2/Hz).
    pub gyro_psd: f64,
    /// Accelerometer bias 1-sigma (m/s^2) and correlation time (s, 0 = random constant).
    pub accel_bias: (f64, f64),
    /// Gyro bias 1-sigma (rad/s) and correlation time (s, 0 = random constant).
    pub gyro_bias: (f64, f64),
}

/// First-order Gauss-Markov rate (-1/tau, 0 for a random constant) and driving PSD 2 sigma^2/tau.
pub fn gauss_markov(sd: f64, tau: f64) -> (f64, f64) {
    if tau > 0.0 {
        (-1.0 / tau, 2.0 * sd * sd / tau)
    } else {
        (0.0, 0.0)
    }
}

/// The sparse F of an N-state filter.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ErrorDynamics<const N: usize> {
    /// The dense INS block F[0..15, 0..15].
    pub core: SMatrix<f64, CORE, CORE>,
    /// F[i, i] for i >= 15 (first-order Gauss-Markov rates); entries below 15 are unused.
    pub diag: SVector<f64, N>,
    /// One off-diagonal coupling (row, column, value) beyond the INS block, e.g. clock bias
    /// driven by clock drift.
    pub coupling: Option<(usize, usize, f64)>,
}

impl<const N: usize> ErrorDynamics<N> {
    /// Dynamics with an INS block of zeros (filled per step by [`ErrorDynamics::set_ins`]).
    pub fn new(diag: SVector<f64, N>, coupling: Option<(usize, usize, f64)>) -> Self {
        ErrorDynamics { core: SMatrix::zeros(), diag, coupling }
    }

    /// Fill the INS block at linearization point `l`. `ba_rate`, `bg_rate` are the Gauss-Markov
    /// rates (-1/tau or 0) of the sensor biases.
    pub fn set_ins(&mut self, l: &Linearization, ba_rate: f64, bg_rate: f64) {
        let f = &mut self.core;
        *f = SMatrix::zeros();
        let lat = l.lat;
        let h = l.alt;
        let v = l.v_ned;
        let (sl, cl) = lat.sin_cos();
        let tl = sl / cl;
        let r = Radii::from_sin_lat(sl);
        let (rm, rn) = (r.meridian + h, r.transverse + h);
        let c_bn = l.c_bn;
        let w_ie = earth_rate_ned_with(sl, cl);
        let w_en = transport_rate_ned_with(tl, h, &v, &r);
        let w_in = w_ie + w_en;

        // Partial derivatives of omega_ie and omega_en w.r.t. the position error (NED metres:
        // dlat = dr_N / R_M, dh = -dr_D) and the velocity error.
        let mut dwie_dr = Matrix3::zeros();
        dwie_dr[(0, 0)] = -OMEGA_IE * sl / rm;
        dwie_dr[(2, 0)] = -OMEGA_IE * cl / rm;
        let mut dwen_dr = Matrix3::zeros();
        dwen_dr[(0, 2)] = v.y / (rn * rn);
        dwen_dr[(1, 2)] = -v.x / (rm * rm);
        dwen_dr[(2, 0)] = -v.y / (rn * rm * cl * cl);
        dwen_dr[(2, 2)] = -v.y * tl / (rn * rn);
        let mut dwen_dv = Matrix3::zeros();
        dwen_dv[(0, 1)] = 1.0 / rn;
        dwen_dv[(1, 0)] = -1.0 / rm;
        dwen_dv[(2, 1)] = -tl / rn;

        // Position error (m): d(dr)/dt = dv + transport terms.
        let mut frr = Matrix3::zeros();
        frr[(0, 0)] = -v.z / rm;
        frr[(0, 2)] = v.x / rm;
        frr[(1, 0)] = v.y * tl / rm;
        frr[(1, 1)] = -(v.z + v.x * tl) / rn;
        frr[(1, 2)] = v.y / rn;
        f.fixed_view_mut::<3, 3>(POS, POS).copy_from(&frr);
        f.fixed_view_mut::<3, 3>(POS, VEL).copy_from(&Matrix3::identity());

        // Velocity error.
        let g = crate::earth::gravity::normal_gravity_with_sin(sl, h);
        let r_geo = (r.meridian * r.transverse).sqrt() + h;
        // -(2 d_omega_ie + d_omega_en) x v = [v x] (2 d_omega_ie + d_omega_en)
        let mut fvr = skew(&v) * (2.0 * dwie_dr + dwen_dr);
        fvr[(2, 2)] += 2.0 * g / r_geo; // gravity decreases with height (dh = -dr_D)
        f.fixed_view_mut::<3, 3>(VEL, POS).copy_from(&fvr);
        let fvv = skew(&v) * dwen_dv - skew(&(2.0 * w_ie + w_en));
        f.fixed_view_mut::<3, 3>(VEL, VEL).copy_from(&fvv);
        f.fixed_view_mut::<3, 3>(VEL, ATT).copy_from(&skew(&l.f_ned));
        f.fixed_view_mut::<3, 3>(VEL, BA).copy_from(&(-c_bn));

        // Attitude error.
        f.fixed_view_mut::<3, 3>(ATT, POS).copy_from(&(dwie_dr + dwen_dr));
        f.fixed_view_mut::<3, 3>(ATT, VEL).copy_from(&dwen_dv);
        f.fixed_view_mut::<3, 3>(ATT, ATT).copy_from(&(-skew(&w_in)));
        f.fixed_view_mut::<3, 3>(ATT, BG).copy_from(&c_bn);

        // Sensor biases (first-order Gauss-Markov or random constant).
        for i in 0..3 {
            f[(BA + i, BA + i)] = ba_rate;
            f[(BG + i, BG + i)] = bg_rate;
        }
    }

    /// F * M, using the structure of F.
    pub fn mul(&self, m: &SMatrix<f64, N, N>) -> SMatrix<f64, N, N> {
        let mut out = SMatrix::<f64, N, N>::zeros();
        for i in 0..CORE {
            for k in 0..CORE {
                let a = self.core[(i, k)];
                if a != 0.0 {
                    for j in 0..N {
                        out[(i, j)] += a * m[(k, j)];
                    }
                }
            }
        }
        for i in CORE..N {
            let a = self.diag[i];
            if a != 0.0 {
                for j in 0..N {
                    out[(i, j)] = a * m[(i, j)];
                }
            }
        }
        if let Some((r, c, a)) = self.coupling {
            for j in 0..N {
                out[(r, j)] += a * m[(c, j)];
            }
        }
        out
    }

    /// F as a dense matrix (for tests and diagnostics).
    pub fn dense(&self) -> SMatrix<f64, N, N> {
        self.mul(&SMatrix::identity())
    }
}

/// Continuous process-noise PSD of the INS error states (diagonal), written into `q[0..15]`.
pub fn ins_process_noise<const N: usize>(noise: &NoiseModel, q: &mut SVector<f64, N>) {
    let (_, qa) = gauss_markov(noise.accel_bias.0, noise.accel_bias.1);
    let (_, qg) = gauss_markov(noise.gyro_bias.0, noise.gyro_bias.1);
    for i in 0..3 {
        q[POS + i] = 0.0;
        // Isotropic sensor noise is unchanged by the body-to-NED rotation.
        q[VEL + i] = noise.accel_psd;
        q[ATT + i] = noise.gyro_psd;
        q[BA + i] = qa;
        q[BG + i] = qg;
    }
}

#[cfg(test)]
mod tests {
    //! F against numerical partial derivatives of the navigation equations, written here
    //! independently from the public Earth-model functions.
    use super::*;
    use crate::attitude::{dcm_from_euler, Euler};
    use crate::earth::ecef::Geodetic;
    use crate::earth::{earth_rate_ned, transport_rate_ned};
    use crate::filter::nav_error::nav_error;
    use crate::ins::NavState;
    use nalgebra::{Rotation3, UnitQuaternion};

    fn point() -> Linearization {
        let c_bn = dcm_from_euler(&Euler { roll: 0.2, pitch: -0.1, yaw: 2.0 });
        Linearization {
            lat: 0.6,
            alt: 1200.0,
            v_ned: Vector3::new(40.0, -30.0, -2.0),
            c_bn,
            f_ned: Vector3::new(0.8, 1.5, -9.6),
        }
    }

    /// (w_in, w_ie) at latitude, height and velocity.
    fn rates(lat: f64, h: f64, v: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
        let w_ie = earth_rate_ned(lat);
        (w_ie + transport_rate_ned(lat, h, v, &Radii::at(lat)), w_ie)
    }

    /// The velocity rate without the specific force: g - (2 w_ie + w_en) x v.
    fn accel(lat: f64, h: f64, v: &Vector3<f64>) -> Vector3<f64> {
        let (w_in, w_ie) = rates(lat, h, v);
        let g = crate::earth::gravity::normal_gravity(lat, h);
        Vector3::new(0.0, 0.0, g) - (w_in + w_ie).cross(v)
    }

    /// d/dt of the position error (NED m) of an estimate moved from the truth by `dr` (NED m)
    /// and `dv`, both flying their velocity: central difference over 1 s.
    fn position_error_rate(l: &Linearization, dr: &Vector3<f64>, dv: &Vector3<f64>) -> Vector3<f64> {
        let fly = |lat: f64, lon: f64, h: f64, v: &Vector3<f64>, t: f64| {
            let r = Radii::at(lat);
            let p = Geodetic::new(
                lat + v.x / (r.meridian + h) * t,
                lon + v.y / ((r.transverse + h) * lat.cos()) * t,
                h - v.z * t,
            );
            NavState { pos: p, v_ned: *v, q_nb: UnitQuaternion::identity() }
        };
        let r = Radii::at(l.lat);
        let (lat_e, lon_e, h_e) = (
            l.lat + dr.x / (r.meridian + l.alt),
            0.3 + dr.y / ((r.transverse + l.alt) * l.lat.cos()),
            l.alt - dr.z,
        );
        let ve = l.v_ned + dv;
        let at = |t: f64| {
            nav_error(&fly(lat_e, lon_e, h_e, &ve, t), &fly(l.lat, 0.3, l.alt, &l.v_ned, t))
                .fixed_rows::<3>(0)
                .into_owned()
        };
        (at(1.0) - at(-1.0)) / 2.0
    }

    #[test]
    fn ins_block_matches_numerical_partials_of_the_navigation_equations() {
        let l = point();
        let mut f = ErrorDynamics::<CORE>::new(SVector::zeros(), None);
        let (ba_rate, bg_rate) = (-1.0 / 100.0, -1.0 / 300.0);
        f.set_ins(&l, ba_rate, bg_rate);
        let fm = f.dense();
        let r = Radii::at(l.lat);
        // A unit NED position error moves latitude and height by these.
        let to_geo = |dr: &Vector3<f64>| (l.lat + dr.x / (r.meridian + l.alt), l.alt - dr.z);
        let mut expect = SMatrix::<f64, CORE, CORE>::zeros();
        for k in 0..3 {
            let mut e = Vector3::zeros();
            let (d_r, d_v) = (100.0, 0.1);
            e[k] = 1.0;
            // Position and velocity columns by central differences.
            let (lp, hp) = to_geo(&(e * d_r));
            let (lm, hm) = to_geo(&(-e * d_r));
            let w_dr = (rates(lp, hp, &l.v_ned).0 - rates(lm, hm, &l.v_ned).0) / (2.0 * d_r);
            let a_dr = (accel(lp, hp, &l.v_ned) - accel(lm, hm, &l.v_ned)) / (2.0 * d_r);
            let (vp, vm) = (l.v_ned + e * d_v, l.v_ned - e * d_v);
            let w_dv = (rates(l.lat, l.alt, &vp).0 - rates(l.lat, l.alt, &vm).0) / (2.0 * d_v);
            let a_dv = (accel(l.lat, l.alt, &vp) - accel(l.lat, l.alt, &vm)) / (2.0 * d_v);
            let p_dr = (position_error_rate(&l, &(e * d_r), &Vector3::zeros())
                - position_error_rate(&l, &(-e * d_r), &Vector3::zeros()))
                / (2.0 * d_r);
            let p_dv = (position_error_rate(&l, &Vector3::zeros(), &(e * d_v))
                - position_error_rate(&l, &Vector3::zeros(), &(-e * d_v)))
                / (2.0 * d_v);
            expect.fixed_view_mut::<3, 1>(POS, POS + k).copy_from(&p_dr);
            expect.fixed_view_mut::<3, 1>(POS, VEL + k).copy_from(&p_dv);
            expect.fixed_view_mut::<3, 1>(VEL, POS + k).copy_from(&a_dr);
            expect.fixed_view_mut::<3, 1>(VEL, VEL + k).copy_from(&a_dv);
            expect.fixed_view_mut::<3, 1>(ATT, POS + k).copy_from(&w_dr);
            expect.fixed_view_mut::<3, 1>(ATT, VEL + k).copy_from(&w_dv);
        }
        let (w_in, _) = rates(l.lat, l.alt, &l.v_ned);
        // C_est = (I - [phi x]) C: the specific force error is f x phi... resolved: [f x] phi.
        expect.fixed_view_mut::<3, 3>(VEL, ATT).copy_from(&skew(&l.f_ned));
        expect.fixed_view_mut::<3, 3>(VEL, BA).copy_from(&(-l.c_bn));
        expect.fixed_view_mut::<3, 3>(ATT, ATT).copy_from(&(-skew(&w_in)));
        expect.fixed_view_mut::<3, 3>(ATT, BG).copy_from(&l.c_bn);
        for i in 0..3 {
            expect[(BA + i, BA + i)] = ba_rate;
            expect[(BG + i, BG + i)] = bg_rate;
        }
        // F neglects the change of the radii of curvature with latitude (about e^2 = 0.7 % of the
        // transport terms) and the latitude gradient of gravity; everything else is exact.
        let scale = |i: usize, j: usize| -> f64 {
            match (i / 3, j / 3) {
                (0, 0) => 1e-2 * l.v_ned.norm() / r.meridian,
                (1, 0) if i == VEL + 2 => 1e-8 + 1e-2 * fm[(i, j)].abs(),
                // Entry by entry (the Coriolis and transport sensitivities are 1e-9..1e-12 /s^2,
                // a thousandth of the gravity gradient beside them).
                (1, 0) => 1e-2 * fm[(i, j)].abs().max(expect[(i, j)].abs()) + 1e-15,
                (b, 0) => 1e-2 * fm.fixed_view::<3, 3>(3 * b, 0).abs().max(),
                _ => 1e-6 * fm[(i, j)].abs() + 1e-15,
            }
        };
        for i in 0..CORE {
            for j in 0..CORE {
                assert!(
                    (fm[(i, j)] - expect[(i, j)]).abs() <= scale(i, j),
                    "F[{i}, {j}] = {:e}, navigation equations {:e}",
                    fm[(i, j)],
                    expect[(i, j)]
                );
            }
        }
    }

    #[test]
    fn mul_uses_the_tail_and_the_coupling() {
        let mut diag = SVector::<f64, 18>::zeros();
        diag[15] = -0.5;
        diag[17] = -0.25;
        let mut f = ErrorDynamics::<18>::new(diag, Some((15, 16, 3.0)));
        f.set_ins(&point(), -0.01, -0.02);
        let dense = f.dense();
        assert_eq!(dense.fixed_view::<CORE, CORE>(0, 0), f.core);
        assert_eq!(
            (dense[(15, 15)], dense[(15, 16)], dense[(16, 16)], dense[(17, 17)]),
            (-0.5, 3.0, 0.0, -0.25)
        );
        assert_eq!(dense.fixed_view::<3, 18>(15, 0).iter().filter(|v| **v != 0.0).count(), 3);
        let m = SMatrix::<f64, 18, 18>::from_fn(|i, j| (i as f64 - j as f64 * 0.5).sin());
        assert!((f.mul(&m) - dense * m).norm() < 1e-12);
    }

    #[test]
    fn process_noise_of_every_ins_state() {
        let noise =
            NoiseModel { accel_psd: 1e-4, gyro_psd: 1e-8, accel_bias: (0.01, 100.0), gyro_bias: (1e-5, 0.0) };
        let mut q = SVector::<f64, 16>::from_element(7.0);
        ins_process_noise(&noise, &mut q);
        for i in 0..3 {
            assert_eq!(
                [q[POS + i], q[VEL + i], q[ATT + i], q[BA + i], q[BG + i]],
                [0.0, 1e-4, 1e-8, 2e-6, 0.0]
            );
        }
        assert_eq!(q[15], 7.0, "states beyond the INS block are the caller's");
    }

    #[test]
    fn linearization_sums_field_by_field() {
        let mut s = Linearization::zero();
        s.add_scaled(&point(), 2.0);
        let p = point();
        assert_eq!(
            (s.lat, s.alt, s.v_ned, s.c_bn, s.f_ned),
            (2.0 * p.lat, 2.0 * p.alt, 2.0 * p.v_ned, 2.0 * p.c_bn, 2.0 * p.f_ned)
        );
        let n = NavState {
            pos: Geodetic::new(0.1, 0.2, 3.0),
            v_ned: Vector3::x(),
            q_nb: UnitQuaternion::from_rotation_matrix(&Rotation3::identity()),
        };
        let k = crate::ins::StepKinematics {
            f_ned: Vector3::y(),
            omega_ib_b: Vector3::z(),
            c_bn: p.c_bn,
            dt: 0.01,
        };
        assert_eq!(
            Linearization::at(&n, &k),
            Linearization { lat: 0.1, alt: 3.0, v_ned: Vector3::x(), c_bn: p.c_bn, f_ned: Vector3::y() }
        );
    }
}
