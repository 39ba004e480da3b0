//! The gate watch: an innovation gate protects the filter from bad measurements, but when the
//! filter itself is wrong (overconfident after a long outage, a receiver clock jump, a bad
//! initialization) it refuses every good measurement and never recovers. After a few epochs in
//! which every measurement was refused, the navigator widens the covariance and fuses.

use super::filter::Tally;

/// Consecutive epochs with every measurement refused before the covariance is widened.
pub const EPOCHS_BEFORE_RECOVERY: u32 = 5;

/// Counts consecutive fully refused epochs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct GateWatch {
    streak: u32,
}

impl GateWatch {
    /// Record one epoch's tally; true when the covariance should be widened now.
    pub fn observe(&mut self, t: &Tally) -> bool {
        if t.accepted > 0 || t.rejected == 0 {
            self.streak = 0;
            return false;
        }
        self.streak += 1;
        if self.streak >= EPOCHS_BEFORE_RECOVERY {
            self.streak = 0;
            return true;
        }
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fires_after_a_run_of_refused_epochs_only() {
        let mut w = GateWatch::default();
        let refused = Tally { accepted: 0, rejected: 6 };
        let good = Tally { accepted: 6, rejected: 0 };
        for _ in 0..EPOCHS_BEFORE_RECOVERY - 1 {
            assert!(!w.observe(&refused));
        }
        assert!(!w.observe(&good), "a good epoch restarts the count");
        for _ in 0..EPOCHS_BEFORE_RECOVERY - 1 {
            assert!(!w.observe(&refused));
        }
        assert!(w.observe(&refused));
        assert!(!w.observe(&Tally::default()), "an empty epoch is not a refusal");
    }
}
