//! Hot kernels compiled twice, for the x86-64 baseline (SSE2, two doubles at a time) and for
//! AVX2 (four), the second chosen at run time when the CPU has it. The results are the same to
//! the bit: Rust never fuses a multiply and an add (no FMA contraction) nor reorders a
//! floating-point sum, so both builds do the same operations in the same order, only wider.
//! The FMU is built for the baseline, so it still runs on any x86-64 (and any other) CPU.
//!
//! A kernel is an `#[inline(always)]` function; its dispatcher calls it from a local
//! `#[target_feature(enable = "avx2")]` function when [`has_avx2`], else directly.

/// True when the CPU supports AVX2 (detected once, then a cached flag).
#[inline(always)]
pub fn has_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}
