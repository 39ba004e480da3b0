//! Tests of `transition`: Phi and the sandwich against dense references.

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
    // The baseline build of the kernel gives the same bits as the AVX2 one `sandwich_in_place`
    // chose (on a CPU without AVX2 both are the baseline).
    let mut baseline = a;
    phi.sandwich_kernel(&mut baseline);
    assert!(c.iter().zip(baseline.iter()).all(|(x, y)| x.to_bits() == y.to_bits()), "N={N}: AVX2 differs");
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
            // The AVX2 build `of` chose (on a CPU with it) and the baseline build agree.
            assert_eq!(Transition::of(&f, t), Transition::of_kernel(&f, t), "real {real}, t {t}");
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
