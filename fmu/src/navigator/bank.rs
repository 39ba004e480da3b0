//! The filter of the chosen mode with its state layout: 18 states for the loosely coupled and
//! uncoupled modes (and the covariance-only free-inertial mode), 29 for tight coupling.

use super::config::{NavConfig, SensorModel};
use crate::filter::layout::{
    ATT, BA, BG, CLOCK_BIAS, CLOCK_DRIFT, CORE, GPS_BIAS, LOOSE_N, POS, PR_BIAS, PR_CHANNELS, TIGHT_N, VEL,
};
use crate::filter::{gauss_markov, ins_process_noise, propagate_state};
use crate::filter::{Ekf, ErrorDynamics, Interval, Linearization, NoiseModel, UpdateOutcome};
use crate::ins::{NavState, StepKinematics};
use crate::measure::{Measurement, NavContext, ObsList};
use nalgebra::{Matrix3, SVector};

/// Position/velocity/attitude error (9), accelerometer and gyro bias errors.
pub type InsError = (SVector<f64, 9>, nalgebra::Vector3<f64>, nalgebra::Vector3<f64>);

/// Longest covariance interval (s) of the aided modes: the covariance is propagated at
/// least this often, and always before a measurement.
pub const COVARIANCE_INTERVAL: f64 = 0.1;
/// Longest covariance interval (s) of the free-inertial mode, where no measurement uses the
/// covariance and the output sigmas grow on the Schuler time scale.
pub const FREE_INERTIAL_COVARIANCE_INTERVAL: f64 = 1.0;

/// An N-state filter with its dynamics template, noise and the pending covariance interval.
///
/// The state estimate and covariance refer to the start of the pending interval; every
/// operation that reads or changes them goes through a method that first propagates them
/// to now ([`Filter::flush`]), except [`Filter::state_now`], which extrapolates without changing
/// anything (for the outputs).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Filter<const N: usize> {
    ekf: Ekf<N>,
    dynamics: ErrorDynamics<N>,
    q: SVector<f64, N>,
    ba_rate: f64,
    bg_rate: f64,
    interval: Interval,
    max_interval: f64,
}

/// Tallies of one batch of scalar updates.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Tally {
    /// Scalars fused.
    pub accepted: i32,
    /// Scalars refused by the gate or as invalid.
    pub rejected: i32,
}

impl<const N: usize> Filter<N> {
    fn new(
        s: &SensorModel,
        p0: SVector<f64, N>,
        diag: SVector<f64, N>,
        coupling: Option<(usize, usize, f64)>,
        mut q: SVector<f64, N>,
        max_interval: f64,
    ) -> Self {
        let noise = NoiseModel {
            accel_psd: s.accel_noise * s.accel_noise,
            gyro_psd: s.gyro_noise * s.gyro_noise,
            accel_bias: (s.accel_bias_sd, s.accel_bias_tau),
            gyro_bias: (s.gyro_bias_sd, s.gyro_bias_tau),
        };
        ins_process_noise(&noise, &mut q);
        Filter {
            ekf: Ekf::new(&p0),
            dynamics: ErrorDynamics::new(diag, coupling),
            q,
            ba_rate: gauss_markov(s.accel_bias_sd, s.accel_bias_tau).0,
            bg_rate: gauss_markov(s.gyro_bias_sd, s.gyro_bias_tau).0,
            interval: Interval::default(),
            max_interval,
        }
    }

    /// The Kalman filter, as of the last propagation.
    pub fn ekf(&self) -> &Ekf<N> {
        &self.ekf
    }

    /// Propagate the state and covariance over the pending interval, with F at the interval's
    /// mean linearization point.
    pub fn flush(&mut self) {
        let Some(mean) = self.interval.mean() else { return };
        self.dynamics.set_ins(&mean, self.ba_rate, self.bg_rate);
        self.ekf.propagate(&self.dynamics, &self.q, self.interval.duration());
        self.interval.clear();
    }

