//! The mapping between the FMI value array and the navigator's API: parameters to a
//! configuration, inputs to an IMU sample and aiding, the solution to outputs. Unit conversions
//! (degrees at the interface, radians inside) happen here and only here.

use super::variables::{channel_vr, system_vr, CHANNELS, CHANNEL_FIELDS, N_VARIABLES};
use crate::attitude::Euler;
use crate::earth::{Geodetic, GravityModel};
use crate::gnss::{RawEpoch, SatObs};
use crate::ins::ImuIncrement;
use crate::navigator::{
    Aiding, Alignment, ConfigError, ImuInput, InitialState, Mode, NavConfig, PvtFix, SensorModel, Solution,
    Velocity,
};
use crate::vr;
use nalgebra::Vector3;

/// All variable values, indexed by value reference (integers and booleans as exact doubles).
pub type Values = [f64; N_VARIABLES];

fn get(v: &Values, name_vr: usize) -> f64 {
    v[name_vr]
}

fn int_param(v: &Values, r: usize, name: &'static str, lo: i32, hi: i32) -> Result<i32, ConfigError> {
    let x = v[r];
    if x >= lo as f64 && x <= hi as f64 && x.fract() == 0.0 {
        Ok(x as i32)
    } else {
        Err(ConfigError { name, reason: format!("{x} is outside [{lo}, {hi}]") })
    }
}

fn vec3(v: &Values, x: usize) -> Vector3<f64> {
    Vector3::new(v[x], v[x + 1], v[x + 2])
}

/// The navigator configuration described by the parameters.
pub fn config(v: &Values) -> Result<NavConfig, ConfigError> {
    let mode = Mode::from_code(int_param(v, vr!("mode"), "mode", 0, 3)?).expect("range checked");
    let imu_input = match int_param(v, vr!("imu_input"), "imu_input", 0, 1)? {
        0 => ImuInput::Increments,
        _ => ImuInput::Rates,
    };
    let gravity = match int_param(v, vr!("gravity_model"), "gravity_model", 0, 1)? {
        0 => GravityModel::Normal,
        _ => GravityModel::J2,
    };
    let align = Alignment::from_code(int_param(v, vr!("align"), "align", 0, 2)?).expect("range checked");
    let d = f64::to_radians;
    let init = InitialState {
        pos: Geodetic::new(d(get(v, vr!("init_lat"))), d(get(v, vr!("init_lon"))), get(v, vr!("init_alt"))),
        v_ned: vec3(v, vr!("init_vn")),
        euler: Euler {
            roll: d(get(v, vr!("init_roll"))),
            pitch: d(get(v, vr!("init_pitch"))),
            yaw: d(get(v, vr!("init_yaw"))),
        },
    };
    let sensors = SensorModel {
        init_pos_sd: get(v, vr!("init_pos_sd")),
        init_vel_sd: get(v, vr!("init_vel_sd")),
        init_att_sd: d(get(v, vr!("init_att_sd"))),
        init_yaw_sd: d(get(v, vr!("init_yaw_sd"))),
        gyro_noise: get(v, vr!("imu_gyro_noise")),
        accel_noise: get(v, vr!("imu_accel_noise")),
        gyro_bias_sd: get(v, vr!("imu_gyro_bias_sd")),
        accel_bias_sd: get(v, vr!("imu_accel_bias_sd")),
        gyro_bias_tau: get(v, vr!("imu_gyro_bias_tau")),
        accel_bias_tau: get(v, vr!("imu_accel_bias_tau")),
        gps_pos_sd: get(v, vr!("gps_pos_sd")),
        gps_alt_sd: get(v, vr!("gps_alt_sd")),
        gps_vel_sd: get(v, vr!("gps_vel_sd")),
        gps_pos_bias_sd: get(v, vr!("gps_pos_bias_sd")),
        gps_pos_bias_tau: get(v, vr!("gps_pos_bias_tau")),
        pr_sd: get(v, vr!("gnss_pr_sd")),
        prr_sd: get(v, vr!("gnss_prr_sd")),
        pr_bias_sd: get(v, vr!("gnss_pr_bias_sd")),
        pr_bias_tau: get(v, vr!("gnss_pr_bias_tau")),
        clock_bias_noise: get(v, vr!("clock_bias_noise")),
        clock_drift_noise: get(v, vr!("clock_drift_noise")),
        isb_sd: get(v, vr!("gnss_isb_sd")),
        isb_noise: get(v, vr!("gnss_isb_noise")),
    };
    let nhc = int_param(v, vr!("nhc"), "nhc", 0, 2)?;
    Ok(NavConfig {
        mode,
        imu_input,
        gravity,
        init,
        align,
        align_time: get(v, vr!("align_time")),
        align_speed: get(v, vr!("align_speed")),
        imu_mount: Euler {
            roll: d(get(v, vr!("imu_mount_roll"))),
            pitch: d(get(v, vr!("imu_mount_pitch"))),
            yaw: d(get(v, vr!("imu_mount_yaw"))),
        },
        imu_time_offset: get(v, vr!("imu_time_offset")),
        gps_vel_latency: get(v, vr!("gps_vel_latency")),
        zupt_auto: int_param(v, vr!("zupt_auto"), "zupt_auto", 0, 1)? == 1,
        nhc_sd: (nhc >= 1).then(|| get(v, vr!("nhc_sd"))),
        nhc_learn_frame: nhc == 2,
        sensors,
        elevation_mask: d(get(v, vr!("elevation_mask"))),
        lever_arm: vec3(v, vr!("lever_x")),
        gate_sigma: get(v, vr!("gate_sigma")),
    })
}

