//! The navigator's two phases: aligning (accumulating a static window) and navigating. The
//! step dispatches on the phase; the alignment hands over the attitude and its covariance.

use super::alignment::{alignment_sd, Aligner};
use super::engine::{Navigator, StepReport};
use crate::attitude::{dcm_from_euler, Quat};
use crate::ins::{ImuIncrement, Strapdown};
use nalgebra::Rotation3;

/// Where the navigator is in its life.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Phase {
    /// Static coarse alignment: the window so far.
    Aligning(Aligner),
    /// Aligned (or started from the given attitude): mechanizing and fusing.
    Navigating,
}

impl Navigator {
    /// One step of the alignment phase over the checked sample `inc`.
    pub(super) fn align_step(&mut self, inc: &ImuIncrement, dt: f64, report: &mut StepReport) {
        let Phase::Aligning(aligner) = &mut self.phase else { return };
        if report.refused.is_empty() {
            aligner.add(inc);
        }
        self.time += dt;
        if aligner.time() >= self.config.align_time - 1e-9 {
            self.finish_alignment(report);
        }
    }

    fn finish_alignment(&mut self, report: &mut StepReport) {
        let Phase::Aligning(aligner) = self.phase else { return };
        let lat = self.ins.state.pos.lat;
        match aligner.solve(lat) {
            Ok(e) => {
                let c_bn = dcm_from_euler(&e);
                self.ins.state.q_nb = Quat::from_rotation_matrix(&Rotation3::from_matrix_unchecked(c_bn));
                self.ins = Strapdown::new(self.ins.state, self.config.gravity);
                let s = &self.config.sensors;
                let (tilt, yaw) = alignment_sd(
                    lat,
                    aligner.time(),
                    (s.accel_bias_sd, s.accel_noise),
                    (s.gyro_bias_sd, s.gyro_noise),
                );
                self.bank.set_attitude_sd(tilt, yaw);
                self.phase = Phase::Navigating;
                report.events.push(format!(
                    "aligned: roll {:.4} pitch {:.4} yaw {:.3} deg (1-sigma tilt {:.4}, yaw {:.3} deg)",
                    e.roll.to_degrees(),
                    e.pitch.to_degrees(),
                    e.yaw.to_degrees(),
                    tilt.to_degrees(),
                    yaw.to_degrees()
                ));
            }
            Err(m) => {
                report.refused.push(format!("{}; alignment restarted", m.0));
                self.phase = Phase::Aligning(Aligner::default());
            }
        }
    }
}
