//! The filter of the chosen mode with its state layout: 18 states for the loosely coupled and
//! uncoupled modes (and the covariance-only free-inertial mode), 30 for tight coupling.

use super::config::{Mode, NavConfig, SensorModel};
use super::filter::{Filter, InsError, COVARIANCE_INTERVAL, FREE_INERTIAL_COVARIANCE_INTERVAL};
use super::sigma_now::Sigmas;
use crate::filter::gauss_markov;
use crate::filter::layout::{
    ATT, BA, BG, CLOCK_BIAS, CLOCK_DRIFT, GPS_BIAS, ISB, LOOSE_N, POS, PR_BIAS, PR_CHANNELS, TIGHT_N, VEL,
};
use crate::ins::{NavState, StepKinematics};
use nalgebra::SVector;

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
    /// 30 states: INS + clock bias and drift + 12 pseudorange biases + the Galileo-minus-GPS
    /// receiver time offset (mode 3).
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
        if c.mode == Mode::Tight {
            let mut p0 = SVector::<f64, TIGHT_N>::zeros();
            core_p0(s, &mut p0);
            p0[CLOCK_BIAS] = CLOCK_BIAS_SD0.powi(2);
            p0[CLOCK_DRIFT] = CLOCK_DRIFT_SD0.powi(2);
            let (rate, q_pr) = gauss_markov(s.pr_bias_sd, s.pr_bias_tau);
            let mut diag = SVector::<f64, TIGHT_N>::zeros();
            let mut q = SVector::<f64, TIGHT_N>::zeros();
            q[CLOCK_BIAS] = s.clock_bias_noise.powi(2);
            q[CLOCK_DRIFT] = s.clock_drift_noise.powi(2);
            p0[ISB] = s.isb_sd.powi(2);
            q[ISB] = s.isb_noise.powi(2);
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
            let interval = if c.mode == Mode::FreeInertial {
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
    pub fn sd(&self) -> Sigmas {
        match self {
            Bank::Loose(f) => f.sd(),
            Bank::Tight(f) => f.sd(),
        }
    }

    /// True when the filter is finite and its position uncertainty is not absurd.
    pub fn healthy(&self) -> bool {
        match self {
            Bank::Loose(f) => f.healthy(),
            Bank::Tight(f) => f.healthy(),
        }
    }
}

#[cfg(test)]
#[path = "bank_tests.rs"]
pub(super) mod tests;
