//! The navigator through its public API (`gpsins::...`), on the crate's exact scene. These are
//! integration tests in spirit, compiled into the crate's own test harness (see `lib.rs`): one
//! build of the crate per test run instead of one more per test file, which halves the cost of a
//! mutant in `make mutants`.

#[path = "../../benches/scene/mod.rs"]
pub(crate) mod scene;

mod consistency;
mod gate_watch_recovery;
mod golden_state;
mod land_vehicle_aiding;
mod meas_counters;
mod navigator_seams;
mod no_allocation;
mod position_only;
mod second_system;
mod timing_and_motion;
