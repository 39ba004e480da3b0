//! The aiding sources. Each turns what the host gave into a batch of measurement models for
//! the filter; every batch goes through the one gate and gate-watch policy of
//! [`fuse_watched`]: fused through the innovation gate and, when the watch says that the
//! filter (not the sensor) is wrong, widened by what the measurements say and fused again.

mod external_pvt;
mod loose_fix;
mod nhc;
mod position_rate;
mod raw_loose;
mod raw_tight;
mod vehicle_frame;
mod zupt;

pub use external_pvt::external_fix;
pub use loose_fix::{BiasModel, LooseFix, Source};
pub use nhc::{fuse_nhc, NhcSchedule};
pub use position_rate::PositionRate;
pub use raw_loose::raw_fix;
pub use raw_tight::{init_clock, TightEpoch, SCALARS_PER_CHANNEL};
pub use vehicle_frame::{VehicleFrame, LEARN_MAX_HEADING_SD};
pub use zupt::{fuse_zupt, ZuptSchedule, ZUPT_INTERVAL};

use super::filter::{Filter, Tally};
use super::gate_watch::{ComponentSet, GateWatch, Watched};
use crate::measure::NavContext;

/// What fusing a batch did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Fused {
    /// Every scalar of the batch, each counted once by its final outcome.
    pub all: Tally,
    /// The scalars of each component the gate watch follows.
    pub watched: Watched,
    /// Channels (bit k: channel k) with an accepted measurement (raw batches; 0 otherwise).
    pub used: u32,
}

/// A batch of measurements of one epoch of one source.
pub trait Batch<const N: usize> {
    /// Fuse every measurement of the batch through `gate` (sigmas, 0 = off).
    fn fuse(&self, f: &mut Filter<N>, ctx: &NavContext, gate: f64) -> Fused;
    /// Fuse, without the gate, only the measurements of the components in `which`.
    fn fuse_ungated(&self, f: &mut Filter<N>, ctx: &NavContext, which: &ComponentSet) -> Fused;
    /// Widen the covariance by what the batch's measurements of the components in `which`
    /// say: called when the gate has refused them for so long that the filter must be the one
    /// that is wrong.
    fn widen(&self, f: &mut Filter<N>, ctx: &NavContext, which: &ComponentSet);
}

/// Fuse `batch` through `gate`, reporting to `watch`. The components the watch locks out
/// (every scalar refused for several epochs) are widened by what the batch says and fused
/// again without the gate; they are returned (empty when the watch did not fire). The
/// components accepted meanwhile are left alone.
pub fn fuse_watched<const N: usize>(
    batch: &impl Batch<N>,
    f: &mut Filter<N>,
    ctx: &NavContext,
    gate: f64,
    watch: &mut GateWatch,
) -> (Fused, ComponentSet) {
    let mut out = batch.fuse(f, ctx, gate);
    let locked = watch.observe(&out.watched);
    if !locked.is_empty() {
        batch.widen(f, ctx, &locked);
        let again = batch.fuse_ungated(f, ctx, &locked);
        // A locked component had every scalar refused this epoch: those fused now move from
        // the refused count to the accepted one.
        out.all.accepted += again.all.accepted;
        out.all.rejected -= again.all.accepted;
        out.used |= again.used;
    }
    (out, locked)
}
