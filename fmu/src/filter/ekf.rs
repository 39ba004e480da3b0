//! The Kalman filter proper: state, covariance, prediction over an interval with the block
//! transition matrix, and sequential scalar updates in Joseph form with an innovation gate.

use super::dynamics::ErrorDynamics;
use super::transition::Transition;
use nalgebra::{SMatrix, SVector};

/// One scalar measurement: innovation model z = h^T x + v, v ~ N(0, r).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScalarObs<const N: usize> {
    /// Measurement residual: predicted (from the navigation state) minus measured.
    pub z: f64,
    /// Sensitivity of `z` to the error state.
    pub h: SVector<f64, N>,
    /// Noise variance.
    pub r: f64,
}

/// What happened to one scalar measurement.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum UpdateOutcome {
    /// Fused; the normalized innovation nu / sqrt(s).
    Accepted(f64),
    /// Refused by the gate; the normalized innovation.
    Gated(f64),
    /// Refused: not finite or a non-positive innovation variance.
    Invalid,
}

/// The error-state filter with N states.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Ekf<const N: usize> {
    /// Error-state estimate.
    pub x: SVector<f64, N>,
    /// Covariance.
    pub p: SMatrix<f64, N, N>,
}

impl<const N: usize> Ekf<N> {
    /// A filter with zero state and diagonal covariance `p0_diag`.
    pub fn new(p0_diag: &SVector<f64, N>) -> Self {
        Ekf { x: SVector::zeros(), p: SMatrix::from_diagonal(p0_diag) }
    }

    /// Predict over an interval `t` with dynamics `f` held over it and continuous diagonal noise
    /// PSD `q`: x = Phi x, P = Phi (P + Q/2) Phi^T + Q/2 with Q = q t (the trapezoidal integral
    /// of the process noise), Phi from [`Transition::of`].
    pub fn propagate(&mut self, f: &ErrorDynamics<N>, q: &SVector<f64, N>, t: f64) {
        if t.is_nan() || t <= 0.0 {
            return;
        }
        let phi = Transition::of(f, t);
        self.x = phi.apply(&self.x);
        let half_q = q * (0.5 * t);
        for i in 0..N {
            self.p[(i, i)] += half_q[i];
        }
        // The sandwich comes out exactly symmetric (each entry computed once and mirrored).
        phi.sandwich_in_place(&mut self.p);
        for i in 0..N {
            self.p[(i, i)] += half_q[i];
            if self.p[(i, i)] < 0.0 {
                self.p[(i, i)] = 0.0;
            }
        }
    }

    /// Fuse one scalar measurement (Joseph form, O(N^2)); `gate` in sigmas, 0 disables it.
    pub fn update(&mut self, obs: &ScalarObs<N>, gate: f64) -> UpdateOutcome {
        let ph = sparse_product(&self.p, &obs.h);
        let s = obs.h.dot(&ph) + obs.r;
        let nu = obs.z - obs.h.dot(&self.x);
        if !(s.is_finite() && s > 0.0 && nu.is_finite() && obs.r >= 0.0) {
            return UpdateOutcome::Invalid;
        }
        let normalized = nu / s.sqrt();
        if gate > 0.0 && normalized.abs() > gate {
            return UpdateOutcome::Gated(normalized);
        }
        let k = ph / s;
        self.x += k * nu;
        // Joseph form (I - k h^T) P (I - k h^T)^T + r k k^T, expanded for any gain k into
        // P - k (Ph)^T - (Ph) k^T + (h^T P h + r) k k^T = P + k w^T + w k^T, w = s k / 2 - Ph:
        // a symmetric rank-two update, O(N^2) in place. Entry (i, j) adds k_i w_j + w_i k_j and
        // (j, i) the same two products in the other order, so P stays exactly symmetric.
        let w = k * (0.5 * s) - ph;
        rank_two_update(&mut self.p, &k, &w);
        for j in 0..N {
            if self.p[(j, j)] < 0.0 {
                self.p[(j, j)] = 0.0;
            }
        }
        UpdateOutcome::Accepted(normalized)
    }

    /// 1-sigma of state `i`.
    pub fn sd(&self, i: usize) -> f64 {
        self.p[(i, i)].max(0.0).sqrt()
    }

