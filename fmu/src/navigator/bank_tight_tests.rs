//! Tests of the bank's tightly coupled side: the receiver clock (its drift, its first value
//! from a fix or from the residuals of fewer than four satellites), the gate watch's widening
//! and the tight epoch's fusion and counting (`aiding/raw_tight.rs`).

use super::*;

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
    for (component, clock, common, spread) in
        [(Component::PseudorangeRate, CLOCK_DRIFT, 0.2, 0.3), (Component::Pseudorange, CLOCK_BIAS, 5.0, 6.0)]
    {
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
