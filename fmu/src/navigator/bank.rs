//! The filter of the chosen mode with its state layout: 18 states for the loosely coupled and
//! uncoupled modes (and the covariance-only free-inertial mode), 30 for tight coupling.

use super::config::{Mode, NavConfig, SensorModel};
use super::filter::{Filter, InsError, COVARIANCE_INTERVAL, FREE_INERTIAL_COVARIANCE_INTERVAL};
use super::sigma_now::Sigmas;
use crate::filter::gauss_markov;
use crate::filter::layout::{
    ATT, BA, BG, CLOCK_BIAS, CLOCK_DRIFT, GPS_BIAS, ISB, LOOSE_N, POS, PR_BIAS, PR_CHANNELS, TIGHT_N, VEL,
};
use crate::ins::{NavState, StepKinematics};
use nalgebra::SVector;

/// Initial variances of the 15 INS error states.
fn core_p0<const N: usize>(s: &SensorModel, p0: &mut SVector<f64, N>) {
    for i in 0..3 {
        p0[POS + i] = s.init_pos_sd.powi(2);
        p0[VEL + i] = s.init_vel_sd.powi(2);
        p0[BA + i] = s.accel_bias_sd.powi(2);
        p0[BG + i] = s.gyro_bias_sd.powi(2);
    }
    p0[ATT] = s.init_att_sd.powi(2);
    p0[ATT + 1] = s.init_att_sd.powi(2);
    p0[ATT + 2] = s.init_yaw_sd.powi(2);
}

/// The filter of a mode.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Bank {
    /// 18 states: INS + GNSS position bias (modes 0, 1, 2).
    Loose(Box<Filter<LOOSE_N>>),
    /// 30 states: INS + clock bias and drift + 12 pseudorange biases + the Galileo-minus-GPS
    /// receiver time offset (mode 3).
    Tight(Box<Filter<TIGHT_N>>),
}

/// Initial clock-bias 1-sigma before the first fix (m): a receiver steers within 1 ms.
pub const CLOCK_BIAS_SD0: f64 = 3.0e5;
/// Initial clock-drift 1-sigma before the first fix (m/s).
pub const CLOCK_DRIFT_SD0: f64 = 300.0;

impl Bank {
    /// The filter for `c.mode`.
    pub fn new(c: &NavConfig) -> Bank {
        let s = &c.sensors;
        if c.mode == Mode::Tight {
            let mut p0 = SVector::<f64, TIGHT_N>::zeros();
            core_p0(s, &mut p0);
            p0[CLOCK_BIAS] = CLOCK_BIAS_SD0.powi(2);
            p0[CLOCK_DRIFT] = CLOCK_DRIFT_SD0.powi(2);
            let (rate, q_pr) = gauss_markov(s.pr_bias_sd, s.pr_bias_tau);
            let mut diag = SVector::<f64, TIGHT_N>::zeros();
            let mut q = SVector::<f64, TIGHT_N>::zeros();
            q[CLOCK_BIAS] = s.clock_bias_noise.powi(2);
            q[CLOCK_DRIFT] = s.clock_drift_noise.powi(2);
            p0[ISB] = s.isb_sd.powi(2);
            q[ISB] = s.isb_noise.powi(2);
            for k in 0..PR_CHANNELS {
                p0[PR_BIAS + k] = s.pr_bias_sd.powi(2);
                diag[PR_BIAS + k] = rate;
                q[PR_BIAS + k] = q_pr;
            }
            let coupling = Some((CLOCK_BIAS, CLOCK_DRIFT, 1.0));
            Bank::Tight(Box::new(Filter::new(s, p0, diag, coupling, q, COVARIANCE_INTERVAL)))
        } else {
            let mut p0 = SVector::<f64, LOOSE_N>::zeros();
            core_p0(s, &mut p0);
            let (rate, q_b) = gauss_markov(s.gps_pos_bias_sd, s.gps_pos_bias_tau);
            let mut diag = SVector::<f64, LOOSE_N>::zeros();
            let mut q = SVector::<f64, LOOSE_N>::zeros();
            for i in 0..3 {
                p0[GPS_BIAS + i] = s.gps_pos_bias_sd.powi(2);
                diag[GPS_BIAS + i] = rate;
                q[GPS_BIAS + i] = q_b;
            }
            let interval = if c.mode == Mode::FreeInertial {
                FREE_INERTIAL_COVARIANCE_INTERVAL
            } else {
                COVARIANCE_INTERVAL
            };
            Bank::Loose(Box::new(Filter::new(s, p0, diag, None, q, interval)))
        }
    }

