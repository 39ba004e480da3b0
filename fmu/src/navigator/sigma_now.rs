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
        #[cfg(target_arch = "x86_64")]
        if crate::filter::simd::has_avx2() {
            /// The kernel compiled for AVX2.
            #[target_feature(enable = "avx2")]
            fn avx2<const N: usize>(
                p: &SMatrix<f64, N, N>,
                f: &ErrorDynamics<N>,
                q: &SVector<f64, N>,
            ) -> SigmaPolynomial {
                SigmaPolynomial::kernel(p, f, q)
            }
            // SAFETY: the CPU supports AVX2, checked just above.
            return unsafe { avx2(p, f, q) };
        }
        Self::kernel(p, f, q)
    }

    /// [`SigmaPolynomial::new`], for the build `filter::simd` chooses.
    #[inline(always)]
    fn kernel<const N: usize>(p: &SMatrix<f64, N, N>, f: &ErrorDynamics<N>, q: &SVector<f64, N>) -> Self {
        let fc = &f.core;
        // The navigation rows of F, padded, and the columns of their nonzeros (bit k).
        let (mut f_n, mut nz) = ([[0.0; W]; NAV], [0u16; NAV]);
        for ((fi, m), i) in f_n.iter_mut().zip(&mut nz).zip(0..) {
            for (k, v) in fi.iter_mut().take(CORE).enumerate() {
                *v = fc[(i, k)];
                *m |= u16::from(*v != 0.0) << k;
            }
        }
        let f_bias: [f64; CORE - NAV] = std::array::from_fn(|b| fc[(NAV + b, NAV + b)]);
        // The Gauss-Markov biases (bit b; random constants have a zero rate).
        let gm = f_bias.iter().enumerate().fold(0u16, |m, (b, r)| m | u16::from(*r != 0.0) << b);
        // The INS block of P by rows: column k of the storage is row k (P is symmetric).
        // (16 of them, the last a copy of the first that no bit of a 15-bit mask selects.)
        let pc: [&[f64; CORE]; W] = std::array::from_fn(|k| {
            let k = k % CORE;
            p.as_slice()[k * N..k * N + CORE].try_into().expect("a row of 15")
        });
        let mut d = [0.0; W];
        for (dk, qk) in d.iter_mut().zip(q.iter()).take(CORE) {
            *dk = qk * 0.5;
        }
        let nav_mask = (1u16 << NAV) - 1;
        // Y = F_n P, 2 G_n = F_n[:, nav] F_n + F_n[:, bias] diag(F_bias) and
        // H = 2 G_n P = F_n[:, nav] Y + F_n[:, bias] diag(F_bias) P[bias, :].
        // (Plain loops, not `array::from_fn`, which the AVX2 build does not inline.)
        let mut y = [[0.0; W]; NAV];
        for (i, acc) in y.iter_mut().enumerate() {
            for k in ones(nz[i]) {
                axpy(acc, f_n[i][k], pc[k]);
            }
        }
        let mut g2 = [[0.0; W]; NAV];
        for (i, acc) in g2.iter_mut().enumerate() {
            for k in ones(nz[i] & nav_mask) {
                axpy(acc, f_n[i][k], &f_n[k]);
            }
            for (k, fb) in (NAV..CORE).zip(&f_bias) {
                acc[k] += f_n[i][k] * fb;
            }
        }
        let mut h = [[0.0; W]; NAV];
        for (i, acc) in h.iter_mut().enumerate() {
            for k in ones(nz[i] & nav_mask) {
                axpy(acc, f_n[i][k], &y[k]);
            }
            for k in ones((nz[i] >> NAV) & gm) {
                axpy(acc, f_n[i][NAV + k] * f_bias[k], pc[NAV + k]);
            }
        }
        let mut coef = [[0.0; DEGREE + 1]; ENTRIES.len()];
        for (c, &(i, j)) in coef.iter_mut().zip(&ENTRIES) {
            let (fi, fj, gi, gj, hi, hj) = (&f_n[i], &f_n[j], &g2[i], &g2[j], &h[i], &h[j]);
            // Lanes of the sums over k: Y_i.F_j; H_i.F_j + H_j.F_i + 2 FD_i.F_j;
            // H_i.G2_j + 2 GD2_i.F_j + 2 FD_i.G2_j; GD2_i.G2_j (u = H_i + 2 FD_i). On the
            // diagonal, the second is 2 (H_i + FD_i).F_i and the third (H_i + 4 FD_i).G2_i.
            let mut s = [[0.0; 2]; 4];
            if i == j {
                for m in 0..W / 2 {
                    #[allow(clippy::needless_range_loop)] // k = 2 m + l indexes 5-8 rows
                    for l in 0..2 {
                        let k = 2 * m + l;
                        let fd = fi[k] * d[k];
                        s[0][l] += y[i][k] * fi[k];
                        s[1][l] += 2.0 * (hi[k] + fd) * fi[k];
                        s[2][l] += (hi[k] + 4.0 * fd) * gi[k];
                        s[3][l] += gi[k] * d[k] * gi[k];
                    }
                }
            } else {
                for m in 0..W / 2 {
                    #[allow(clippy::needless_range_loop)] // k = 2 m + l indexes 5-8 rows
                    for l in 0..2 {
                        let k = 2 * m + l;
                        let (fd, gd) = (fi[k] * d[k], gi[k] * d[k]);
                        let u = hi[k] + 2.0 * fd;
                        s[0][l] += y[i][k] * fj[k];
                        s[1][l] += u * fj[k] + hj[k] * fi[k];
                        s[2][l] += u * gj[k] + 2.0 * gd * fj[k];
                        s[3][l] += gd * gj[k];
                    }
                }
            }
            let [s0, s1, s2, s3] = s.map(|v| v[0] + v[1]);
            let d_ij = if i == j { d[i] } else { 0.0 };
            *c = [
                pc[i][j],
                y[i][j] + y[j][i] + 2.0 * d_ij,
                0.5 * (hi[j] + hj[i]) + s0 + fi[j] * d[j] + fj[i] * d[i],
                0.5 * (s1 + gi[j] * d[j] + gj[i] * d[i]),
                0.25 * s2,
                0.25 * s3,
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

/// Padded row length: the 15 columns of the INS block and a zero, for pairs of lanes.
const W: usize = 16;
/// One row of the INS block, padded.
type Row = [f64; W];

/// The positions of the set bits of `m`, ascending.
fn ones(mut m: u16) -> impl Iterator<Item = usize> {
    std::iter::from_fn(move || {
        (m != 0).then(|| {
            let k = m.trailing_zeros() as usize;
            m &= m - 1;
            k
        })
    })
}

/// y += a x.
#[inline(always)]
fn axpy<const L: usize>(y: &mut Row, a: f64, x: &[f64; L]) {
    for (yi, xi) in y.iter_mut().zip(x) {
        *yi += a * xi;
    }
}

#[cfg(test)]
#[path = "sigma_now_tests.rs"]
mod tests;
