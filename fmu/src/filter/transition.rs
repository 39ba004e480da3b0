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
        // Tail states mostly share a few rates (the pseudorange biases one, the random walks 0):
        // one exp per distinct rate, the same values.
        let mut exps = Exps::new();
        let mut diag = SVector::<f64, N>::zeros();
        for i in CORE..N {
            diag[i] = exps.of(f.diag[i] * t);
        }
        let coupling = f.coupling.map(|(r, c, k)| (r, c, coupled(f, (r, c, k), t, diag[r], || diag[c])));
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

/// Phi[i, i] of tail state i over t: exp(a_i t) (1 for a random walk, without a call).
fn decay<const N: usize>(f: &ErrorDynamics<N>, i: usize, t: f64) -> f64 {
    Exps::new().of(f.diag[i] * t)
}

/// Phi[r, c] of the coupling (r, c, k) over t, given the decay `dr` of state r and that of
/// state c, `dc` (asked only when the rates differ).
fn coupled<const N: usize>(
    f: &ErrorDynamics<N>,
    (r, c, k): (usize, usize, f64),
    t: f64,
    dr: f64,
    dc: impl FnOnce() -> f64,
) -> f64 {
    let (ar, ac) = (f.diag[r], f.diag[c]);
    if ar == ac {
        // (ar + ac) / 2 = ar exactly, so exp((ar + ac) t / 2) below is `dr` to the bit.
        k * t * dr
    } else if ((ar - ac) * t).abs() < 1e-6 {
        k * t * (0.5 * (ar + ac) * t).exp()
    } else {
        k * (dr - dc()) / (ar - ac)
    }
}

/// exp of a few arguments, each distinct one evaluated once (exact: the same argument gives the
/// same value); exp(0) = 1 without a call.
struct Exps {
    /// The arguments seen so far and their exps; `len` of them in use.
    seen: [(f64, f64); 4],
    /// Number of entries of `seen` in use.
    len: usize,
}

impl Exps {
    fn new() -> Self {
        Exps { seen: [(0.0, 1.0); 4], len: 1 }
    }

    /// exp(x).
    #[inline(always)]
    fn of(&mut self, x: f64) -> f64 {
        if let Some(&(_, v)) = self.seen[..self.len].iter().find(|(a, _)| *a == x) {
            return v;
        }
        let v = x.exp();
        if self.len < self.seen.len() {
            self.seen[self.len] = (x, v);
            self.len += 1;
        }
        v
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
        Some((r, c, k)) => v + coupled(f, (r, c, k), t, d, || decay(f, c, t)) * x[c],
        None => v,
    }
}

