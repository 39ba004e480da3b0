//! The transition matrix Phi of one covariance interval of length T with F held at its mean,
//! in F's block structure: the navigation rows of the INS block to second order,
//! I + F T + (F T)^2 / 2, the sensor-bias rows and the Gauss-Markov tail (diagonal plus one
//! coupling) exactly. Phi is block diagonal (no tail state drives an INS error) and its bias
//! rows are diagonal, so P -> Phi P Phi^T costs 2 x 9 x 15 x N instead of 2 N^3.

use super::dynamics::ErrorDynamics;
use super::layout::{BA, CORE};
use nalgebra::{SMatrix, SVector};

/// Rows of the navigation errors (position, velocity, attitude): the dense part of Phi's INS
/// block. The sensor-bias rows of F are diagonal (Gauss-Markov), so theirs are too.
const NAV: usize = BA;
/// Number of sensor-bias rows.
const BIAS: usize = CORE - NAV;

/// The tail of Phi: exp(a_i T) on the diagonal and the one coupled entry (row, column, value).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tail<const N: usize> {
    /// Phi[i, i] for i >= 15 (unused below).
    pub diag: SVector<f64, N>,
    /// Phi[r, c] of the coupling.
    pub coupling: Option<(usize, usize, f64)>,
}

impl<const N: usize> Tail<N> {
    /// The exact tail transition of `f` over `t`: for dx_r = a_r x_r + k x_c, dx_c = a_c x_c,
    /// Phi_rc = k (exp(a_r t) - exp(a_c t)) / (a_r - a_c), or k t exp(a t) when the rates agree.
    pub fn of(f: &ErrorDynamics<N>, t: f64) -> Self {
        let diag = SVector::<f64, N>::from_fn(|i, _| if i >= CORE { decay(f, i, t) } else { 0.0 });
        let coupling = f.coupling.map(|(r, c, k)| (r, c, coupled(f, (r, c, k), t, diag[r], diag[c])));
        Tail { diag, coupling }
    }

    /// The tail rows of Phi applied in place to the column `x` (its INS rows are left alone).
    #[inline(always)]
    fn apply_in_place(&self, x: &mut [f64; N]) {
        let coupled = self.coupling.map(|(r, c, phi)| (r, phi * x[c]));
        for (v, d) in x[CORE..].iter_mut().zip(&self.diag.as_slice()[CORE..]) {
            *v *= d;
        }
        if let Some((r, add)) = coupled {
            x[r] += add;
        }
    }
}

/// Phi[i, i] of tail state i over t: exp(a_i t).
fn decay<const N: usize>(f: &ErrorDynamics<N>, i: usize, t: f64) -> f64 {
    (f.diag[i] * t).exp()
}

/// Phi[r, c] of the coupling (r, c, k) over t, given the two decays `dr`, `dc`.
fn coupled<const N: usize>(
    f: &ErrorDynamics<N>,
    (r, c, k): (usize, usize, f64),
    t: f64,
    dr: f64,
    dc: f64,
) -> f64 {
    let (ar, ac) = (f.diag[r], f.diag[c]);
    if ((ar - ac) * t).abs() < 1e-6 {
        k * t * (0.5 * (ar + ac) * t).exp()
    } else {
        k * (dr - dc) / (ar - ac)
    }
}

/// Tail state `i` (i >= 15) of `x` propagated over `t`, alone: the tail rows of Phi involve no
/// INS state, so one of them costs a decay and the coupling (what the outputs need of the
/// receiver clock), not a whole [`propagate_state`]. The same arithmetic as [`Tail::of`].
pub fn propagate_tail_state<const N: usize>(
    f: &ErrorDynamics<N>,
    x: &SVector<f64, N>,
    t: f64,
    i: usize,
) -> f64 {
    debug_assert!(i >= CORE, "state {i} is not in the tail");
    let d = decay(f, i, t);
    let v = x[i] * d;
    match f.coupling.filter(|&(r, _, _)| r == i) {
        Some((r, c, k)) => v + coupled(f, (r, c, k), t, d, decay(f, c, t)) * x[c],
        None => v,
    }
}

/// The exact transition of the sensor-bias rows, exp(F_ii T).
fn bias_diagonal<const N: usize>(f: &ErrorDynamics<N>, t: f64) -> [f64; BIAS] {
    std::array::from_fn(|i| (f.core[(NAV + i, NAV + i)] * t).exp())
}

/// Phi of one interval.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transition<const N: usize> {
    /// The navigation rows of the INS block, (I + S + S^2 / 2)[0..9, 0..15] with S = F_c T, as
    /// columns (plain fixed-length arrays, which the compiler unrolls and vectorizes;
    /// nalgebra's generic small matrix-vector product was three times slower here).
    pub nav: [[f64; NAV]; CORE],
    /// The sensor-bias rows' diagonal.
    pub bias: [f64; BIAS],
    /// The Gauss-Markov tail.
    pub tail: Tail<N>,
}

