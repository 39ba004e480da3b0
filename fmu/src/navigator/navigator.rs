//! The navigator proper: owns the strapdown and the filter, runs the mode's aiding, feeds the
//! estimated errors back (closed loop) or into the output only (open loop), and keeps the
//! status and counters.

use super::aiding::{Aiding, PvtFix};
use super::alignment::{alignment_sd, Aligner};
use super::bank::{Bank, Filter, Tally};
use super::config::{check_range, ConfigError, Mode, NavConfig};
use super::gate_watch::GateWatch;
use super::solution::{GnssOutput, Solution, Status};
use crate::attitude::{dcm_from_euler, Quat};
use crate::earth::{earth_rate_ned, geodetic_to_ecef, gravity_ned, ned_to_ecef_matrix};
use crate::filter::layout::{
    CLOCK_BIAS, CLOCK_DRIFT, GPS_BIAS, LOOSE_N, POS, PR_BIAS, PR_CHANNELS, TIGHT_N, VEL,
};
use crate::filter::nav_error::correct;
use crate::gnss::{check_epoch, line_of_sight, solve, Fix, RangeErrorModel, RawEpoch, MAX_CHANNELS};
use crate::ins::{ImuIncrement, NavState, StepKinematics, Strapdown};
use crate::measure::{
    antenna_offset, antenna_velocity, GnssPosition, GnssVelocity, Measurement, NavContext, ObsList,
    Pseudorange, PseudorangeRate, ZeroRate, ZeroVelocity,
};
use nalgebra::{Matrix3, Rotation3, Vector3};

/// Largest angular rate accepted from the IMU (rad/s); beyond it a sample is refused.
pub const MAX_ANGULAR_RATE: f64 = 100.0;
/// Largest specific force accepted from the IMU (m/s^2), about 200 g.
pub const MAX_SPECIFIC_FORCE: f64 = 2000.0;
/// Aiding older than this makes the status "coasting" (s).
pub const COAST_AFTER: f64 = 2.0;
/// ZUPT residual velocity 1-sigma (m/s) and the interval between ZUPT updates (s).
pub const ZUPT_SD: f64 = 0.005;
const ZUPT_INTERVAL: f64 = 0.1;

/// Logged when the gate watch widens the covariance.
const RECOVERY_EVENT: &str =
    "every GNSS measurement refused by the gate for several epochs: covariance widened, epoch fused";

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
    config: NavConfig,
    ins: Strapdown,
    bank: Bank,
    /// Sensor bias estimates applied to the raw increments (closed loop).
    accel_bias: Vector3<f64>,
    gyro_bias: Vector3<f64>,
    aligner: Option<Aligner>,
    last_good: Option<ImuIncrement>,
    omega_ib_b: Vector3<f64>,
    time: f64,
    last_aided: Option<f64>,
    last_zupt: Option<f64>,
    /// Sum of the corrected angular increments and their time since the last ZUPT.
    rest_rate: (Vector3<f64>, f64),
    fault: bool,
    imu_refused: i32,
    meas_accepted: i32,
    meas_rejected: i32,
    sats_used: i32,
    gnss: GnssOutput,
    channel_prn: [i32; MAX_CHANNELS],
    clock_ready: bool,
    bias_source: Option<Source>,
    gate_streak: GateWatch,
}

/// Where loosely coupled fixes come from (the position-bias model differs).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
enum Source {
    /// The FMU's own least-squares fix from the raw channels.
    Raw,
    /// The external receiver's PVT (`gps_*`).
    External,
}

