//! One N-state error filter with its dynamics template, process noise and the pending
//! covariance interval: the navigator's view of the Kalman core.

use super::config::SensorModel;
use super::sigma_now::{sigmas_of, SigmaPolynomial, Sigmas};
use crate::filter::layout::{BA, BG, CORE, POS};
use crate::filter::{gauss_markov, ins_process_noise, propagate_state, propagate_tail_state};
use crate::filter::{Ekf, ErrorDynamics, Interval, Linearization, NoiseModel, UpdateOutcome};
use crate::ins::{NavState, StepKinematics};
use crate::measure::{Measurement, NavContext, ObsList};
use nalgebra::SVector;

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
/// to now ([`Filter::flush`]), except [`Filter::state_now`] and [`Filter::sd`], which
/// extrapolate without changing anything (for the outputs). So P does not change while an
/// interval is pending, and the output sigmas' polynomial is set when an interval starts.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Filter<const N: usize> {
    pub(super) ekf: Ekf<N>,
    pub(super) dynamics: ErrorDynamics<N>,
    pub(super) q: SVector<f64, N>,
    ba_rate: f64,
    bg_rate: f64,
    interval: Interval,
    max_interval: f64,
    /// The output sigmas over the pending interval (see [`SigmaPolynomial`]).
    sigmas: SigmaPolynomial,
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
    /// A filter with initial variances `p0`, Gauss-Markov rates `diag` (and an optional
    /// integrating coupling), process noise `q` (the INS part is filled in from `s`), whose
    /// covariance is propagated at least every `max_interval` seconds.
    pub(super) fn new(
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
            sigmas: SigmaPolynomial::default(),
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

    /// The error-state estimate propagated to now, leaving the filter as it is. The outputs
    /// need it only in open loop: between closed-loop updates the INS block is zero, and
    /// [`Filter::ins_error`] and [`Filter::tail_now`] skip the whole-state extrapolation.
    pub fn state_now(&self) -> SVector<f64, N> {
        let x = &self.ekf.x;
        // Nothing to move (free inertial, or closed loop with no tail estimate): Phi 0 = 0.
        if x.iter().all(|v| *v == 0.0) {
            return *x;
        }
        let Some(mean) = self.interval.mean() else { return *x };
        let mut f = self.dynamics;
        f.set_ins(&mean, self.ba_rate, self.bg_rate);
        propagate_state(&f, x, self.interval.duration())
    }

    /// Tail state `i` (i >= 15, e.g. the receiver clock) now, extrapolated like
    /// [`Filter::state_now`] but alone.
    pub fn tail_now(&self, i: usize) -> f64 {
        if self.interval.is_empty() {
            return self.ekf.x[i];
        }
        propagate_tail_state(&self.dynamics, &self.ekf.x, self.interval.duration(), i)
    }

    /// True when the INS error estimate (the first 15 states) is zero.
    fn ins_block_is_zero(&self) -> bool {
        self.ekf.x.fixed_rows::<CORE>(0).iter().all(|v| *v == 0.0)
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
        let point = Linearization::at(state, k);
        if self.interval.is_empty() {
            let mut f = self.dynamics;
            f.set_ins(&point, self.ba_rate, self.bg_rate);
            self.sigmas = SigmaPolynomial::new(&self.ekf.p, &f, &self.q);
        }
        self.interval.add(&point, k.dt);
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

    /// Fuse the scalars `i` of a measurement model of at most M scalars (a whitened vector
    /// measurement: independent scalars) for which `pick[i]`; the tally of each.
    pub fn fuse_picked<const M: usize>(
        &mut self,
        m: &impl Measurement<N>,
        ctx: &NavContext,
        gate: f64,
        pick: [bool; M],
    ) -> [Tally; M] {
        let mut obs = ObsList::<N>::new();
        m.observe(ctx, &mut obs);
        debug_assert!(obs.len() <= M, "a model of {} scalars, {M} expected", obs.len());
        self.flush();
        let mut t = [Tally::default(); M];
        for (i, o) in obs.iter().enumerate().filter(|(i, _)| pick[(*i).min(M - 1)]) {
            let slot = &mut t[i.min(M - 1)];
            match self.ekf.update(o, gate) {
                UpdateOutcome::Accepted(_) => slot.accepted += 1,
                UpdateOutcome::Gated(_) | UpdateOutcome::Invalid => slot.rejected += 1,
            }
        }
        t
    }

    /// The INS part of the estimated error now (position, velocity, attitude) and the two bias
    /// errors.
    pub fn ins_error(&self) -> InsError {
        // Closed loop between updates: the INS block is zero, and Phi keeps it zero (no tail
        // state drives it), so there is nothing to extrapolate.
        if self.ins_block_is_zero() {
            return (SVector::zeros(), nalgebra::Vector3::zeros(), nalgebra::Vector3::zeros());
        }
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
        if self.ins_block_is_zero() {
            return None;
        }
        self.flush();
        let e = self.ins_error();
        self.ekf.x.fixed_rows_mut::<CORE>(0).fill(0.0);
        Some(e)
    }

    /// 1-sigma of position, velocity, and the attitude covariance block (phi, NED), now: the
    /// covariance extrapolated over the pending interval like the state, without changing it.
    pub fn sd(&self) -> Sigmas {
        if self.interval.is_empty() {
            sigmas_of(&self.ekf.p)
        } else {
            self.sigmas.at(self.interval.duration())
        }
    }

    /// True when the filter is finite and its position uncertainty is not absurd.
    pub fn healthy(&self) -> bool {
        // Position 1-sigma below 1e7 m, compared as variances.
        self.ekf.is_finite() && (0..3).all(|i| self.ekf.p[(POS + i, POS + i)] < 1.0e14)
    }
}