    /// Set the attitude variances after an alignment (tilt, heading, rad).
    pub fn set_attitude_sd(&mut self, tilt: f64, yaw: f64) {
        fn set<const N: usize>(f: &mut Filter<N>, tilt: f64, yaw: f64) {
            f.reset_state(ATT, 0.0, tilt * tilt);
            f.reset_state(ATT + 1, 0.0, tilt * tilt);
            f.reset_state(ATT + 2, 0.0, yaw * yaw);
        }
        match self {
            Bank::Loose(f) => set(f, tilt, yaw),
            Bank::Tight(f) => set(f, tilt, yaw),
        }
    }

    /// Predict over one step.
    pub fn predict(&mut self, state: &NavState, k: &StepKinematics) {
        match self {
            Bank::Loose(f) => f.predict(state, k),
            Bank::Tight(f) => f.predict(state, k),
        }
    }

    /// The INS error estimate (see [`Filter::ins_error`]).
    pub fn ins_error(&self) -> InsError {
        match self {
            Bank::Loose(f) => f.ins_error(),
            Bank::Tight(f) => f.ins_error(),
        }
    }

    /// The INS error estimate, removed from the filter (see [`Filter::take_ins_error`]).
    pub fn take_ins_error(&mut self) -> Option<InsError> {
        match self {
            Bank::Loose(f) => f.take_ins_error(),
            Bank::Tight(f) => f.take_ins_error(),
        }
    }

    /// Position, velocity 1-sigma and attitude covariance.
    pub fn sd(&self) -> Sigmas {
        match self {
            Bank::Loose(f) => f.sd(),
            Bank::Tight(f) => f.sd(),
        }
    }

    /// True when the filter is finite and its position uncertainty is not absurd.
    pub fn healthy(&self) -> bool {
        match self {
            Bank::Loose(f) => f.healthy(),
            Bank::Tight(f) => f.healthy(),
        }
    }
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use crate::attitude::{Euler, Quat};
    use crate::earth::{Geodetic, GravityModel};
    use crate::filter::layout::CORE;
    use crate::navigator::config::{Alignment, ImuInput, InitialState, Mode};
    use nalgebra::Vector3;

    /// A sensor model for the navigator's unit tests.
    pub fn sensors() -> SensorModel {
        SensorModel {
            init_pos_sd: 5.0,
            init_vel_sd: 0.5,
            init_att_sd: 0.01,
            init_yaw_sd: 0.02,
            gyro_noise: 1e-5,
            accel_noise: 1e-3,
            gyro_bias_sd: 5e-6,
            accel_bias_sd: 1e-3,
            gyro_bias_tau: 0.0,
            accel_bias_tau: 0.0,
            gps_pos_sd: 3.0,
            gps_alt_sd: 5.0,
            gps_vel_sd: 0.1,
            gps_pos_bias_sd: 2.0,
            gps_pos_bias_tau: 600.0,
            pr_sd: 1.0,
            prr_sd: 0.05,
            pr_bias_sd: 2.0,
            pr_bias_tau: 600.0,
            clock_bias_noise: 0.1,
            clock_drift_noise: 0.2,
            isb_sd: 30.0,
            isb_noise: 0.01,
        }
    }

