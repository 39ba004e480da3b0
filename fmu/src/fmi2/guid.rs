//! The GUID: a deterministic digest of the variable table, computed at compile time, so the
//! binary and the modelDescription.xml generated from the same table always agree and any
//! change to the interface yields a new GUID.

use super::variables::{Causality, Initial, VarType, Variability, N_VARIABLES, TABLE, UNITS};

const FNV_PRIME: u64 = 0x0000_0100_0000_01b3;

const fn fnv(mut h: u64, bytes: &[u8]) -> u64 {
    let mut i = 0;
    while i < bytes.len() {
        h ^= bytes[i] as u64;
        h = h.wrapping_mul(FNV_PRIME);
        i += 1;
    }
    // Field separator, so ("ab","c") and ("a","bc") differ.
    h ^= 0xff;
    h.wrapping_mul(FNV_PRIME)
}

const fn fnv_f64(h: u64, x: Option<f64>) -> u64 {
    match x {
        Some(v) => fnv(h, &v.to_bits().to_le_bytes()),
        None => fnv(h, b"-"),
    }
}

const fn fnv_str(h: u64, s: Option<&str>) -> u64 {
    match s {
        Some(v) => fnv(h, v.as_bytes()),
        None => fnv(h, b"-"),
    }
}

const fn digest(seed: u64) -> u64 {
    let mut h = fnv(seed, b"GpsIns/gpsins/FMI2.0/CS");
    let mut i = 0;
    while i < N_VARIABLES {
        let v = &TABLE[i];
        h = fnv(h, v.name.as_bytes());
        h = fnv(h, &[v.ty as u8, v.causality as u8, v.variability as u8]);
        h = fnv(
            h,
            match v.initial {
                Some(Initial::Exact) => b"e",
                Some(Initial::Calculated) => b"c",
                None => b"-",
            },
        );
        h = fnv_f64(h, v.start);
        h = fnv_f64(h, v.min);
        h = fnv_f64(h, v.max);
        h = fnv_str(h, v.unit);
        h = fnv(h, v.group.name().as_bytes());
        i += 1;
    }
    let mut u = 0;
    while u < UNITS.len() {
        h = fnv(h, UNITS[u].name.as_bytes());
        h = fnv_f64(h, Some(UNITS[u].factor));
        u += 1;
    }
    h
}

const HEX: &[u8; 16] = b"0123456789abcdef";

const fn format_guid(hi: u64, lo: u64) -> [u8; 38] {
    let mut out = [0u8; 38];
    out[0] = b'{';
    out[37] = b'}';
    let mut nibble = 0;
    let mut pos = 1;
    while nibble < 32 {
        if pos == 9 || pos == 14 || pos == 19 || pos == 24 {
            out[pos] = b'-';
            pos += 1;
        }
        let word = if nibble < 16 { hi } else { lo };
        let shift = 60 - 4 * (nibble % 16);
        out[pos] = HEX[((word >> shift) & 0xf) as usize];
        pos += 1;
        nibble += 1;
    }
    out
}

const GUID_BYTES: [u8; 38] = format_guid(digest(0xcbf2_9ce4_8422_2325), digest(0x6c62_272e_07bb_0142));

/// The model's GUID, e.g. `{1f0e...}`.
pub const GUID: &str = match std::str::from_utf8(&GUID_BYTES) {
    Ok(s) => s,
    Err(_) => panic!("GUID is ASCII"),
};

// The enums hashed above must stay in sync with the table's meaning.
const _: () = {
    assert!(VarType::Boolean as u8 == 2 && Causality::Output as u8 == 2);
    assert!(Variability::Continuous as u8 == 3);
};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn guid_is_well_formed_and_depends_on_the_table() {
        assert_eq!(GUID.len(), 38);
        assert!(GUID.starts_with('{') && GUID.ends_with('}'));
        assert_eq!(GUID.matches('-').count(), 4);
        assert_ne!(digest(1), digest(2));
        // A change of a single field changes the digest.
        assert_ne!(fnv(0, b"nav_lat"), fnv(0, b"nav_lon"));
        assert_ne!(fnv(fnv(0, b"ab"), b"c"), fnv(fnv(0, b"a"), b"bc"));
    }
}
