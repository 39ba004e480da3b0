//! The aiding sources. Each turns what the host gave into a batch of measurement models for
//! the filter; every batch goes through the one gate and gate-watch policy of
//! [`fuse_watched`]: fused through the innovation gate and, when the watch says that the
//! filter (not the sensor) is wrong, widened by what the measurements say and fused again.

mod external_pvt;
mod loose_fix;
mod nhc;
mod raw_loose;
mod raw_tight;
mod zupt;

pub use external_pvt::external_fix;
pub use loose_fix::{BiasModel, LooseFix, Source};
pub use nhc::{fuse_nhc, NhcSchedule};
pub use raw_loose::raw_fix;
pub use raw_tight::{init_clock, TightEpoch};
pub use zupt::{fuse_zupt, ZuptSchedule};

use super::filter::{Filter, Tally};
use super::gate_watch::GateWatch;
use crate::measure::NavContext;

/// What fusing a batch did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Fused {
    /// Every scalar of the batch.
    pub all: Tally,
    /// The scalars the gate watch looks at (those an overconfident filter refuses).
    pub watched: Tally,
    /// Satellites with an accepted measurement (raw batches; 0 otherwise).
    pub used: i32,
}

/// A batch of measurements of one epoch of one source.
pub trait Batch<const N: usize> {
    /// Fuse every measurement of the batch through `gate` (sigmas, 0 = off).
    fn fuse(&self, f: &mut Filter<N>, ctx: &NavContext, gate: f64) -> Fused;
    /// Widen the covariance by what the batch's measurements say: called when the gate has
    /// refused them for so long that the filter must be the one that is wrong.
    fn widen(&self, f: &mut Filter<N>, ctx: &NavContext);
}

/// Fuse `batch` through `gate`, reporting to `watch`; true in the second element when the
/// watch fired, the covariance was widened and the batch fused again without the gate.
pub fn fuse_watched<const N: usize>(
    batch: &impl Batch<N>,
    f: &mut Filter<N>,
    ctx: &NavContext,
    gate: f64,
    watch: &mut GateWatch,
) -> (Fused, bool) {
    let mut out = batch.fuse(f, ctx, gate);
    let recovered = watch.observe(&out.watched);
    if recovered {
        batch.widen(f, ctx);
        let again = batch.fuse(f, ctx, 0.0);
        out.all.accepted += again.all.accepted;
        out.used = again.used;
    }
    (out, recovered)
}