    /// A configuration for `mode` at rest, level, heading north.
    pub fn config(mode: Mode) -> NavConfig {
        let s = sensors();
        let init = InitialState {
            pos: Geodetic::new(0.5, 0.2, 100.0),
            v_ned: Vector3::zeros(),
            euler: Euler { roll: 0.0, pitch: 0.0, yaw: 0.0 },
        };
        NavConfig {
            mode,
            imu_input: ImuInput::Increments,
            gravity: GravityModel::Normal,
            init,
            align: Alignment::None,
            align_speed: 3.0,
            imu_mount: Euler { roll: 0.0, pitch: 0.0, yaw: 0.0 },
            imu_time_offset: 0.0,
            gps_vel_latency: 0.0,
            zupt_auto: false,
            nhc_sd: None,
            align_time: 60.0,
            sensors: s,
            elevation_mask: 0.17,
            lever_arm: Vector3::zeros(),
            gate_sigma: 5.0,
        }
    }

    #[test]
    fn an_alignment_sets_the_attitude_variances_and_clears_their_correlations() {
        for mode in [Mode::Loose, Mode::Tight] {
            let mut b = Bank::new(&config(mode));
            b.set_attitude_sd(2e-3, 3e-2);
            let (_, _, att) = b.sd();
            assert!((att[(0, 0)] - 4e-6).abs() < 1e-18 && (att[(1, 1)] - 4e-6).abs() < 1e-18, "{att}");
            assert!((att[(2, 2)] - 9e-4).abs() < 1e-16, "{att}");
            assert!(att[(0, 1)] == 0.0 && att[(0, 2)] == 0.0 && att[(1, 2)] == 0.0);
        }
    }

    /// Closed-loop feedback takes the estimate out of the filter: what `take_ins_error`
    /// returns is the error the filter held, and after it the filter holds none.
    #[test]
    fn taking_the_ins_error_empties_the_filter() {
        for mode in [Mode::Loose, Mode::Tight] {
            let mut b = Bank::new(&config(mode));
            assert_eq!(b.take_ins_error(), None, "{mode:?}: nothing to take at the start");
            let set = |f: &mut [f64]| {
                f[POS] = 3.0;
                f[VEL + 1] = -0.2;
                f[BA + 2] = 1e-3;
            };
            match &mut b {
                Bank::Loose(f) => set(f.ekf.x.as_mut_slice()),
                Bank::Tight(f) => set(f.ekf.x.as_mut_slice()),
            }
            let (nav, ba, _) = b.take_ins_error().expect("an estimate");
            assert_eq!((nav[POS], nav[VEL + 1], ba[2]), (3.0, -0.2, 1e-3), "{mode:?}");
            assert_eq!(b.take_ins_error(), None, "{mode:?}: taken");
            assert!(b.ins_error().0.iter().all(|v| *v == 0.0));
        }
    }

    /// Healthy: finite, and no position variance absurd (1-sigma over 1e7 m) on any axis.
    #[test]
    fn health_is_finiteness_and_a_plausible_position_variance_on_every_axis() {
        for mode in [Mode::Loose, Mode::Tight] {
            let mut b = Bank::new(&config(mode));
            assert!(b.healthy(), "{mode:?} at the start");
            for axis in 0..3 {
                fn poke<const N: usize>(f: &mut Filter<N>, i: usize, v: f64) {
                    f.ekf.p[(i, i)] = v;
                }
                match &mut b {
                    Bank::Loose(f) => poke(f, POS + axis, 1e15),
                    Bank::Tight(f) => poke(f, POS + axis, 1e15),
                }
                assert!(!b.healthy(), "{mode:?}: axis {axis} absurd");
                match &mut b {
                    Bank::Loose(f) => poke(f, POS + axis, 1.0),
                    Bank::Tight(f) => poke(f, POS + axis, 1.0),
                }
                assert!(b.healthy(), "{mode:?}: axis {axis} back");
            }
            match &mut b {
                Bank::Loose(f) => f.ekf.x[VEL] = f64::NAN,
                Bank::Tight(f) => f.ekf.x[VEL] = f64::NAN,
            }
            assert!(!b.healthy(), "{mode:?}: a NaN state");
        }
    }