    /// The error-state estimate propagated to now, leaving the filter as it is. In closed loop
    /// the INS block is zero between updates and only the tail moves, which needs no F.
    pub fn state_now(&self) -> SVector<f64, N> {
        let x = &self.ekf.x;
        let Some(mean) = self.interval.mean() else { return *x };
        let mut f = self.dynamics;
        if x.fixed_rows::<CORE>(0).iter().any(|v| *v != 0.0) {
            f.set_ins(&mean, self.ba_rate, self.bg_rate);
        } else {
            f.core = nalgebra::SMatrix::zeros();
        }
        propagate_state(&f, x, self.interval.duration())
    }

    /// Reset state `i` to `value` with variance `var` (see [`Ekf::reset_state`]).
    pub fn reset_state(&mut self, i: usize, value: f64, var: f64) {
        self.flush();
        self.ekf.reset_state(i, value, var);
    }

    /// Add `var` to the variance of state `i` (see [`Ekf::inflate`]).
    pub fn inflate(&mut self, i: usize, var: f64) {
        self.flush();
        self.ekf.inflate(i, var);
    }

    /// Make state `i` a first-order Gauss-Markov process with 1-sigma `sd` and correlation
    /// time `tau` (0 = random constant); with `reset`, restart it at zero with variance sd^2.
    pub fn set_gauss_markov(&mut self, i: usize, sd: f64, tau: f64, reset: bool) {
        let (rate, q) = gauss_markov(sd, tau);
        // The pending interval ran under the old model.
        self.flush();
        self.dynamics.diag[i] = rate;
        self.q[i] = q;
        if reset {
            self.ekf.reset_state(i, 0.0, sd * sd);
        }
    }

    /// Predict over one IMU step linearized at `state` with the step's kinematics: the step
    /// joins the pending interval, which is propagated once it is long enough.
    pub fn predict(&mut self, state: &NavState, k: &StepKinematics) {
        self.interval.add(&Linearization::at(state, k), k.dt);
        if self.interval.duration() >= self.max_interval - 1e-9 {
            self.flush();
        }
    }

    /// Fuse a measurement model's scalars with gate `gate` (sigmas, 0 = off).
    pub fn fuse(&mut self, m: &impl Measurement<N>, ctx: &NavContext, gate: f64) -> Tally {
        let mut obs = ObsList::<N>::new();
        m.observe(ctx, &mut obs);
        self.flush();
        let mut t = Tally::default();
        for o in obs.iter() {
            match self.ekf.update(o, gate) {
                UpdateOutcome::Accepted(_) => t.accepted += 1,
                UpdateOutcome::Gated(_) | UpdateOutcome::Invalid => t.rejected += 1,
            }
        }
        t
    }

    /// The INS part of the estimated error now (position, velocity, attitude) and the two bias
    /// errors.
    pub fn ins_error(&self) -> InsError {
        let x = &self.state_now();
        (
            x.fixed_rows::<9>(POS).into_owned(),
            x.fixed_rows::<3>(BA).into_owned(),
            x.fixed_rows::<3>(BG).into_owned(),
        )
    }

    /// [`Filter::ins_error`], removed from the filter state (closed-loop feedback); `None` when
    /// it is zero (no update since the last feedback).
    pub fn take_ins_error(&mut self) -> Option<InsError> {
        if self.ekf.x.fixed_rows::<CORE>(0).iter().all(|v| *v == 0.0) {
            return None;
        }
        self.flush();
        let e = self.ins_error();
        self.ekf.x.fixed_rows_mut::<CORE>(0).fill(0.0);
        Some(e)
    }

    /// 1-sigma of position, velocity, and the attitude covariance block (phi, NED).
    pub fn sd(&self) -> (nalgebra::Vector3<f64>, nalgebra::Vector3<f64>, Matrix3<f64>) {
        let e = &self.ekf;
        let v3 = |i: usize| nalgebra::Vector3::new(e.sd(i), e.sd(i + 1), e.sd(i + 2));
        (v3(POS), v3(VEL), e.p.fixed_view::<3, 3>(ATT, ATT).into_owned())
    }
}