impl Navigator {
    /// A navigator for `config`, or the first parameter that cannot be used.
    pub fn new(config: NavConfig) -> Result<Self, ConfigError> {
        validate(&config)?;
        let init = config.init;
        let c_bn = dcm_from_euler(&init.euler);
        let q_nb = Quat::from_rotation_matrix(&Rotation3::from_matrix_unchecked(c_bn));
        let v_ned = if config.align { Vector3::zeros() } else { init.v_ned };
        let state = NavState { pos: init.pos, v_ned, q_nb };
        Ok(Navigator {
            config,
            ins: Strapdown::new(state, config.gravity),
            bank: Bank::new(&config),
            accel_bias: Vector3::zeros(),
            gyro_bias: Vector3::zeros(),
            aligner: config.align.then(Aligner::default),
            last_good: None,
            omega_ib_b: Vector3::zeros(),
            time: 0.0,
            last_aided: None,
            last_zupt: None,
            rest_rate: (Vector3::zeros(), 0.0),
            fault: false,
            imu_refused: 0,
            meas_accepted: 0,
            meas_rejected: 0,
            sats_used: 0,
            gnss: GnssOutput::default(),
            channel_prn: [0; MAX_CHANNELS],
            clock_ready: false,
            bias_source: None,
            gate_streak: GateWatch::default(),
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

    fn closed_loop(&self) -> bool {
        matches!(self.config.mode, Mode::Loose | Mode::Tight)
    }

    fn context(&self) -> NavContext {
        NavContext { state: self.ins.state, lever_arm: self.config.lever_arm, omega_ib_b: self.omega_ib_b }
    }

    /// Fuse the aiding valid now, then propagate over `imu` (increments over `[t, t + dt]`).
    /// A non-finite or impossible IMU sample is refused: the last good sample, rescaled to this
    /// interval, is used instead so the state stays plausible, and the status shows a fault.
    pub fn step(&mut self, imu: &ImuIncrement, aiding: &Aiding) -> StepReport {
        let mut report = StepReport::default();
        let inc = self.checked_imu(imu, &mut report);

        if let Some(aligner) = self.aligner.as_mut() {
            if report.refused.is_empty() {
                aligner.add(&inc);
            }
            self.time += imu.dt;
            if aligner.time() >= self.config.align_time - 1e-9 {
                self.finish_alignment(&mut report);
            }
            self.fault = !report.refused.is_empty();
            return report;
        }

        if let Some(raw) = &aiding.raw {
            self.gnss_epoch(raw, &mut report);
        }
        if let Some(pvt) = &aiding.pvt {
            self.external_pvt(pvt, &mut report);
        }
        if aiding.zupt && self.config.mode != Mode::FreeInertial {
            self.zupt();
        } else {
            self.rest_rate = Default::default();
        }
        if self.closed_loop() {
            self.feed_back();
        }

        let corrected = ImuIncrement {
            dtheta: inc.dtheta - self.gyro_bias * inc.dt,
            dvel: inc.dvel - self.accel_bias * inc.dt,
            dt: inc.dt,
        };
        let before = self.ins.state;
        let k: StepKinematics = self.ins.step(&corrected);
        self.omega_ib_b = k.omega_ib_b;
        self.rest_rate.0 += corrected.dtheta;
        self.rest_rate.1 += corrected.dt;
        self.bank.predict(&before, &k);
        self.time += inc.dt;
        let healthy = self.bank.healthy();
        if !healthy {
            report.refused.push("filter diverged (non-finite or absurd covariance)".into());
        }
        self.fault = !report.refused.is_empty();
        report
    }

    fn checked_imu(&mut self, imu: &ImuIncrement, report: &mut StepReport) -> ImuIncrement {
        match check_imu(imu) {
            Ok(()) => {
                self.last_good = Some(*imu);
                *imu
            }
            Err(why) => {
                report.refused.push(why);
                self.imu_refused = self.imu_refused.saturating_add(1);
                match self.last_good {
                    Some(g) => ImuIncrement {
                        dtheta: g.dtheta * (imu.dt / g.dt),
                        dvel: g.dvel * (imu.dt / g.dt),
                        dt: imu.dt,
                    },
                    None => self.at_rest_increment(imu.dt),
                }
            }
        }
    }

    fn finish_alignment(&mut self, report: &mut StepReport) {
        let Some(aligner) = self.aligner else { return };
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
                self.aligner = None;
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
                self.aligner = Some(Aligner::default());
            }
        }
    }

    /// Increments of an IMU at rest with the current attitude: the fallback when the very first
    /// sample is unusable.
    fn at_rest_increment(&self, dt: f64) -> ImuIncrement {
        let s = &self.ins.state;
        let c_nb = s.q_nb.inverse();
        let g = gravity_ned(self.ins.gravity_model(), &s.pos);
        ImuIncrement { dtheta: c_nb * earth_rate_ned(s.pos.lat) * dt, dvel: -(c_nb * g) * dt, dt }
    }

    fn tally(&mut self, t: Tally) {
        self.meas_accepted = self.meas_accepted.saturating_add(t.accepted);
        self.meas_rejected = self.meas_rejected.saturating_add(t.rejected);
        if t.accepted > 0 {
            self.last_aided = Some(self.time);
        }
    }

    /// INS antenna ECEF position, the starting point of the least-squares fix.
    fn antenna_ecef(&self) -> Vector3<f64> {
        let s = &self.ins.state;
        geodetic_to_ecef(&s.pos) + ned_to_ecef_matrix(s.pos.lat, s.pos.lon) * (s.q_nb * self.config.lever_arm)
    }

    fn gnss_epoch(&mut self, raw: &RawEpoch, report: &mut StepReport) {
        let (clean, why) = check_epoch(raw);
        let tight = self.config.mode == Mode::Tight;
        for w in why {
            report.refused.push(w);
            if tight {
                self.meas_rejected = self.meas_rejected.saturating_add(2);
            }
        }
        let start = if self.ins.state.pos.alt.abs() < 1.0e6 { self.antenna_ecef() } else { Vector3::zeros() };
        let fix = solve(&clean, start, self.config.elevation_mask, &self.range_model());
        self.gnss.record(fix.as_ref().ok());
        match self.config.mode {
            Mode::FreeInertial => {}
            Mode::Uncoupled | Mode::Loose => {
                if let Ok(f) = fix {
                    // The correlated pseudorange errors reach the fix as a slowly varying position
                    // bias: its per-axis size comes from the geometry, its time constant from the
                    // pseudorange bias model.
                    let sd = f.bias_cov_ned.diagonal().map(|v| v.max(0.0).sqrt());
                    self.set_position_bias_model(&sd, self.config.sensors.pr_bias_tau, Source::Raw);
                    if self.loose_update(&f.pos, &f.v_ned, &f.pos_cov_ned, &f.vel_cov_ned) {
                        report.events.push(RECOVERY_EVENT.into());
                    }
                }
            }
            Mode::Tight => {
                if self.tight_update(&clean, fix.ok()) {
                    report.events.push(RECOVERY_EVENT.into());
                }
            }
        }
    }

    fn external_pvt(&mut self, pvt: &PvtFix, report: &mut StepReport) {
        if let Some(why) = pvt.problem() {
            report.refused.push(why);
            if matches!(self.config.mode, Mode::Uncoupled | Mode::Loose) {
                self.meas_rejected = self.meas_rejected.saturating_add(6);
            }
            return;
        }
        if matches!(self.config.mode, Mode::Uncoupled | Mode::Loose) {
            let s = self.config.sensors;
            let pc = Matrix3::from_diagonal(&Vector3::new(
                s.gps_pos_sd.powi(2),
                s.gps_pos_sd.powi(2),
                s.gps_alt_sd.powi(2),
            ));
            let vc = Matrix3::identity() * s.gps_vel_sd.powi(2);
            // The bias is as much larger vertically as the white error is.
            let ratio = s.gps_alt_sd / s.gps_pos_sd;
            let sd = Vector3::new(s.gps_pos_bias_sd, s.gps_pos_bias_sd, s.gps_pos_bias_sd * ratio);
            self.set_position_bias_model(&sd, s.gps_pos_bias_tau, Source::External);
            if self.loose_update(&pvt.pos, &pvt.v_ned, &pc, &vc) {
                report.events.push(RECOVERY_EVENT.into());
            }
        }
    }

    /// The pseudorange error model of the parameters.
    fn range_model(&self) -> RangeErrorModel {
        let s = &self.config.sensors;
        RangeErrorModel { white: s.pr_sd, correlated: s.pr_bias_sd, rate: s.prr_sd }
    }

    /// Set the GNSS position-bias states' model; restart them when the source changes.
    fn set_position_bias_model(&mut self, sd: &Vector3<f64>, tau: f64, source: Source) {
        let reset = self.bias_source != Some(source);
        self.bias_source = Some(source);
        if let Bank::Loose(f) = &mut self.bank {
            for i in 0..3 {
                f.set_gauss_markov(GPS_BIAS + i, sd[i], tau, reset);
            }
        }
    }

    /// Open-loop context: the measurement models see the INS as corrected by the current
    /// estimate, which is what the filter's residual H x refers to in closed loop too.
    fn loose_update(
        &mut self,
        pos: &crate::earth::Geodetic,
        v: &Vector3<f64>,
        pc: &Matrix3<f64>,
        vc: &Matrix3<f64>,
    ) -> bool {
        let ctx = self.context();
        let gate = self.config.gate_sigma;
        let Bank::Loose(f) = &mut self.bank else { return false };
        let p = GnssPosition { pos: *pos, cov_ned: *pc, bias_states: Some(GPS_BIAS) };
        let vm = GnssVelocity { v_ned: *v, cov_ned: *vc };
        // The gate watch looks at the position: it is what an overconfident filter refuses.
        let fuse = |f: &mut Filter<LOOSE_N>, gate: f64| {
            let tp = f.fuse(&p, &ctx, gate);
            let tv = f.fuse(&vm, &ctx, gate);
            (Tally { accepted: tp.accepted + tv.accepted, rejected: tp.rejected + tv.rejected }, tp)
        };
        let (mut t, tp) = fuse(f, gate);
        let recovered = self.gate_streak.observe(&tp);
        if recovered {
            // The filter, not the receiver, is wrong: widen position and velocity by what the
            // fixes say and take this one without the gate.
            let dp = antenna_offset(&ctx, pos);
            let dv = antenna_velocity(&ctx).1 - v;
            for i in 0..3 {
                f.inflate(POS + i, dp[i] * dp[i] + pc[(i, i)]);
                f.inflate(VEL + i, dv[i] * dv[i] + vc[(i, i)]);
            }
            let (again, _) = fuse(f, 0.0);
            t.accepted += again.accepted;
        }
        self.tally(t);
        recovered
    }

    fn tight_update(&mut self, epoch: &RawEpoch, fix: Option<Fix>) -> bool {
        let ctx = self.context();
        let gate = self.config.gate_sigma;
        let s = self.config.sensors;
        let mask = self.config.elevation_mask;
        let r_ant = self.antenna_ecef();
        let pos = self.ins.state.pos;
        let down = ned_to_ecef_matrix(pos.lat, pos.lon).column(2).into_owned();
        let first_clock = !self.clock_ready;
        let model = self.range_model();
        let Bank::Tight(f) = &mut self.bank else { return false };
        // Channel bookkeeping: a new PRN in a channel starts a fresh bias state; every bias
        // state follows the slant-path growth of the correlated error with its elevation.
        let mut elevations = [f64::NAN; MAX_CHANNELS];
        const _: () = assert!(PR_CHANNELS == MAX_CHANNELS);
        for (k, el_k) in elevations.iter_mut().enumerate() {
            let Some(sat) = epoch.channels[k] else {
                self.channel_prn[k] = 0;
                continue;
            };
            let e = line_of_sight(&sat, &r_ant, &Vector3::zeros()).e;
            let el = (-e.dot(&down)).clamp(-1.0, 1.0).asin();
            *el_k = el;
            f.set_gauss_markov(
                PR_BIAS + k,
                model.correlated_at(el),
                s.pr_bias_tau,
                sat.prn != self.channel_prn[k],
            );
            self.channel_prn[k] = sat.prn;
        }
        if first_clock {
            if !init_clock(f, epoch, fix.as_ref(), &r_ant, &s) {
                return false;
            }
            self.clock_ready = true;
        }
        let (mut total, ranges, mut used) = fuse_channels(f, epoch, &ctx, gate, &s, &elevations, mask);
        let recovered = self.gate_streak.observe(&ranges);
        if recovered {
            // Widen position, velocity and clock by the spread and the common part of the
            // innovations (a receiver clock jump moves every pseudorange alike).
            let (common, spread) = innovation_stats(f, epoch, &ctx, &s, false);
            let (common_rate, spread_rate) = innovation_stats(f, epoch, &ctx, &s, true);
            f.inflate(CLOCK_BIAS, common * common + spread * spread);
            f.inflate(CLOCK_DRIFT, common_rate * common_rate + spread_rate * spread_rate);
            for i in 0..3 {
                f.inflate(POS + i, spread * spread);
                f.inflate(VEL + i, spread_rate * spread_rate);
            }
            let (again, _, n) = fuse_channels(f, epoch, &ctx, 0.0, &s, &elevations, mask);
            total.accepted += again.accepted;
            used = n;
        }
        self.sats_used = used;
        self.tally(total);
        recovered
    }

    fn zupt(&mut self) {
        if self.last_zupt.is_some_and(|t| self.time - t < ZUPT_INTERVAL - 1e-9) {
            return;
        }
        self.last_zupt = Some(self.time);
        // Zero-rate update on the mean rate since the last one: its noise is the angle random walk
        // over that time.
        let (sum, span) = std::mem::take(&mut self.rest_rate);
        let mut ctx = self.context();
        let gate = self.config.gate_sigma;
        if span <= 0.0 {
            return;
        }
        ctx.omega_ib_b = sum / span;
        let rate_sd = (self.config.sensors.gyro_noise / span.sqrt()).max(1e-7);
        let t = match &mut self.bank {
            Bank::Loose(f) => fuse_zupt(f, &ctx, gate, rate_sd),
            Bank::Tight(f) => fuse_zupt(f, &ctx, gate, rate_sd),
        };
        self.tally(t);
    }

    /// Closed loop: move the estimated INS and sensor errors into the strapdown and the bias
    /// corrections, and zero them in the filter.
    fn feed_back(&mut self) {
        let Some((nav, ba, bg)) = self.bank.take_ins_error() else { return };
        self.ins.state = correct(&self.ins.state, &nav);
        self.accel_bias -= ba;
        self.gyro_bias -= bg;
    }

    /// The current solution: the INS corrected by the filter's estimate (zero in closed loop).
    pub fn solution(&self) -> Solution {
        let (nav, ba, bg) = self.bank.ins_error();
        let s = correct(&self.ins.state, &nav);
        let e = s.euler();
        let (pos_sd, vel_sd, att_cov) = self.bank.sd();
        let status = if self.fault {
            Status::Fault
        } else if self.aligner.is_some() {
            Status::Initializing
        } else if self.last_aided.is_some_and(|t| self.time - t <= COAST_AFTER) {
            Status::Aided
        } else {
            Status::Coasting
        };
        let clock = match &self.bank {
            Bank::Tight(f) if self.clock_ready => {
                let x = f.state_now();
                [x[CLOCK_BIAS], x[CLOCK_DRIFT]]
            }
            _ => [0.0, 0.0],
        };
        Solution {
            lat: s.pos.lat,
            lon: s.pos.lon,
            alt: s.pos.alt,
            v_ned: s.v_ned,
            rpy: Vector3::new(e.roll, e.pitch, e.yaw),
            pos_sd,
            vel_sd,
            att_sd: euler_sd(&s, &att_cov),
            gyro_bias: self.gyro_bias - bg,
            accel_bias: self.accel_bias - ba,
            clock,
            status,
            sats_used: self.sats_used,
            meas_accepted: self.meas_accepted,
            meas_rejected: self.meas_rejected,
            imu_refused: self.imu_refused,
            gnss: self.gnss,
        }
    }
}

/// Pseudorange and pseudorange-rate updates of every channel whose elevation (rad, by channel)
/// is above the mask; the tally of all, that of the pseudoranges alone, and the number of
/// satellites with an accepted measurement.
fn fuse_channels(
    f: &mut Filter<TIGHT_N>,
    epoch: &RawEpoch,
    ctx: &NavContext,
    gate: f64,
    s: &super::config::SensorModel,
    elevations: &[f64; MAX_CHANNELS],
    mask: f64,
) -> (Tally, Tally, i32) {
    let mut total = Tally::default();
    let mut ranges = Tally::default();
    let mut used = 0;
    for (k, ch) in epoch.channels.iter().enumerate() {
        let Some(sat) = ch else { continue };
        if elevations[k].is_nan() || elevations[k] < mask {
            continue;
        }
        let a = f.fuse(&Pseudorange { sat: *sat, channel: k, sd: s.pr_sd }, ctx, gate);
        let b = f.fuse(&PseudorangeRate { sat: *sat, sd: s.prr_sd }, ctx, gate);
        if a.accepted + b.accepted > 0 {
            used += 1;
        }
        total.accepted += a.accepted + b.accepted;
        total.rejected += a.rejected + b.rejected;
        ranges.accepted += a.accepted;
        ranges.rejected += a.rejected;
    }
    (total, ranges, used)
}

/// Median and largest deviation from it of the pseudorange (or, with `rate`, the
/// pseudorange-rate) innovations of an epoch.
fn innovation_stats(
    f: &Filter<TIGHT_N>,
    epoch: &RawEpoch,
    ctx: &NavContext,
    s: &super::config::SensorModel,
    rate: bool,
) -> (f64, f64) {
    let mut nu = [0.0; MAX_CHANNELS];
    let mut n = 0;
    for (k, sat) in epoch.channels.iter().enumerate() {
        let Some(sat) = sat else { continue };
        let mut obs = ObsList::<TIGHT_N>::new();
        if rate {
            PseudorangeRate { sat: *sat, sd: s.prr_sd }.observe(ctx, &mut obs);
        } else {
            Pseudorange { sat: *sat, channel: k, sd: s.pr_sd }.observe(ctx, &mut obs);
        }
        let first = obs.iter().next().map(|o| o.z - o.h.dot(&f.ekf().x));
        if let Some(v) = first {
            nu[n] = v;
            n += 1;
        }
    }
    if n == 0 {
        return (0.0, 0.0);
    }
    let v = &mut nu[..n];
    v.sort_by(f64::total_cmp);
    let median = v[n / 2];
    let spread = v.iter().map(|x| (x - median).abs()).fold(0.0, f64::max);
    (median, spread)
}

fn fuse_zupt<const N: usize>(
    f: &mut Filter<N>,
    ctx: &NavContext,
    gate: f64,
    rate_sd: f64,
) -> super::bank::Tally {
    let mut t = f.fuse(&ZeroVelocity { sd: ZUPT_SD }, ctx, gate);
    let r = f.fuse(&ZeroRate { sd: rate_sd }, ctx, gate);
    t.accepted += r.accepted;
    t.rejected += r.rejected;
    t
}

/// Initialize the clock states from the least-squares fix, or with fewer than four satellites
/// from the mean pseudorange residual against the INS. False when nothing is usable.
fn init_clock(
    f: &mut Filter<TIGHT_N>,
    epoch: &RawEpoch,
    fix: Option<&Fix>,
    r_ant: &Vector3<f64>,
    s: &super::config::SensorModel,
) -> bool {
    let (bias, drift, var_b, var_d) = match fix {
        Some(fx) => (
            fx.clock[0],
            fx.clock[1],
            fx.clock_var[0] + s.pr_bias_sd.powi(2),
            fx.clock_var[1] + s.prr_sd.powi(2),
        ),
        None => {
            let mut n = 0.0;
            let (mut b, mut d) = (0.0, 0.0);
            for sat in epoch.channels.iter().flatten() {
                let los = line_of_sight(sat, r_ant, &Vector3::zeros());
                b += sat.pr - los.range;
                d += sat.prr - los.range_rate;
                n += 1.0;
            }
            if n == 0.0 {
                return false;
            }
            // The INS position and velocity errors enter the residual fully.
            let vb = s.init_pos_sd.powi(2) + s.pr_sd.powi(2) + s.pr_bias_sd.powi(2);
            let vd = s.init_vel_sd.powi(2) + s.prr_sd.powi(2);
            (b / n, d / n, vb * 3.0, vd * 3.0)
        }
    };
    f.reset_state(CLOCK_BIAS, bias, var_b);
    f.reset_state(CLOCK_DRIFT, drift, var_d);
    true
}

/// 1-sigma of roll, pitch, yaw from the covariance of phi: Euler error = -W C^T phi, with W the
/// body-rate-to-Euler-rate matrix.
fn euler_sd(s: &NavState, att_cov: &Matrix3<f64>) -> Vector3<f64> {
    let e = s.euler();
    let (sr, cr) = e.roll.sin_cos();
    let cp = e.pitch.cos().max(1e-6);
    let tp = e.pitch.sin() / cp;
    let w = Matrix3::new(1.0, sr * tp, cr * tp, 0.0, cr, -sr, 0.0, sr / cp, cr / cp);
    let m = w * s.q_nb.inverse().to_rotation_matrix().into_inner();
    let cov = m * att_cov * m.transpose();
    Vector3::new(cov[(0, 0)].max(0.0).sqrt(), cov[(1, 1)].max(0.0).sqrt(), cov[(2, 2)].max(0.0).sqrt())
}

/// Refuse a sample that is non-finite or beyond what any IMU measures.
fn check_imu(imu: &ImuIncrement) -> Result<(), String> {
    if !imu.is_finite() {
        return Err("non-finite IMU sample".into());
    }
    // Squared norms against squared limits: no root or division on the usual path.
    let (w_max, f_max) = (MAX_ANGULAR_RATE * imu.dt, MAX_SPECIFIC_FORCE * imu.dt);
    if imu.dtheta.norm_squared() > w_max * w_max {
        let w = imu.dtheta.norm() / imu.dt;
        return Err(format!("angular rate {w:.3e} rad/s exceeds {MAX_ANGULAR_RATE} rad/s"));
    }
    if imu.dvel.norm_squared() > f_max * f_max {
        let f = imu.dvel.norm() / imu.dt;
        return Err(format!("specific force {f:.3e} m/s^2 exceeds {MAX_SPECIFIC_FORCE} m/s^2"));
    }
    Ok(())
}

/// Check every configuration value against its physical range.
fn validate(c: &NavConfig) -> Result<(), ConfigError> {
    use std::f64::consts::{FRAC_PI_2, PI};
    let i = &c.init;
    check_range("init_lat", i.pos.lat, -FRAC_PI_2, FRAC_PI_2)?;
    check_range("init_lon", i.pos.lon, -PI, PI)?;
    check_range("init_alt", i.pos.alt, -12_000.0, 1.0e6)?;
    for (name, v) in [("init_vn", i.v_ned.x), ("init_ve", i.v_ned.y), ("init_vd", i.v_ned.z)] {
        check_range(name, v, -8000.0, 8000.0)?;
    }
    check_range("init_roll", i.euler.roll, -PI, PI)?;
    check_range("init_pitch", i.euler.pitch, -FRAC_PI_2, FRAC_PI_2)?;
    check_range("init_yaw", i.euler.yaw, -2.0 * PI, 2.0 * PI)?;
    check_range("align_time", c.align_time, 1.0, 3600.0)?;
    let s = &c.sensors;
    for (name, v) in [
        ("init_pos_sd", s.init_pos_sd),
        ("init_vel_sd", s.init_vel_sd),
        ("init_att_sd", s.init_att_sd),
        ("init_yaw_sd", s.init_yaw_sd),
        ("imu_gyro_noise", s.gyro_noise),
        ("imu_accel_noise", s.accel_noise),
        ("imu_gyro_bias_sd", s.gyro_bias_sd),
        ("imu_accel_bias_sd", s.accel_bias_sd),
        ("imu_gyro_bias_tau", s.gyro_bias_tau),
        ("imu_accel_bias_tau", s.accel_bias_tau),
        ("gps_pos_sd", s.gps_pos_sd),
        ("gps_alt_sd", s.gps_alt_sd),
        ("gps_vel_sd", s.gps_vel_sd),
        ("gps_pos_bias_sd", s.gps_pos_bias_sd),
        ("gps_pos_bias_tau", s.gps_pos_bias_tau),
        ("gnss_pr_sd", s.pr_sd),
        ("gnss_prr_sd", s.prr_sd),
        ("gnss_pr_bias_sd", s.pr_bias_sd),
        ("gnss_pr_bias_tau", s.pr_bias_tau),
        ("clock_bias_noise", s.clock_bias_noise),
        ("clock_drift_noise", s.clock_drift_noise),
    ] {
        check_range(name, v, 0.0, 1.0e9)?;
    }
    // Measurement noise of zero would make the filter singular where it is used.
    for (name, v) in [
        ("gps_pos_sd", s.gps_pos_sd),
        ("gps_alt_sd", s.gps_alt_sd),
        ("gps_vel_sd", s.gps_vel_sd),
        ("gnss_pr_sd", s.pr_sd),
        ("gnss_prr_sd", s.prr_sd),
    ] {
        check_range(name, v, 1.0e-6, 1.0e9)?;
    }
    check_range("elevation_mask", c.elevation_mask, -FRAC_PI_2, FRAC_PI_2)?;
    for (name, v) in [("lever_x", c.lever_arm.x), ("lever_y", c.lever_arm.y), ("lever_z", c.lever_arm.z)] {
        check_range(name, v, -100.0, 100.0)?;
    }
    check_range("gate_sigma", c.gate_sigma, 0.0, 1.0e3)?;
    Ok(())
}
