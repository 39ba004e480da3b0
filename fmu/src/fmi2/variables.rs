//! The variable table: every FMI variable, its type, causality, unit, start and range. It is
//! the single source of truth: modelDescription.xml and the GUID are generated from it, and the
//! value reference of a variable is its index in [`VARIABLES`]. The table is written in
//! sections, one per [`Group`]; a variable's group is its section's.

pub use super::groups::Group;

use crate::navigator::{MEAS_ACCEPTED, MEAS_REJECTED};

/// FMI base type of a variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VarType {
    /// fmi2Real.
    Real,
    /// fmi2Integer.
    Integer,
    /// fmi2Boolean.
    Boolean,
}

/// FMI causality.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    /// Set by the user before (or, if tunable, during) the run.
    Parameter,
    /// Set by the master at each communication point.
    Input,
    /// Computed by the FMU.
    Output,
}

/// FMI variability.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    /// Fixed after initialization.
    Fixed,
    /// May change between steps.
    Tunable,
    /// Changes only at communication points (Integer and Boolean signals).
    Discrete,
    /// Real signal.
    Continuous,
}

/// FMI `initial` attribute.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Initial {
    /// The start value is used as given.
    Exact,
    /// Computed during initialization.
    Calculated,
}

/// One FMI variable.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Variable {
    /// Name, as in `../shared/interface.md`.
    pub name: &'static str,
    /// One-line meaning.
    pub description: &'static str,
    /// Base type.
    pub ty: VarType,
    /// Causality.
    pub causality: Causality,
    /// Variability.
    pub variability: Variability,
    /// Initial attribute, where one is declared.
    pub initial: Option<Initial>,
    /// Start value (integers and booleans as exact doubles).
    pub start: Option<f64>,
    /// Unit name (declared in [`UNITS`]), Real only.
    pub unit: Option<&'static str>,
    /// Smallest valid value.
    pub min: Option<f64>,
    /// Largest valid value.
    pub max: Option<f64>,
    /// What the variable is for (set by its section of the table).
    pub group: Group,
}

impl Variable {
    const fn new(name: &'static str, ty: VarType, causality: Causality, variability: Variability) -> Self {
        Variable {
            name,
            description: "",
            ty,
            causality,
            variability,
            initial: None,
            start: None,
            unit: None,
            min: None,
            max: None,
            group: Group::Parameters,
        }
    }

    /// A fixed Real parameter.
    pub const fn param(
        name: &'static str,
        unit: &'static str,
        start: f64,
        min: f64,
        max: f64,
        d: &'static str,
    ) -> Self {
        let mut v = Variable::new(name, VarType::Real, Causality::Parameter, Variability::Fixed);
        v.description = d;
        v.initial = Some(Initial::Exact);
        v.start = Some(start);
        v.unit = Some(unit);
        v.min = Some(min);
        v.max = Some(max);
        v
    }

    /// A fixed Real parameter without unit.
    pub const fn param_plain(name: &'static str, start: f64, min: f64, max: f64, d: &'static str) -> Self {
        let mut v = Variable::param(name, "", start, min, max, d);
        v.unit = None;
        v
    }

    /// A fixed Integer parameter.
    pub const fn param_int(name: &'static str, start: i32, min: i32, max: i32, d: &'static str) -> Self {
        let mut v = Variable::new(name, VarType::Integer, Causality::Parameter, Variability::Fixed);
        v.description = d;
        v.initial = Some(Initial::Exact);
        v.start = Some(start as f64);
        v.min = Some(min as f64);
        v.max = Some(max as f64);
        v
    }

    /// The same variable, tunable during the run.
    pub const fn tunable(mut self) -> Self {
        self.variability = Variability::Tunable;
        self
    }

    /// A Real input with start 0.
    pub const fn input(name: &'static str, unit: &'static str, d: &'static str) -> Self {
        let mut v = Variable::new(name, VarType::Real, Causality::Input, Variability::Continuous);
        v.description = d;
        v.start = Some(0.0);
        v.unit = Some(unit);
        v
    }