/// Initial variances of the 15 INS error states.
fn core_p0<const N: usize>(s: &SensorModel, p0: &mut SVector<f64, N>) {
    for i in 0..3 {
        p0[POS + i] = s.init_pos_sd.powi(2);
        p0[VEL + i] = s.init_vel_sd.powi(2);
        p0[BA + i] = s.accel_bias_sd.powi(2);
        p0[BG + i] = s.gyro_bias_sd.powi(2);
    }
    p0[ATT] = s.init_att_sd.powi(2);
    p0[ATT + 1] = s.init_att_sd.powi(2);
    p0[ATT + 2] = s.init_yaw_sd.powi(2);
}

/// The filter of a mode.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Bank {
    /// 18 states: INS + GNSS position bias (modes 0, 1, 2).
    Loose(Box<Filter<LOOSE_N>>),
    /// 29 states: INS + clock bias and drift + 12 pseudorange biases (mode 3).
    Tight(Box<Filter<TIGHT_N>>),
}

/// Initial clock-bias 1-sigma before the first fix (m): a receiver steers within 1 ms.
pub const CLOCK_BIAS_SD0: f64 = 3.0e5;
/// Initial clock-drift 1-sigma before the first fix (m/s).
pub const CLOCK_DRIFT_SD0: f64 = 300.0;

impl Bank {
    /// The filter for `c.mode`.
    pub fn new(c: &NavConfig) -> Bank {
        let s = &c.sensors;
        if c.mode == super::config::Mode::Tight {
            let mut p0 = SVector::<f64, TIGHT_N>::zeros();
            core_p0(s, &mut p0);
            p0[CLOCK_BIAS] = CLOCK_BIAS_SD0.powi(2);
            p0[CLOCK_DRIFT] = CLOCK_DRIFT_SD0.powi(2);
            let (rate, q_pr) = gauss_markov(s.pr_bias_sd, s.pr_bias_tau);
            let mut diag = SVector::<f64, TIGHT_N>::zeros();
            let mut q = SVector::<f64, TIGHT_N>::zeros();
            q[CLOCK_BIAS] = s.clock_bias_noise.powi(2);
            q[CLOCK_DRIFT] = s.clock_drift_noise.powi(2);
            for k in 0..PR_CHANNELS {
                p0[PR_BIAS + k] = s.pr_bias_sd.powi(2);
                diag[PR_BIAS + k] = rate;
                q[PR_BIAS + k] = q_pr;
            }
            let coupling = Some((CLOCK_BIAS, CLOCK_DRIFT, 1.0));
            Bank::Tight(Box::new(Filter::new(s, p0, diag, coupling, q, COVARIANCE_INTERVAL)))
        } else {
            let mut p0 = SVector::<f64, LOOSE_N>::zeros();
            core_p0(s, &mut p0);
            let (rate, q_b) = gauss_markov(s.gps_pos_bias_sd, s.gps_pos_bias_tau);
            let mut diag = SVector::<f64, LOOSE_N>::zeros();
            let mut q = SVector::<f64, LOOSE_N>::zeros();
            for i in 0..3 {
                p0[GPS_BIAS + i] = s.gps_pos_bias_sd.powi(2);
                diag[GPS_BIAS + i] = rate;
                q[GPS_BIAS + i] = q_b;
            }
            let interval = if c.mode == super::config::Mode::FreeInertial {
                FREE_INERTIAL_COVARIANCE_INTERVAL
            } else {
                COVARIANCE_INTERVAL
            };
            Bank::Loose(Box::new(Filter::new(s, p0, diag, None, q, interval)))
        }
    }