impl<const N: usize> Transition<N> {
    /// Phi of `f` held over `t`.
    pub fn of(f: &ErrorDynamics<N>, t: f64) -> Self {
        debug_assert!(
            (NAV..CORE).all(|i| (0..CORE).all(|j| i == j || f.core[(i, j)] == 0.0)),
            "the sensor-bias rows of F must be diagonal"
        );
        // S = [S_n; diag(s_b)] with S_n the navigation rows: (S^2)_n = S_n[:, nav] S_n +
        // S_n[:, bias] diag(s_b).
        let s_nav: SMatrix<f64, NAV, CORE> = f.core.fixed_rows::<NAV>(0) * t;
        let mut s2 = s_nav.fixed_columns::<NAV>(0) * s_nav;
        for j in 0..BIAS {
            let scaled = s_nav.column(NAV + j) * (f.core[(NAV + j, NAV + j)] * t);
            let mut c = s2.column_mut(NAV + j);
            c += scaled;
        }
        let mut nav = s_nav + s2 * 0.5;
        for i in 0..NAV {
            nav[(i, i)] += 1.0;
        }
        Transition {
            nav: std::array::from_fn(|k| std::array::from_fn(|i| nav[(i, k)])),
            bias: bias_diagonal(f, t),
            tail: Tail::of(f, t),
        }
    }

    /// x <- Phi x for one column `x`.
    #[inline(always)]
    fn apply_in_place(&self, x: &mut [f64; N]) {
        let mut y = [0.0; NAV];
        for (nav_k, xk) in self.nav.iter().zip(&x[..CORE]) {
            for i in 0..NAV {
                y[i] += nav_k[i] * xk;
            }
        }
        for (v, b) in x[NAV..CORE].iter_mut().zip(&self.bias) {
            *v *= b;
        }
        self.tail.apply_in_place(x);
        x[..NAV].copy_from_slice(&y);
    }

    /// Phi x.
    pub fn apply(&self, x: &SVector<f64, N>) -> SVector<f64, N> {
        let mut out = *x;
        self.apply_in_place(column(out.as_mut_slice()));
        out
    }

    /// a <- Phi a Phi^T for a symmetric `a`, as Phi (Phi a)^T since (Phi a)^T = a Phi^T;
    /// each product column by column on the column-major storage.
    pub fn sandwich_in_place(&self, a: &mut SMatrix<f64, N, N>) {
        for col in a.as_mut_slice().chunks_exact_mut(N) {
            self.apply_in_place(column(col));
        }
        a.transpose_mut();
        for col in a.as_mut_slice().chunks_exact_mut(N) {
            self.apply_in_place(column(col));
        }
    }
}

/// Phi x over `t` without forming Phi: x + S x + S (S x) / 2 on the navigation rows, the bias
/// rows and the tail exact (as in [`Transition`]).
pub fn propagate_state<const N: usize>(f: &ErrorDynamics<N>, x: &SVector<f64, N>, t: f64) -> SVector<f64, N> {
    let xc = x.fixed_rows::<CORE>(0);
    let sx = f.core * xc * t;
    let ssx = f.core * sx * t;
    let mut out = *x;
    out.fixed_rows_mut::<NAV>(0).copy_from(&(xc + sx + ssx * 0.5).fixed_rows::<NAV>(0));
    for (v, b) in out.as_mut_slice()[NAV..CORE].iter_mut().zip(&bias_diagonal(f, t)) {
        *v *= b;
    }
    Tail::of(f, t).apply_in_place(column(out.as_mut_slice()));
    out
}

