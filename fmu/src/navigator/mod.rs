//! The navigator: the integration modes (free inertial, uncoupled, loose, tight), alignment,
//! feedback and status. Plain Rust: it knows nothing of FMI.
//!
//! A step runs through these rooms: [`engine`] (the type and the step), [`phase`] (aligning or
//! navigating), [`mechanize`] (the checked IMU sample through the strapdown), [`aid`] (the
//! aiding of the mode, each source in [`aiding`] behind one gate and gate-watch policy),
//! [`channels`] (tight coupling's PRN bookkeeping), [`bank`] and [`filter`] (the error filter of
//! the mode) and [`solution`] (the outputs).

mod aid;
mod aiding;
mod alignment;
mod bank;
mod channels;
mod config;
mod engine;
mod filter;
mod gate_watch;
mod handover;
mod in_motion;
mod inertial_fit;
mod inputs;
mod mechanize;
mod phase;
mod sigma_now;
mod solution;
mod standstill;
mod timing;

pub use config::{Alignment, ConfigError, ImuInput, InitialState, Mode, NavConfig, SensorModel};
pub use engine::{Navigator, StepReport};
pub use inputs::{Aiding, PvtFix, Velocity};
pub use mechanize::{MAX_ANGULAR_RATE, MAX_SPECIFIC_FORCE};
pub use solution::{GnssOutput, Solution, Status, COAST_AFTER, MEAS_ACCEPTED, MEAS_REJECTED};
