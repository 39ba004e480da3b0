//! Two-sided consistency of the loosely coupled filter on a matched error model: the mean
//! squared normalized error (error / reported 1-sigma) of position, velocity and attitude over
//! a small Monte Carlo must be near 1 from both sides, so a filter that inflates its sigmas
//! fails as well as one that is overconfident. (The Python tests' ">= 98 % inside 3 sigma"
//! checks are one-sided.) Matched model: the simulated errors are drawn from the very model the
//! filter is told (initial errors from P0, IMU white noise and constant biases, GNSS white noise
//! and Gauss-Markov position bias), so this shows consistency, not robustness.

#![allow(missing_docs)]

use super::scene;

use gpsins::earth::{Geodetic, Radii};
use gpsins::ins::ImuIncrement;
use gpsins::navigator::{Aiding, Mode, Navigator, PvtFix, Solution};
use nalgebra::Vector3;
use scene::{DT, STEPS_PER_EPOCH};

/// A small deterministic normal generator (splitmix64 + Box-Muller).
struct Normal(u64);

impl Normal {
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn next(&mut self) -> f64 {
        let (u, v) = (self.uniform().max(1e-300), self.uniform());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
    fn vec(&mut self, sd: Vector3<f64>) -> Vector3<f64> {
        Vector3::new(self.next() * sd.x, self.next() * sd.y, self.next() * sd.z)
    }
}

fn displaced(p: &Geodetic, d: &Vector3<f64>) -> Geodetic {
    let r = Radii::at(p.lat);
    Geodetic::new(
        p.lat + d.x / (r.meridian + p.alt),
        p.lon + d.y / ((r.transverse + p.alt) * p.lat.cos()),
        p.alt - d.z,
    )
}

/// Sums of squared normalized errors (position, velocity, attitude) and their count.
#[derive(Default)]
struct Nees {
    sum: [f64; 3],
    n: f64,
}

impl Nees {
    fn add(&mut self, s: &Solution, t: f64) {
        let truth = scene::truth(t);
        let r = Radii::at(truth.pos.lat);
        let dp = Vector3::new(
            (s.lat - truth.pos.lat) * (r.meridian + truth.pos.alt),
            (s.lon - truth.pos.lon) * (r.transverse + truth.pos.alt) * truth.pos.lat.cos(),
            truth.pos.alt - s.alt,
        );
        let e = truth.euler();
        let da = s.rpy - Vector3::new(e.roll, e.pitch, e.yaw);
        let dv = s.v_ned - truth.v_ned;
        for (k, (err, sd)) in [(dp, s.pos_sd), (dv, s.vel_sd), (da, s.att_sd)].iter().enumerate() {
            self.sum[k] += err.component_div(sd).norm_squared() / 3.0;
        }
        self.n += 1.0;
    }
}

/// One run of 60 s with seed `seed`, sampled every 15 s.
fn run(seed: u64, nees: &mut Nees) {
    let mut rng = Normal(seed);
    let mut c = scene::config(Mode::Loose);
    let s = c.sensors;
    let truth0 = scene::truth(0.0);
    c.init.pos = displaced(&truth0.pos, &rng.vec(Vector3::repeat(s.init_pos_sd)));
    c.init.v_ned = truth0.v_ned + rng.vec(Vector3::repeat(s.init_vel_sd));
    let tilt = rng.vec(Vector3::new(s.init_att_sd, s.init_att_sd, s.init_yaw_sd));
    (c.init.euler.roll, c.init.euler.pitch, c.init.euler.yaw) =
        (c.init.euler.roll + tilt.x, c.init.euler.pitch + tilt.y, c.init.euler.yaw + tilt.z);
    let accel_bias = rng.vec(Vector3::repeat(s.accel_bias_sd));
    let gyro_bias = rng.vec(Vector3::repeat(s.gyro_bias_sd));
    // GNSS: white noise of the parameters, position bias Gauss-Markov (vertical scaled as the
    // white noise is, as the filter's external-fix model says).
    let ratio = s.gps_alt_sd / s.gps_pos_sd;
    let bias_sd = Vector3::new(s.gps_pos_bias_sd, s.gps_pos_bias_sd, s.gps_pos_bias_sd * ratio);
    let white_sd = Vector3::new(s.gps_pos_sd, s.gps_pos_sd, s.gps_alt_sd);
    let mut gps_bias = rng.vec(bias_sd);
    let phi = (-1.0 / s.gps_pos_bias_tau).exp();
    let mut nav = Navigator::new(c).expect("valid configuration");
    let exact = scene::imu();
    let (sd_dv, sd_dth) = (s.accel_noise * DT.sqrt(), s.gyro_noise * DT.sqrt());
    for k in 0..60 {
        let t = k as f64;
        let truth = scene::truth(t);
        let pos = displaced(&truth.pos, &(gps_bias + rng.vec(white_sd)));
        let v_ned = truth.v_ned + rng.vec(Vector3::repeat(s.gps_vel_sd));
        gps_bias = gps_bias * phi + rng.vec(bias_sd * (1.0 - phi * phi).sqrt());
        let mut aiding = Aiding { pvt: Some(PvtFix::new(pos, v_ned, [0.0; 3])), ..Default::default() };
        for _ in 0..STEPS_PER_EPOCH {
            let imu = ImuIncrement {
                dtheta: exact.dtheta + gyro_bias * DT + rng.vec(Vector3::repeat(sd_dth)),
                dvel: exact.dvel + accel_bias * DT + rng.vec(Vector3::repeat(sd_dv)),
                dt: DT,
            };
            nav.step(&imu, &aiding);
            aiding = Aiding::default();
        }
        if (k + 1) % 15 == 0 {
            nees.add(&nav.solution(), t + 1.0);
        }
    }
}

#[test]
fn normalized_errors_are_near_one_from_both_sides() {
    let mut nees = Nees::default();
    for seed in 0..16 {
        run(seed, &mut nees);
    }
    for (k, name) in ["position", "velocity", "attitude"].iter().enumerate() {
        let mean = nees.sum[k] / nees.n;
        eprintln!("{name}: mean squared normalized error {mean:.3}");
        // 16 runs x 3 axes, samples within a run correlated: about 48 independent squares, so
        // the mean is 1 +- 0.2 (1 sigma). Measured 1.08, 1.19, 1.12; [0.6, 1.7] fails with the
        // sigmas x1.5 (tried: 0.48-0.53) or x0.7.
        assert!((0.6..1.7).contains(&mean), "{name}: {mean:.3} (1 if consistent)");
    }
}
