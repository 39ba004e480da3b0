//! The FMU's own least-squares fix from the raw channels, fused as loose coupling.

use super::{BiasModel, LooseFix, Source};
use crate::gnss::Fix;

/// The loose-coupling fix and bias model of a least-squares fix; `tau` is the correlation
/// time of the pseudorange biases.
pub fn raw_fix(f: &Fix, tau: f64) -> (LooseFix, BiasModel) {
    // The correlated pseudorange errors reach the fix as a slowly varying position bias: its
    // per-axis size comes from the geometry, its time constant from the pseudorange bias model.
    let sd = f.bias_cov_ned.diagonal().map(|v| v.max(0.0).sqrt());
    let fix = LooseFix {
        pos: f.pos,
        v_ned: f.v_ned,
        pos_cov: f.pos_cov_ned,
        vel_cov: f.vel_cov_ned,
        has_velocity: true,
    };
    (fix, BiasModel { sd, tau, source: Source::Raw })
}
