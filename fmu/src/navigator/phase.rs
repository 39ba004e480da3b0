//! The navigator's two phases: aligning and navigating. The step dispatches on the phase; the
//! alignment hands over the attitude and its covariance. While aligning, the raw GNSS epochs
//! still give the FMU's own fix (`gnss_*` outputs) and any GNSS speed refuses a static window.

use super::aiding::external_fix;
use super::alignment::{alignment_sd, Aligner, MotionDetected, MOVING_GNSS_SPEED};
use super::config::Alignment;
use super::engine::{Navigator, StepReport};
use super::in_motion::InMotion;
use super::inputs::Aiding;
use crate::attitude::{dcm_from_euler, Quat};
use crate::earth::{earth_rate_ned, geodetic_to_ecef, gravity_ned, Geodetic};
use crate::gnss::{check_epoch, solve};
use crate::ins::{ImuIncrement, Strapdown};
use nalgebra::{Rotation3, Vector3};

/// Where the navigator is in its life.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Phase {
    /// Finding the initial attitude.
    Aligning(Aligning),
    /// Aligned (or started from the given attitude): mechanizing and fusing.
    Navigating,
}

/// The alignment under way.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Aligning {
    /// A static window (`align=1`).
    Static(Aligner),
    /// Leveling and waiting for the GNSS track (`align=2`).
    InMotion(Box<InMotion>),
}

/// A GNSS position and velocity seen while aligning, with their 1-sigma.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GnssSeen {
    /// Antenna position.
    pub pos: Geodetic,
    /// Antenna NED velocity (m/s).
    pub v_ned: Vector3<f64>,
    /// Position 1-sigma, NED (m).
    pub pos_sd: Vector3<f64>,
    /// Velocity 1-sigma per axis (m/s).
    pub vel_sd: f64,
}

impl Phase {
    /// The phase a navigator starts in under `align`, with a window of `align_time` seconds.
    pub fn start(align: Alignment, align_time: f64) -> Phase {
        match align {
            Alignment::None => Phase::Navigating,
            Alignment::InMotion => Phase::Aligning(Aligning::InMotion(Box::default())),
            Alignment::Static => Phase::Aligning(Aligning::Static(Aligner::with_capacity(align_time, false))),
        }
    }
}

impl Navigator {
    /// One step of the alignment phase over the checked sample `inc`, with the aiding of the
    /// step's start. True when the alignment handed over at the step's start, which the
    /// navigator then runs as navigating (the sample not yet used).
    pub(super) fn align_step(
        &mut self,
        inc: &ImuIncrement,
        aiding: &Aiding,
        report: &mut StepReport,
    ) -> bool {
        let seen = self.gnss_while_aligning(aiding, report);
        let speed = seen.map(|g| g.v_ned.xy().norm());
        if let Phase::Aligning(Aligning::InMotion(m)) = &mut self.phase {
            if let Some(g) = &seen {
                m.on_fix(&g.v_ned);
            }
            let fast = seen.filter(|g| g.v_ned.xy().norm() >= self.config.align_speed);
            if let Some(g) = fast.filter(|_| m.can_level()) {
                self.hand_over_in_motion(&g, report);
                return true;
            }
            m.add(inc, speed.is_some_and(|s| s > MOVING_GNSS_SPEED));
            self.time += inc.dt;
            return false;
        }
        let align_time = self.config.align_time;
        let Phase::Aligning(Aligning::Static(aligner)) = &mut self.phase else { return false };
        let mut check = speed.map_or(Ok(()), |s| aligner.check_gnss_speed(s));
        if check.is_ok() && report.refused.is_empty() {
            check = aligner.add(inc);
        }
        self.time += inc.dt;
        match check {
            Err(m) => self.restart_alignment(m, report),
            Ok(()) if aligner.time() >= align_time - 1e-9 => self.finish_alignment(report),
            Ok(()) => {}
        }
        false
    }

