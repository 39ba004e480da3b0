//! The output sigmas at the end of the step, without propagating the covariance.
//!
//! The filter propagates P once per covariance interval (0.1 s aided, 1 s free inertial), but
//! the outputs describe t+h every step, like the extrapolated state. Over an interval of
//! length tau with F held, the filter's own propagation of the navigation block is
//! P_nn(tau) = Phi_n (P + tau Q/2) Phi_n^T + tau Q_n/2 with Phi_n = E + tau F_n + tau^2 G_n
//! (E = [I 0], F_n the navigation rows of F, G_n those of F^2 / 2; see `filter::transition`):
//! a polynomial of degree 5 in tau. Its coefficients for the 12 entries the outputs need are
//! computed once when an interval starts (F at its first step, where the filter uses the
//! interval's mean); a read evaluates 12 polynomials.

use crate::filter::layout::{ATT, CORE, POS, VEL};
use crate::filter::ErrorDynamics;
use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

/// Rows of the navigation errors (position, velocity, attitude).
const NAV: usize = 9;
/// The covariance entries the outputs read: position and velocity variances, the attitude
/// block's upper triangle.
const ENTRIES: [(usize, usize); 12] = [
    (POS, POS),
    (POS + 1, POS + 1),
    (POS + 2, POS + 2),
    (VEL, VEL),
    (VEL + 1, VEL + 1),
    (VEL + 2, VEL + 2),
    (ATT, ATT),
    (ATT, ATT + 1),
    (ATT, ATT + 2),
    (ATT + 1, ATT + 1),
    (ATT + 1, ATT + 2),
    (ATT + 2, ATT + 2),
];
/// Polynomial degree in tau (`at` spells out its Horner scheme).
const DEGREE: usize = 5;

/// Coefficients (ascending powers of tau) of the output entries of P over one interval.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SigmaPolynomial {
    coef: [[f64; DEGREE + 1]; ENTRIES.len()],
}

/// Position and velocity 1-sigma and the attitude covariance block.
pub type Sigmas = (Vector3<f64>, Vector3<f64>, Matrix3<f64>);

impl SigmaPolynomial {
    /// The polynomial of covariance `p` under the INS block `f` of the dynamics and the
    /// process noise PSD `q` (only the first 15 states matter: the tail does not drive them).
    ///
    /// With Y = F_n P, 2G_n = F_n[:, nav] F_n + F_n[:, bias] diag(F_bias) (the sensor-bias rows
    /// of F are diagonal, as `filter::transition` uses too) and D = Q/2, the coefficients of
    /// entry (i, j) are, in ascending powers of tau (`Phi_n (P + tau D) Phi_n^T + tau D_n`
    /// expanded; rows i, j of the 9 x 15 matrices, `.` the dot product):
    ///
    /// - 0: P_ij
    /// - 1: Y_ij + Y_ji + 2 D_ij
    /// - 2: (GP)_ij + (GP)_ji + Y_i.F_j + (FD)_ij + (FD)_ji
    /// - 3: (GP)_i.F_j + (GP)_j.F_i + (FD)_i.F_j + (GD)_ij + (GD)_ji
    /// - 4: (GP)_i.G_j + (GD)_i.F_j + (FD)_i.G_j
    /// - 5: (GD)_i.G_j
    ///
    /// 2 G_n P = F_n[:, nav] Y + F_n[:, bias] diag(F_bias) P[bias, :] reuses Y, so every product
    /// is F_n times 15 rows, whose structural zeros are skipped; the factors 1/2 of G are
    /// applied to the sums (exact scalings).
    pub fn new<const N: usize>(p: &SMatrix<f64, N, N>, f: &ErrorDynamics<N>, q: &SVector<f64, N>) -> Self {
        let fc = &f.core;
        let mut f_n = [[0.0; CORE]; NAV];
        for (i, fi) in f_n.iter_mut().enumerate() {
            for (k, v) in fi.iter_mut().enumerate() {
                *v = fc[(i, k)];
            }
        }
        let f_bias: [f64; CORE - NAV] = std::array::from_fn(|b| fc[(NAV + b, NAV + b)]);
        // The INS block of P by rows: column k of the storage is row k (P is symmetric).
        let pc = |k: usize| -> &Row { p.as_slice()[k * N..k * N + CORE].try_into().expect("15") };
        let d: Row = std::array::from_fn(|k| q[k] * 0.5);
        // Y = F_n P and 2 G_n in one pass over the nonzeros of F_n.
        let mut y = [[0.0; CORE]; NAV];
        let mut g2 = [[0.0; CORE]; NAV];
        for i in 0..NAV {
            let (yi, gi) = (&mut y[i], &mut g2[i]);
            for k in 0..CORE {
                let a = f_n[i][k];
                if a != 0.0 {
                    axpy(yi, a, pc(k));
                    if k < NAV {
                        axpy(gi, a, &f_n[k]);
                    } else {
                        gi[k] += a * f_bias[k - NAV];
                    }
                }
            }
        }
        // 2 G_n P = F_n[:, nav] Y + F_n[:, bias] diag(F_bias) P[bias, :].
        let mut h = [[0.0; CORE]; NAV];
        for (hi, fi) in h.iter_mut().zip(&f_n) {
            for k in 0..NAV {
                if fi[k] != 0.0 {
                    axpy(hi, fi[k], &y[k]);
                }
            }
            for k in NAV..CORE {
                let w = fi[k] * f_bias[k - NAV];
                if w != 0.0 {
                    axpy(hi, w, pc(k));
                }
            }
        }
        let scaled = |m: &[Row; NAV]| -> [Row; NAV] {
            let mut out = *m;
            for r in out.iter_mut() {
                for (v, dk) in r.iter_mut().zip(&d) {
                    *v *= dk;
                }
            }
            out
        };
        let (fd, gd2) = (scaled(&f_n), scaled(&g2));
        let mut coef = [[0.0; DEGREE + 1]; ENTRIES.len()];
        for (c, &(i, j)) in coef.iter_mut().zip(&ENTRIES) {
            let s = Dots::of(i, j, &y, &h, &f_n, &g2, &fd, &gd2);
            let d_ij = if i == j { d[i] } else { 0.0 };
            *c = [
                pc(i)[j],
                y[i][j] + y[j][i] + 2.0 * d_ij,
                0.5 * (h[i][j] + h[j][i]) + s.yf + fd[i][j] + fd[j][i],
                0.5 * (s.hf + gd2[i][j] + gd2[j][i]) + s.fdf,
                0.25 * s.hg + 0.5 * (s.gdf + s.fdg),
                0.25 * s.gdg,
            ];
        }
        SigmaPolynomial { coef }
    }