    /// Reset state `i` to `value` with variance `var`, removing its correlations (e.g. a new
    /// satellite in a channel).
    pub fn reset_state(&mut self, i: usize, value: f64, var: f64) {
        self.x[i] = value;
        for j in 0..N {
            self.p[(i, j)] = 0.0;
            self.p[(j, i)] = 0.0;
        }
        self.p[(i, i)] = var;
    }

    /// Add `var` to the variance of state `i`, keeping its correlations (the covariance stays
    /// positive definite).
    pub fn inflate(&mut self, i: usize, var: f64) {
        if var.is_finite() && var > 0.0 {
            self.p[(i, i)] += var;
        }
    }

    /// True when the state and covariance are finite. Checking the diagonal suffices: an
    /// infinite or NaN off-diagonal term of a covariance spreads into the diagonal at the next
    /// propagation or update, and it is an O(N) check on every step instead of O(N^2).
    /// One sum, not a test per entry (it runs every step): a NaN or an infinity makes the sum
    /// non-finite, and so does an overflow, which only entries near 1e308 (absurd for a
    /// navigation filter) can cause.
    pub fn is_finite(&self) -> bool {
        let diagonal = (0..N).map(|i| self.p[(i, i)]);
        self.x.iter().copied().chain(diagonal).sum::<f64>().is_finite()
    }
}

/// M h, visiting only the non-zero entries of h (a measurement row touches a few states).
fn sparse_product<const N: usize>(m: &SMatrix<f64, N, N>, h: &SVector<f64, N>) -> SVector<f64, N> {
    let mut out = SVector::<f64, N>::zeros();
    for (k, &hk) in h.iter().enumerate() {
        if hk != 0.0 {
            out.axpy(hk, &m.column(k), 1.0);
        }
    }
    out
}

/// P += k w^T + w k^T (see [`Ekf::update`]), in the build [`super::simd`] chooses.
fn rank_two_update<const N: usize>(p: &mut SMatrix<f64, N, N>, k: &SVector<f64, N>, w: &SVector<f64, N>) {
    #[cfg(target_arch = "x86_64")]
    if super::simd::has_avx2() {
        /// The kernel compiled for AVX2.
        #[target_feature(enable = "avx2")]
        fn avx2<const N: usize>(p: &mut SMatrix<f64, N, N>, k: &SVector<f64, N>, w: &SVector<f64, N>) {
            rank_two_kernel(p, k, w)
        }
        // SAFETY: the CPU supports AVX2, checked just above.
        return unsafe { avx2(p, k, w) };
    }
    rank_two_kernel(p, k, w)
}

