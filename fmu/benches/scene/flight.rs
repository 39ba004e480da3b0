//! The benchmarks' flight and sky, shared by the navigation-core benchmarks (`fmu/benches`) and
//! the C-ABI benchmark (`tests/benches`, which includes this file): plain numbers only, so each
//! side builds its measurements with its own code.

/// Latitude (deg) of the flight: the parallel of the paper's route.
pub const LAT_DEG: f64 = 32.9;
/// Longitude at t = 0 (deg).
pub const LON_DEG: f64 = 13.2;
/// Ellipsoidal height (m).
pub const ALT: f64 = 1219.0;
/// East speed (m/s).
pub const SPEED: f64 = 50.0;
/// Receiver clock bias at t = 0 (m).
pub const CLOCK_BIAS: f64 = 150.0;
/// Receiver clock drift (m/s).
pub const CLOCK_DRIFT: f64 = 0.4;

/// Azimuth, elevation (deg) of the 12 satellites; the first 8 make the 8-satellite sky.
pub const SKY: [(f64, f64); 12] = [
    (0.0, 80.0),
    (45.0, 30.0),
    (135.0, 50.0),
    (225.0, 20.0),
    (300.0, 40.0),
    (190.0, 65.0),
    (100.0, 25.0),
    (260.0, 55.0),
    (10.0, 15.0),
    (160.0, 18.0),
    (330.0, 22.0),
    (75.0, 60.0),
];
