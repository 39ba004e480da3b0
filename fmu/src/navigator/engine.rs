//! The navigator proper: owns the strapdown and the filter bank, and runs one step: the phase
//! (aligning or navigating), the aiding valid now, the closed-loop feedback, the mechanization
//! and the covariance prediction.

use super::aiding::{NhcSchedule, PositionRate, Source, VehicleFrame, ZuptSchedule};
use super::bank::Bank;
use super::channels::Channels;
use super::config::{Alignment, ConfigError, Mode, NavConfig};
use super::filter::Tally;
use super::gate_watch::GateWatch;
use super::inputs::{Aiding, PvtFix, Velocity};
use super::mechanize::{at_rest_increment, mechanize, ImuGuard, Mount, SensorBias};
use super::phase::Phase;
use super::solution::GnssOutput;
use super::standstill::Standstill;
use super::timing::Timing;
use crate::attitude::{dcm_from_euler, Quat};
use crate::filter::nav_error::correct;
use crate::ins::{ImuIncrement, NavState, Strapdown};
use crate::measure::NavContext;
use nalgebra::{Rotation3, Vector3};

/// What happened in one step, for the host's status and logging.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StepReport {
    /// Inputs that were refused, each with the reason; empty when all were used.
    pub refused: Vec<String>,
    /// Events worth logging (alignment done, clock initialized).
    pub events: Vec<String>,
}

/// The navigation filter and its integration modes.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct Navigator {
    pub(super) config: NavConfig,
    /// The IMU's sensor axes relative to the body.
    pub(super) mount: Mount,
    pub(super) ins: Strapdown,
    pub(super) bank: Bank,
    /// Sensor bias estimates applied to the raw increments (closed loop).
    pub(super) bias: SensorBias,
    pub(super) phase: Phase,
    pub(super) imu: ImuGuard,
    pub(super) omega_ib_b: Vector3<f64>,
    pub(super) time: f64,
    pub(super) last_aided: Option<f64>,
    /// When a GNSS batch (loose fix or raw epoch) last fused a scalar.
    pub(super) last_gnss: Option<f64>,
    pub(super) zupt: ZuptSchedule,
    pub(super) nhc: NhcSchedule,
    /// The vehicle frame the land-vehicle constraint is fused in, when learned (`nhc` = 2).
    pub(super) vehicle: VehicleFrame,
    pub(super) standstill: Standstill,
    pub(super) fault: bool,
    pub(super) meas_accepted: i32,
    pub(super) meas_rejected: i32,
    pub(super) sats_used: i32,
    pub(super) gnss: GnssOutput,
    pub(super) channels: Channels,
    pub(super) clock_ready: bool,
    pub(super) bias_source: Option<Source>,
    pub(super) gate_watch: GateWatch,
    /// GNSS measurements against the state at their own time.
    pub(super) timing: Timing,
    /// The state a measurement being fused belongs to, when not the present one.
    pub(super) meas_state: Option<NavState>,
    /// The last position-only fix, for the next one's velocity.
    pub(super) position_rate: PositionRate,
}

impl Navigator {
    /// A navigator for `config`, or the first parameter that cannot be used. Parameter ranges
    /// are the FMI shell's business (declared once, in the variable table); what is checked
    /// here is what no single range expresses.
    pub fn new(config: NavConfig) -> Result<Self, ConfigError> {
        if config.align == Alignment::InMotion && config.mode == Mode::FreeInertial {
            let reason = "2 (in-motion alignment from the GNSS track) needs an aided mode (1-3)".into();
            return Err(ConfigError { name: "align", reason });
        }
        let init = config.init;
        let c_bn = dcm_from_euler(&init.euler);
        let q_nb = Quat::from_rotation_matrix(&Rotation3::from_matrix_unchecked(c_bn));
        let aligning = config.align != Alignment::None;
        let v_ned = if aligning { Vector3::zeros() } else { init.v_ned };
        let state = NavState { pos: init.pos, v_ned, q_nb };
        Ok(Navigator {
            config,
            ins: Strapdown::new(state, config.gravity),
            bank: Bank::new(&config),
            bias: SensorBias::default(),
            phase: Phase::start(config.align, config.align_time),
            mount: Mount::new(&config.imu_mount),
            imu: ImuGuard::default(),
            omega_ib_b: Vector3::zeros(),
            time: 0.0,
            last_aided: None,
            last_gnss: None,
            zupt: ZuptSchedule::default(),
            nhc: NhcSchedule::default(),
            vehicle: VehicleFrame::default(),
            standstill: Standstill::default(),
            fault: false,
            meas_accepted: 0,
            meas_rejected: 0,
            sats_used: 0,
            gnss: GnssOutput::default(),
            channels: Channels::default(),
            clock_ready: false,
            bias_source: None,
            gate_watch: GateWatch::default(),
            timing: Timing::new(config.imu_time_offset, config.gps_vel_latency),
            meas_state: None,
            position_rate: PositionRate::default(),
        })
    }