    /// Set the attitude variances after an alignment (tilt, heading, rad).
    pub fn set_attitude_sd(&mut self, tilt: f64, yaw: f64) {
        fn set<const N: usize>(f: &mut Filter<N>, tilt: f64, yaw: f64) {
            f.reset_state(ATT, 0.0, tilt * tilt);
            f.reset_state(ATT + 1, 0.0, tilt * tilt);
            f.reset_state(ATT + 2, 0.0, yaw * yaw);
        }
        match self {
            Bank::Loose(f) => set(f, tilt, yaw),
            Bank::Tight(f) => set(f, tilt, yaw),
        }
    }

    /// Predict over one step.
    pub fn predict(&mut self, state: &NavState, k: &StepKinematics) {
        match self {
            Bank::Loose(f) => f.predict(state, k),
            Bank::Tight(f) => f.predict(state, k),
        }
    }

    /// The INS error estimate (see [`Filter::ins_error`]).
    pub fn ins_error(&self) -> InsError {
        match self {
            Bank::Loose(f) => f.ins_error(),
            Bank::Tight(f) => f.ins_error(),
        }
    }

    /// The INS error estimate, removed from the filter (see [`Filter::take_ins_error`]).
    pub fn take_ins_error(&mut self) -> Option<InsError> {
        match self {
            Bank::Loose(f) => f.take_ins_error(),
            Bank::Tight(f) => f.take_ins_error(),
        }
    }

    /// Position, velocity 1-sigma and attitude covariance.
    pub fn sd(&self) -> (nalgebra::Vector3<f64>, nalgebra::Vector3<f64>, Matrix3<f64>) {
        match self {
            Bank::Loose(f) => f.sd(),
            Bank::Tight(f) => f.sd(),
        }
    }

