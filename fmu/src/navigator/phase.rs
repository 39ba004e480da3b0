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