    /// An Integer input with start 0.
    pub const fn input_int(name: &'static str, d: &'static str) -> Self {
        let mut v = Variable::new(name, VarType::Integer, Causality::Input, Variability::Discrete);
        v.description = d;
        v.start = Some(0.0);
        v
    }

    /// A Boolean input with start false.
    pub const fn input_bool(name: &'static str, d: &'static str) -> Self {
        let mut v = Variable::new(name, VarType::Boolean, Causality::Input, Variability::Discrete);
        v.description = d;
        v.start = Some(0.0);
        v
    }

    /// The same variable starting at true (a Boolean input whose default is on).
    pub const fn starting_true(mut self) -> Self {
        self.start = Some(1.0);
        self
    }

    /// A Real output.
    pub const fn output(name: &'static str, unit: &'static str, d: &'static str) -> Self {
        let mut v = Variable::new(name, VarType::Real, Causality::Output, Variability::Continuous);
        v.description = d;
        v.initial = Some(Initial::Calculated);
        v.unit = Some(unit);
        v
    }

    /// A Real output without unit.
    pub const fn output_plain(name: &'static str, d: &'static str) -> Self {
        let mut v = Variable::output(name, "", d);
        v.unit = None;
        v
    }

    /// An Integer output.
    pub const fn output_int(name: &'static str, d: &'static str) -> Self {
        let mut v = Variable::new(name, VarType::Integer, Causality::Output, Variability::Discrete);
        v.description = d;
        v.initial = Some(Initial::Calculated);
        v
    }

    /// A Boolean output.
    pub const fn output_bool(name: &'static str, d: &'static str) -> Self {
        let mut v = Variable::new(name, VarType::Boolean, Causality::Output, Variability::Discrete);
        v.description = d;
        v.initial = Some(Initial::Calculated);
        v
    }
}

/// A unit: name, SI base-unit exponents (kg, m, s, rad) and factor, when expressible.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Unit {
    /// Unit name as used by variables.
    pub name: &'static str,
    /// Exponents of kg, m, s, rad; `None` when not expressible with integer exponents.
    pub base: Option<[i32; 4]>,
    /// Factor to the base unit.
    pub factor: f64,
}

/// Every unit used by a variable.
pub const UNITS: &[Unit] = &[
    Unit { name: "m", base: Some([0, 1, 0, 0]), factor: 1.0 },
    Unit { name: "m/s", base: Some([0, 1, -1, 0]), factor: 1.0 },
    Unit { name: "m/s2", base: Some([0, 1, -2, 0]), factor: 1.0 },
    Unit { name: "s", base: Some([0, 0, 1, 0]), factor: 1.0 },
    Unit { name: "rad", base: Some([0, 0, 0, 1]), factor: 1.0 },
    Unit { name: "rad/s", base: Some([0, 0, -1, 1]), factor: 1.0 },
    Unit { name: "deg", base: Some([0, 0, 0, 1]), factor: std::f64::consts::PI / 180.0 },
    Unit { name: "rad/s/sqrt(Hz)", base: None, factor: 1.0 },
    Unit { name: "m/s2/sqrt(Hz)", base: None, factor: 1.0 },
    Unit { name: "m/sqrt(s)", base: None, factor: 1.0 },
    Unit { name: "m/s/sqrt(s)", base: None, factor: 1.0 },
];

/// Log categories the FMU declares and honours.
pub const LOG_CATEGORIES: &[(&str, &str)] = &[
    ("logEvents", "Initialization, mode changes, GNSS epochs and resets"),
    ("logStatusWarning", "Calls that returned fmi2Warning, e.g. a refused input"),
    ("logStatusError", "Calls that returned fmi2Error or fmi2Fatal"),
    ("logAll", "Everything, including per-step details"),
];

/// Number of GNSS raw-measurement channels.
pub const CHANNELS: usize = 12;
/// Variables of one channel, in table order.
pub const CHANNEL_FIELDS: [&str; 10] = ["valid", "prn", "pr", "prr", "x", "y", "z", "vx", "vy", "vz"];

