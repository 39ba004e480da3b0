//! The Earth model: WGS84 constants, radii of curvature, gravity, frame rates and
//! geodetic <-> ECEF conversions. Everything here is pure and SI (angles in radians).

pub mod ecef;
pub mod gravity;
pub mod radii;
pub mod rates;
pub mod wgs84;

pub use ecef::{ecef_to_geodetic, geodetic_to_ecef, ned_to_ecef_matrix, Geodetic};
pub use gravity::{gravity_ned, gravity_ned_with_sin, GravityModel};
pub use radii::Radii;
pub use rates::{earth_rate_ned, earth_rate_ned_with, transport_rate_ned, transport_rate_ned_with};