    #[test]
    fn clock_bias_integrates_the_clock_drift() {
        // The tight filter's clock bias must follow its drift: 1 s at 3 m/s moves it by 3 m,
        // and the drift's uncertainty feeds the bias's.
        let Bank::Tight(mut f) = Bank::new(&config(Mode::Tight)) else { panic!("tight bank") };
        f.reset_state(CLOCK_DRIFT, 3.0, 1.0);
        f.reset_state(CLOCK_BIAS, 100.0, 1.0);
        let state =
            NavState { pos: Geodetic::new(0.5, 0.2, 100.0), v_ned: Vector3::zeros(), q_nb: Quat::identity() };
        let k = StepKinematics {
            f_ned: Vector3::new(0.0, 0.0, -9.8),
            omega_ib_b: Vector3::zeros(),
            c_bn: nalgebra::Matrix3::identity(),
            dt: 0.01,
        };
        for i in 0..100 {
            f.predict(&state, &k);
            // Between propagations the output state is extrapolated.
            let expect = 100.0 + 3.0 * 0.01 * (i + 1) as f64;
            assert!((f.state_now()[CLOCK_BIAS] - expect).abs() < 1e-9, "step {i}");
        }
        f.flush();
        assert!((f.ekf.x[CLOCK_BIAS] - 103.0).abs() < 1e-9, "{}", f.ekf.x[CLOCK_BIAS]);
        assert!(f.ekf.p[(CLOCK_BIAS, CLOCK_DRIFT)] > 0.9, "bias and drift become correlated");
        assert!(f.ekf.p[(CLOCK_BIAS, CLOCK_BIAS)] > 2.0);
    }

    /// A least-squares fix of clock (120 m, -0.5 m/s) and, with `isb`, inter-system bias.
    fn fix(isb: Option<[f64; 2]>) -> crate::gnss::Fix {
        crate::gnss::Fix {
            r_ecef: Vector3::new(6.4e6, 0.0, 0.0),
            pos: Geodetic::new(0.0, 0.0, 0.0),
            v_ecef: Vector3::zeros(),
            v_ned: Vector3::zeros(),
            clock: [120.0, -0.5],
            isb,
            pos_cov_ned: nalgebra::Matrix3::identity(),
            bias_cov_ned: nalgebra::Matrix3::zeros(),
            vel_cov_ned: nalgebra::Matrix3::identity(),
            clock_var: [4.0, 0.01],
            dop: [2.0, 1.5, 1.3],
            n_sats: 8,
            used: [true; crate::gnss::MAX_CHANNELS],
        }
    }

    #[test]
    fn the_first_fix_sets_the_clock_and_the_inter_system_bias_with_their_variances() {
        use crate::navigator::aiding::init_clock;
        let c = config(Mode::Tight);
        let s = c.sensors;
        let none = crate::gnss::RawEpoch::default();
        let Bank::Tight(mut f) = Bank::new(&c) else { panic!("tight bank") };
        assert!(init_clock(&mut f, &none, Some(&fix(Some([3.0, 0.5]))), &Vector3::zeros(), &s));
        assert_eq!((f.ekf.x[CLOCK_BIAS], f.ekf.x[CLOCK_DRIFT], f.ekf.x[ISB]), (120.0, -0.5, 3.0));
        // The fix's variances plus what the fix cannot see: a satellite bias on the clock, one
        // on each system's side of the offset.
        assert!((f.ekf.p[(CLOCK_BIAS, CLOCK_BIAS)] - (4.0 + s.pr_bias_sd.powi(2))).abs() < 1e-12);
        assert!((f.ekf.p[(CLOCK_DRIFT, CLOCK_DRIFT)] - (0.01 + s.prr_sd.powi(2))).abs() < 1e-12);
        assert!((f.ekf.p[(ISB, ISB)] - (0.5 + 2.0 * s.pr_bias_sd.powi(2))).abs() < 1e-12);
        // One system: the offset keeps its prior.
        let Bank::Tight(mut g) = Bank::new(&c) else { panic!("tight bank") };
        assert!(init_clock(&mut g, &none, Some(&fix(None)), &Vector3::zeros(), &s));
        assert_eq!((g.ekf.x[ISB], g.ekf.p[(ISB, ISB)]), (0.0, s.isb_sd.powi(2)));
    }