/// The IMU sample over `[t, t + h]` from the inputs.
pub fn imu(v: &Values, input: ImuInput, h: f64) -> ImuIncrement {
    match input {
        ImuInput::Increments => {
            ImuIncrement { dtheta: vec3(v, vr!("imu_dtheta_x")), dvel: vec3(v, vr!("imu_dvel_x")), dt: h }
        }
        ImuInput::Rates => {
            ImuIncrement::from_rates(vec3(v, vr!("imu_gyro_x")), vec3(v, vr!("imu_accel_x")), h)
        }
    }
}

/// Last seen values of the GNSS counters: a measurement is new when its counter changes.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Counters {
    gps_fix: f64,
    gnss_epoch: f64,
}

impl Counters {
    /// Counters at their start values (a first fix must change them).
    pub fn from_values(v: &Values) -> Self {
        Counters { gps_fix: v[vr!("gps_fix")], gnss_epoch: v[vr!("gnss_epoch")] }
    }
}

/// The aiding inputs valid at `t`; GNSS measurements only when their counter changed.
pub fn aiding(v: &Values, last: &mut Counters) -> Aiding {
    let d = f64::to_radians;
    let pvt = (v[vr!("gps_fix")] != last.gps_fix).then(|| PvtFix {
        pos: Geodetic::new(d(v[vr!("gps_lat")]), d(v[vr!("gps_lon")]), v[vr!("gps_alt")]),
        v_ned: vec3(v, vr!("gps_vn")),
        sd: [v[vr!("gps_sd_h")], v[vr!("gps_sd_alt")], v[vr!("gps_sd_vel")]],
        velocity: if v[vr!("gps_vel_valid")] != 0.0 { Velocity::Measured } else { Velocity::Absent },
    });
    // The raw epoch (about 1 kB) is written into the aiding only at an epoch: built apart
    // as an `Option` and moved in, it would be copied whole at every step.
    let epoch = v[vr!("gnss_epoch")] != last.gnss_epoch;
    let mut aiding = Aiding { zupt: v[vr!("zupt")] != 0.0, pvt, raw: None };
    if epoch {
        aiding.raw = Some(raw_epoch(v));
    }
    *last = Counters::from_values(v);
    aiding
}

/// The raw channels of the inputs.
fn raw_epoch(v: &Values) -> RawEpoch {
    let mut e = RawEpoch::default();
    // Field positions in CHANNEL_FIELDS: valid, prn, pr, prr, x, y, z, vx, vy, vz.
    const _: () = assert!(CHANNEL_FIELDS.len() == 10);
    for k in 0..CHANNELS {
        let at = |f: usize| v[channel_vr(k, f)];
        if at(0) != 0.0 {
            e.channels[k] = Some(SatObs {
                system: v[system_vr(k)] as i32,
                prn: at(1) as i32,
                pr: at(2),
                prr: at(3),
                pos: Vector3::new(at(4), at(5), at(6)),
                vel: Vector3::new(at(7), at(8), at(9)),
            });
        }
    }
    e
}

/// Write a solution into the outputs.
pub fn write_solution(v: &mut Values, s: &Solution) {
    let deg = f64::to_degrees;
    v[vr!("nav_lat")] = deg(s.lat);
    v[vr!("nav_lon")] = deg(s.lon);
    v[vr!("nav_alt")] = s.alt;
    put3(v, vr!("nav_vn"), &s.v_ned);
    put3(v, vr!("nav_roll"), &s.rpy.map(deg));
    put3(v, vr!("nav_sd_n"), &s.pos_sd);
    put3(v, vr!("nav_sd_vn"), &s.vel_sd);
    put3(v, vr!("nav_sd_roll"), &s.att_sd.map(deg));
    put3(v, vr!("nav_gyro_bias_x"), &s.gyro_bias);
    put3(v, vr!("nav_accel_bias_x"), &s.accel_bias);
    v[vr!("nav_clock_bias")] = s.clock[0];
    v[vr!("nav_clock_drift")] = s.clock[1];
    v[vr!("nav_isb")] = s.isb;
    v[vr!("nav_status")] = s.status as i32 as f64;
    v[vr!("sats_used")] = s.sats_used as f64;
    v[vr!("meas_accepted")] = s.meas_accepted as f64;
    v[vr!("meas_rejected")] = s.meas_rejected as f64;
    v[vr!("imu_refused")] = s.imu_refused as f64;
    let g = &s.gnss;
    v[vr!("gnss_valid")] = if g.valid { 1.0 } else { 0.0 };
    v[vr!("gnss_lat")] = deg(g.lat);
    v[vr!("gnss_lon")] = deg(g.lon);
    v[vr!("gnss_alt")] = g.alt;
    put3(v, vr!("gnss_vn"), &g.v_ned);
    v[vr!("gnss_pdop")] = g.dop[0];
    v[vr!("gnss_hdop")] = g.dop[1];
    v[vr!("gnss_vdop")] = g.dop[2];
    v[vr!("gnss_sats")] = g.sats as f64;
}

