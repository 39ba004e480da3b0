//! GpsIns: a GPS/INS navigation filter (strapdown INS, GNSS, error-state Kalman filter) with an
//! FMI 2.0 co-simulation shell.
//!
//! The rooms flow one way: `earth` and `attitude` know nothing above them; `ins` builds on
//! them; `navigator` runs the modes; `fmi2` is the C ABI and knows only the navigator's API.

pub mod attitude;
pub mod earth;
pub mod filter;
pub mod fmi2;
pub mod gnss;
pub mod ins;
pub mod measure;
pub mod navigator;

#[cfg(test)]
mod alloc_count;
#[cfg(test)]
#[global_allocator]
static ALLOCATOR: alloc_count::Counting = alloc_count::Counting;

// The API tests (fmu/tests/api) name the crate `gpsins`, as a user does.
#[cfg(test)]
extern crate self as gpsins;
#[cfg(test)]
#[path = "../tests/api/mod.rs"]
mod api_tests;