    /// The measurement context of a navigator at `v_ned` with the antenna at the IMU (no lever
    /// arm, no turn), and its antenna's ECEF position and velocity.
    fn plain_context(v_ned: Vector3<f64>) -> (crate::measure::NavContext, Vector3<f64>, Vector3<f64>) {
        use crate::earth::{geodetic_to_ecef, ned_to_ecef_matrix};
        let ctx = crate::measure::testing::context();
        let ctx = crate::measure::NavContext {
            state: NavState { v_ned, ..ctx.state },
            lever_arm: Vector3::zeros(),
            omega_ib_b: Vector3::zeros(),
        };
        let c = ned_to_ecef_matrix(ctx.state.pos.lat, ctx.state.pos.lon);
        (ctx, geodetic_to_ecef(&ctx.state.pos), c * v_ned)
    }

    /// Satellites seen from `r` (ECEF, moving at `v`) whose ranges carry `offsets` (m) and rates
    /// `rate_offsets` (m/s) over the true ones.
    fn offset_epoch(
        r: &Vector3<f64>,
        v: &Vector3<f64>,
        offsets: &[f64],
        rate_offsets: &[f64],
    ) -> crate::gnss::RawEpoch {
        use crate::gnss::{line_of_sight, SatObs};
        let mut e = crate::gnss::RawEpoch::default();
        let dirs = [(0.3, -0.5, 0.8), (-0.6, 0.2, 0.7), (0.1, 0.7, 0.6), (-0.2, -0.3, 0.9)];
        for (k, (&o, &ro)) in offsets.iter().zip(rate_offsets).enumerate() {
            let (x, y, z) = dirs[k];
            let pos = r + (Vector3::new(x, y, z).normalize() + r.normalize() * 2.0).normalize() * 2.1e7;
            let vel = Vector3::new(900.0, -2000.0, 1300.0);
            let sat = SatObs { system: 0, prn: k as i32 + 1, pr: 0.0, prr: 0.0, pos, vel };
            let los = line_of_sight(&sat, r, v);
            e.channels[k] = Some(SatObs { pr: los.range + o, prr: los.range_rate + ro, ..sat });
        }
        e
    }

    #[test]
    fn fewer_than_four_satellites_start_the_clock_from_their_mean_residual() {
        use crate::navigator::aiding::init_clock;
        let c = config(Mode::Tight);
        let s = c.sensors;
        // The residuals are taken against a receiver at rest.
        let (_, r, v) = plain_context(Vector3::zeros());
        let epoch = offset_epoch(&r, &v, &[90.0, 100.0, 116.0], &[1.0, 2.0, 4.5]);
        let Bank::Tight(mut f) = Bank::new(&c) else { panic!("tight bank") };
        assert!(init_clock(&mut f, &epoch, None, &r, &s));
        assert!((f.ekf.x[CLOCK_BIAS] - 102.0).abs() < 1e-6, "{}", f.ekf.x[CLOCK_BIAS]);
        assert!((f.ekf.x[CLOCK_DRIFT] - 2.5).abs() < 1e-6, "{}", f.ekf.x[CLOCK_DRIFT]);
        // Three times the variance of one residual: INS position (velocity), noise and bias.
        let vb = 3.0 * (s.init_pos_sd.powi(2) + s.pr_sd.powi(2) + s.pr_bias_sd.powi(2));
        let vd = 3.0 * (s.init_vel_sd.powi(2) + s.prr_sd.powi(2));
        assert!((f.ekf.p[(CLOCK_BIAS, CLOCK_BIAS)] - vb).abs() < 1e-9 * vb);
        assert!((f.ekf.p[(CLOCK_DRIFT, CLOCK_DRIFT)] - vd).abs() < 1e-9 * vd);
        assert!(!init_clock(&mut f, &crate::gnss::RawEpoch::default(), None, &r, &s), "nothing usable");
    }