    /// True when the filter is finite and its position uncertainty is not absurd.
    pub fn healthy(&self) -> bool {
        fn ok<const N: usize>(e: &Ekf<N>) -> bool {
            // Position 1-sigma below 1e7 m, compared as variances.
            e.is_finite() && (0..3).all(|i| e.p[(POS + i, POS + i)] < 1.0e14)
        }
        match self {
            Bank::Loose(f) => ok(&f.ekf),
            Bank::Tight(f) => ok(&f.ekf),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::attitude::{Euler, Quat};
    use crate::earth::{Geodetic, GravityModel};
    use crate::navigator::config::{ImuInput, InitialState, Mode};
    use nalgebra::Vector3;

    fn config(mode: Mode) -> NavConfig {
        let s = SensorModel {
            init_pos_sd: 5.0,
            init_vel_sd: 0.5,
            init_att_sd: 0.01,
            init_yaw_sd: 0.02,
            gyro_noise: 1e-5,
            accel_noise: 1e-3,
            gyro_bias_sd: 5e-6,
            accel_bias_sd: 1e-3,
            gyro_bias_tau: 0.0,
            accel_bias_tau: 0.0,
            gps_pos_sd: 3.0,
            gps_alt_sd: 5.0,
            gps_vel_sd: 0.1,
            gps_pos_bias_sd: 2.0,
            gps_pos_bias_tau: 600.0,
            pr_sd: 1.0,
            prr_sd: 0.05,
            pr_bias_sd: 2.0,
            pr_bias_tau: 600.0,
            clock_bias_noise: 0.1,
            clock_drift_noise: 0.2,
        };
        let init = InitialState {
            pos: Geodetic::new(0.5, 0.2, 100.0),
            v_ned: Vector3::zeros(),
            euler: Euler { roll: 0.0, pitch: 0.0, yaw: 0.0 },
        };
        NavConfig {
            mode,
            imu_input: ImuInput::Increments,
            gravity: GravityModel::Normal,
            init,
            align: false,
            align_time: 60.0,
            sensors: s,
            elevation_mask: 0.17,
            lever_arm: Vector3::zeros(),
            gate_sigma: 5.0,
        }
    }

    #[test]
    fn clock_bias_integrates_the_clock_drift() {
        // The tight filter's clock bias must follow its drift: 1 s at 3 m/s moves it by 3 m,
        // and the drift's uncertainty feeds the bias's.
        let Bank::Tight(mut f) = Bank::new(&config(Mode::Tight)) else { panic!("tight bank") };
        f.reset_state(CLOCK_DRIFT, 3.0, 1.0);
        f.reset_state(CLOCK_BIAS, 100.0, 1.0);
        let state =
            NavState { pos: Geodetic::new(0.5, 0.2, 100.0), v_ned: Vector3::zeros(), q_nb: Quat::identity() };
        let k = StepKinematics {
            f_ned: Vector3::new(0.0, 0.0, -9.8),
            omega_ib_b: Vector3::zeros(),
            c_bn: nalgebra::Matrix3::identity(),
            dt: 0.01,
        };
        for i in 0..100 {
            f.predict(&state, &k);
            // Between propagations the output state is extrapolated.
            let expect = 100.0 + 3.0 * 0.01 * (i + 1) as f64;
            assert!((f.state_now()[CLOCK_BIAS] - expect).abs() < 1e-9, "step {i}");
        }
        f.flush();
        assert!((f.ekf.x[CLOCK_BIAS] - 103.0).abs() < 1e-9, "{}", f.ekf.x[CLOCK_BIAS]);
        assert!(f.ekf.p[(CLOCK_BIAS, CLOCK_DRIFT)] > 0.9, "bias and drift become correlated");
        assert!(f.ekf.p[(CLOCK_BIAS, CLOCK_BIAS)] > 2.0);
    }

    /// The interval-averaged propagation against the step-by-step one (every IMU step its own
    /// interval) along a manoeuvring flight: 60 s of turns at up to 10 deg/s with varying
    /// specific force, from a covariance with every INS error present.
    #[test]
    fn interval_propagation_matches_step_by_step() {
        use crate::ins::{ImuIncrement, Strapdown};
        let c = config(Mode::Loose);
        let s = c.sensors;
        let run = |max_interval: f64| {
            let Bank::Loose(template) = Bank::new(&c) else { panic!("loose bank") };
            let mut f = Filter::new(
                &s,
                template.ekf.p.diagonal(),
                template.dynamics.diag,
                None,
                template.q,
                max_interval,
            );
            let start = NavState {
                pos: Geodetic::new(0.5, 0.2, 1000.0),
                v_ned: Vector3::new(60.0, 10.0, 0.0),
                q_nb: Quat::identity(),
            };
            let mut ins = Strapdown::new(start, GravityModel::Normal);
            let dt = 0.01;
            for i in 0..6000 {
                let t = i as f64 * dt;
                let gyro = Vector3::new(0.05 * (0.3 * t).sin(), 0.02, 0.17 * (0.1 * t).cos());
                let accel = Vector3::new(0.5 * (0.2 * t).sin(), 2.0 * (0.1 * t).cos(), -9.8);
                let before = ins.state;
                let k = ins.step(&ImuIncrement::from_rates(gyro, accel, dt));
                f.predict(&before, &k);
            }
            f.flush();
            f.ekf.p
        };
        let reference = run(0.0);
        for interval in [COVARIANCE_INTERVAL, FREE_INERTIAL_COVARIANCE_INTERVAL] {
            let p = run(interval);
            for i in 0..CORE {
                let rel = (p[(i, i)] - reference[(i, i)]).abs() / reference[(i, i)];
                // Measured: 1.4e-6 at 0.1 s, 1.4e-4 at 1 s; first order (no S^2 / 2) gives 2.8e-3.
                assert!(rel < 1e-3, "interval {interval}: state {i} variance off by {rel:e}");
            }
            let rel = (p - reference).norm() / reference.norm();
            assert!(rel < 3e-4, "interval {interval}: covariance off by {rel:e}");
        }
    }

    #[test]
    fn loose_and_tight_layouts_have_the_paper_sizes() {
        assert!(matches!(Bank::new(&config(Mode::Loose)), Bank::Loose(_)));
        assert!(matches!(Bank::new(&config(Mode::Tight)), Bank::Tight(_)));
        assert_eq!((LOOSE_N, TIGHT_N), (18, 29));
    }
}
