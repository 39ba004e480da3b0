//! The in-motion alignment's hand-over: attitude from the leveling and the GNSS track,
//! position and velocity from the GNSS fix, and the filter's covariance to match.

use super::bank::Bank;
use super::engine::{Navigator, StepReport};
use super::filter::Filter;
use super::in_motion::{track_sd, FREE_BODY_SIDESLIP_SD, SIDESLIP_SD};
use super::phase::{Aligning, GnssSeen, Phase};
use crate::earth::{gravity_ned, Geodetic, Radii};
use crate::filter::layout::{POS, VEL};
use crate::ins::{NavState, Strapdown};
use nalgebra::Vector3;

/// Tilt 1-sigma (rad) when the vehicle was never at rest: leveled by a specific force that
/// carries the vehicle's acceleration (about 0.5 m/s^2 over g).
const UNLEVELED_TILT_SD: f64 = 0.05;

/// Reset the position and velocity states of `f` to zero error with the given 1-sigma.
fn reset_pos_vel<const N: usize>(f: &mut Filter<N>, pos_sd: &Vector3<f64>, vel_sd: f64) {
    for i in 0..3 {
        f.reset_state(POS + i, 0.0, pos_sd[i] * pos_sd[i]);
        f.reset_state(VEL + i, 0.0, vel_sd * vel_sd);
    }
}

impl Navigator {
    /// Start navigating from the GNSS fix `g`, whose horizontal speed reached `align_speed`.
    pub(super) fn hand_over_in_motion(&mut self, g: &GnssSeen, report: &mut StepReport) {
        let Phase::Aligning(Aligning::InMotion(m)) = &self.phase else { return };
        let q_nb = m.attitude(&g.v_ned, &gravity_ned(self.config.gravity, &g.pos));
        // The IMU is the lever arm behind the antenna.
        let d = q_nb * self.config.lever_arm;
        let r = Radii::at(g.pos.lat);
        let pos = Geodetic::new(
            g.pos.lat - d.x / (r.meridian + g.pos.alt),
            g.pos.lon - d.y / ((r.transverse + g.pos.alt) * g.pos.lat.cos()),
            g.pos.alt + d.z,
        );
        self.ins = Strapdown::new(NavState { pos, v_ned: g.v_ned, q_nb }, self.config.gravity);
        let s = &self.config.sensors;
        let tilt = match (m.since_level(), m.leveled_in_motion()) {
            (Some(t), _) => (s.accel_bias_sd / 9.8).hypot(s.gyro_bias_sd * t).max(s.accel_noise / 9.8),
            // The GNSS acceleration: two velocities' noise over the interval.
            (None, Some(dt)) => (s.accel_bias_sd / 9.8).hypot(2f64.sqrt() * g.vel_sd / (dt * 9.8)),
            (None, None) => UNLEVELED_TILT_SD,
        };
        // A land vehicle follows its track (the constraint says so); anything else may not.
        let sideslip = if self.config.nhc_sd.is_some() { SIDESLIP_SD } else { FREE_BODY_SIDESLIP_SD };
        let yaw = track_sd(&g.v_ned, g.vel_sd, sideslip);
        match &mut self.bank {
            Bank::Loose(f) => reset_pos_vel(f, &g.pos_sd, g.vel_sd),
            Bank::Tight(f) => reset_pos_vel(f, &g.pos_sd, g.vel_sd),
        }
        self.bank.set_attitude_sd(tilt, yaw);
        self.phase = Phase::Navigating;
        let e = self.ins.state.euler();
        report.events.push(format!(
            "aligned in motion at {:.2} m/s: roll {:.3} pitch {:.3} yaw {:.2} deg (1-sigma tilt {:.3}, yaw {:.2} deg)",
            g.v_ned.xy().norm(),
            e.roll.to_degrees(),
            e.pitch.to_degrees(),
            e.yaw.to_degrees(),
            tilt.to_degrees(),
            yaw.to_degrees()
        ));
    }
}