const G: f64 = 1.0e9; // a generous upper bound for non-negative noise figures
/// Smallest measurement noise accepted: a zero would make the filter singular where it is used.
const POSITIVE: f64 = 1.0e-6;

/// The table before the channels, in sections. (Not reformatted, so that a section reads as
/// a flat list and adding a variable is a one-line change.)
#[rustfmt::skip]
const SECTIONS: &[(Group, &[Variable])] = &[
    // Parameters.
    (Group::Parameters, &[
    Variable::param_int(
        "mode",
        0,
        0,
        3,
        "0 free inertial, 1 uncoupled, 2 loosely coupled, 3 tightly coupled",
    ),
    Variable::param_int("imu_input", 0, 0, 1, "0 increments imu_dtheta/imu_dvel, 1 rates imu_gyro/imu_accel"),
    Variable::param("init_lat", "deg", 0.0, -90.0, 90.0, "initial geodetic latitude"),
    Variable::param("init_lon", "deg", 0.0, -180.0, 180.0, "initial longitude"),
    Variable::param("init_alt", "m", 0.0, -12000.0, 1.0e6, "initial ellipsoidal height"),
    Variable::param("init_vn", "m/s", 0.0, -8000.0, 8000.0, "initial north velocity"),
    Variable::param("init_ve", "m/s", 0.0, -8000.0, 8000.0, "initial east velocity"),
    Variable::param("init_vd", "m/s", 0.0, -8000.0, 8000.0, "initial down velocity"),
    Variable::param("init_roll", "deg", 0.0, -180.0, 180.0, "initial roll (body to NED, Z-Y-X)"),
    Variable::param("init_pitch", "deg", 0.0, -90.0, 90.0, "initial pitch"),
    Variable::param("init_yaw", "deg", 0.0, -360.0, 360.0, "initial yaw (true heading)"),
    Variable::param_int(
        "align",
        0,
        0,
        2,
        "0 start from init_*, 1 static alignment over align_time, 2 in-motion (level at rest, heading from the GNSS track); 1, 2 ignore init attitude",
    ),
    Variable::param("align_time", "s", 60.0, 1.0, 3600.0, "length of the static alignment"),
    Variable::param(
        "align_speed",
        "m/s",
        3.0,
        0.1,
        100.0,
        "align=2: horizontal GNSS speed from which the track gives the heading",
    ),
    Variable::param_int(
        "gravity_model",
        0,
        0,
        1,
        "0 WGS84 normal gravity, 1 WGS84 J2 + centrifugal (JSBSim)",
    ),
    Variable::param("init_pos_sd", "m", 5.0, 0.0, G, "initial position error 1-sigma"),
    Variable::param("init_vel_sd", "m/s", 0.5, 0.0, G, "initial velocity error 1-sigma"),
    Variable::param("init_att_sd", "deg", 0.5, 0.0, 180.0, "initial roll/pitch error 1-sigma"),
    Variable::param("init_yaw_sd", "deg", 2.0, 0.0, 180.0, "initial yaw error 1-sigma"),
    Variable::param("imu_gyro_noise", "rad/s/sqrt(Hz)", 1.0e-5, 0.0, G, "angular random walk density"),
    Variable::param("imu_accel_noise", "m/s2/sqrt(Hz)", 1.0e-3, 0.0, G, "velocity random walk density"),
    Variable::param("imu_gyro_bias_sd", "rad/s", 5.0e-6, 0.0, G, "gyro turn-on bias 1-sigma"),
    Variable::param("imu_accel_bias_sd", "m/s2", 1.0e-3, 0.0, G, "accelerometer turn-on bias 1-sigma"),
    Variable::param(
        "imu_gyro_bias_tau",
        "s",
        3600.0,
        0.0,
        G,
        "gyro bias correlation time, 0 = random constant",
    ),
    Variable::param(
        "imu_accel_bias_tau",
        "s",
        3600.0,
        0.0,
        G,
        "accelerometer bias correlation time, 0 = random constant",
    ),
    Variable::param("gps_pos_sd", "m", 3.0, POSITIVE, G, "GNSS PVT horizontal position 1-sigma"),
    Variable::param("gps_alt_sd", "m", 5.0, POSITIVE, G, "GNSS PVT height 1-sigma"),
    Variable::param("gps_vel_sd", "m/s", 0.1, POSITIVE, G, "GNSS PVT velocity 1-sigma"),
    Variable::param("gps_pos_bias_sd", "m", 2.0, 0.0, G, "GNSS position bias 1-sigma"),
    Variable::param("gps_pos_bias_tau", "s", 600.0, 0.0, G, "GNSS position bias correlation time"),
    Variable::param("gnss_pr_sd", "m", 1.0, POSITIVE, G, "pseudorange noise 1-sigma"),
    Variable::param("gnss_prr_sd", "m/s", 0.05, POSITIVE, G, "pseudorange-rate noise 1-sigma"),
    Variable::param("gnss_pr_bias_sd", "m", 2.0, 0.0, G, "per-satellite pseudorange bias 1-sigma"),
    Variable::param("gnss_pr_bias_tau", "s", 600.0, 0.0, G, "pseudorange bias correlation time"),
    Variable::param("clock_bias_noise", "m/sqrt(s)", 0.1, 0.0, G, "receiver clock bias random-walk density"),
    Variable::param(
        "clock_drift_noise",
        "m/s/sqrt(s)",
        0.2,
        0.0,
        G,
        "receiver clock drift random-walk density",
    ),
    Variable::param("elevation_mask", "deg", 10.0, -90.0, 90.0, "satellites below it are not used"),
    Variable::param("lever_x", "m", 0.0, -100.0, 100.0, "GNSS antenna from the IMU, body x"),
    Variable::param("lever_y", "m", 0.0, -100.0, 100.0, "GNSS antenna from the IMU, body y"),
    Variable::param("lever_z", "m", 0.0, -100.0, 100.0, "GNSS antenna from the IMU, body z"),
    Variable::param("imu_mount_roll", "deg", 0.0, -180.0, 180.0, "IMU sensor axes relative to the body: roll (Z-Y-X)"),
    Variable::param("imu_mount_pitch", "deg", 0.0, -90.0, 90.0, "IMU sensor axes relative to the body: pitch"),
    Variable::param("imu_mount_yaw", "deg", 0.0, -360.0, 360.0, "IMU sensor axes relative to the body: yaw"),
    Variable::param(
        "imu_time_offset",
        "s",
        0.0,
        -2.0,
        2.0,
        "how late the IMU time stamps are against GNSS time (GNSS fused at its own time)",
    ),
    Variable::param(
        "gps_vel_latency",
        "s",
        0.0,
        0.0,
        1.0,
        "how much older the receiver's velocity is than its position (fused at its own time)",
    ),
    Variable::param_int("zupt_auto", 0, 0, 1, "1: detect standstill from the IMU and the GNSS speed, fuse ZUPT/ZARU"),
    Variable::param_int(
        "nhc",
        0,
        0,
        2,
        "1: land-vehicle constraint, zero lateral and vertical body velocity; 2: the same in a vehicle frame learned from the aided velocity (an uncalibrated mounting's boresight)",
    ),
    Variable::param("nhc_sd", "m/s", 0.1, POSITIVE, G, "1-sigma of the land-vehicle constraint"),
    Variable::param_plain("gate_sigma", 5.0, 0.0, 1000.0, "innovation gate in standard deviations, 0 = off")
        .tunable(),
    ]),
    // Inputs.
    (Group::ImuIncrements, &[
    Variable::input("imu_dtheta_x", "rad", "angular increment over [t, t+h], body x"),
    Variable::input("imu_dtheta_y", "rad", "angular increment over [t, t+h], body y"),
    Variable::input("imu_dtheta_z", "rad", "angular increment over [t, t+h], body z"),
    Variable::input("imu_dvel_x", "m/s", "specific-force increment over [t, t+h], body x"),
    Variable::input("imu_dvel_y", "m/s", "specific-force increment over [t, t+h], body y"),
    Variable::input("imu_dvel_z", "m/s", "specific-force increment over [t, t+h], body z"),
    ]),
    (Group::ImuRates, &[
    Variable::input("imu_gyro_x", "rad/s", "angular rate w.r.t. inertial space, body x"),
    Variable::input("imu_gyro_y", "rad/s", "angular rate w.r.t. inertial space, body y"),
    Variable::input("imu_gyro_z", "rad/s", "angular rate w.r.t. inertial space, body z"),
    Variable::input("imu_accel_x", "m/s2", "specific force, body x"),
    Variable::input("imu_accel_y", "m/s2", "specific force, body y"),
    Variable::input("imu_accel_z", "m/s2", "specific force, body z"),
    ]),
    (Group::ExternalPvt, &[
    Variable::input_int("gps_fix", "changes on every new PVT fix"),
    Variable::input("gps_lat", "deg", "GNSS antenna latitude"),
    Variable::input("gps_lon", "deg", "GNSS antenna longitude"),
    Variable::input("gps_alt", "m", "GNSS antenna ellipsoidal height"),
    Variable::input("gps_vn", "m/s", "GNSS north velocity"),
    Variable::input("gps_ve", "m/s", "GNSS east velocity"),
    Variable::input("gps_vd", "m/s", "GNSS down velocity"),
    ]),
    (Group::GnssSigmas, &[
    Variable::input("gps_sd_h", "m", "1-sigma of this fix, horizontal per axis, as reported (0 = gps_pos_sd)"),
    Variable::input("gps_sd_alt", "m", "1-sigma of this fix, vertical, as reported (0 = gps_alt_sd)"),
    Variable::input("gps_sd_vel", "m/s", "1-sigma of this fix's velocity per axis, as reported (0 = gps_vel_sd)"),
    ]),
    (Group::RawChannels, &[
    Variable::input_int("gnss_epoch", "changes on every new raw-measurement epoch"),
    ]),
    (Group::Zupt, &[
    Variable::input_bool("zupt", "the vehicle is known to be at rest"),
    ]),
    // Outputs.
    (Group::Solution, &[
    Variable::output("nav_lat", "deg", "latitude of the IMU"),
    Variable::output("nav_lon", "deg", "longitude of the IMU"),
    Variable::output("nav_alt", "m", "ellipsoidal height of the IMU"),
    Variable::output("nav_vn", "m/s", "north velocity"),
    Variable::output("nav_ve", "m/s", "east velocity"),
    Variable::output("nav_vd", "m/s", "down velocity"),
    Variable::output("nav_roll", "deg", "roll"),
    Variable::output("nav_pitch", "deg", "pitch"),
    Variable::output("nav_yaw", "deg", "yaw (true heading) in (-180, 180]"),
    ]),
    (Group::Sigmas, &[
    Variable::output("nav_sd_n", "m", "north position 1-sigma"),
    Variable::output("nav_sd_e", "m", "east position 1-sigma"),
    Variable::output("nav_sd_d", "m", "down position 1-sigma"),
    Variable::output("nav_sd_vn", "m/s", "north velocity 1-sigma"),
    Variable::output("nav_sd_ve", "m/s", "east velocity 1-sigma"),
    Variable::output("nav_sd_vd", "m/s", "down velocity 1-sigma"),
    Variable::output("nav_sd_roll", "deg", "roll 1-sigma"),
    Variable::output("nav_sd_pitch", "deg", "pitch 1-sigma"),
    Variable::output("nav_sd_yaw", "deg", "yaw 1-sigma"),
    ]),
    (Group::Biases, &[
    Variable::output("nav_gyro_bias_x", "rad/s", "estimated gyro bias, body x"),
    Variable::output("nav_gyro_bias_y", "rad/s", "estimated gyro bias, body y"),
    Variable::output("nav_gyro_bias_z", "rad/s", "estimated gyro bias, body z"),
    Variable::output("nav_accel_bias_x", "m/s2", "estimated accelerometer bias, body x"),
    Variable::output("nav_accel_bias_y", "m/s2", "estimated accelerometer bias, body y"),
    Variable::output("nav_accel_bias_z", "m/s2", "estimated accelerometer bias, body z"),
    ]),
    (Group::Clock, &[
    Variable::output("nav_clock_bias", "m", "estimated receiver clock bias"),
    Variable::output("nav_clock_drift", "m/s", "estimated receiver clock drift"),
    ]),
    (Group::Status, &[
    Variable::output_int("nav_status", "0 initializing, 1 aided, 2 coasting, 3 fault"),
    ]),
    (Group::GnssFix, &[
    Variable::output_bool("gnss_valid", "a GNSS-only fix was computed at the last epoch"),
    Variable::output("gnss_lat", "deg", "GNSS-only antenna latitude at the last epoch"),
    Variable::output("gnss_lon", "deg", "GNSS-only antenna longitude at the last epoch"),
    Variable::output("gnss_alt", "m", "GNSS-only antenna height at the last epoch"),
    Variable::output("gnss_vn", "m/s", "GNSS-only north velocity"),
    Variable::output("gnss_ve", "m/s", "GNSS-only east velocity"),
    Variable::output("gnss_vd", "m/s", "GNSS-only down velocity"),
    Variable::output_plain("gnss_pdop", "position dilution of precision"),
    Variable::output_plain("gnss_hdop", "horizontal dilution of precision"),
    Variable::output_plain("gnss_vdop", "vertical dilution of precision"),
    Variable::output_int("gnss_sats", "satellites in the GNSS-only fix"),
    ]),
    (Group::TightUpdate, &[
    Variable::output_int("sats_used", "satellites fused in the last tightly coupled update"),
    ]),
    (Group::Counters, &[
    Variable::output_int("meas_accepted", MEAS_ACCEPTED),
    Variable::output_int("meas_rejected", MEAS_REJECTED),
    Variable::output_int("imu_refused", "cumulative IMU samples refused as non-finite or impossible"),
    ]),
];

