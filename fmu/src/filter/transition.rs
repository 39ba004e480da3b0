//! The transition matrix Phi of one covariance interval of length T with F held at its mean,
//! in F's block structure: the navigation rows of the INS block to second order,
//! I + F T + (F T)^2 / 2, the sensor-bias rows and the Gauss-Markov tail (diagonal plus one
//! coupling) exactly. Phi is block diagonal (no tail state drives an INS error) and its bias
//! rows are diagonal, so P -> Phi P Phi^T costs 9 x 15 multiply-adds per column of P and
//! about six columns' worth more for the symmetric 9 x 9 navigation block, instead of 2 N^3.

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
        #[cfg(target_arch = "x86_64")]
        if super::simd::has_avx2() {
            /// The kernel compiled for AVX2.
            #[target_feature(enable = "avx2")]
            fn avx2<const N: usize>(f: &ErrorDynamics<N>, t: f64) -> Transition<N> {
                Transition::of_kernel(f, t)
            }
            // SAFETY: the CPU supports AVX2, checked just above.
            return unsafe { avx2(f, t) };
        }
        Self::of_kernel(f, t)
    }

    /// [`Transition::of`], for the build [`super::simd`] chooses.
    #[inline(always)]
    fn of_kernel(f: &ErrorDynamics<N>, t: f64) -> Self {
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
        #[cfg(target_arch = "x86_64")]
        if super::simd::has_avx2() {
            /// The kernel compiled for AVX2.
            #[target_feature(enable = "avx2")]
            fn avx2<const N: usize>(phi: &Transition<N>, a: &mut SMatrix<f64, N, N>) {
                phi.sandwich_kernel(a)
            }
            // SAFETY: the CPU supports AVX2, checked just above.
            return unsafe { avx2(self, a) };
        }
        self.sandwich_kernel(a)
    }

    /// [`Transition::sandwich_in_place`], for the build [`super::simd::wide`] chooses.
    #[inline(always)]
    fn sandwich_kernel(&self, a: &mut SMatrix<f64, N, N>) {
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
#[path = "transition_tests.rs"]
mod tests;