    #[test]
    fn the_gate_watch_widens_by_the_common_part_and_the_spread_of_the_innovations() {
        use crate::navigator::aiding::{Batch, TightEpoch};
        use crate::navigator::gate_watch::{Component, ComponentSet};
        let c = config(Mode::Tight);
        let (ctx, r, v) = plain_context(Vector3::new(40.0, -10.0, 2.0));
        // Ranges 5, 5, 5, 11 m long, rates 0.2, 0.2, 0.2, 0.5 m/s high: the innovations (predicted
        // minus measured) -5, -5, -5, -11 and -0.2, -0.2, -0.2, -0.5; median -5 and -0.2, largest
        // deviation 6 and 0.3.
        let epoch = offset_epoch(&r, &v, &[5.0, 5.0, 5.0, 11.0], &[0.2, 0.2, 0.2, 0.5]);
        let elevations = [0.5; crate::gnss::MAX_CHANNELS];
        let batch = TightEpoch { epoch: &epoch, elevations: &elevations, mask: 0.1, pr_sd: 1.0, prr_sd: 0.1 };
        for (component, clock, axis, common, spread) in [
            (Component::Pseudorange, CLOCK_BIAS, POS, 5.0, 6.0),
            (Component::PseudorangeRate, CLOCK_DRIFT, VEL, 0.2, 0.3),
        ] {
            let Bank::Tight(mut f) = Bank::new(&c) else { panic!("tight bank") };
            let before = f.ekf.p;
            let mut which = ComponentSet::default();
            which.insert(component);
            batch.widen(&mut f, &ctx, &which);
            let grew = |i: usize| f.ekf.p[(i, i)] - before[(i, i)];
            let want = common * common + spread * spread;
            assert!((grew(clock) - want).abs() < 1e-6 * want, "{component:?}: clock {}", grew(clock));
            for i in 0..3 {
                let g = grew(axis + i);
                assert!((g - spread * spread).abs() < 1e-6 * spread * spread, "{component:?} {i}: {g}");
            }
            let other = if axis == POS { VEL } else { POS };
            assert_eq!(grew(other), 0.0, "{component:?}: only its own states");
        }
    }

    /// The innovations the gate watch widens by are taken against the filter's estimate: with
    /// the clock bias at 100 m and the drift at 3 m/s, ranges 105, 105, 105, 111 m long and rates
    /// 3.2, 3.2, 3.2, 3.5 m/s high widen exactly as 5, 5, 5, 11 m and 0.2, 0.2, 0.2, 0.5 m/s
    /// would with a zero clock (common part 5 and 0.2, spread 6 and 0.3).
    #[test]
    fn the_gate_watch_widens_by_the_innovations_against_the_estimated_clock() {
        use crate::navigator::aiding::{Batch, TightEpoch};
        use crate::navigator::gate_watch::{Component, ComponentSet};
        let c = config(Mode::Tight);
        let (ctx, r, v) = plain_context(Vector3::new(40.0, -10.0, 2.0));
        let epoch = offset_epoch(&r, &v, &[105.0, 105.0, 105.0, 111.0], &[3.2, 3.2, 3.2, 3.5]);
        let elevations = [0.5; crate::gnss::MAX_CHANNELS];
        let batch = TightEpoch { epoch: &epoch, elevations: &elevations, mask: 0.1, pr_sd: 1.0, prr_sd: 0.1 };
        for (component, clock, common, spread) in [
            (Component::PseudorangeRate, CLOCK_DRIFT, 0.2, 0.3),
            (Component::Pseudorange, CLOCK_BIAS, 5.0, 6.0),
        ] {
            let Bank::Tight(mut f) = Bank::new(&c) else { panic!("tight bank") };
            f.reset_state(CLOCK_BIAS, 100.0, 1.0);
            f.reset_state(CLOCK_DRIFT, 3.0, 0.01);
            let before = f.ekf.p;
            let mut which = ComponentSet::default();
            which.insert(component);
            batch.widen(&mut f, &ctx, &which);
            let grew = f.ekf.p[(clock, clock)] - before[(clock, clock)];
            let want = common * common + spread * spread;
            assert!((grew - want).abs() < 1e-6 * want, "{component:?}: clock {grew}, want {want}");
        }
    }