/// The variables of GNSS channel K (1-based), in [`CHANNEL_FIELDS`] order.
macro_rules! channel {
    ($k:literal) => {
        [
            Variable::input_bool(concat!("sv", $k, "_valid"), "channel holds a measurement this epoch"),
            Variable::input_int(concat!("sv", $k, "_prn"), "satellite PRN"),
            Variable::input(concat!("sv", $k, "_pr"), "m", "pseudorange, clock/iono/tropo corrected"),
            Variable::input(
                concat!("sv", $k, "_prr"),
                "m/s",
                "pseudorange rate, satellite clock drift corrected",
            ),
            Variable::input(concat!("sv", $k, "_x"), "m", "satellite ECEF x at transmission"),
            Variable::input(concat!("sv", $k, "_y"), "m", "satellite ECEF y at transmission"),
            Variable::input(concat!("sv", $k, "_z"), "m", "satellite ECEF z at transmission"),
            Variable::input(concat!("sv", $k, "_vx"), "m/s", "satellite ECEF velocity x"),
            Variable::input(concat!("sv", $k, "_vy"), "m/s", "satellite ECEF velocity y"),
            Variable::input(concat!("sv", $k, "_vz"), "m/s", "satellite ECEF velocity z"),
        ]
    };
}

const CHANNEL_TABLE: [[Variable; CHANNEL_FIELDS.len()]; CHANNELS] = [
    channel!(1),
    channel!(2),
    channel!(3),
    channel!(4),
    channel!(5),
    channel!(6),
    channel!(7),
    channel!(8),
    channel!(9),
    channel!(10),
    channel!(11),
    channel!(12),
];

