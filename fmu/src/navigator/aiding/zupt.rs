//! Zero velocity and zero angular rate (w.r.t. Earth) while the vehicle is known to be at rest,
//! at a fixed rate: the rate update uses the mean corrected rate since the previous one.

use super::Fused;
use crate::measure::{NavContext, ZeroRate, ZeroVelocity};
use crate::navigator::filter::Filter;
use nalgebra::Vector3;

/// ZUPT residual velocity 1-sigma (m/s).
pub const ZUPT_SD: f64 = 0.005;
/// The interval between ZUPT updates (s).
pub const ZUPT_INTERVAL: f64 = 0.1;

/// When the last update was, and the corrected angular increments since.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ZuptSchedule {
    last: Option<f64>,
    /// Sum of the corrected angular increments and their time since the last update.
    rest_rate: (Vector3<f64>, f64),
}

impl ZuptSchedule {
    /// Add one step's corrected angular increment over `dt`.
    pub fn add(&mut self, dtheta: &Vector3<f64>, dt: f64) {
        self.rest_rate.0 += dtheta;
        self.rest_rate.1 += dt;
    }

    /// The vehicle is not (known to be) at rest: the mean rate starts again.
    pub fn moving(&mut self) {
        self.rest_rate = Default::default();
    }

    /// At time `now`: the mean corrected rate and the time it spans when an update is due,
    /// `None` otherwise.
    pub fn due(&mut self, now: f64) -> Option<(Vector3<f64>, f64)> {
        if self.last.is_some_and(|t| now - t < ZUPT_INTERVAL - 1e-9) {
            return None;
        }
        self.last = Some(now);
        let (sum, span) = std::mem::take(&mut self.rest_rate);
        (span > 0.0).then(|| (sum / span, span))
    }
}

/// Fuse zero velocity and zero rate at the mean rate `ctx.omega_ib_b` whose noise is the
/// angle random walk `gyro_noise` over `span` seconds.
pub fn fuse_zupt<const N: usize>(
    f: &mut Filter<N>,
    ctx: &NavContext,
    gate: f64,
    gyro_noise: f64,
    span: f64,
) -> Fused {
    let rate_sd = (gyro_noise / span.sqrt()).max(1e-7);
    let mut t = f.fuse(&ZeroVelocity { sd: ZUPT_SD }, ctx, gate);
    let r = f.fuse(&ZeroRate { sd: rate_sd }, ctx, gate);
    t.accepted += r.accepted;
    t.rejected += r.rejected;
    Fused { all: t, ..Fused::default() }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The zero-rate update uses the mean rate of the rest only: a turn at 0.1 rad/s before
    /// the vehicle stopped is forgotten when it moves (the mean over 0.1 s at rest, 1e-5 rad/s
    /// of Earth rate and bias, not 0.05 rad/s).
    #[test]
    fn the_rest_rate_starts_again_after_motion() {
        let mut z = ZuptSchedule::default();
        for _ in 0..10 {
            z.add(&Vector3::new(0.0, 0.0, 0.1 * 0.01), 0.01);
        }
        z.moving();
        for _ in 0..10 {
            z.add(&Vector3::new(1e-5 * 0.01, 0.0, 0.0), 0.01);
        }
        let (rate, span) = z.due(1.0).expect("due");
        assert!(
            (rate - Vector3::new(1e-5, 0.0, 0.0)).norm() < 1e-15 && (span - 0.1).abs() < 1e-12,
            "{rate} {span}"
        );
    }

    /// A ZUPT/ZARU while turning at 0.05 rad/s about every axis (through a 5-sigma gate, with
    /// a rate sigma near 3e-5 rad/s): the three zero-velocity scalars are fused, the three
    /// zero-rate scalars refused, and the update counts 3 accepted and 3 refused.
    #[test]
    fn a_zupt_counts_its_refused_rate_scalars() {
        use crate::earth::earth_rate_ned;
        use crate::navigator::bank::{tests::config, Bank};
        use crate::navigator::config::Mode;
        let c = config(Mode::Loose);
        let Bank::Loose(mut f) = Bank::new(&c) else { panic!("loose bank") };
        let mut ctx = crate::measure::testing::context();
        ctx.state.v_ned = Vector3::zeros();
        let earth = ctx.state.q_nb.inverse() * earth_rate_ned(ctx.state.pos.lat);
        ctx.omega_ib_b = earth + Vector3::new(0.05, -0.05, 0.05);
        let out = fuse_zupt(&mut *f, &ctx, 5.0, c.sensors.gyro_noise, 0.1);
        assert_eq!((out.all.accepted, out.all.rejected), (3, 3));
    }
}
