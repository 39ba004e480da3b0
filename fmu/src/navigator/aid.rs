//! The aiding of one step, dispatched on the filter bank of the mode: the raw epoch (the
//! GNSS-only fix in every mode; loose or tight coupling), the external PVT, ZUPT/ZARU. Every
//! batch goes through the one gate and gate-watch policy of [`fuse_watched`].

use super::aiding::{
    external_fix, fuse_nhc, fuse_watched, fuse_zupt, init_clock, raw_fix, BiasModel, LooseFix, TightEpoch,
    LEARN_MAX_HEADING_SD, SCALARS_PER_CHANNEL, ZUPT_INTERVAL,
};
use super::bank::Bank;
use super::config::Mode;
use super::engine::{Navigator, StepReport};
use super::filter::Tally;
use super::gate_watch::{ComponentSet, EPOCHS_BEFORE_RECOVERY};
use super::inputs::{Aiding, PvtFix};
use crate::earth::{geodetic_to_ecef, ned_to_ecef_matrix};
use crate::gnss::{check_epoch, solve, Fix, RangeErrorModel, RawEpoch};
use crate::measure::NavContext;
use nalgebra::Vector3;

/// The vehicle frame is learned only within this time (s) of a GNSS aiding: a missed epoch of a
/// 1 Hz receiver, not a coast.
const LEARN_AIDED_WITHIN: f64 = 1.5;

/// Logged when the gate watch widens the covariance of the components `locked`.
fn recovery_event(locked: &ComponentSet) -> String {
    format!(
        "{} refused by the gate for {EPOCHS_BEFORE_RECOVERY} epochs: covariance widened, fused",
        locked.names()
    )
}

impl Navigator {
    /// Fuse the aiding valid at the start of the step.
    pub(super) fn aid(&mut self, aiding: &Aiding, report: &mut StepReport) {
        if let Some(raw) = &aiding.raw {
            self.gnss_epoch(raw, report);
        }
        if let Some(pvt) = &aiding.pvt {
            self.external_pvt(pvt, report);
        }
        if self.config.mode == Mode::FreeInertial {
            self.zupt.moving();
            return;
        }
        let auto = self.config.zupt_auto && self.standstill.at_rest(self.time, self.ins.state.v_ned.norm());
        if aiding.zupt || auto {
            self.zupt_update();
        } else {
            self.zupt.moving();
            if let Some(sd) = self.config.nhc_sd {
                self.nhc_update(sd, report);
            }
        }
    }

    /// [`Navigator::tally`] for a GNSS batch, which also dates the last GNSS aiding.
    fn gnss_tally(&mut self, t: Tally) {
        if t.accepted > 0 {
            self.last_gnss = Some(self.time);
        }
        self.tally(t);
    }

    /// The land-vehicle constraint, at the ZUPT rate while moving; with `nhc` = 2 in the
    /// vehicle frame, learned first.
    fn nhc_update(&mut self, sd: f64, report: &mut StepReport) {
        if !self.nhc.due(self.time) {
            return;
        }
        let ctx = self.context();
        let c_vb = if self.config.nhc_learn_frame {
            self.learn_vehicle_frame(&ctx, report);
            let Some(c_vb) = self.vehicle.c_vb() else {
                return; // not learned yet: not fused
            };
            Some(c_vb)
        } else {
            None
        };
        let gate = self.config.gate_sigma;
        let fused = match &mut self.bank {
            Bank::Loose(f) => fuse_nhc(f, &ctx, gate, sd, c_vb),
            Bank::Tight(f) => fuse_nhc(f, &ctx, gate, sd, c_vb),
        };
        self.tally(fused.all);
    }

    /// Learn the vehicle frame from the velocity while GNSS aids the filter (a GNSS fix fused
    /// within `LEARN_AIDED_WITHIN`) and the heading is known (`LEARN_MAX_HEADING_SD`).
    fn learn_vehicle_frame(&mut self, ctx: &NavContext, report: &mut StepReport) {
        let aided = self.last_gnss.is_some_and(|t| self.time - t <= LEARN_AIDED_WITHIN);
        let heading_sd = self.bank.sd().2[(2, 2)].max(0.0).sqrt();
        if !(aided && heading_sd < LEARN_MAX_HEADING_SD) {
            return;
        }
        let v_b = ctx.state.q_nb.inverse() * ctx.state.v_ned;
        let first = !self.vehicle.is_learned();
        if self.vehicle.learn(&v_b, self.omega_ib_b.z, ZUPT_INTERVAL) {
            let (pitch, yaw) = self.vehicle.angles().unwrap_or_default();
            let (what, then) =
                if first { ("learned", "; land-vehicle constraint on") } else { ("refined", "") };
            report.events.push(format!(
                "vehicle frame {what} over {:.0} m: pitch {:.2} yaw {:.2} deg from the body{then}",
                self.vehicle.learned(),
                pitch.to_degrees(),
                yaw.to_degrees()
            ));
        }
    }

    /// INS antenna ECEF position, the starting point of the least-squares fix.
    pub(super) fn antenna_ecef(&self) -> Vector3<f64> {
        let s = &self.meas_nav();
        geodetic_to_ecef(&s.pos) + ned_to_ecef_matrix(s.pos.lat, s.pos.lon) * (s.q_nb * self.config.lever_arm)
    }