    /// The raw epoch's least-squares fix (recorded for the outputs) and the GNSS position and
    /// velocity of the step's aiding (the external PVT first), if any.
    fn gnss_while_aligning(&mut self, aiding: &Aiding, report: &mut StepReport) -> Option<GnssSeen> {
        let mut seen = None;
        if let Some(raw) = &aiding.raw {
            let (clean, why) = check_epoch(raw);
            report.refused.extend(why);
            // Before navigating, the INS position is only the initial guess, often left at its
            // default (0, 0, 0), where every satellite of the user's sky is below the mask: the
            // first fix starts from the Earth's centre, later ones from the last fix.
            let start = if self.gnss.sats > 0 {
                geodetic_to_ecef(&Geodetic::new(self.gnss.lat, self.gnss.lon, self.gnss.alt))
            } else {
                Vector3::zeros()
            };
            let fix = solve(&clean, start, self.config.elevation_mask, &self.range_model()).ok();
            self.gnss.record(fix.as_ref());
            seen = fix.map(|f| GnssSeen {
                pos: f.pos,
                v_ned: f.v_ned,
                pos_sd: (f.pos_cov_ned + f.bias_cov_ned).diagonal().map(|v| v.max(0.0).sqrt()),
                vel_sd: (f.vel_cov_ned.trace() / 3.0).max(0.0).sqrt(),
            });
        }
        if let Some(pvt) = &aiding.pvt {
            match pvt.problem() {
                Some(why) => report.refused.push(why),
                // A position-only fix without a previous one has no velocity to align with.
                None if pvt.any_velocity().is_none() => {}
                None => {
                    let (fix, _) = external_fix(pvt, &self.config.sensors);
                    let b = self.config.sensors.gps_pos_bias_sd;
                    seen = Some(GnssSeen {
                        pos: pvt.pos,
                        v_ned: pvt.v_ned,
                        pos_sd: fix.pos_cov.diagonal().map(|v| (v + b * b).sqrt()),
                        vel_sd: fix.vel_cov[(0, 0)].sqrt(),
                    });
                }
            }
        }
        seen
    }

    /// Start the window again after motion; reported once per episode of motion.
    fn restart_alignment(&mut self, m: MotionDetected, report: &mut StepReport) {
        let Phase::Aligning(Aligning::Static(aligner)) = &self.phase else { return };
        if !aligner.after_motion {
            report.refused.push(format!("not at rest during alignment: {}; alignment restarted", m.0));
        }
        self.phase = Phase::Aligning(Aligning::Static(Aligner::with_capacity(self.config.align_time, true)));
    }