    /// A tight epoch fuses the pseudorange and the rate of every channel at or above the
    /// elevation mask, ungated here: elevations 0.5, 0.1 (the mask itself), 0.05 and 0.5 rad use
    /// channels 0, 1 and 3, six scalars; channel 2 below the mask is left out, counted nowhere.
    /// Fusing one component alone, a channel with its scalar accepted is still used.
    #[test]
    fn a_tight_epoch_fuses_the_channels_at_or_above_the_mask() {
        use crate::navigator::aiding::{Batch, TightEpoch};
        use crate::navigator::gate_watch::{Component, ComponentSet};
        let c = config(Mode::Tight);
        let (ctx, r, v) = plain_context(Vector3::zeros());
        let epoch = offset_epoch(&r, &v, &[0.0; 4], &[0.0; 4]);
        let mut elevations = [f64::NAN; crate::gnss::MAX_CHANNELS];
        elevations[..4].copy_from_slice(&[0.5, 0.1, 0.05, 0.5]);
        let batch = TightEpoch { epoch: &epoch, elevations: &elevations, mask: 0.1, pr_sd: 1.0, prr_sd: 0.1 };
        let Bank::Tight(mut f) = Bank::new(&c) else { panic!("tight bank") };
        let out = batch.fuse(&mut f, &ctx, 0.0);
        assert_eq!(out.used, 0b1011);
        assert_eq!((out.all.accepted, out.all.rejected), (6, 0));
        for component in [Component::Pseudorange, Component::PseudorangeRate] {
            assert_eq!(out.watched.get(component).accepted, 3, "{component:?}");
            let Bank::Tight(mut f) = Bank::new(&c) else { panic!("tight bank") };
            let mut which = ComponentSet::default();
            which.insert(component);
            let out = batch.fuse_ungated(&mut f, &ctx, &which);
            assert_eq!(out.used, 0b1011, "{component:?} alone");
            assert_eq!((out.all.accepted, out.all.rejected), (3, 0), "{component:?} alone");
        }
    }

    /// Through the gate, a channel whose range is 1 km and whose rate is 100 m/s off, after three
    /// good ones have pinned the clock, has both scalars refused: the epoch counts 6 accepted
    /// and 2 refused, and the channel is not used.
    #[test]
    fn a_tight_epoch_counts_the_refused_scalars_and_leaves_their_channel_unused() {
        use crate::navigator::aiding::{Batch, TightEpoch};
        use crate::navigator::gate_watch::Component;
        let c = config(Mode::Tight);
        let (ctx, r, v) = plain_context(Vector3::zeros());
        let epoch = offset_epoch(&r, &v, &[0.0, 0.0, 0.0, 1000.0], &[0.0, 0.0, 0.0, 100.0]);
        let elevations = [0.5; crate::gnss::MAX_CHANNELS];
        let batch = TightEpoch { epoch: &epoch, elevations: &elevations, mask: 0.1, pr_sd: 1.0, prr_sd: 0.1 };
        let Bank::Tight(mut f) = Bank::new(&c) else { panic!("tight bank") };
        let out = batch.fuse(&mut f, &ctx, 5.0);
        assert_eq!(out.used, 0b0111);
        assert_eq!((out.all.accepted, out.all.rejected), (6, 2));
        for component in [Component::Pseudorange, Component::PseudorangeRate] {
            let t = out.watched.get(component);
            assert_eq!((t.accepted, t.rejected), (3, 1), "{component:?}");
        }
    }