fn put3(v: &mut Values, at: usize, x: &Vector3<f64>) {
    v[at] = x.x;
    v[at + 1] = x.y;
    v[at + 2] = x.z;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmi2::variables::VARIABLES;

    // The bindings read consecutive value references for vectors: check the table's order.
    #[test]
    fn vector_variables_are_consecutive() {
        for base in [
            "init_vn",
            "imu_dtheta_x",
            "imu_dvel_x",
            "imu_gyro_x",
            "imu_accel_x",
            "lever_x",
            "gps_sd_h",
            "nav_vn",
            "nav_roll",
            "nav_sd_n",
            "nav_sd_vn",
            "nav_sd_roll",
            "nav_gyro_bias_x",
            "nav_accel_bias_x",
        ] {
            let r = crate::fmi2::variables::vr(base);
            let stem = &base[..base.len() - 1];
            let names: Vec<_> = (0..3).map(|i| VARIABLES[r + i].name).collect();
            let ok = names == [format!("{stem}x"), format!("{stem}y"), format!("{stem}z")]
                || names == ["init_vn", "init_ve", "init_vd"]
                || names == ["nav_vn", "nav_ve", "nav_vd"]
                || names == ["nav_roll", "nav_pitch", "nav_yaw"]
                || names == ["nav_sd_n", "nav_sd_e", "nav_sd_d"]
                || names == ["nav_sd_vn", "nav_sd_ve", "nav_sd_vd"]
                || names == ["nav_sd_roll", "nav_sd_pitch", "nav_sd_yaw"]
                || names == ["gps_vn", "gps_ve", "gps_vd"]
                || names == ["gps_sd_h", "gps_sd_alt", "gps_sd_vel"]
                || names == ["gnss_vn", "gnss_ve", "gnss_vd"];
            assert!(ok, "{base}: {names:?}");
        }
    }

    #[test]
    fn defaults_give_a_valid_config_and_bad_integers_are_named() {
        let mut v = started();
        assert!(config(&v).is_ok());
        v[vr!("mode")] = 7.0;
        let e = config(&v).unwrap_err();
        assert_eq!(e.name, "mode");
        assert!(e.to_string().contains("[0, 3]"));
    }

    /// Every variable at its start value.
    fn started() -> Values {
        let mut v: Values = [0.0; N_VARIABLES];
        for (i, var) in VARIABLES.iter().enumerate() {
            v[i] = var.start.unwrap_or(0.0);
        }
        v
    }

    /// Reading the aiding at a step, an epoch's twelve channels and a fix included, allocates
    /// nothing (the raw epoch lives in the aiding itself; see `no_allocation` for the step).
    #[test]
    fn the_aiding_of_an_epoch_is_read_without_allocating() {
        let mut v = started();
        let mut last = Counters::from_values(&v);
        for k in 0..CHANNELS {
            v[channel_vr(k, 0)] = 1.0;
            v[channel_vr(k, 1)] = (k + 1) as f64;
            v[channel_vr(k, 2)] = 2.2e7 + k as f64;
        }
        v[vr!("gnss_epoch")] += 1.0;
        v[vr!("gps_fix")] += 1.0;
        let mut aiding = Aiding::default();
        let n = crate::alloc_count::allocations_in(|| aiding = super::aiding(&v, &mut last));
        assert_eq!(n, 0);
        let raw = aiding.raw.expect("a new epoch");
        assert_eq!(raw.channels.iter().flatten().count(), CHANNELS);
        assert_eq!(raw.channels[3].expect("valid").pr, 2.2e7 + 3.0);
        assert!(aiding.pvt.is_some());
    }

    /// `gps_vel_valid` starts true (a fix with a velocity, as before the input existed);
    /// false makes the next fix position-only.
    #[test]
    fn gps_vel_valid_says_whether_a_fix_has_a_velocity() {
        let mut v = started();
        let mut last = Counters::from_values(&v);
        v[vr!("gps_fix")] += 1.0;
        assert_eq!(super::aiding(&v, &mut last).pvt.expect("a new fix").velocity, Velocity::Measured);
        v[vr!("gps_fix")] += 1.0;
        v[vr!("gps_vel_valid")] = 0.0;
        assert_eq!(super::aiding(&v, &mut last).pvt.expect("a new fix").velocity, Velocity::Absent);
    }
}
