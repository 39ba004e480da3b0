//! The land-vehicle constraint as an aiding source: zero lateral and vertical body velocity,
//! fused at the ZUPT rate while the vehicle moves.

use super::zupt::ZUPT_INTERVAL;
use super::Fused;
use crate::measure::{NavContext, NonHolonomic};
use crate::navigator::filter::Filter;
use nalgebra::Matrix3;

/// When the constraint was last fused.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct NhcSchedule {
    last: Option<f64>,
}

impl NhcSchedule {
    /// True when an update is due at time `now` (and it is then taken as done).
    pub fn due(&mut self, now: f64) -> bool {
        if self.last.is_some_and(|t| now - t < ZUPT_INTERVAL - 1e-9) {
            return false;
        }
        self.last = Some(now);
        true
    }
}

/// Fuse the constraint with 1-sigma `sd` (m/s) through `gate`, in the vehicle frame `c_vb`
/// (from the body; `None`: the body frame).
pub fn fuse_nhc<const N: usize>(
    f: &mut Filter<N>,
    ctx: &NavContext,
    gate: f64,
    sd: f64,
    c_vb: Option<Matrix3<f64>>,
) -> Fused {
    let t = f.fuse(&NonHolonomic { sd, c_vb }, ctx, gate);
    Fused { all: t, ..Fused::default() }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn due_at_the_zupt_rate() {
        let mut s = NhcSchedule::default();
        let due: Vec<bool> = (0..25).map(|i| s.due(i as f64 * 0.01)).collect();
        let times: Vec<usize> = due.iter().enumerate().filter(|(_, d)| **d).map(|(i, _)| i).collect();
        assert_eq!(times, vec![0, 10, 20]);
    }
}
