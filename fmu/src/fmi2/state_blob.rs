//! The serialized FMU state: a versioned, self-checking byte string.
//!
//! Layout (little endian): magic `GPSINSst`, format version (u32), the GUID of the build (38
//! bytes), the crate version (16 bytes, NUL padded), payload length (u64), the payload, and an
//! FNV-1a 64 checksum of everything before it. The payload is the instance snapshot: FMI state,
//! times, GNSS counters, every variable value, and the navigator (postcard encoding of its serde
//! form, which stores every f64 as its 8 bytes, so a restored state continues bit for bit).
//! A blob from another build, of another format, truncated or corrupted is refused with a
//! message saying which.

use super::guid::GUID;

const MAGIC: &[u8; 8] = b"GPSINSst";
/// Version of the blob layout; bump when the layout or any serialized type changes (2: the
/// filter carries its pending covariance interval instead of an accumulated transition; 3: the
/// navigator split into phase, mechanization, aiding and channel parts, and the IMU mounting;
/// 4: the filter carries the output sigmas' polynomial over the pending interval, the inertial-frame
/// alignment window, the in-motion alignment, the GNSS timing queues; 5: the land-vehicle aiding;
/// 6: a channel's system, the tight filter's inter-system bias state; 7: the learned vehicle
/// frame and the time of the last GNSS aiding).
pub const FORMAT_VERSION: u32 = 8;
const VERSION_FIELD: usize = 16;
const HEADER: usize = 8 + 4 + 38 + VERSION_FIELD + 8;

fn fnv64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= *b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

fn crate_version() -> [u8; VERSION_FIELD] {
    let mut v = [0u8; VERSION_FIELD];
    let s = env!("CARGO_PKG_VERSION").as_bytes();
    let n = s.len().min(VERSION_FIELD);
    v[..n].copy_from_slice(&s[..n]);
    v
}

/// Wrap `payload` into a blob.
pub fn seal(payload: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(HEADER + payload.len() + 8);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(GUID.as_bytes());
    out.extend_from_slice(&crate_version());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(payload);
    let sum = fnv64(&out);
    out.extend_from_slice(&sum.to_le_bytes());
    out
}

/// The payload of a blob, or why the blob cannot be used.
pub fn open(blob: &[u8]) -> Result<&[u8], String> {
    if blob.len() < HEADER + 8 {
        return Err(format!(
            "FMU state of {} bytes is truncated (at least {} expected)",
            blob.len(),
            HEADER + 8
        ));
    }
    if &blob[..8] != MAGIC {
        return Err("not a serialized GpsIns FMU state (bad magic)".into());
    }
    let version = u32::from_le_bytes(blob[8..12].try_into().expect("4 bytes"));
    if version != FORMAT_VERSION {
        return Err(format!("FMU state format {version}, this build reads format {FORMAT_VERSION}"));
    }
    let guid = &blob[12..50];
    if guid != GUID.as_bytes() || blob[50..50 + VERSION_FIELD] != crate_version() {
        return Err(format!(
            "FMU state from another build ({} {}), this is {GUID} {}",
            String::from_utf8_lossy(guid),
            String::from_utf8_lossy(&blob[50..50 + VERSION_FIELD]).trim_end_matches('\0'),
            env!("CARGO_PKG_VERSION")
        ));
    }
    let len = u64::from_le_bytes(blob[HEADER - 8..HEADER].try_into().expect("8 bytes")) as usize;
    if blob.len() != HEADER + len + 8 {
        return Err(format!("FMU state is {} bytes, its header says {}", blob.len(), HEADER + len + 8));
    }
    let (body, sum) = blob.split_at(HEADER + len);
    if fnv64(body) != u64::from_le_bytes(sum.try_into().expect("8 bytes")) {
        return Err("FMU state is corrupted (checksum mismatch)".into());
    }
    Ok(&body[HEADER..])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_every_kind_of_damage_is_named() {
        let blob = seal(b"hello state");
        assert_eq!(open(&blob).unwrap(), b"hello state");
        assert!(open(&blob[..blob.len() - 1]).unwrap_err().contains("bytes"));
        assert!(open(&blob[..10]).unwrap_err().contains("truncated"));
        let mut bad = blob.clone();
        bad[HEADER + 2] ^= 1;
        assert!(open(&bad).unwrap_err().contains("corrupted"));
        let mut other = blob.clone();
        other[20] ^= 1;
        assert!(open(&other).unwrap_err().contains("another build"));
        let mut future = blob.clone();
        future[8] = 9;
        assert!(open(&future).unwrap_err().contains("format 9"));
        assert!(open(b"0123456789012345678901234567890123456789012345678901234567890123456789012345678901")
            .unwrap_err()
            .contains("magic"));
    }
}