    fn finish_alignment(&mut self, report: &mut StepReport) {
        let Phase::Aligning(Aligning::Static(aligner)) = &self.phase else { return };
        let pos = self.ins.state.pos;
        let g_n = gravity_ned(self.config.gravity, &pos);
        let s = &self.config.sensors;
        match aligner.solve(&g_n, &earth_rate_ned(pos.lat), s.gyro_bias_sd) {
            Ok((e, fit)) => {
                let c_bn = dcm_from_euler(&e);
                self.ins.state.q_nb = Quat::from_rotation_matrix(&Rotation3::from_matrix_unchecked(c_bn));
                self.ins = Strapdown::new(self.ins.state, self.config.gravity);
                let accel = (s.accel_bias_sd, s.accel_noise);
                let (tilt, yaw) =
                    alignment_sd(pos.lat, aligner.time(), accel, (s.gyro_bias_sd, s.gyro_noise), &fit.cov);
                self.bank.set_attitude_sd(tilt, yaw);
                self.phase = Phase::Navigating;
                report.events.push(format!(
                    "aligned: roll {:.4} pitch {:.4} yaw {:.3} deg (1-sigma tilt {:.4}, yaw {:.3} deg; rocking {:.1} mm RMS)",
                    e.roll.to_degrees(),
                    e.pitch.to_degrees(),
                    e.yaw.to_degrees(),
                    tilt.to_degrees(),
                    yaw.to_degrees(),
                    fit.rms_residual * 1e3
                ));
            }
            Err(m) => self.restart_alignment(m, report),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::navigator::bank::tests::config;
    use crate::navigator::config::Mode;
    use crate::navigator::inputs::PvtFix;

    use crate::api_tests::scene;

    /// A still IMU sample (level, 10 ms) and a PVT fix at the configuration's place moving
    /// north at `speed`.
    fn still_with_fix(nav: &Navigator, speed: f64) -> (ImuIncrement, Aiding) {
        let inc = ImuIncrement::from_rates(Vector3::zeros(), Vector3::new(0.0, 0.0, -9.8), 0.01);
        let pvt = PvtFix::new(nav.config.init.pos, Vector3::new(speed, 0.0, 0.0), [0.0; 3]);
        (inc, Aiding { pvt: Some(pvt), ..Default::default() })
    }

    /// Aligning in motion, the IMU's specific force alone cannot tell rest from a steady
    /// 1 m/s: the GNSS says the vehicle moves, so no block levels at rest; at 0 m/s, it does,
    /// and at exactly the moving speed (0.5 m/s, which is not above it) too.
    /// The navigator's clock runs through the alignment (2 s of 10 ms samples).
    #[test]
    fn a_gnss_speed_keeps_the_in_motion_alignment_from_leveling_at_rest() {
        for (speed, leveled) in [(1.0, false), (0.0, true), (MOVING_GNSS_SPEED, true)] {
            let mut c = config(Mode::Loose);
            c.align = Alignment::InMotion;
            let mut nav = Navigator::new(c).unwrap();
            let (inc, aiding) = still_with_fix(&nav, speed);
            for _ in 0..200 {
                assert!(!nav.align_step(&inc, &aiding, &mut StepReport::default()));
            }
            let Phase::Aligning(Aligning::InMotion(m)) = &nav.phase else { panic!("{:?}", nav.phase) };
            assert_eq!(m.since_level().is_some(), leveled, "{speed} m/s");
            assert!((nav.time - 2.0).abs() < 1e-9, "{}", nav.time);
        }
    }

    /// A static window restarts when the GNSS sees the vehicle move (1 m/s), though the IMU
    /// is still; the clock runs on.
    #[test]
    fn a_gnss_speed_restarts_a_static_alignment_though_the_imu_is_still() {
        let mut c = config(Mode::Loose);
        c.align = Alignment::Static;
        let mut nav = Navigator::new(c).unwrap();
        let (inc, aiding) = still_with_fix(&nav, 1.0);
        let mut report = StepReport::default();
        for _ in 0..100 {
            nav.align_step(&inc, &aiding, &mut report);
        }
        assert!(report.refused.iter().any(|r| r.contains("alignment restarted")), "{:?}", report.refused);
        let Phase::Aligning(Aligning::Static(a)) = &nav.phase else { panic!("{:?}", nav.phase) };
        assert_eq!(a.time(), 0.0);
        assert!((nav.time - 1.0).abs() < 1e-9, "{}", nav.time);
    }

    /// An external fix's sigma while aligning is its own and the GNSS position bias, added as
    /// variances: a 4 m fix with a 3 m bias is 5 m on every axis.
    #[test]
    fn an_external_fix_while_aligning_carries_its_sigma_and_the_bias() {
        let mut c = config(Mode::Loose);
        c.align = Alignment::InMotion;
        c.sensors.gps_pos_bias_sd = 3.0;
        let mut nav = Navigator::new(c).unwrap();
        let pvt = PvtFix::new(c.init.pos, Vector3::new(5.0, 0.0, 0.0), [4.0, 4.0, 0.2]);
        let aiding = Aiding { pvt: Some(pvt), ..Default::default() };
        let seen = nav.gnss_while_aligning(&aiding, &mut StepReport::default()).expect("a fix");
        assert!((seen.pos_sd - Vector3::new(5.0, 5.0, 5.0)).norm() < 1e-12, "{}", seen.pos_sd);
        assert!((seen.vel_sd - 0.2).abs() < 1e-15);
    }

    /// A raw fix's sigmas while aligning, from the least-squares fix's covariances: per axis,
    /// its white-noise part and its pseudorange-bias part added as the independent errors they
    /// are (1 m of noise, 2 m of bias); the velocity's per-axis sigma the RMS of its three axes.
    #[test]
    fn a_raw_fix_while_aligning_carries_noise_and_bias_sigmas() {
        let mut c = scene::config(Mode::Loose);
        c.align = Alignment::InMotion;
        (c.sensors.pr_sd, c.sensors.pr_bias_sd) = (1.0, 2.0);
        let mut nav = Navigator::new(c).unwrap();
        let epoch = scene::epoch(0.0, 8);
        let aiding = Aiding { raw: Some(epoch), ..Default::default() };
        let seen = nav.gnss_while_aligning(&aiding, &mut StepReport::default()).expect("a fix");
        let f = solve(&epoch, Vector3::zeros(), c.elevation_mask, &nav.range_model()).unwrap();
        for i in 0..3 {
            let (white, bias) = (f.pos_cov_ned[(i, i)], f.bias_cov_ned[(i, i)]);
            assert!(bias > 0.5 * white, "axis {i}: the bias part counts ({bias} vs {white} m^2)");
            assert!((seen.pos_sd[i].powi(2) - (white + bias)).abs() < 1e-9 * (white + bias), "axis {i}");
        }
        let v = f.vel_cov_ned;
        let rms = ((v[(0, 0)] + v[(1, 1)] + v[(2, 2)]) / 3.0).sqrt();
        assert!((seen.vel_sd - rms).abs() < 1e-12 * rms, "{} vs {rms}", seen.vel_sd);
    }
}