/// `svK_system` of channel K (1-based), added after the channels so that every earlier value
/// reference stays what it was.
macro_rules! system {
    ($k:literal) => {
        Variable::input_int(
            concat!("sv", $k, "_system"),
            "GNSS system of the channel's satellite: 0 GPS, 1 Galileo (its range carries nav_isb)",
        )
    };
}

const SYSTEM_TABLE: [Variable; CHANNELS] = [
    system!(1),
    system!(2),
    system!(3),
    system!(4),
    system!(5),
    system!(6),
    system!(7),
    system!(8),
    system!(9),
    system!(10),
    system!(11),
    system!(12),
];

/// The variables after the channels' `svK_system`, in sections: a second GNSS system (Galileo)
/// in tight coupling, appended so that no earlier value reference moves.
#[rustfmt::skip]
const TAIL_SECTIONS: &[(Group, &[Variable])] = &[
    (Group::Parameters, &[
    Variable::param(
        "gnss_isb_sd",
        "m",
        30.0,
        0.0,
        G,
        "initial 1-sigma of the receiver's Galileo-minus-GPS time offset (inter-system bias)",
    ),
    Variable::param("gnss_isb_noise", "m/sqrt(s)", 0.01, 0.0, G, "inter-system bias random-walk density"),
    ]),
    (Group::Clock, &[
    Variable::output("nav_isb", "m", "estimated receiver Galileo-minus-GPS time offset (inter-system bias)"),
    ]),
    (Group::GnssSigmas, &[
    Variable::input_bool(
        "gps_vel_valid",
        "the fix carries a velocity (gps_vn/ve/vd); false = position only (NMEA GGA, RTKLIB without velocity \
         output): its velocity inputs are ignored and only its position is fused",
    )
    .starting_true(),
    ]),
];