    /// The sigmas `tau` seconds into the interval.
    pub fn at(&self, tau: f64) -> Sigmas {
        let mut v = [0.0; ENTRIES.len()];
        for (ve, c) in v.iter_mut().zip(&self.coef) {
            *ve = c[0] + tau * (c[1] + tau * (c[2] + tau * (c[3] + tau * (c[4] + tau * c[5]))));
        }
        let sd = |k: usize| v[k].max(0.0).sqrt();
        let att = Matrix3::new(v[6], v[7], v[8], v[7], v[9], v[10], v[8], v[10], v[11]);
        (Vector3::new(sd(0), sd(1), sd(2)), Vector3::new(sd(3), sd(4), sd(5)), att)
    }
}

/// The sigmas of covariance `p` as they are (no interval pending).
pub fn sigmas_of<const N: usize>(p: &SMatrix<f64, N, N>) -> Sigmas {
    let sd = |i: usize| p[(i, i)].max(0.0).sqrt();
    let v3 = |i: usize| Vector3::new(sd(i), sd(i + 1), sd(i + 2));
    (v3(POS), v3(VEL), p.fixed_view::<3, 3>(ATT, ATT).into_owned())
}

/// One row of the INS block (15 columns).
type Row = [f64; CORE];

/// y += a x.
#[inline(always)]
fn axpy(y: &mut Row, a: f64, x: &Row) {
    for (yi, xi) in y.iter_mut().zip(x) {
        *yi += a * xi;
    }
}

/// The dot products of one entry (i, j): H = 2 G_n P, G2 = 2 G_n, FD = F_n D, GD2 = 2 G_n D.
struct Dots {
    /// Y_i . F_j
    yf: f64,
    /// H_i . F_j + H_j . F_i
    hf: f64,
    /// FD_i . F_j
    fdf: f64,
    /// H_i . G2_j
    hg: f64,
    /// GD2_i . F_j
    gdf: f64,
    /// FD_i . G2_j
    fdg: f64,
    /// GD2_i . G2_j
    gdg: f64,
}

impl Dots {
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn of(
        i: usize,
        j: usize,
        y: &[Row; NAV],
        h: &[Row; NAV],
        f: &[Row; NAV],
        g2: &[Row; NAV],
        fd: &[Row; NAV],
        gd2: &[Row; NAV],
    ) -> Self {
        let mut s = Dots { yf: 0.0, hf: 0.0, fdf: 0.0, hg: 0.0, gdf: 0.0, fdg: 0.0, gdg: 0.0 };
        for k in 0..CORE {
            s.yf += y[i][k] * f[j][k];
            s.hf += h[i][k] * f[j][k] + h[j][k] * f[i][k];
            s.fdf += fd[i][k] * f[j][k];
            s.hg += h[i][k] * g2[j][k];
            s.gdf += gd2[i][k] * f[j][k];
            s.fdg += fd[i][k] * g2[j][k];
            s.gdg += gd2[i][k] * g2[j][k];
        }
        s
    }
}

#[cfg(test)]
#[path = "sigma_now_tests.rs"]
mod tests;
