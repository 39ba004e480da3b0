//! The covariance interval: the filter's linearization point averaged over the IMU steps since
//! the covariance was last propagated.
//!
//! Why: forming F and propagating P at every IMU step costs O(N^2 x 15) per step; the INS error
//! dynamics change on the Schuler and Earth-rate time scales, so one mean F over a fraction of a
//! second, discretized to second order, is as exact as the step-by-step product (the tests
//! compare the two) at a small fraction of the cost. F is linear in the attitude matrix and the
//! specific force, so their time-weighted means give the interval's mean F.

use super::dynamics::Linearization;

/// Time-weighted sums of the linearization points of an interval.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Interval {
    duration: f64,
    /// Sum of each step's point times its length.
    sum: Linearization,
}

impl Default for Interval {
    fn default() -> Self {
        Interval { duration: 0.0, sum: Linearization::zero() }
    }
}

impl Interval {
    /// Add one step of length `dt` linearized at `l`.
    pub fn add(&mut self, l: &Linearization, dt: f64) {
        self.duration += dt;
        self.sum.add_scaled(l, dt);
    }

    /// Length of the interval so far (s).
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// True when no step has been added since the last [`Interval::clear`].
    pub fn is_empty(&self) -> bool {
        self.duration <= 0.0
    }

    /// The mean linearization point, or `None` for an empty interval.
    pub fn mean(&self) -> Option<Linearization> {
        if self.is_empty() {
            return None;
        }
        let mut m = Linearization::zero();
        m.add_scaled(&self.sum, 1.0 / self.duration);
        Some(m)
    }

    /// Start a new interval.
    pub fn clear(&mut self) {
        *self = Interval::default();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix3, Vector3};

    fn point(x: f64) -> Linearization {
        Linearization {
            lat: 0.5 + x,
            alt: 100.0 * x,
            v_ned: Vector3::new(x, 2.0 * x, -x),
            c_bn: Matrix3::identity() * x,
            f_ned: Vector3::new(0.0, x, -9.8),
        }
    }

    #[test]
    fn mean_is_time_weighted() {
        let mut i = Interval::default();
        assert!(i.mean().is_none() && i.is_empty());
        i.add(&point(1.0), 0.3);
        i.add(&point(2.0), 0.1);
        let m = i.mean().unwrap();
        // (1 * 0.3 + 2 * 0.1) / 0.4 = 1.25
        let expect = point(1.25);
        assert!((m.lat - expect.lat).abs() < 1e-15 && (m.alt - expect.alt).abs() < 1e-12);
        assert!((m.v_ned - expect.v_ned).norm() < 1e-15 && (m.c_bn - expect.c_bn).norm() < 1e-15);
        assert!((m.f_ned - expect.f_ned).norm() < 1e-14);
        assert!((i.duration() - 0.4).abs() < 1e-15);
        i.clear();
        assert!(i.is_empty());
    }
}