/// Number of variables in `sections`.
const fn count(sections: &[(Group, &[Variable])]) -> usize {
    let mut n = 0;
    let mut s = 0;
    while s < sections.len() {
        n += sections[s].1.len();
        s += 1;
    }
    n
}

/// Number of variables before the channels (every section).
const SECTIONED: usize = count(SECTIONS);

/// Number of variables.
pub const N_VARIABLES: usize = SECTIONED + CHANNELS * (CHANNEL_FIELDS.len() + 1) + count(TAIL_SECTIONS);

/// Value reference of the first channel variable (`sv1_valid`).
pub const CHANNEL_BASE: usize = SECTIONED;

/// Value reference of `sv1_system`.
pub const SYSTEM_BASE: usize = SECTIONED + CHANNELS * CHANNEL_FIELDS.len();

/// Every variable; the value reference is the index. (The const table is for compile-time
/// lookups and the GUID; run-time code reads [`VARIABLES`].)
#[allow(clippy::large_const_arrays)] // needed at compile time; run-time code uses the static
pub const TABLE: [Variable; N_VARIABLES] = {
    let mut out = [SECTIONS[0].1[0]; N_VARIABLES];
    let mut i = place(&mut out, 0, SECTIONS);
    let mut k = 0;
    while k < CHANNELS {
        i = place(&mut out, i, &[(Group::RawChannels, &CHANNEL_TABLE[k])]);
        k += 1;
    }
    i = place(&mut out, i, &[(Group::RawChannels, &SYSTEM_TABLE)]);
    i = place(&mut out, i, TAIL_SECTIONS);
    assert!(i == N_VARIABLES);
    out
};