/// A column of N values as a fixed-length array (its length known to the compiler).
fn column<const N: usize>(x: &mut [f64]) -> &mut [f64; N] {
    x.try_into().expect("a column of N values")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Dense exp(F t) by a long Taylor series (F small here).
    fn expm<const N: usize>(f: &SMatrix<f64, N, N>, t: f64) -> SMatrix<f64, N, N> {
        let mut sum = SMatrix::<f64, N, N>::identity();
        let mut term = SMatrix::<f64, N, N>::identity();
        for k in 1..30 {
            term = term * f * (t / k as f64);
            sum += term;
        }
        sum
    }

    /// 18 states: a made-up dense-ish INS block, Gauss-Markov tail and one coupling.
    fn dynamics() -> ErrorDynamics<18> {
        let mut diag = SVector::<f64, 18>::zeros();
        diag[15] = -0.2;
        diag[16] = -0.05;
        diag[17] = -1.0 / 600.0;
        let mut f = ErrorDynamics::new(diag, Some((15, 16, 1.5)));
        for i in 0..NAV {
            for j in 0..CORE {
                f.core[(i, j)] = (((3 * i + 7 * j) % 11) as f64 - 5.0) * 1e-3;
            }
        }
        // Sensor biases: Gauss-Markov, diagonal as the INS error model has them.
        for i in NAV..CORE {
            f.core[(i, i)] = -1.0 / (20.0 + i as f64);
        }
        f
    }

    #[test]
    fn nearly_equal_coupled_rates_take_the_series() {
        // (a_r - a_c) t = 1e-7: the difference of exponentials would lose nine digits; the
        // series k t exp((a_r + a_c) t / 2) is exact to (d t)^2 / 24.
        let mut diag = SVector::<f64, 18>::zeros();
        diag[15] = -0.05 + 1e-5;
        diag[16] = -0.05;
        let f = ErrorDynamics::new(diag, Some((15, 16, 1.5)));
        let t = 0.01;
        let d = diag[15] - diag[16];
        let expect = 1.5 * t * (diag[16] * t).exp() * ((d * t).exp_m1() / (d * t));
        let (_, _, phi) = Tail::of(&f, t).coupling.expect("coupled");
        assert!((phi - expect).abs() < 1e-13 * expect, "{phi} vs {expect}");
    }

    #[test]
    fn one_tail_state_alone_is_the_whole_propagation_of_it() {
        let f = dynamics();
        let x = SVector::<f64, 18>::from_fn(|i, _| 0.3 * i as f64 - 2.0);
        for t in [0.01, 0.37, 1.0] {
            let whole = propagate_state(&f, &x, t);
            for i in CORE..18 {
                // The same arithmetic: equal to the last bit, the coupled row (15) included.
                assert_eq!(propagate_tail_state(&f, &x, t, i), whole[i], "state {i}, t {t}");
            }
        }
    }

    #[test]
    fn tail_is_exact_and_core_is_second_order() {
        let f = dynamics();
        let dense = f.dense();
        for t in [0.01, 0.1, 1.0] {
            let exact = expm(&dense, t);
            let phi = Transition::of(&f, t);
            let mut full = SMatrix::<f64, 18, 18>::zeros();
            for j in 0..18 {
                let mut e = SVector::<f64, 18>::zeros();
                e[j] = 1.0;
                full.set_column(j, &phi.apply(&e));
            }
            let tail_err = (full.fixed_view::<3, 3>(15, 15) - exact.fixed_view::<3, 3>(15, 15)).norm();
            assert!(tail_err < 1e-13, "t={t}: tail {tail_err}");
            // Third-order remainder: |F t|^3 / 6.
            let bound = (dense.fixed_view::<CORE, CORE>(0, 0).norm() * t).powi(3) / 6.0 * 2.0;
            let core_err = (full - exact).norm();
            assert!(core_err < bound + 1e-15, "t={t}: core {core_err} vs {bound}");
            // Block diagonal: nothing couples the INS block and the tail.
            assert_eq!(full.fixed_view::<CORE, 3>(0, 15).norm(), 0.0);
        }
    }

    #[test]
    fn sandwich_and_state_match_dense_products() {
        let f = dynamics();
        let t = 0.1;
        let phi = Transition::of(&f, t);
        let mut dense_phi = SMatrix::<f64, 18, 18>::identity();
        for j in 0..18 {
            let mut e = SVector::<f64, 18>::zeros();
            e[j] = 1.0;
            dense_phi.set_column(j, &phi.apply(&e));
        }
        let a = SMatrix::<f64, 18, 18>::from_fn(|i, j| if i == j { 2.0 } else { 0.1 / (1 + i + j) as f64 });
        let expect = dense_phi * a * dense_phi.transpose();
        let mut b = a;
        phi.sandwich_in_place(&mut b);
        assert!((b - expect).norm() < 1e-12 * expect.norm());
        let x = SVector::<f64, 18>::from_fn(|i, _| (i as f64 - 7.0) * 0.3);
        assert!((propagate_state(&f, &x, t) - dense_phi * x).norm() < 1e-13 * x.norm());
    }

    #[test]
    fn coupling_with_equal_or_close_rates_is_exact() {
        // dx_r = a x_r + k x_c, dx_c = a x_c: Phi_rc = k t exp(a t); the general formula takes over
        // once the rates differ.
        for (ar, ac) in [(-0.3, -0.3), (-0.3, -0.3 + 1e-8), (-0.3, -0.1), (0.0, 0.0)] {
            let mut diag = SVector::<f64, 17>::zeros();
            diag[15] = ar;
            diag[16] = ac;
            let f = ErrorDynamics::<17>::new(diag, Some((15, 16, 2.0)));
            for t in [0.1, 3.0] {
                let exact = expm(&f.dense(), t);
                let mut e = SVector::<f64, 17>::zeros();
                e[16] = 1.0;
                let col = Transition::of(&f, t).apply(&e);
                assert!(
                    (col[15] - exact[(15, 16)]).abs() < 1e-12,
                    "{ar} {ac} t={t}: {} vs {}",
                    col[15],
                    exact[(15, 16)]
                );
                assert!((col[16] - exact[(16, 16)]).abs() < 1e-14);
                assert!((propagate_state(&f, &e, t) - col).norm() < 1e-15);
            }
        }
    }
}
