//! The error-state Kalman filter core: the INS error dynamics, prediction over an interval
//! with the block transition matrix, sequential scalar updates in Joseph form with an innovation gate, and
//! covariance hygiene. It knows the error-state layout but nothing of GNSS or FMI.

mod dynamics;
mod ekf;
mod interval;
pub mod layout;
pub mod nav_error;
pub mod simd;
mod transition;

pub use dynamics::{gauss_markov, ins_process_noise, ErrorDynamics, Linearization, NoiseModel};
pub use ekf::{Ekf, ScalarObs, UpdateOutcome};
pub use interval::Interval;
pub use transition::{propagate_state, propagate_tail_state, Tail, Transition};
