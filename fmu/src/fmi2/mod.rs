//! The FMI 2.0 co-simulation shell: the C ABI, the instance state machine, the variable table
//! (the single source of truth for modelDescription.xml and the GUID), logging and FMU state.
//! It maps values to the navigator's API and holds no numerics of its own.

pub mod abi;
mod bindings;
pub mod groups;
pub mod guid;
mod instance;
mod logger;
mod state_blob;
pub mod types;
pub mod variables;

pub use groups::Group;
pub use guid::GUID;
pub use instance::{FmiState, Instance};
pub use variables::{Causality, Initial, VarType, Variability, Variable, LOG_CATEGORIES, UNITS, VARIABLES};

/// The FMI model name.
pub const MODEL_NAME: &str = "GpsIns";
/// The FMI model identifier (name of the shared library).
pub const MODEL_IDENTIFIER: &str = "gpsins";