/// The exact transition of the sensor-bias rows, exp(F_ii T).
fn bias_diagonal<const N: usize>(f: &ErrorDynamics<N>, t: f64) -> [f64; BIAS] {
    // The three accelerometer biases share a rate, so do the three gyro biases.
    let mut exps = Exps::new();
    std::array::from_fn(|i| exps.of(f.core[(NAV + i, NAV + i)] * t))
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
        // S_n[:, bias] diag(s_b). Plain arrays, columns of the navigation rows: s[k][i] = S[i, k].
        let s: [[f64; NAV]; CORE] = std::array::from_fn(|k| std::array::from_fn(|i| f.core[(i, k)] * t));
        let mut nav = [[0.0; NAV]; CORE];
        for (k, (out, s_k)) in nav.iter_mut().zip(&s).enumerate() {
            // Column k of S_n[:, nav] S_n, summed over m in order; F's navigation rows are
            // half structural zeros, and skipping a zero term (y + 0 x = y) is exact.
            let mut s2 = [0.0; NAV];
            for (s_m, &w) in s.iter().zip(&s_k[..]) {
                if w != 0.0 {
                    for (y, v) in s2.iter_mut().zip(s_m) {
                        *y += v * w;
                    }
                }
            }
            if k >= NAV {
                let w = f.core[(k, k)] * t;
                for (y, v) in s2.iter_mut().zip(s_k) {
                    *y += v * w;
                }
            }
            for ((o, v), y) in out.iter_mut().zip(s_k).zip(&s2) {
                *o = v + y * 0.5;
            }
            if k < NAV {
                out[k] += 1.0;
            }
        }
        Transition { nav, bias: bias_diagonal(f, t), tail: Tail::of(f, t) }
    }

    /// x <- Phi x for one column `x`.
    #[inline(always)]
    fn apply_in_place(&self, x: &mut [f64; N]) {
        let y = self.nav_rows(x);
        for (v, b) in x[NAV..CORE].iter_mut().zip(&self.bias) {
            *v *= b;
        }
        self.tail.apply_in_place(x);
        x[..NAV].copy_from_slice(&y);
    }

    /// The navigation rows of Phi x.
    #[inline(always)]
    fn nav_rows(&self, x: &[f64; N]) -> [f64; NAV] {
        let mut y = [0.0; NAV];
        for (nav_k, xk) in self.nav.iter().zip(&x[..CORE]) {
            for i in 0..NAV {
                y[i] += nav_k[i] * xk;
            }
        }
        y
    }

    /// Phi[j, j] for j >= 9 (a sensor bias or a tail state).
    #[inline(always)]
    fn diagonal(&self, j: usize) -> f64 {
        if j < CORE {
            self.bias[j - NAV]
        } else {
            self.tail.diag[j]
        }
    }

    /// Phi x.
    pub fn apply(&self, x: &SVector<f64, N>) -> SVector<f64, N> {
        let mut out = *x;
        self.apply_in_place(column(out.as_mut_slice()));
        out
    }

    /// a <- Phi a Phi^T for a symmetric `a`, as C = X Phi^T with X = Phi a, on the
    /// column-major storage. Only the navigation rows of Phi are dense: column j >= 9 of
    /// X Phi^T is Phi[j, j] X[:, j] (plus, for the coupled row r, Phi[r, c] X[:, c]), and of
    /// the first 9 columns only the navigation rows, X[nav, core] Phi[nav, core]^T, take
    /// products. Each entry is computed once, on or below the diagonal (in the mixed blocks:
    /// in the columns >= 9), and mirrored, so the result is exactly symmetric; each is, bit
    /// for bit, one of the two values of the two-pass product Phi (Phi a)^T.
    pub fn sandwich_in_place(&self, a: &mut SMatrix<f64, N, N>) {
        let x = a.as_mut_slice();
        // X = Phi a, without the rows >= 9 of the first 9 columns (mirrored below).
        for (j, col) in x.chunks_exact_mut(N).enumerate() {
            let col = column(col);
            if j < NAV {
                let y = self.nav_rows(col);
                col[..NAV].copy_from_slice(&y);
            } else {
                self.apply_in_place(col);
            }
        }
        // C[nav, nav] = X[nav, core] Phi[nav, core]^T, before the columns of X are scaled,
        // on and below the diagonal in blocks of three rows.
        let mut c_nav = [[0.0; NAV]; NAV];
        for (i, c) in c_nav.iter_mut().enumerate() {
            match i {
                0..3 => self.nav_block_column::<0>(x, i, c),
                3..6 => self.nav_block_column::<3>(x, i, c),
                _ => self.nav_block_column::<6>(x, i, c),
            }
        }
        // Columns j >= 9, the navigation rows and those from j down: Phi[j, j] X[:, j], the
        // coupled one plus Phi[r, c] X[:, c] (taken before column c is scaled).
        let coupled = self.tail.coupling.map(|(r, c, phi)| {
            let x_c = &x[c * N..(c + 1) * N];
            (r, std::array::from_fn::<f64, N, _>(|i| phi * x_c[i]))
        });
        for (j, col) in x.chunks_exact_mut(N).enumerate().skip(NAV) {
            let d = self.diagonal(j);
            for v in &mut col[..NAV] {
                *v *= d;
            }
            for v in &mut col[j..] {
                *v *= d;
            }
        }
        if let Some((r, add)) = coupled {
            let col = &mut x[r * N..(r + 1) * N];
            for (v, w) in col[..NAV].iter_mut().zip(&add) {
                *v += w;
            }
            for (v, w) in col[r..].iter_mut().zip(&add[r..]) {
                *v += w;
            }
        }
        // Above the diagonal of the other states' block: from below.
        for j in NAV + 1..N {
            for i in NAV..j {
                x[j * N + i] = x[i * N + j];
            }
        }
        // The first 9 columns: the navigation block, its upper triangle from the lower, and
        // the rows >= 9 from the columns >= 9.
        for (j, c) in c_nav.iter().enumerate() {
            for (i, v) in c.iter().enumerate().skip(j) {
                x[j * N + i] = *v;
                x[i * N + j] = *v;
            }
            for i in NAV..N {
                x[j * N + i] = x[i * N + j];
            }
        }
    }

    /// Rows `FROM..9` of column `i` of X[nav, core] Phi[nav, core]^T added to `c`: the sum
    /// over k of Phi[i, k] X[nav, k], X column-major with N rows.
    #[inline(always)]
    fn nav_block_column<const FROM: usize>(&self, x: &[f64], i: usize, c: &mut [f64; NAV]) {
        for (nav_k, x_k) in self.nav.iter().zip(x.chunks_exact(N)) {
            let p = nav_k[i];
            for (y, v) in c[FROM..].iter_mut().zip(&x_k[FROM..NAV]) {
                *y += p * v;
            }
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

    /// Deterministic values in [-1, 1) (xorshift), for "random" test matrices.
    fn noise(seed: &mut u64) -> f64 {
        *seed ^= *seed << 13;
        *seed ^= *seed >> 7;
        *seed ^= *seed << 17;
        (*seed >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }

    /// N states: the INS block of a real linearization (with its structural zeros) or a dense
    /// made-up one, distinct sensor-bias rates, the tail rates `rates` and the coupling.
    fn model<const N: usize>(real: bool, rates: &[f64], coupling: (usize, usize, f64)) -> ErrorDynamics<N> {
        let mut diag = SVector::<f64, N>::zeros();
        diag.as_mut_slice()[CORE..].copy_from_slice(rates);
        let mut f = ErrorDynamics::new(diag, Some(coupling));
        if real {
            let c_bn =
                crate::attitude::dcm_from_euler(&crate::attitude::Euler { roll: 0.2, pitch: -0.1, yaw: 2.0 });
            let l = super::super::dynamics::Linearization {
                lat: 0.6,
                alt: 1200.0,
                v_ned: nalgebra::Vector3::new(40.0, -30.0, -2.0),
                c_bn,
                f_ned: nalgebra::Vector3::new(0.8, 1.5, -9.6),
            };
            f.set_ins(&l, -1.0 / 300.0, -1.0 / 3600.0);
        } else {
            let mut seed = 7;
            for i in 0..NAV {
                for j in 0..CORE {
                    f.core[(i, j)] = 0.05 * noise(&mut seed);
                }
            }
            for i in NAV..CORE {
                f.core[(i, i)] = -1.0 / (20.0 + i as f64);
            }
        }
        f
    }

    /// Transition::of as it was, in nalgebra products: the plain-array version must agree to
    /// the bit.
    fn nav_rows_reference<const N: usize>(f: &ErrorDynamics<N>, t: f64) -> [[f64; NAV]; CORE] {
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
        std::array::from_fn(|k| std::array::from_fn(|i| nav[(i, k)]))
    }

    /// The sandwich as it was: Phi applied to every column, transposed, applied again.
    fn sandwich_reference<const N: usize>(phi: &Transition<N>, a: &SMatrix<f64, N, N>) -> SMatrix<f64, N, N> {
        let mut b = *a;
        for col in b.as_mut_slice().chunks_exact_mut(N) {
            phi.apply_in_place(column(col));
        }
        b.transpose_mut();
        for col in b.as_mut_slice().chunks_exact_mut(N) {
            phi.apply_in_place(column(col));
        }
        b
    }

    /// Phi as a dense matrix, column by column.
    fn dense_phi<const N: usize>(phi: &Transition<N>) -> SMatrix<f64, N, N> {
        let mut out = SMatrix::<f64, N, N>::zeros();
        for j in 0..N {
            let mut e = SVector::<f64, N>::zeros();
            e[j] = 1.0;
            out.set_column(j, &phi.apply(&e));
        }
        out
    }

    /// A symmetric positive definite matrix with every entry nonzero.
    fn covariance<const N: usize>(seed: u64) -> SMatrix<f64, N, N> {
        let mut seed = seed;
        let m = SMatrix::<f64, N, N>::from_fn(|_, _| noise(&mut seed));
        let mut p = m * m.transpose() + SMatrix::<f64, N, N>::identity();
        for i in 0..N {
            for j in 0..i {
                p[(j, i)] = p[(i, j)];
            }
        }
        p
    }

    fn check_sandwich<const N: usize>(f: &ErrorDynamics<N>, t: f64) {
        let phi = Transition::of(f, t);
        let a = covariance::<N>(N as u64 + 1);
        let mut c = a;
        phi.sandwich_in_place(&mut c);
        // Against the dense product, entry by entry.
        let d = dense_phi(&phi);
        let expect = d * a * d.transpose();
        let scale = expect.abs().max();
        for i in 0..N {
            for j in 0..N {
                let e = (c[(i, j)] - expect[(i, j)]).abs();
                assert!(e <= 1e-14 * scale, "N={N} t={t} ({i}, {j}): {} vs {}", c[(i, j)], expect[(i, j)]);
            }
        }
        // Exactly symmetric, and against the old two-pass sandwich: every entry is one of its
        // two values to the bit, the one on or below the diagonal but in the mixed blocks the one
        // in the rows >= 9.
        assert_eq!(c, c.transpose(), "N={N} t={t}");
        let old = sandwich_reference(&phi, &a);
        for i in 0..N {
            for j in 0..N {
                let (lo, hi) = (i.min(j), i.max(j));
                let (r, k) = if (i < NAV) == (j < NAV) { (lo, hi) } else { (hi, lo) };
                assert_eq!(c[(i, j)].to_bits(), old[(r, k)].to_bits(), "N={N} ({i}, {j})");
            }
        }
    }

    #[test]
    fn plain_array_transition_is_the_matrix_products_to_the_bit() {
        let rates = [-0.2, 0.0, -0.01];
        for real in [true, false] {
            let f = model::<18>(real, &rates, (15, 16, 1.5));
            for t in [0.01, 0.1, 1.0] {
                assert_eq!(Transition::of(&f, t).nav, nav_rows_reference(&f, t), "real {real}, t {t}");
            }
        }
    }

    #[test]
    fn sandwich_matches_the_dense_and_the_two_pass_products() {
        let loose = [-0.2, -0.05, -1.0 / 600.0];
        for real in [true, false] {
            check_sandwich(&model::<18>(real, &loose, (15, 16, 1.5)), 0.1);
            check_sandwich(&model::<18>(real, &loose, (17, 15, -0.7)), 1.0);
        }
        // Tight coupling's tail: random-walk clock (bias driven by drift), twelve biases sharing
        // a rate, the inter-system bias; and a coupling of a later row by an earlier column.
        let mut tight = [-1.0 / 60.0; TIGHT_TAIL];
        (tight[0], tight[1], tight[TIGHT_TAIL - 1]) = (0.0, 0.0, 0.0);
        for real in [true, false] {
            check_sandwich(&model::<30>(real, &tight, (15, 16, 1.0)), 0.1);
            check_sandwich(&model::<30>(real, &tight, (22, 18, 0.3)), 1.0);
        }
    }

    /// The tail of the tightly coupled state.
    const TIGHT_TAIL: usize = 15;

    #[test]
    fn shared_rates_give_the_same_exps_as_one_call_each() {
        // More distinct rates than the cache holds, repeats, zeros of both signs.
        let rates: [f64; TIGHT_TAIL] =
            [0.0, -0.0, -0.1, -0.2, -0.1, -0.3, -0.4, -0.5, -0.2, -0.6, -0.6, 0.0, -0.5, -0.7, -0.1];
        let f = model::<30>(false, &rates, (15, 17, 2.0));
        for t in [0.1, 1.0] {
            let tail = Tail::of(&f, t);
            for (i, a) in rates.iter().enumerate() {
                assert_eq!(tail.diag[CORE + i].to_bits(), (a * t).exp().to_bits(), "state {}", CORE + i);
            }
            let phi = Transition::of(&f, t);
            for i in 0..BIAS {
                assert_eq!(phi.bias[i].to_bits(), (f.core[(NAV + i, NAV + i)] * t).exp().to_bits());
            }
        }
        let mut exps = Exps::new();
        for x in [0.0, -0.5, -0.5, -0.25, -0.5, -0.0, -0.125, -1.0, -0.25] {
            assert_eq!(exps.of(x), x.exp());
        }
        assert_eq!(exps.len, 4, "0, -0.5, -0.25, -0.125 held; -1 computed without a slot");
        assert_eq!(exps.seen[..4].iter().map(|e| e.0).collect::<Vec<_>>(), [0.0, -0.5, -0.25, -0.125]);
    }

    #[test]
    fn equal_coupled_rates_reuse_the_decay_to_the_bit() {
        // The shortcut k t exp(a_r t) for a_r = a_c is the series' value to the bit.
        for a in [0.0, -0.3, -1.0 / 600.0] {
            let f = model::<18>(false, &[a, a, -0.1], (15, 16, 1.7));
            for t in [0.1, 1.0] {
                let (_, _, phi) = Tail::of(&f, t).coupling.expect("coupled");
                assert_eq!(phi.to_bits(), (1.7 * t * (0.5 * (a + a) * t).exp()).to_bits(), "{a} {t}");
            }
        }
    }
}