/// Copy the variables of `sections` into `out` from index `i`, each with its section's group;
/// the index after them.
const fn place(out: &mut [Variable; N_VARIABLES], mut i: usize, sections: &[(Group, &[Variable])]) -> usize {
    let mut s = 0;
    while s < sections.len() {
        let (group, vars) = sections[s];
        let mut j = 0;
        while j < vars.len() {
            out[i] = vars[j];
            out[i].group = group;
            i += 1;
            j += 1;
        }
        s += 1;
    }
    i
}

/// Every variable; the value reference is the index.
pub static VARIABLES: [Variable; N_VARIABLES] = TABLE;

/// What fmi2Get/fmi2Set check of a variable on every call: its type, causality and variability.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Access {
    /// Base type.
    pub ty: VarType,
    /// Causality.
    pub causality: Causality,
    /// Variability.
    pub variability: Variability,
}

/// [`Access`] of every variable, by value reference: one small array instead of the table's
/// large entries, for the checks a master's every call makes.
pub static ACCESS: [Access; N_VARIABLES] = {
    let v = &TABLE[0];
    let mut t = [Access { ty: v.ty, causality: v.causality, variability: v.variability }; N_VARIABLES];
    let mut i = 0;
    while i < N_VARIABLES {
        let v = &TABLE[i];
        t[i] = Access { ty: v.ty, causality: v.causality, variability: v.variability };
        i += 1;
    }
    t
};

