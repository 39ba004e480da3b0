//! GNSS measurements against the navigation state at their own time.
//!
//! `imu_time_offset` o: the IMU samples set at communication point t were measured over
//! [t - o, t - o + h] of GNSS time, so the navigation state at communication point c describes
//! GNSS time c - o. A GNSS measurement set at c (valid at GNSS time c) therefore belongs to the
//! state of communication point c + o: with o > 0 it waits in a short queue until then; with
//! o < 0 it is fused at once against the state of c + o, kept in a short history (the
//! correction it makes is applied now: the error state changes little over |o|).
//!
//! `gps_vel_latency` L: the receiver's velocity is L older than its position; the INS
//! velocity change over those L seconds is added to it.
//!
//! Both buffers reach their size within the first seconds and are not reallocated after.

use super::inputs::{Aiding, Velocity};
use crate::filter::nav_error::correct;
use crate::ins::NavState;
use nalgebra::SVector;
use std::borrow::Cow;
use std::collections::VecDeque;

/// The delay queue and the state history.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Timing {
    offset: f64,
    vel_latency: f64,
    /// Measurements waiting for their state: (communication time due, aiding).
    queue: VecDeque<(f64, Aiding)>,
    /// (communication time, state at its start), oldest first.
    history: VecDeque<(f64, NavState)>,
}

impl Timing {
    /// Timing for an IMU offset `offset` and a receiver velocity latency `vel_latency` (s).
    pub fn new(offset: f64, vel_latency: f64) -> Self {
        Timing { offset, vel_latency, ..Timing::default() }
    }

    /// How far back (s) the history must reach.
    fn span(&self) -> f64 {
        (-self.offset).max(0.0) + self.vel_latency
    }

    /// Record the state at the start of the step at communication time `now`.
    pub fn record(&mut self, now: f64, state: &NavState, dt: f64) {
        let span = self.span();
        if span <= 0.0 {
            return;
        }
        self.history.push_back((now, *state));
        while self.history.len() > 2 && self.history[1].0 < now - span - 2.0 * dt {
            self.history.pop_front();
        }
    }

    /// The communication time of the state that the aiding fused at `now` belongs to (`None`:
    /// the present one).
    pub fn measured_at(&self, now: f64) -> Option<f64> {
        (self.offset < 0.0).then_some(now + self.offset)
    }

