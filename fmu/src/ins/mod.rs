//! Strapdown inertial navigation in the local-level NED frame, driven by angular and velocity
//! increments.

#[cfg(test)]
mod flight_tests;
#[cfg(test)]
mod motion_tests;
mod state;
mod strapdown;

pub use state::{ImuIncrement, NavState};
pub use strapdown::{StepKinematics, Strapdown};