const fn same(a: &str, b: &str) -> bool {
    let (a, b) = (a.as_bytes(), b.as_bytes());
    if a.len() != b.len() {
        return false;
    }
    let mut i = 0;
    while i < a.len() {
        if a[i] != b[i] {
            return false;
        }
        i += 1;
    }
    true
}

/// Value reference of a variable by name; a name not in the table fails to compile when used
/// in a constant.
pub const fn vr(name: &str) -> usize {
    let mut i = 0;
    while i < N_VARIABLES {
        if same(TABLE[i].name, name) {
            return i;
        }
        i += 1;
    }
    panic!("unknown variable name")
}

/// Value reference of a variable by name, evaluated at compile time (a misspelt name does not
/// compile, and no name is searched for at run time).
#[macro_export]
macro_rules! vr {
    ($name:literal) => {{
        const VR: usize = $crate::fmi2::variables::vr($name);
        VR
    }};
}

/// Value reference of field `field` (index into [`CHANNEL_FIELDS`]) of channel `k` (0-based).
pub const fn channel_vr(k: usize, field: usize) -> usize {
    CHANNEL_BASE + k * CHANNEL_FIELDS.len() + field
}

/// Value reference of `svK_system` of channel `k` (0-based).
pub const fn system_vr(k: usize) -> usize {
    SYSTEM_BASE + k
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_and_channels_are_where_channel_vr_says() {
        for (i, a) in VARIABLES.iter().enumerate() {
            for b in &VARIABLES[i + 1..] {
                assert_ne!(a.name, b.name);
            }
        }
        for k in 0..CHANNELS {
            for (f, field) in CHANNEL_FIELDS.iter().enumerate() {
                assert_eq!(VARIABLES[channel_vr(k, f)].name, format!("sv{}_{}", k + 1, field));
            }
            assert_eq!(VARIABLES[system_vr(k)].name, format!("sv{}_system", k + 1));
        }
    }

    #[test]
    fn every_unit_is_declared_and_every_non_output_has_a_start() {
        for v in &VARIABLES {
            if let Some(u) = v.unit {
                assert!(UNITS.iter().any(|d| d.name == u), "{}: unit {u}", v.name);
                assert_eq!(v.ty, VarType::Real);
            }
            assert_eq!(v.start.is_some(), v.causality != Causality::Output, "{}", v.name);
            if let (Some(s), Some(lo), Some(hi)) = (v.start, v.min, v.max) {
                assert!(lo <= s && s <= hi, "{}", v.name);
            }
            if v.ty != VarType::Real {
                assert!(matches!(
                    v.variability,
                    Variability::Discrete | Variability::Fixed | Variability::Tunable
                ));
            }
        }
    }

    /// Names of the contract (`../shared/interface.md`), kept apart from the table on purpose:
    /// the one independent list of variable names, so that renaming a contract variable in the
    /// table fails here.
    const CONTRACT_NAMES: [&str; 19] = [
        "mode",
        "imu_input",
        "gate_sigma",
        "imu_dvel_z",
        "gps_fix",
        "sv12_vz",
        "zupt",
        "nav_yaw",
        "nav_status",
        "gnss_valid",
        "gnss_vdop",
        "meas_rejected",
        "nav_clock_drift",
        "imu_mount_yaw",
        "align_speed",
        "imu_time_offset",
        "zupt_auto",
        "nhc_sd",
        "gps_sd_vel",
    ];

    #[test]
    fn contract_names_exist() {
        for n in CONTRACT_NAMES {
            assert_eq!(VARIABLES[vr(n)].name, n);
        }
    }
}
