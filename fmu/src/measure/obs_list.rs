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
        if self.len < CAPACITY {
            self.items[self.len] = o;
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