    /// The pseudorange error model of the parameters.
    pub(super) fn range_model(&self) -> RangeErrorModel {
        let s = &self.config.sensors;
        RangeErrorModel { white: s.pr_sd, correlated: s.pr_bias_sd, rate: s.prr_sd }
    }

    fn gnss_epoch(&mut self, raw: &RawEpoch, report: &mut StepReport) {
        let (clean, why) = check_epoch(raw);
        if self.config.mode == Mode::Tight {
            // A refused channel's pseudorange and rate are scalars this mode fuses (in the other
            // modes the measurement is the least-squares fix, which does without the channel).
            self.tally(Tally { accepted: 0, rejected: SCALARS_PER_CHANNEL * why.len() as i32 });
        }
        report.refused.extend(why);
        let start = if self.ins.state.pos.alt.abs() < 1.0e6 { self.antenna_ecef() } else { Vector3::zeros() };
        let fix = solve(&clean, start, self.config.elevation_mask, &self.range_model());
        self.gnss.record(fix.as_ref().ok());
        if let Ok(f) = &fix {
            self.standstill.gnss_speed(self.time, f.v_ned.xy().norm());
        }
        let locked = match self.config.mode {
            Mode::FreeInertial => ComponentSet::default(),
            Mode::Uncoupled | Mode::Loose => match fix {
                Ok(f) => {
                    let (fix, model) = raw_fix(&f, self.config.sensors.pr_bias_tau);
                    self.loose_update(&fix, &model)
                }
                Err(_) => ComponentSet::default(),
            },
            Mode::Tight => self.tight_update(&clean, fix.ok()),
        };
        if !locked.is_empty() {
            report.events.push(recovery_event(&locked));
        }
    }

    fn external_pvt(&mut self, pvt: &PvtFix, report: &mut StepReport) {
        let loose = matches!(self.config.mode, Mode::Uncoupled | Mode::Loose);
        if let Some(why) = pvt.problem() {
            report.refused.push(why);
            if loose {
                self.tally(Tally { accepted: 0, rejected: pvt.scalars() });
            }
            return;
        }
        if let Some(v) = pvt.any_velocity() {
            self.standstill.gnss_speed(self.time, v.xy().norm());
        }
        if loose {
            let (fix, model) = external_fix(pvt, &self.config.sensors);
            let locked = self.loose_update(&fix, &model);
            if !locked.is_empty() {
                report.events.push(recovery_event(&locked));
            }
        }
    }

    /// Fuse a loose-coupling fix with its bias model; the components the gate watch widened.
    fn loose_update(&mut self, fix: &LooseFix, model: &BiasModel) -> ComponentSet {
        let ctx = self.context();
        let gate = self.config.gate_sigma;
        let (fused, locked) = match &mut self.bank {
            Bank::Loose(f) => {
                model.apply(f, &mut self.bias_source);
                fuse_watched(fix, f, &ctx, gate, &mut self.gate_watch)
            }
            Bank::Tight(_) => unreachable!("loose coupling runs on the loose bank (Bank::new)"),
        };
        self.gnss_tally(fused.all);
        locked
    }

    /// Fuse the raw channels of `epoch`; the components the gate watch widened.
    fn tight_update(&mut self, epoch: &RawEpoch, fix: Option<Fix>) -> ComponentSet {
        let ctx = self.context();
        let gate = self.config.gate_sigma;
        let s = self.config.sensors;
        let r_ant = self.antenna_ecef();
        let pos = self.ins.state.pos;
        let down = ned_to_ecef_matrix(pos.lat, pos.lon).column(2).into_owned();
        let model = self.range_model();
        let Bank::Tight(f) = &mut self.bank else {
            unreachable!("tight coupling runs on the tight bank (Bank::new)")
        };
        let elevations = self.channels.update(f, epoch, &r_ant, &down, &model, s.pr_bias_tau);
        if !self.clock_ready {
            if !init_clock(f, epoch, fix.as_ref(), &r_ant, &s) {
                return ComponentSet::default();
            }
            self.clock_ready = true;
        }
        let batch = TightEpoch {
            epoch,
            elevations: &elevations,
            mask: self.config.elevation_mask,
            pr_sd: s.pr_sd,
            prr_sd: s.prr_sd,
        };
        let (fused, locked) = fuse_watched(&batch, f, &ctx, gate, &mut self.gate_watch);
        self.sats_used = fused.used.count_ones() as i32;
        self.gnss_tally(fused.all);
        locked
    }

    fn zupt_update(&mut self) {
        let Some((rate, span)) = self.zupt.due(self.time) else { return };
        let mut ctx = self.context();
        ctx.omega_ib_b = rate;
        let (gate, noise) = (self.config.gate_sigma, self.config.sensors.gyro_noise);
        let fused = match &mut self.bank {
            Bank::Loose(f) => fuse_zupt(f, &ctx, gate, noise, span),
            Bank::Tight(f) => fuse_zupt(f, &ctx, gate, noise, span),
        };
        self.tally(fused.all);
    }
}
