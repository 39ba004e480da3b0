//! The gate watch: an innovation gate protects the filter from bad measurements, but when the
//! filter itself is wrong (overconfident after a long outage, a receiver clock jump, a bad
//! initialization) it refuses every good measurement and never recovers. The watch follows
//! each measurement component on its own (position north/east/down and velocity north/east/
//! down of a loose fix; pseudoranges and pseudorange rates in tight coupling): after a few
//! consecutive epochs in which every scalar of a component was refused, that component is
//! locked out, and the navigator widens the covariance it observes and fuses it. A filter
//! whose horizontal position is refused while its height is accepted recovers too.

use super::filter::Tally;

/// Consecutive epochs with every scalar of a component refused before it is widened.
pub const EPOCHS_BEFORE_RECOVERY: u32 = 5;

/// A measurement component the watch follows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Component {
    /// Loose fix, north position.
    PosN,
    /// Loose fix, east position.
    PosE,
    /// Loose fix, down position.
    PosD,
    /// Loose fix, north velocity.
    VelN,
    /// Loose fix, east velocity.
    VelE,
    /// Loose fix, down velocity.
    VelD,
    /// Tight coupling, the pseudoranges of an epoch.
    Pseudorange,
    /// Tight coupling, the pseudorange rates of an epoch.
    PseudorangeRate,
}

/// Number of components.
pub const COMPONENTS: usize = 8;
/// Every component, in index order.
pub const ALL: [Component; COMPONENTS] = [
    Component::PosN,
    Component::PosE,
    Component::PosD,
    Component::VelN,
    Component::VelE,
    Component::VelD,
    Component::Pseudorange,
    Component::PseudorangeRate,
];
/// The position components of a loose fix, north, east, down.
pub const POSITION: [Component; 3] = [Component::PosN, Component::PosE, Component::PosD];
/// The velocity components of a loose fix, north, east, down.
pub const VELOCITY: [Component; 3] = [Component::VelN, Component::VelE, Component::VelD];

/// A set of components (e.g. those locked out now).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ComponentSet(u16);

impl ComponentSet {
    /// Every component.
    pub const ALL: ComponentSet = ComponentSet((1 << COMPONENTS) - 1);

    /// True when `c` is in the set.
    pub fn contains(&self, c: Component) -> bool {
        self.0 & (1 << c as u16) != 0
    }

    /// Add `c`.
    pub fn insert(&mut self, c: Component) {
        self.0 |= 1 << c as u16;
    }

    /// True when the set is empty.
    pub fn is_empty(&self) -> bool {
        self.0 == 0
    }

    /// The names of the components in the set, for the log.
    pub fn names(&self) -> String {
        let names: Vec<String> =
            ALL.iter().filter(|c| self.contains(**c)).map(|c| format!("{c:?}")).collect();
        names.join(", ")
    }
}

/// The tallies of one epoch per component.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Watched([Tally; COMPONENTS]);

impl Watched {
    /// Add `t` to component `c`.
    pub fn add(&mut self, c: Component, t: Tally) {
        let s = &mut self.0[c as usize];
        s.accepted += t.accepted;
        s.rejected += t.rejected;
    }

    /// The tally of component `c`.
    pub fn get(&self, c: Component) -> Tally {
        self.0[c as usize]
    }
}

/// Counts, per component, the consecutive epochs in which it was entirely refused.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct GateWatch {
    streak: [u32; COMPONENTS],
}

impl GateWatch {
    /// Record one epoch's tallies; the components to widen now. A component with an accepted
    /// scalar, or absent from the epoch, restarts its count.
    pub fn observe(&mut self, w: &Watched) -> ComponentSet {
        let mut locked = ComponentSet::default();
        for c in ALL {
            let t = w.get(c);
            let streak = &mut self.streak[c as usize];
            if t.accepted > 0 || t.rejected == 0 {
                *streak = 0;
                continue;
            }
            *streak += 1;
            if *streak >= EPOCHS_BEFORE_RECOVERY {
                *streak = 0;
                locked.insert(c);
            }
        }
        locked
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn epoch(refused: &[Component], accepted: &[Component]) -> Watched {
        let mut w = Watched::default();
        refused.iter().for_each(|c| w.add(*c, Tally { accepted: 0, rejected: 2 }));
        accepted.iter().for_each(|c| w.add(*c, Tally { accepted: 1, rejected: 1 }));
        w
    }

    #[test]
    fn fires_after_a_run_of_refused_epochs_only() {
        let mut w = GateWatch::default();
        let refused = epoch(&[Component::PosN], &[]);
        for _ in 0..EPOCHS_BEFORE_RECOVERY - 1 {
            assert!(w.observe(&refused).is_empty());
        }
        let good = epoch(&[], &[Component::PosN]);
        assert!(w.observe(&good).is_empty(), "an accepted scalar restarts the count");
        for _ in 0..EPOCHS_BEFORE_RECOVERY - 1 {
            assert!(w.observe(&refused).is_empty());
        }
        let mut expect = ComponentSet::default();
        expect.insert(Component::PosN);
        assert_eq!(w.observe(&refused), expect);
        for _ in 0..EPOCHS_BEFORE_RECOVERY - 1 {
            assert!(w.observe(&refused).is_empty(), "the count restarts after firing");
        }
        assert!(w.observe(&Watched::default()).is_empty(), "an empty epoch is not a refusal");
        assert!(w.observe(&refused).is_empty());
    }

    #[test]
    fn components_are_watched_apart() {
        // North/east position and east velocity refused while the down ones are accepted: the
        // refused ones are locked out, the accepted ones are not.
        let mut w = GateWatch::default();
        let refused = [Component::PosN, Component::PosE, Component::VelE];
        let accepted = [Component::PosD, Component::VelN, Component::VelD];
        let e = epoch(&refused, &accepted);
        for _ in 0..EPOCHS_BEFORE_RECOVERY - 1 {
            assert!(w.observe(&e).is_empty());
        }
        let locked = w.observe(&e);
        for c in ALL {
            assert_eq!(locked.contains(c), refused.contains(&c), "{c:?}");
        }
        assert_eq!(locked.names(), "PosN, PosE, VelE");
        assert!(ComponentSet::ALL.contains(Component::PseudorangeRate));
    }
}
