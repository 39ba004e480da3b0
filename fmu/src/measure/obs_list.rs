//! A fixed-capacity list of scalar observations, so the update path never allocates.

use crate::filter::ScalarObs;
use nalgebra::SVector;

/// Capacity: the scalars of one measurement model, at most a 3-vector (position, velocity,
/// zero velocity, zero rate; a pseudorange or its rate is one). Kept this small because a list
/// is built for every model fused, 24 times in a 12-satellite epoch.
const CAPACITY: usize = 3;

/// Scalar observations of one update.
#[derive(Clone, Copy, Debug)]
pub struct ObsList<const N: usize> {
    items: [ScalarObs<N>; CAPACITY],
    len: usize,
}

impl<const N: usize> Default for ObsList<N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize> ObsList<N> {
    /// An empty list.
    pub fn new() -> Self {
        ObsList { items: [ScalarObs { z: 0.0, h: SVector::zeros(), r: 0.0 }; CAPACITY], len: 0 }
    }

    /// Append an observation (ignored, with a debug assertion, beyond the capacity).
    pub fn push(&mut self, o: ScalarObs<N>) {
        debug_assert!(self.len < CAPACITY, "observation list full");
        if let Some(slot) = self.items.get_mut(self.len) {
            *slot = o;
            self.len += 1;
        }
    }

    /// Number of observations.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True when there is none.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The observations.
    pub fn iter(&self) -> impl Iterator<Item = &ScalarObs<N>> {
        self.items[..self.len].iter()
    }

    /// Remove every observation.
    pub fn clear(&mut self) {
        self.len = 0;
    }

    /// Push a vector measurement z = H x + v, v ~ N(0, R), whitened with the Cholesky factor
    /// of R into independent unit-variance scalars. Nothing is pushed if R is not positive
    /// definite.
    pub fn push_whitened<const M: usize>(
        &mut self,
        z: &SVector<f64, M>,
        h: &nalgebra::SMatrix<f64, M, N>,
        r: &nalgebra::SMatrix<f64, M, M>,
    ) -> bool {
        let Some(chol) = r.cholesky() else { return false };
        let l = chol.l();
        let (Some(zw), Some(hw)) = (l.solve_lower_triangular(z), l.solve_lower_triangular(h)) else {
            return false;
        };
        for i in 0..M {
            self.push(ScalarObs { z: zw[i], h: hw.row(i).transpose(), r: 1.0 });
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix2, SMatrix, Vector2};

    #[test]
    fn whitened_rows_carry_the_same_information() {
        // H^T R^-1 H and H^T R^-1 z are what the filter takes from a measurement: the unit-variance
        // scalars must give the same sums for a correlated R.
        let r = Matrix2::new(4.0, 1.5, 1.5, 2.0);
        let h = SMatrix::<f64, 2, 3>::new(1.0, -2.0, 0.5, 0.3, 1.0, -1.0);
        let z = Vector2::new(0.7, -1.3);
        let mut list = ObsList::<3>::new();
        assert!(list.push_whitened(&z, &h, &r));
        assert_eq!(list.len(), 2);
        let ri = r.try_inverse().unwrap();
        let (info, score) = (h.transpose() * ri * h, h.transpose() * ri * z);
        let (mut info_w, mut score_w) = (SMatrix::<f64, 3, 3>::zeros(), SVector::<f64, 3>::zeros());
        for o in list.iter() {
            assert_eq!(o.r, 1.0);
            info_w += o.h * o.h.transpose();
            score_w += o.h * o.z;
        }
        assert!((info - info_w).norm() < 1e-14 && (score - score_w).norm() < 1e-14);
        // The first row is the first measurement over its sigma (lower-triangular factor).
        let first = list.iter().next().unwrap();
        assert!((first.z - 0.35).abs() < 1e-15 && (first.h[1] + 1.0).abs() < 1e-15);
    }

    #[test]
    fn a_covariance_that_is_not_positive_definite_pushes_nothing() {
        let mut list = ObsList::<2>::new();
        let h = SMatrix::<f64, 2, 2>::identity();
        assert!(!list.push_whitened(&Vector2::new(1.0, 2.0), &h, &Matrix2::new(1.0, 2.0, 2.0, 1.0)));
        assert!(list.is_empty() && list.iter().count() == 0);
    }

    #[test]
    fn push_len_and_clear() {
        let mut list = ObsList::<1>::default();
        assert!(list.is_empty());
        for k in 0..CAPACITY {
            list.push(ScalarObs { z: k as f64, h: SVector::from([1.0]), r: 2.0 });
            assert_eq!(list.len(), k + 1);
        }
        assert!(!list.is_empty());
        let zs: Vec<f64> = list.iter().map(|o| o.z).collect();
        assert_eq!(zs, [0.0, 1.0, 2.0]);
        list.clear();
        assert!(list.is_empty() && list.iter().next().is_none());
    }
}
