//! Variable groups: every variable of the table belongs to one, so whoever needs "the IMU
//! inputs" or "the 1-sigma outputs" (the HIL packets, the harness, the test kit) asks the table
//! instead of keeping its own list of names. The group is written into modelDescription.xml as
//! a vendor annotation of each variable, so the Python side reads it from the FMU itself.

use super::variables::{VarType, Variable, N_VARIABLES, TABLE, VARIABLES};

/// What a variable is for. The order of [`Group::ALL`] is the table's order of sections.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Group {
    /// Every parameter (configuration set before the run).
    Parameters,
    /// IMU increments over the step (`imu_input` = 0).
    ImuIncrements,
    /// IMU rates (`imu_input` = 1).
    ImuRates,
    /// The external receiver's PVT fix and its counter (loose coupling).
    ExternalPvt,
    /// What the receiver reports of each fix besides it: its 1-sigma, and whether it carries a
    /// velocity (`gps_vel_valid`).
    GnssSigmas,
    /// The raw-measurement epoch counter and the channels (tight coupling, GNSS-only fix).
    RawChannels,
    /// The known-at-rest flag.
    Zupt,
    /// Navigation solution: position, velocity, attitude.
    Solution,
    /// 1-sigma of the solution.
    Sigmas,
    /// Estimated IMU biases.
    Biases,
    /// Estimated receiver clock.
    Clock,
    /// Filter status.
    Status,
    /// The FMU's own GNSS-only least-squares fix.
    GnssFix,
    /// Satellites fused by the last tightly coupled update.
    TightUpdate,
    /// Cumulative counts of fused, refused and replaced samples.
    Counters,
}

impl Group {
    /// Every group, in table order.
    pub const ALL: [Group; 15] = [
        Group::Parameters,
        Group::ImuIncrements,
        Group::ImuRates,
        Group::ExternalPvt,
        Group::GnssSigmas,
        Group::RawChannels,
        Group::Zupt,
        Group::Solution,
        Group::Sigmas,
        Group::Biases,
        Group::Clock,
        Group::Status,
        Group::GnssFix,
        Group::TightUpdate,
        Group::Counters,
    ];

    /// The name written into modelDescription.xml (`<Group name="..."/>`).
    pub const fn name(self) -> &'static str {
        match self {
            Group::Parameters => "parameters",
            Group::ImuIncrements => "imu_increments",
            Group::ImuRates => "imu_rates",
            Group::ExternalPvt => "external_pvt",
            Group::GnssSigmas => "gnss_sigmas",
            Group::RawChannels => "raw_channels",
            Group::Zupt => "zupt",
            Group::Solution => "solution",
            Group::Sigmas => "sigmas",
            Group::Biases => "biases",
            Group::Clock => "clock",
            Group::Status => "status",
            Group::GnssFix => "gnss_fix",
            Group::TightUpdate => "tight_update",
            Group::Counters => "counters",
        }
    }

    /// The group of a name written by [`Group::name`].
    pub fn from_name(name: &str) -> Option<Group> {
        Group::ALL.into_iter().find(|g| g.name() == name)
    }

    /// The variables of the group with their value references, in table order.
    pub fn members(self) -> impl Iterator<Item = (usize, &'static Variable)> {
        VARIABLES.iter().enumerate().filter(move |(_, v)| v.group == self)
    }

    /// The names of the group's variables, in table order.
    pub fn names(self) -> Vec<&'static str> {
        self.members().map(|(_, v)| v.name).collect()
    }

    /// The names of several groups' variables, group after group.
    pub fn names_of(groups: &[Group]) -> Vec<&'static str> {
        groups.iter().flat_map(|g| g.names()).collect()
    }
}

/// The names of the variables of type `ty` in `groups` (group after group, each in table
/// order), as a constant array: `N` must be their number, or the constant does not compile.
pub const fn names_of<const N: usize>(groups: &[Group], ty: VarType) -> [&'static str; N] {
    let mut out = [""; N];
    let mut k = 0;
    let mut g = 0;
    while g < groups.len() {
        let mut i = 0;
        while i < N_VARIABLES {
            let v = &TABLE[i];
            if v.group as u8 == groups[g] as u8 && v.ty as u8 == ty as u8 {
                assert!(k < N, "names_of: the groups hold more variables of that type than N");
                out[k] = v.name;
                k += 1;
            }
            i += 1;
        }
        g += 1;
    }
    assert!(k == N, "names_of: the groups hold fewer variables of that type than N");
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmi2::{Causality, VarType};

    #[test]
    fn names_round_trip_and_groups_do_not_mix_causalities() {
        for g in Group::ALL {
            assert_eq!(Group::from_name(g.name()), Some(g));
            let causalities: Vec<Causality> = g.members().map(|(_, v)| v.causality).collect();
            assert!(causalities.windows(2).all(|w| w[0] == w[1]), "{g:?}");
        }
        assert_eq!(Group::from_name("nonsense"), None);
    }

    #[test]
    fn groups_hold_what_their_names_say() {
        assert_eq!(Group::ImuIncrements.names()[0], "imu_dtheta_x");
        assert_eq!(Group::ImuRates.names()[5], "imu_accel_z");
        assert_eq!(&Group::ExternalPvt.names()[..2], &["gps_fix", "gps_lat"]);
        let raw = Group::RawChannels.names();
        assert_eq!((raw[0], raw[1], raw.len()), ("gnss_epoch", "sv1_valid", 133));
        assert_eq!((raw[121], raw[132]), ("sv1_system", "sv12_system"));
        assert_eq!(Group::Clock.names(), ["nav_clock_bias", "nav_clock_drift", "nav_isb"]);
        assert_eq!(Group::Solution.names().len(), 9);
        assert!(Group::Sigmas.names().iter().all(|n| n.starts_with("nav_sd_")));
        assert_eq!(Group::Counters.names(), ["meas_accepted", "meas_rejected", "imu_refused"]);
        assert!(Group::Parameters.members().all(|(_, v)| v.causality == Causality::Parameter));
        assert!(Group::GnssFix.members().any(|(_, v)| v.ty == VarType::Boolean));
        const PVT: [&str; 6] = names_of(&[Group::ExternalPvt], VarType::Real);
        assert_eq!(PVT, ["gps_lat", "gps_lon", "gps_alt", "gps_vn", "gps_ve", "gps_vd"]);
        const INTS: [&str; 2] = names_of(&[Group::Status, Group::TightUpdate], VarType::Integer);
        assert_eq!(INTS, ["nav_status", "sats_used"]);
    }
}
