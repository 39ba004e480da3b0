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