    /// The configuration in use.
    pub fn config(&self) -> &NavConfig {
        &self.config
    }

    /// Change the innovation gate (the one tunable parameter); 0 disables gating.
    pub fn set_gate_sigma(&mut self, gate_sigma: f64) {
        self.config.gate_sigma = gate_sigma;
    }

    pub(super) fn closed_loop(&self) -> bool {
        matches!(self.config.mode, Mode::Loose | Mode::Tight)
    }

    pub(super) fn context(&self) -> NavContext {
        NavContext { state: self.meas_nav(), lever_arm: self.config.lever_arm, omega_ib_b: self.omega_ib_b }
    }

    /// The navigation state the measurement being fused is compared with (see [`Timing`]).
    pub(super) fn meas_nav(&self) -> NavState {
        self.meas_state.unwrap_or(self.ins.state)
    }

    /// Fuse the aiding valid now, then propagate over `imu` (increments over `[t, t + dt]`).
    /// A non-finite or impossible IMU sample is refused: the last good sample, rescaled to this
    /// interval, is used instead so the state stays plausible, and the status shows a fault.
    pub fn step(&mut self, imu: &ImuIncrement, aiding: &Aiding) -> StepReport {
        // A copy of the aiding (1 kB with the raw epoch) only for a position-only fix.
        let completed;
        let aiding = match self.position_rate_of(aiding) {
            Some(pvt) => {
                completed = Aiding { pvt: Some(pvt), ..*aiding };
                &completed
            }
            None => aiding,
        };
        let mut report = StepReport::default();
        let ins = &self.ins;
        let inc = self.imu.checked(imu, || at_rest_increment(ins, imu.dt), &mut report.refused);
        let inc = self.mount.rotate(&inc);
        if matches!(self.phase, Phase::Aligning(_)) && !self.align_step(&inc, aiding, &mut report) {
            self.fault = !report.refused.is_empty();
            return report;
        }
        let now = self.time;
        self.timing.record(now, &self.ins.state, imu.dt);
        let mut due = self.timing.due(aiding, now, imu.dt);
        let at = self.timing.measured_at(now);
        self.timing.compensate_velocity(&mut due, at.unwrap_or(now), &self.ins.state);
        self.meas_state = at.and_then(|t| self.timing.state_at(t));
        self.aid(&due, &mut report);
        self.meas_state = None;
        if self.closed_loop() {
            self.feed_back();
        }
        self.propagate(&inc);
        if !self.bank.healthy() {
            report.refused.push("filter diverged (non-finite or absurd covariance)".into());
        }
        self.fault = !report.refused.is_empty();
        report
    }

    /// A valid position-only fix of `aiding`, given the velocity since the previous one (see
    /// [`PositionRate`]); `None` for any other aiding, which is used as it is.
    fn position_rate_of(&mut self, aiding: &Aiding) -> Option<PvtFix> {
        let mut pvt = aiding.pvt.filter(|p| p.velocity != Velocity::Measured && p.problem().is_none())?;
        self.position_rate.complete(&mut pvt, self.time, self.config.sensors.gps_pos_sd);
        Some(pvt)
    }

    /// Mechanize the bias-corrected sample and predict the filter over it.
    fn propagate(&mut self, inc: &ImuIncrement) {
        let corrected = self.bias.correct(inc);
        let (before, k) = mechanize(&mut self.ins, &corrected);
        self.omega_ib_b = k.omega_ib_b;
        self.zupt.add(&corrected.dtheta, corrected.dt);
        self.bank.predict(&before, &k);
        self.time += inc.dt;
        // Standstill detection serves only the automatic ZUPT (a fixed parameter).
        if self.config.zupt_auto {
            self.standstill.add(&corrected, self.time);
        }
    }

    /// Add a batch's tally to the counters; an accepted scalar makes the solution aided.
    pub(super) fn tally(&mut self, t: Tally) {
        self.meas_accepted = self.meas_accepted.saturating_add(t.accepted);
        self.meas_rejected = self.meas_rejected.saturating_add(t.rejected);
        if t.accepted > 0 {
            self.last_aided = Some(self.time);
        }
    }

    /// Closed loop: move the estimated INS and sensor errors into the strapdown and the bias
    /// corrections, and zero them in the filter.
    fn feed_back(&mut self) {
        let Some((nav, ba, bg)) = self.bank.take_ins_error() else { return };
        self.ins.state = correct(&self.ins.state, &nav);
        self.timing.correct_history(&nav);
        self.bias.accel -= ba;
        self.bias.gyro -= bg;
    }
}