    #[test]
    fn the_state_now_of_a_filter_with_every_state_set_is_the_propagated_one() {
        // No zero entry: the "nothing to move" shortcut must not apply, and the extrapolation
        // must be the one the next propagation applies.
        let Bank::Tight(mut f) = Bank::new(&config(Mode::Tight)) else { panic!("tight bank") };
        for i in 0..TIGHT_N {
            f.ekf.x[i] = 1e-3 * (i as f64 + 1.0) * if i % 2 == 0 { 1.0 } else { -1.0 };
        }
        let state = NavState {
            pos: Geodetic::new(0.5, 0.2, 100.0),
            v_ned: Vector3::new(30.0, -5.0, 1.0),
            q_nb: Quat::identity(),
        };
        let k = StepKinematics {
            f_ned: Vector3::new(0.5, -0.3, -9.8),
            omega_ib_b: Vector3::new(0.01, 0.0, 0.02),
            c_bn: nalgebra::Matrix3::identity(),
            dt: 0.01,
        };
        for _ in 0..7 {
            f.predict(&state, &k);
        }
        let now = f.state_now();
        let mut flushed = f.clone();
        flushed.flush();
        assert!(now != f.ekf.x, "the estimate moves over 0.07 s");
        for i in 0..TIGHT_N {
            let (a, b) = (now[i], flushed.ekf.x[i]);
            assert!((a - b).abs() <= 1e-12 * b.abs().max(1e-9), "state {i}: {a} vs {b}");
        }
    }

    /// The interval-averaged propagation against the step-by-step one (every IMU step its own
    /// interval) along a manoeuvring flight: 60 s of turns at up to 10 deg/s with varying
    /// specific force, from a covariance with every INS error present.
    #[test]
    fn interval_propagation_matches_step_by_step() {
        use crate::ins::{ImuIncrement, Strapdown};
        let c = config(Mode::Loose);
        let s = c.sensors;
        let run = |max_interval: f64| {
            let Bank::Loose(template) = Bank::new(&c) else { panic!("loose bank") };
            let mut f = Filter::new(
                &s,
                template.ekf.p.diagonal(),
                template.dynamics.diag,
                None,
                template.q,
                max_interval,
            );
            let start = NavState {
                pos: Geodetic::new(0.5, 0.2, 1000.0),
                v_ned: Vector3::new(60.0, 10.0, 0.0),
                q_nb: Quat::identity(),
            };
            let mut ins = Strapdown::new(start, GravityModel::Normal);
            let dt = 0.01;
            for i in 0..6000 {
                let t = i as f64 * dt;
                let gyro = Vector3::new(0.05 * (0.3 * t).sin(), 0.02, 0.17 * (0.1 * t).cos());
                let accel = Vector3::new(0.5 * (0.2 * t).sin(), 2.0 * (0.1 * t).cos(), -9.8);
                let before = ins.state;
                let k = ins.step(&ImuIncrement::from_rates(gyro, accel, dt));
                f.predict(&before, &k);
            }
            f.flush();
            f.ekf.p
        };
        let reference = run(0.0);
        for interval in [COVARIANCE_INTERVAL, FREE_INERTIAL_COVARIANCE_INTERVAL] {
            let p = run(interval);
            for i in 0..CORE {
                let rel = (p[(i, i)] - reference[(i, i)]).abs() / reference[(i, i)];
                // Measured: 1.4e-6 at 0.1 s, 1.4e-4 at 1 s; first order (no S^2 / 2) gives 2.8e-3.
                assert!(rel < 1e-3, "interval {interval}: state {i} variance off by {rel:e}");
            }
            let rel = (p - reference).norm() / reference.norm();
            assert!(rel < 3e-4, "interval {interval}: covariance off by {rel:e}");
        }
    }

    #[test]
    fn loose_and_tight_layouts_have_the_paper_sizes() {
        assert!(matches!(Bank::new(&config(Mode::Loose)), Bank::Loose(_)));
        assert!(matches!(Bank::new(&config(Mode::Tight)), Bank::Tight(_)));
        assert_eq!((LOOSE_N, TIGHT_N, ISB), (18, 30, 29));
        // The inter-system bias: its own prior and random walk, uncorrelated at the start.
        let c = config(Mode::Tight);
        let Bank::Tight(f) = Bank::new(&c) else { panic!("tight bank") };
        assert_eq!(f.ekf.p[(ISB, ISB)], c.sensors.isb_sd.powi(2));
        assert_eq!(f.q[ISB], c.sensors.isb_noise.powi(2));
        assert_eq!((f.dynamics.diag[ISB], f.ekf.p[(ISB, CLOCK_BIAS)]), (0.0, 0.0), "a random walk");
        assert_ne!(c.sensors.isb_sd, c.sensors.pr_bias_sd, "the test tells the two apart");
    }
}
