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
        // With `nhc` = 2 the mounting's yaw is not known yet: the body need not follow the track.
        let land_vehicle = self.config.nhc_sd.is_some() && !self.config.nhc_learn_frame;
        let sideslip = if land_vehicle { SIDESLIP_SD } else { FREE_BODY_SIDESLIP_SD };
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ins::ImuIncrement;
    use crate::navigator::bank::tests::config;
    use crate::navigator::config::{Alignment, Mode};
    use crate::navigator::in_motion::InMotion;

    /// Hand over from `m` at 10 m/s north (velocity 1-sigma `vel_sd`) with an accelerometer
    /// bias 1-sigma `accel_bias_sd` and white noise `accel_noise`: the tilt 1-sigma set.
    fn tilt_after(m: InMotion, accel_bias_sd: f64, accel_noise: f64, vel_sd: f64) -> f64 {
        let mut c = config(Mode::Loose);
        c.align = Alignment::InMotion;
        c.sensors.accel_bias_sd = accel_bias_sd;
        c.sensors.accel_noise = accel_noise;
        let pos = c.init.pos;
        let mut nav = Navigator::new(c).unwrap();
        nav.phase = Phase::Aligning(Aligning::InMotion(Box::new(m)));
        let g = GnssSeen {
            pos,
            v_ned: Vector3::new(10.0, 0.0, 0.0),
            pos_sd: Vector3::new(2.0, 2.0, 4.0),
            vel_sd,
        };
        nav.hand_over_in_motion(&g, &mut StepReport::default());
        assert_eq!(nav.phase, Phase::Navigating);
        let (_, _, att) = nav.bank.sd();
        assert!((att[(0, 0)] - att[(1, 1)]).abs() < 1e-18, "{att}");
        att[(0, 0)].sqrt()
    }

    /// At rest for `rest` 1-s blocks (level, 10 samples a second), then `moving` seconds of
    /// motion at constant velocity.
    fn leveled_at_rest(rest: usize, moving: f64) -> InMotion {
        let mut m = InMotion::default();
        let still = ImuIncrement::from_rates(Vector3::zeros(), Vector3::new(0.0, 0.0, -9.8), 0.1);
        for _ in 0..10 * rest {
            m.add(&still, false);
        }
        for _ in 0..(moving * 10.0).round() as usize {
            m.add(&still, true);
        }
        m
    }

    /// Leveled at rest 100 s before the hand-over: the tilt has since drifted with the gyro
    /// bias (5e-6 rad/s: 5e-4 rad), beside the accelerometer bias's leveling error (0.098
    /// m/s^2 over g: 0.01 rad); with a tiny bias, the accelerometer noise (0.049 m/s^2 over g:
    /// 0.005 rad) is the floor.
    #[test]
    fn tilt_sigma_after_leveling_at_rest_grows_with_the_gyro_bias() {
        let m = leveled_at_rest(1, 100.0);
        assert!(m.since_level().is_some_and(|t| (t - 100.0).abs() < 1e-9), "{:?}", m.since_level());
        // sqrt(0.01^2 + 0.0005^2)
        let tilt = tilt_after(m, 0.098, 1e-4, 0.1);
        assert!((tilt - 0.010_012_49).abs() < 1e-8, "{tilt}");
        // The bias's 1e-4 rad and the drift's 5e-4 rad, under the noise's 0.005 rad.
        let tilt = tilt_after(m, 9.8e-4, 0.049, 0.1);
        assert!((tilt - 0.005).abs() < 1e-12, "{tilt}");
    }

    /// Never at rest, leveled from the GNSS acceleration between two fixes 0.5 s apart: the
    /// difference of two velocities of 1-sigma 0.05 m/s is 0.0707 m/s, 0.141 m/s^2 over the
    /// half second, a tilt of 0.0144 rad; with the accelerometer bias's 0.01 rad (0.098
    /// m/s^2), 0.01756 rad.
    #[test]
    fn tilt_sigma_leveled_in_motion_is_the_gnss_acceleration_noise() {
        let mut m = InMotion::default();
        let cruise = ImuIncrement::from_rates(Vector3::zeros(), Vector3::new(0.0, 0.0, -9.8), 0.01);
        for k in 0..=50 {
            if k % 50 == 0 {
                m.on_fix(&Vector3::new(10.0, 0.0, 0.0));
            }
            m.add(&cruise, true);
        }
        assert!(m.leveled_in_motion().is_some_and(|dt| (dt - 0.5).abs() < 1e-9));
        let tilt = tilt_after(m, 0.098, 1e-3, 0.05);
        // sqrt(0.01^2 + (0.05 sqrt(2) / 0.5 / 9.8)^2)
        assert!((tilt - 0.017_556_95).abs() < 1e-8, "{tilt}");
        // Never leveled at all: the allowance for a force that carries the acceleration.
        assert_eq!(tilt_after(InMotion::default(), 0.098, 1e-3, 0.05), UNLEVELED_TILT_SD);
    }
}