/// [`rank_two_update`]'s arithmetic.
#[inline(always)]
fn rank_two_kernel<const N: usize>(p: &mut SMatrix<f64, N, N>, k: &SVector<f64, N>, w: &SVector<f64, N>) {
    // Plain slices: nalgebra's own iterators do not vectorize here.
    let (k, w) = (k.as_slice(), w.as_slice());
    for (j, col) in p.as_mut_slice().chunks_exact_mut(N).enumerate() {
        let (kj, wj) = (k[j], w[j]);
        for ((v, ki), wi) in col.iter_mut().zip(k).zip(w) {
            *v += ki * wj + wi * kj;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scalar_update_matches_the_textbook_formulas() {
        let mut f = Ekf::<3>::new(&SVector::from([4.0, 1.0, 9.0]));
        f.p[(0, 1)] = 0.5;
        f.p[(1, 0)] = 0.5;
        let p0 = f.p;
        let obs = ScalarObs { z: 2.0, h: SVector::from([1.0, 1.0, 0.0]), r: 0.25 };
        assert!(matches!(f.update(&obs, 0.0), UpdateOutcome::Accepted(_)));
        let s = (obs.h.transpose() * p0 * obs.h)[0] + obs.r;
        let k = p0 * obs.h / s;
        let p_expected = p0 - k * obs.h.transpose() * p0;
        assert!((f.x - k * 2.0).norm() < 1e-14);
        assert!((f.p - p_expected).norm() < 1e-12);
    }

    #[test]
    fn gate_refuses_outliers_and_leaves_the_filter_untouched() {
        let mut f = Ekf::<2>::new(&SVector::from([1.0, 1.0]));
        let before = f.clone();
        let obs = ScalarObs { z: 50.0, h: SVector::from([1.0, 0.0]), r: 1.0 };
        assert!(
            matches!(f.update(&obs, 5.0), UpdateOutcome::Gated(g) if (g - 50.0 / 2f64.sqrt()).abs() < 1e-12)
        );
        assert_eq!(f, before);
        assert!(matches!(f.update(&ScalarObs { z: f64::NAN, ..obs }, 5.0), UpdateOutcome::Invalid));
        assert_eq!(f, before);
    }

    /// The rank-two update's AVX2 build (chosen on a CPU that has it) gives the baseline
    /// build's bits, for the tightly coupled size.
    #[test]
    fn rank_two_update_is_the_same_in_both_builds() {
        let v = |s: f64| {
            SVector::<f64, 30>::from_fn(|i, _| (s * (i as f64 + 1.0)).sin() * 10f64.powi(i as i32 % 7 - 3))
        };
        let (k, w) = (v(0.7), v(1.9));
        let p0 = SMatrix::<f64, 30, 30>::from_fn(|i, j| ((i * 31 + j) as f64 * 0.37).cos());
        let (mut a, mut b) = (p0, p0);
        rank_two_update(&mut a, &k, &w);
        rank_two_kernel(&mut b, &k, &w);
        assert!(a.iter().zip(b.iter()).all(|(x, y)| x.to_bits() == y.to_bits()));
        let expect = p0 + k * w.transpose() + w * k.transpose();
        assert!((a - expect).abs().max() < 1e-14 * expect.abs().max(), "P + k w^T + w k^T");
    }

    #[test]
    fn joseph_update_matches_the_full_joseph_form_for_a_correlated_covariance() {
        let mut f = Ekf::<4>::new(&SVector::from([4.0, 1.0, 9.0, 2.0]));
        f.p[(0, 2)] = 1.2;
        f.p[(2, 0)] = 1.2;
        f.p[(1, 3)] = -0.4;
        f.p[(3, 1)] = -0.4;
        let p0 = f.p;
        let obs = ScalarObs { z: -1.0, h: SVector::from([0.0, 2.0, 1.0, 0.0]), r: 0.5 };
        assert!(matches!(f.update(&obs, 0.0), UpdateOutcome::Accepted(_)));
        let s = (obs.h.transpose() * p0 * obs.h)[0] + obs.r;
        let k = p0 * obs.h / s;
        let i_kh = SMatrix::<f64, 4, 4>::identity() - k * obs.h.transpose();
        let joseph = i_kh * p0 * i_kh.transpose() + k * k.transpose() * obs.r;
        assert!((f.p - joseph).norm() < 1e-13, "{}", (f.p - joseph).norm());
        assert!((f.x - k * -1.0).norm() < 1e-14);
        // Exactly symmetric, bit for bit, also after more updates.
        let other = ScalarObs { z: 0.3, h: SVector::from([0.7, 0.0, -0.2, 1.1]), r: 0.1 };
        f.update(&other, 0.0);
        assert_eq!(f.p, f.p.transpose());
    }

    #[test]
    fn clock_pair_propagation_is_exact() {
        // Clock bias driven by a random-walk drift: over t, x_b += t x_d, P_bb grows by
        // 2 t P_bd + t^2 P_dd + the noise integrals.
        let mut diag = SVector::<f64, 17>::zeros();
        diag[16] = 0.0;
        let dynf = ErrorDynamics::<17>::new(diag, Some((15, 16, 1.0)));
        let mut q = SVector::<f64, 17>::zeros();
        q[15] = 0.01;
        q[16] = 0.02;
        let mut e = Ekf::new(&SVector::<f64, 17>::from_element(1.0));
        e.x[15] = 100.0;
        e.x[16] = 3.0;
        let t = 0.5;
        e.propagate(&dynf, &q, t);
        assert!((e.x[15] - 101.5).abs() < 1e-12 && (e.x[16] - 3.0).abs() < 1e-15);
        // Trapezoid: Phi (P + Q/2) Phi^T + Q/2, Phi = [1 t; 0 1].
        let (pb, pd) = (1.0 + q[15] * t / 2.0, 1.0 + q[16] * t / 2.0);
        let expect_bb = pb + t * t * pd + q[15] * t / 2.0;
        assert!((e.p[(15, 15)] - expect_bb).abs() < 1e-12, "{}", e.p[(15, 15)]);
        assert!((e.p[(15, 16)] - t * pd).abs() < 1e-12);
        assert!((e.p[(16, 16)] - (1.0 + q[16] * t)).abs() < 1e-12);
    }

    #[test]
    fn gate_accepts_at_the_threshold_and_zero_disables_it() {
        // s = 3 + 1 = 4, nu = 6: exactly 3 sigma.
        let obs = ScalarObs { z: 6.0, h: SVector::from([1.0, 0.0]), r: 1.0 };
        let mut f = Ekf::<2>::new(&SVector::from([3.0, 1.0]));
        assert_eq!(f.update(&obs, 3.0), UpdateOutcome::Accepted(3.0));
        let mut f = Ekf::<2>::new(&SVector::from([3.0, 1.0]));
        assert_eq!(f.update(&obs, 2.999), UpdateOutcome::Gated(3.0));
        assert_eq!(f.update(&ScalarObs { z: -6.0, ..obs }, 2.999), UpdateOutcome::Gated(-3.0));
        assert!(matches!(f.update(&ScalarObs { z: 600.0, ..obs }, 0.0), UpdateOutcome::Accepted(_)));
        // The innovation is measured against the current estimate: z - h x.
        let mut f = Ekf::<2>::new(&SVector::from([3.0, 1.0]));
        f.x[0] = 5.0;
        assert_eq!(f.update(&ScalarObs { z: 7.0, ..obs }, 1.5), UpdateOutcome::Accepted(1.0));
        assert!((f.x[0] - 6.5).abs() < 1e-15, "x += k nu with k = 3/4: {}", f.x[0]);
    }

    #[test]
    fn invalid_measurements_are_refused_and_leave_the_filter_untouched() {
        let f0 = Ekf::<2>::new(&SVector::from([3.0, 1.0]));
        let obs = ScalarObs { z: 1.0, h: SVector::from([1.0, 0.0]), r: 1.0 };
        for bad in [
            ScalarObs { r: -0.5, ..obs },          // s = 2.5 > 0 but a negative variance
            ScalarObs { r: f64::INFINITY, ..obs }, // s infinite
            ScalarObs { h: SVector::from([0.0, 0.0]), r: 0.0, ..obs }, // s = 0
            ScalarObs { z: f64::INFINITY, ..obs },
        ] {
            let mut f = f0.clone();
            assert_eq!(f.update(&bad, 0.0), UpdateOutcome::Invalid, "{bad:?}");
            assert_eq!(f, f0);
        }
        // A perfect measurement (r = 0) is valid.
        let mut f = f0.clone();
        assert_eq!(f.update(&ScalarObs { r: 0.0, ..obs }, 0.0), UpdateOutcome::Accepted(1.0 / 3f64.sqrt()));
        assert_eq!(f.p[(0, 0)], 0.0);
    }

    #[test]
    fn a_perfect_measurement_never_leaves_a_negative_variance() {
        // With r = 0 the measured variance falls to zero; rounding would leave some of these a
        // few 1e-17 below it without the clamp.
        for k in 1..200 {
            let a = 0.1 + k as f64 * 0.0137;
            let mut f = Ekf::<2>::new(&SVector::from([a, 2.0 * a]));
            f.p[(0, 1)] = 0.3 * a;
            f.p[(1, 0)] = 0.3 * a;
            let c = 0.3 + k as f64 * 0.0071;
            f.update(&ScalarObs { z: 0.0, h: SVector::from([c, 0.0]), r: 0.0 }, 0.0);
            assert!(f.p[(0, 0)] >= 0.0 && f.p[(0, 0)] < 1e-15, "{a}: {}", f.p[(0, 0)]);
        }
    }

    #[test]
    fn propagation_over_no_time_or_a_negative_one_does_nothing() {
        let mut core = ErrorDynamics::<16>::new(SVector::from_element(-0.1), None);
        core.core[(0, 3)] = 1.0;
        let q = SVector::<f64, 16>::from_element(0.5);
        let mut f = Ekf::<16>::new(&SVector::from_element(2.0));
        f.x[3] = 1.0;
        let f0 = f.clone();
        for t in [0.0, -1.0, f64::NAN] {
            f.propagate(&core, &q, t);
            assert_eq!(f, f0, "t = {t}");
        }
        f.propagate(&core, &q, 1.0);
        assert!(
            (f.x[0] - 1.0).abs() < 1e-15
                && (f.p[(15, 15)] - (2.0 * (-0.2f64).exp() + 0.25 * (1.0 + (-0.2f64).exp()))).abs() < 1e-14
        );
    }

    #[test]
    fn propagation_keeps_p_exactly_symmetric_and_clamps_a_negative_variance() {
        let mut dynf = ErrorDynamics::<18>::new(SVector::from_element(-0.01), Some((15, 16, 1.0)));
        for i in 0..9 {
            for j in 0..15 {
                dynf.core[(i, j)] = ((i * 7 + j * 3) % 5) as f64 * 0.01 - 0.02;
            }
        }
        let mut f = Ekf::<18>::new(&SVector::from_fn(|i, _| 1.0 + i as f64));
        for i in 0..18 {
            for j in 0..i {
                let c = 0.1 / (1 + i + j) as f64;
                f.p[(i, j)] = c;
                f.p[(j, i)] = c;
            }
        }
        f.propagate(&dynf, &SVector::from_element(0.01), 0.7);
        assert_eq!(f.p, f.p.transpose());
        // A negative variance (e.g. set by hand) comes out at zero.
        let mut g = Ekf::<16>::new(&SVector::from_fn(|i, _| if i == 0 { -1.0 } else { 1.0 }));
        g.propagate(&ErrorDynamics::new(SVector::zeros(), None), &SVector::zeros(), 1.0);
        assert_eq!(g.p[(0, 0)], 0.0);
        assert_eq!(g.sd(1), 1.0);
    }

    #[test]
    fn first_order_gauss_markov_reaches_its_stationary_variance() {
        // P -> phi^2 (P + Q/2) + Q/2, phi = exp(-x), Q = 2 sd^2 x, x = t / tau: the fixed point is
        // sd^2 x coth(x), sd^2 (1 + x^2 / 3) to second order.
        let (sd, tau, t) = (0.3, 50.0, 0.5);
        let (rate, psd) = super::super::dynamics::gauss_markov(sd, tau);
        assert_eq!((rate, psd), (-1.0 / tau, 2.0 * sd * sd / tau));
        assert_eq!(super::super::dynamics::gauss_markov(sd, 0.0), (0.0, 0.0));
        let mut diag = SVector::<f64, 16>::zeros();
        diag[15] = rate;
        let dynf = ErrorDynamics::<16>::new(diag, None);
        let mut q = SVector::<f64, 16>::zeros();
        q[15] = psd;
        let mut f = Ekf::<16>::new(&SVector::from_element(0.0));
        for _ in 0..3000 {
            f.propagate(&dynf, &q, t);
        }
        let x = t / tau;
        let stationary = sd * sd * x / x.tanh();
        assert!((f.p[(15, 15)] - stationary).abs() < 1e-12, "{} vs {stationary}", f.p[(15, 15)]);
        assert!((f.sd(15) - stationary.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn reset_inflate_and_finiteness() {
        let mut f = Ekf::<3>::new(&SVector::from([1.0, 2.0, 3.0]));
        f.p[(0, 1)] = 0.5;
        f.p[(1, 0)] = 0.5;
        f.inflate(1, 0.25);
        f.inflate(1, -1.0);
        f.inflate(1, f64::NAN);
        assert_eq!((f.p[(1, 1)], f.p[(0, 1)]), (2.25, 0.5));
        f.reset_state(1, 7.0, 4.0);
        assert_eq!((f.x[1], f.p[(1, 1)], f.p[(0, 1)], f.p[(1, 0)], f.p[(0, 0)]), (7.0, 4.0, 0.0, 0.0, 1.0));
        assert!(f.is_finite());
        f.p[(2, 2)] = f64::NAN;
        assert!(!f.is_finite());
        f.p[(2, 2)] = 1.0;
        f.x[0] = f64::INFINITY;
        assert!(!f.is_finite());
    }
}