    /// The aiding to fuse at communication time `now`, given what the host set now. Without a
    /// positive IMU offset that is the host's aiding itself, borrowed: an `Aiding` holds a whole
    /// raw epoch (about 1 kB), not worth copying at every step (nor returned beside another
    /// value, which makes the compiler copy it whole).
    pub fn due<'a>(&mut self, aiding: &'a Aiding, now: f64, dt: f64) -> Cow<'a, Aiding> {
        if self.offset <= 0.0 {
            return Cow::Borrowed(aiding);
        }
        if aiding.pvt.is_some() || aiding.raw.is_some() {
            let gnss = Aiding { zupt: false, ..*aiding };
            self.queue.push_back((now + self.offset, gnss));
        }
        // Fused at the step whose start is nearest to the measurement's own time.
        let mut out = Aiding { zupt: aiding.zupt, pvt: None, raw: None };
        while self.queue.front().is_some_and(|(t, _)| *t < now + 0.5 * dt) {
            let (_, a) = self.queue.pop_front().expect("front exists");
            out.pvt = a.pvt.or(out.pvt);
            out.raw = a.raw.or(out.raw);
        }
        Cow::Owned(out)
    }

    /// Apply a closed-loop correction `nav` (the estimated position, velocity and attitude
    /// error, removed from the navigation state now) to the recorded states as well: the error
    /// it removes was in them too, and a measurement fused against an uncorrected past state
    /// would find it again and have it corrected twice.
    pub fn correct_history(&mut self, nav: &SVector<f64, 9>) {
        for (_, s) in self.history.iter_mut() {
            *s = correct(s, nav);
        }
    }

    /// The recorded state at communication time `t`, interpolated (attitude: the nearer).
    pub fn state_at(&self, t: f64) -> Option<NavState> {
        let i = self.history.iter().position(|(ti, _)| *ti >= t)?;
        let (t1, s1) = self.history[i];
        if i == 0 || t1 == t {
            return Some(s1);
        }
        let (t0, s0) = self.history[i - 1];
        let w = (t - t0) / (t1 - t0);
        let mut s = if w < 0.5 { s0 } else { s1 };
        s.pos.lat = s0.pos.lat + w * (s1.pos.lat - s0.pos.lat);
        s.pos.lon = s0.pos.lon + w * (s1.pos.lon - s0.pos.lon);
        s.pos.alt = s0.pos.alt + w * (s1.pos.alt - s0.pos.alt);
        s.v_ned = s0.v_ned + w * (s1.v_ned - s0.v_ned);
        Some(s)
    }

    /// `aiding` with its PVT velocity moved forward over the receiver's velocity latency,
    /// by the INS velocity change between `at - L` and `at` (`current` when `at` is now).
    pub fn compensate_velocity(&self, aiding: &mut Cow<Aiding>, at: f64, current: &NavState) {
        // Only a measured velocity has the receiver's latency (see `inputs::Velocity`).
        if aiding.pvt.is_none_or(|p| p.velocity != Velocity::Measured) || self.vel_latency <= 0.0 {
            return;
        }
        let then = self.state_at(at - self.vel_latency);
        let now = if self.history.back().is_some_and(|(t, _)| *t >= at) {
            self.state_at(at)
        } else {
            Some(*current)
        };
        if let (Some(then), Some(now), Some(pvt)) = (then, now, aiding.to_mut().pvt.as_mut()) {
            pvt.v_ned += now.v_ned - then.v_ned;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::attitude::Quat;
    use crate::earth::Geodetic;
    use crate::navigator::inputs::PvtFix;
    use nalgebra::Vector3;

    fn state(v_north: f64) -> NavState {
        NavState {
            pos: Geodetic::new(0.5, 0.2, 0.0),
            v_ned: Vector3::new(v_north, 0.0, 0.0),
            q_nb: Quat::identity(),
        }
    }

    /// A second of states accelerating north at 2 m/s^2 at 100 Hz, with a 0.13 s velocity latency.
    fn accelerating_with_late_velocity() -> Timing {
        let mut t = Timing::new(0.0, 0.13);
        let dt = 0.01;
        for k in 0..100 {
            t.record(k as f64 * dt, &state(2.0 * k as f64 * dt), dt);
        }
        t
    }

    #[test]
    fn a_late_velocity_is_moved_forward_by_the_ins_velocity_change() {
        // Accelerating north at 2 m/s^2; the receiver's velocity is 0.13 s old.
        let t = accelerating_with_late_velocity();
        let now = 0.99;
        let pvt =
            PvtFix::new(Geodetic::new(0.5, 0.2, 0.0), Vector3::new(2.0 * (now - 0.13), 0.0, 0.0), [0.0; 3]);
        let set = Aiding { zupt: false, pvt: Some(pvt), raw: None };
        let mut a = Cow::Borrowed(&set);
        t.compensate_velocity(&mut a, now, &state(2.0 * now));
        assert!((a.pvt.unwrap().v_ned.x - 2.0 * now).abs() < 1e-9, "{}", a.pvt.unwrap().v_ned.x);
    }

    /// A velocity the navigator took from two positions (or none) is not the receiver's: the
    /// latency is not taken off it.
    #[test]
    fn only_a_measured_velocity_is_moved_forward() {
        let t = accelerating_with_late_velocity();
        for velocity in [Velocity::FromPositions, Velocity::Absent] {
            let pvt = PvtFix {
                velocity,
                ..PvtFix::new(Geodetic::new(0.5, 0.2, 0.0), Vector3::new(1.0, 0.0, 0.0), [0.0; 3])
            };
            let set = Aiding { zupt: false, pvt: Some(pvt), raw: None };
            let mut a = Cow::Borrowed(&set);
            t.compensate_velocity(&mut a, 0.99, &state(1.98));
            assert_eq!(a.pvt.unwrap().v_ned.x, 1.0, "{velocity:?}");
        }
    }

    #[test]
    fn a_feedback_correction_reaches_the_recorded_states() {
        let mut t = Timing::new(-0.2, 0.0);
        let dt = 0.01;
        for k in 0..50 {
            t.record(k as f64 * dt, &state(1.0), dt);
        }
        // The filter found the velocity 0.3 m/s too high and removed it from the present.
        let mut nav = SVector::<f64, 9>::zeros();
        nav[3] = 0.3;
        t.correct_history(&nav);
        let past = t.state_at(0.3).expect("recorded");
        assert!((past.v_ned.x - 0.7).abs() < 1e-12, "{}", past.v_ned.x);
    }

    #[test]
    fn the_history_reaches_back_over_a_long_negative_offset_and_no_further() {
        // IMU stamps 1.5 s early and a velocity 0.2 s late: states back to 1.7 s are needed.
        let mut t = Timing::new(-1.5, 0.2);
        let dt = 0.01;
        for k in 0..1000 {
            t.record(k as f64 * dt, &state(k as f64 * dt), dt);
        }
        let now = 9.99;
        for back in [1.5, 1.7] {
            let s = t.state_at(now - back).expect("within the history");
            assert!((s.v_ned.x - (now - back)).abs() < 1e-9, "{back} s back: {}", s.v_ned.x);
        }
        // Bounded: the span and two steps, plus the two kept at the edge.
        let kept = t.history.len();
        assert!((170..=175).contains(&kept), "{kept} states kept");
    }

    /// Between two recorded states the position and velocity are interpolated linearly and the
    /// attitude is the nearer state's, a tie going to the later one. States at 0, 0.25 and
    /// 0.5 s (times exact in binary, so the weights are 1/4, 1/2 and 3/4 exactly).
    #[test]
    fn a_state_between_two_records_is_interpolated_with_the_nearer_attitude() {
        let rec = |k: f64| NavState {
            pos: Geodetic::new(0.5 + 1e-5 * k, 0.2 - 2e-5 * k, 100.0 + 40.0 * k),
            v_ned: Vector3::new(3.0 + 4.0 * k, -1.0 - 8.0 * k, 0.5 + 2.0 * k),
            q_nb: Quat::from_euler_angles(0.0, 0.0, 0.1 + 0.3 * k),
        };
        let mut t = Timing::new(0.0, 1.0);
        for k in 0..3 {
            t.record(0.25 * k as f64, &rec(k as f64), 0.25);
        }
        // At 0.0625 s: a quarter of the way from the first record to the second, and so on.
        for (at, w, nearer) in
            [(0.0625, 0.25, 0.0), (0.125, 0.5, 1.0), (0.1875, 0.75, 1.0), (0.3125, 1.25, 1.0)]
        {
            let s = t.state_at(at).expect("within the history");
            let want = rec(w);
            assert!((s.pos.lat - want.pos.lat).abs() < 1e-15, "{at}: lat {}", s.pos.lat);
            assert!((s.pos.lon - want.pos.lon).abs() < 1e-15, "{at}: lon {}", s.pos.lon);
            assert!((s.pos.alt - want.pos.alt).abs() < 1e-12, "{at}: alt {}", s.pos.alt);
            assert!((s.v_ned - want.v_ned).norm() < 1e-12, "{at}: v {}", s.v_ned);
            assert_eq!(s.q_nb, rec(nearer).q_nb, "{at}: the attitude of the nearer record");
        }
        // On a record, that record.
        assert_eq!(t.state_at(0.25), Some(rec(1.0)));
    }

    /// With the IMU stamped early (offset -0.2 s), the measurement belongs to the state 0.2 s
    /// back: the velocity latency (0.1 s) is made up by the INS velocity change over the
    /// 0.1 s before that state, not by the change up to the present one. Accelerating north
    /// at 2 m/s^2: the velocity grows by 0.2 m/s (up to the present it would be 0.6 m/s).
    #[test]
    fn a_late_velocity_of_a_past_state_is_moved_forward_to_that_state() {
        let mut t = Timing::new(-0.2, 0.1);
        let dt = 0.01;
        for k in 0..100 {
            t.record(k as f64 * dt, &state(2.0 * k as f64 * dt), dt);
        }
        let at = 0.99 - 0.2;
        let pvt = PvtFix::new(Geodetic::new(0.5, 0.2, 0.0), Vector3::new(5.0, 0.0, 0.0), [0.0; 3]);
        let set = Aiding { zupt: false, pvt: Some(pvt), raw: None };
        let mut a = Cow::Borrowed(&set);
        t.compensate_velocity(&mut a, at, &state(1.98));
        let v = a.pvt.unwrap().v_ned.x;
        assert!((v - 5.2).abs() < 1e-9, "{v}");
    }

    /// A measurement whose own time falls exactly half-way between two step starts (offset
    /// 0.125 s, steps of 0.25 s, all exact in binary) is fused at the later step, never against
    /// a state from before its time.
    #[test]
    fn a_measurement_half_a_step_late_is_fused_at_the_later_step() {
        let mut t = Timing::new(0.125, 0.0);
        let pvt = PvtFix::new(Geodetic::new(0.5, 0.2, 0.0), Vector3::zeros(), [0.0; 3]);
        let dt = 0.25;
        let mut fused_at = None;
        for k in 0..8 {
            let set =
                if k == 2 { Aiding { zupt: false, pvt: Some(pvt), raw: None } } else { Aiding::default() };
            let due = t.due(&set, k as f64 * dt, dt);
            if due.pvt.is_some() {
                assert!(fused_at.is_none(), "fused once");
                fused_at = Some(k);
            }
        }
        assert_eq!(fused_at, Some(3));
    }

    #[test]
    fn a_positive_offset_delays_a_measurement_by_the_offset() {
        let mut t = Timing::new(0.3, 0.0);
        let pvt = PvtFix::new(Geodetic::new(0.5, 0.2, 0.0), Vector3::zeros(), [0.0; 3]);
        let dt = 0.01;
        let mut fused_at = None;
        for k in 0..100 {
            let set =
                if k == 10 { Aiding { zupt: false, pvt: Some(pvt), raw: None } } else { Aiding::default() };
            let due = t.due(&set, k as f64 * dt, dt);
            assert!(t.measured_at(k as f64 * dt).is_none());
            if due.pvt.is_some() {
                assert!(fused_at.is_none(), "fused once");
                fused_at = Some(k);
            }
        }
        assert_eq!(fused_at, Some(40));
    }

    /// A negative IMU offset fuses against the state of `now + offset`; none or a positive one
    /// (the queue waits instead) against the present state.
    #[test]
    fn only_a_negative_offset_names_a_past_state() {
        assert_eq!(Timing::new(-0.25, 0.0).measured_at(1.0), Some(0.75));
        assert_eq!(Timing::new(0.0, 0.0).measured_at(1.0), None);
        assert_eq!(Timing::new(0.25, 0.0).measured_at(1.0), None);
    }
}
