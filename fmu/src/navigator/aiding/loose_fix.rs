//! A position and velocity fix of the GNSS antenna, fused as loose coupling: position with the
//! GNSS position-bias states, velocity with the lever-arm rotation term.

use super::{Batch, Fused};
use crate::earth::Geodetic;
use crate::filter::layout::{GPS_BIAS, LOOSE_N, POS, VEL};
use crate::measure::{antenna_offset, antenna_velocity, GnssPosition, GnssVelocity, NavContext};
use crate::navigator::filter::Filter;
use crate::navigator::gate_watch::{ComponentSet, POSITION, VELOCITY};
use nalgebra::{Matrix3, Vector3};

/// Where loosely coupled fixes come from (the position-bias model differs).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Source {
    /// The FMU's own least-squares fix from the raw channels.
    Raw,
    /// The external receiver's PVT (`gps_*`).
    External,
}

/// The Gauss-Markov model of the fix's slowly varying position error.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BiasModel {
    /// Per-axis 1-sigma, NED (m).
    pub sd: Vector3<f64>,
    /// Correlation time (s).
    pub tau: f64,
    /// Where the fixes come from: a change of source restarts the bias states.
    pub source: Source,
}

impl BiasModel {
    /// Set the filter's position-bias states to this model; restart them when the source
    /// differs from `last`, which becomes this one.
    pub fn apply(&self, f: &mut Filter<LOOSE_N>, last: &mut Option<Source>) {
        let reset = *last != Some(self.source);
        *last = Some(self.source);
        for i in 0..3 {
            f.set_gauss_markov(GPS_BIAS + i, self.sd[i], self.tau, reset);
        }
    }
}

/// One antenna fix with its white-noise covariances (NED).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LooseFix {
    /// Antenna position.
    pub pos: Geodetic,
    /// Antenna NED velocity (m/s).
    pub v_ned: Vector3<f64>,
    /// Position covariance, NED (m^2).
    pub pos_cov: Matrix3<f64>,
    /// Velocity covariance, NED (m^2/s^2).
    pub vel_cov: Matrix3<f64>,
    /// The velocity is a measurement to fuse (false: a position-only fix).
    pub has_velocity: bool,
}

impl LooseFix {
    /// Fuse the components in `which` through `gate`.
    fn fuse_components(
        &self,
        f: &mut Filter<LOOSE_N>,
        ctx: &NavContext,
        gate: f64,
        which: &ComponentSet,
    ) -> Fused {
        let p = GnssPosition { pos: self.pos, cov_ned: self.pos_cov, bias_states: Some(GPS_BIAS) };
        let v = GnssVelocity { v_ned: self.v_ned, cov_ned: self.vel_cov };
        let tp = f.fuse_picked(&p, ctx, gate, POSITION.map(|c| which.contains(c)));
        let tv = f.fuse_picked(&v, ctx, gate, VELOCITY.map(|c| self.has_velocity && which.contains(c)));
        let mut out = Fused::default();
        for i in 0..3 {
            out.watched.add(POSITION[i], tp[i]);
            out.watched.add(VELOCITY[i], tv[i]);
            for t in [tp[i], tv[i]] {
                out.all.accepted += t.accepted;
                out.all.rejected += t.rejected;
            }
        }
        out
    }
}

impl Batch<LOOSE_N> for LooseFix {
    fn fuse(&self, f: &mut Filter<LOOSE_N>, ctx: &NavContext, gate: f64) -> Fused {
        self.fuse_components(f, ctx, gate, &ComponentSet::ALL)
    }

    fn fuse_ungated(&self, f: &mut Filter<LOOSE_N>, ctx: &NavContext, which: &ComponentSet) -> Fused {
        self.fuse_components(f, ctx, 0.0, which)
    }

    /// Widen each locked position and velocity axis by the fix's own innovation and noise.
    fn widen(&self, f: &mut Filter<LOOSE_N>, ctx: &NavContext, which: &ComponentSet) {
        let dp = antenna_offset(ctx, &self.pos);
        let dv = antenna_velocity(ctx).1 - self.v_ned;
        for i in 0..3 {
            if which.contains(POSITION[i]) {
                f.inflate(POS + i, dp[i] * dp[i] + self.pos_cov[(i, i)]);
            }
            if self.has_velocity && which.contains(VELOCITY[i]) {
                f.inflate(VEL + i, dv[i] * dv[i] + self.vel_cov[(i, i)]);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::earth::Radii;
    use crate::navigator::bank::tests::config;
    use crate::navigator::bank::Bank;
    use crate::navigator::config::Mode;
    use crate::navigator::Navigator;

    /// A locked axis is widened by what the fix says of it: its innovation squared plus its
    /// own noise. A fix 3 m north of and 4 m below the INS (noise 3 m, 3 m, 5 m) and 0.5 m/s
    /// slower north, 0.2 m/s faster up, than its 10 m/s (noise 0.1 m/s): position variances
    /// + (18, 9, 41) m^2, velocity + (0.26, 0.01, 0.05) (m/s)^2.
    #[test]
    fn widening_adds_the_innovation_squared_and_the_fix_noise() {
        for has_velocity in [true, false] {
            widening_case(has_velocity);
        }
    }

    /// The case of [`widening_adds_the_innovation_squared_and_the_fix_noise`]; a position-only
    /// fix (`has_velocity` false) leaves the velocity variances as they were.
    fn widening_case(has_velocity: bool) {
        let mut c = config(Mode::Loose);
        c.init.v_ned = Vector3::new(10.0, 0.0, 0.0);
        let nav = Navigator::new(c).unwrap();
        let ctx = nav.context();
        let p = c.init.pos;
        let r = Radii::at(p.lat);
        let fix = LooseFix {
            pos: Geodetic::new(p.lat + 3.0 / (r.meridian + p.alt), p.lon, p.alt - 4.0),
            v_ned: Vector3::new(9.5, 0.0, -0.2),
            pos_cov: Matrix3::from_diagonal(&Vector3::new(9.0, 9.0, 25.0)),
            vel_cov: Matrix3::identity() * 0.01,
            has_velocity,
        };
        let Bank::Loose(mut f) = Bank::new(&c) else { unreachable!() };
        let before = f.ekf().p;
        fix.widen(&mut f, &ctx, &ComponentSet::ALL);
        let added = f.ekf().p - before;
        let vel = if has_velocity { Vector3::new(0.26, 0.01, 0.05) } else { Vector3::zeros() };
        let pos = Vector3::new(18.0, 9.0, 41.0);
        for i in 0..3 {
            assert!(
                (added[(POS + i, POS + i)] - pos[i]).abs() < 1e-6,
                "position {i}: {}",
                added[(POS + i, POS + i)]
            );
            assert!(
                (added[(VEL + i, VEL + i)] - vel[i]).abs() < 1e-9,
                "velocity {i}: {}",
                added[(VEL + i, VEL + i)]
            );
        }
    }
}
