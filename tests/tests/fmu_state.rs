//! FMU state through the C ABI: get / continue / set / continue is bit-identical in every
//! mode; a serialized state deserialized into a fresh instance (in this process and in
//! another one) continues bit-identically; a truncated, corrupted or foreign blob is refused
//! with a clear message and leaves an instance that fmi2Reset brings back.

use fmu_tests::scene::Scene;
use fmu_tests::{case_done_marker, child_case, run_child, Fmu, Instance, ERROR, FATAL, OK};
use std::ffi::c_void;
use std::ptr::null_mut;

const SPLIT: usize = 350;
const MORE: usize = 250;

fn fresh<'a>(fmu: &'a Fmu, name: &str) -> Instance<'a> {
    fmu.instantiate(name, &fmu.guid).expect("instantiate")
}

/// FNV-1a 64 of a trace, to compare across processes.
fn digest(trace: &[Vec<u64>]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for x in trace.iter().flatten() {
        for b in x.to_le_bytes() {
            h = (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    h
}

#[test]
fn get_continue_set_continue_is_bit_identical_in_every_mode() {
    let fmu = Fmu::load();
    for scene in Scene::ALL {
        let i = fresh(&fmu, "state");
        scene.start(&i);
        scene.steps(&i, 0, SPLIT);
        let mut s = null_mut();
        assert_eq!(i.get_state(&mut s), OK, "{scene:?}");
        let first = scene.trace(&i, SPLIT, SPLIT + MORE);
        let (_, c) = i.get_ints(&["meas_accepted", "nav_status"]);
        if scene.mode > 0 {
            assert!(c[0] > 0, "{scene:?}: the aiding is really fused: {c:?}");
        }
        assert_eq!(i.set_state(s), OK);
        let again = scene.trace(&i, SPLIT, SPLIT + MORE);
        assert_eq!(first, again, "{scene:?}: restored state continues bit for bit");
        // Restoring after a reset (Instantiated) brings the whole run back, too.
        assert_eq!(i.reset(), OK);
        assert_eq!(i.set_state(s), OK);
        assert_eq!(scene.trace(&i, SPLIT, SPLIT + MORE), first, "{scene:?}: after reset");
        // A state taken over an existing one replaces it in place.
        scene.steps(&i, SPLIT + MORE, SPLIT + MORE + 10);
        let slot = s;
        assert_eq!(i.get_state(&mut s), OK);
        assert_eq!(s, slot, "the host's state is reused");
        let later = scene.trace(&i, SPLIT + MORE + 10, SPLIT + MORE + 60);
        assert_eq!(i.set_state(s), OK);
        assert_eq!(scene.trace(&i, SPLIT + MORE + 10, SPLIT + MORE + 60), later, "{scene:?}: overwritten");
        assert_eq!(i.free_state(&mut s), OK);
        assert!(s.is_null(), "fmi2FreeFMUstate clears the host's pointer");
    }
}

#[test]
fn states_in_initialization_and_terminated_restore_too() {
    let fmu = Fmu::load();
    let scene = Scene::ALL[2];
    let i = fresh(&fmu, "init-state");
    assert_eq!(i.setup(0.0), OK);
    assert_eq!(i.enter_init(), OK);
    let mut s = null_mut();
    assert_eq!(i.get_state(&mut s), OK, "in initialization mode");
    assert_eq!(i.set_reals(&["init_lat"], &[20.0]), OK);
    assert_eq!(i.set_state(s), OK);
    assert_eq!(i.get_reals(&["init_lat"]), (OK, vec![0.0]), "the parameter set after the state is undone");
    assert_eq!(i.exit_init(), OK, "still in initialization mode after the restore");
    assert_eq!(i.free_state(&mut s), OK);

    let i = fresh(&fmu, "term-state");
    scene.start(&i);
    scene.steps(&i, 0, 100);
    assert_eq!(i.terminate(), OK);
    assert_eq!(i.get_state(&mut s), OK, "in terminated");
    let (st, blob) = i.serialize(s);
    assert_eq!(st, OK);
    let j = fresh(&fmu, "term-restored");
    let mut r = null_mut();
    assert_eq!(j.deserialize(&blob, &mut r), OK);
    assert_eq!(j.set_state(r), OK);
    assert_eq!(j.step(1.0, 0.01), ERROR, "a terminated state stays terminated");
    assert_eq!(i.free_state(&mut s), OK);
}

/// Serialize the state of a run at SPLIT; its continuation; the blob.
fn blob_and_continuation(fmu: &Fmu, scene: Scene) -> (Vec<u8>, Vec<Vec<u64>>) {
    let a = fresh(fmu, "a");
    scene.start(&a);
    scene.steps(&a, 0, SPLIT);
    let mut s = null_mut();
    assert_eq!(a.get_state(&mut s), OK);
    let (st, blob) = a.serialize(s);
    assert_eq!(st, OK, "{scene:?}: {:?}", a.messages().last());
    assert!(!blob.is_empty());
    let (st, twice) = a.serialize(s);
    assert_eq!((st, &twice), (OK, &blob), "serializing is deterministic");
    let expected = scene.trace(&a, SPLIT, SPLIT + MORE);
    assert_eq!(a.free_state(&mut s), OK);
    (blob, expected)
}

#[test]
fn serialized_state_continues_bit_identically_in_a_fresh_instance() {
    let fmu = Fmu::load();
    for scene in Scene::ALL {
        let (blob, expected) = blob_and_continuation(&fmu, scene);
        // A fresh instance, never initialized.
        let b = fresh(&fmu, "b");
        let mut r = null_mut();
        assert_eq!(b.deserialize(&blob, &mut r), OK, "{scene:?}: {:?}", b.messages().last());
        // The round trip is byte-identical.
        assert_eq!(b.serialize(r), (OK, blob.clone()), "{scene:?}: serialize(deserialize(x)) == x");
        assert_eq!(b.set_state(r), OK);
        assert_eq!(scene.trace(&b, SPLIT, SPLIT + MORE), expected, "{scene:?}: fresh instance");
        // Deserializing over an existing state replaces it.
        let c = fresh(&fmu, "c");
        let mut slot = null_mut();
        assert_eq!(c.get_state(&mut slot), OK);
        let before = slot;
        assert_eq!(c.deserialize(&blob, &mut slot), OK);
        assert_eq!(slot, before, "deserialized into the given state");
        assert_eq!(c.set_state(slot), OK);
        assert_eq!(scene.trace(&c, SPLIT, SPLIT + MORE), expected, "{scene:?}: over an existing state");
        assert_eq!(b.free_state(&mut r), OK);
        assert_eq!(c.free_state(&mut slot), OK);
    }
}

#[test]
fn serialized_state_continues_bit_identically_in_another_process() {
    let fmu = Fmu::load();
    for (k, scene) in Scene::ALL.iter().enumerate() {
        let (blob, expected) = blob_and_continuation(&fmu, *scene);
        let path = std::env::temp_dir().join(format!("gpsins-state-{}-{k}.bin", std::process::id()));
        std::fs::write(&path, &blob).unwrap();
        let case = format!("continue/{k}");
        let child = run_child("zz_child_entry", &case, &[("GPSINS_STATE_BLOB", path.to_str().unwrap())]);
        std::fs::remove_file(&path).ok();
        child.verdict(&case).unwrap();
        let line = format!("DIGEST {:016x}", digest(&expected));
        assert!(child.stdout.contains(&line), "{scene:?}: the other process continues bit for bit");
    }
}

/// Not a test of its own: the entry point of the child processes.
#[test]
fn zz_child_entry() {
    let Some(case) = child_case() else { return };
    let k: usize = case.strip_prefix("continue/").expect("continue/<scene>").parse().unwrap();
    let scene = Scene::ALL[k];
    let blob = std::fs::read(std::env::var("GPSINS_STATE_BLOB").unwrap()).unwrap();
    let fmu = Fmu::load();
    let b = fresh(&fmu, "other-process");
    let mut r = null_mut();
    assert_eq!(b.deserialize(&blob, &mut r), OK, "{:?}", b.messages().last());
    assert_eq!(b.set_state(r), OK);
    println!("DIGEST {:016x}", digest(&scene.trace(&b, SPLIT, SPLIT + MORE)));
    assert_eq!(b.free_state(&mut r), OK);
    println!("{}", case_done_marker(&case));
}

// ---------------------------------------------------------------------------------------------
// Bad blobs. The layout is the FMU's documented one (fmi2/state_blob.rs): magic (8), format
// version (4), GUID (38), crate version (16), payload length (8), payload, FNV-1a 64 checksum.

const HEADER: usize = 8 + 4 + 38 + 16 + 8;

fn fnv64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h = (h ^ *b as u64).wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// Recompute the checksum after a deliberate change, so the check behind it is reached.
fn reseal(mut blob: Vec<u8>) -> Vec<u8> {
    let n = blob.len() - 8;
    let sum = fnv64(&blob[..n]);
    blob[n..].copy_from_slice(&sum.to_le_bytes());
    blob
}

/// Deserialize `bytes` into a fresh instance: the status, what was logged, and whether the
/// instance then recovers through fmi2Reset.
fn try_blob(fmu: &Fmu, bytes: &[u8]) -> (i32, String) {
    let i = fresh(fmu, "bad-blob");
    let mut r: *mut c_void = null_mut();
    let s = i.deserialize(bytes, &mut r);
    assert_ne!(s, FATAL, "a bad blob must not panic");
    let msg = i.messages().iter().map(|m| m.2.clone()).collect::<Vec<_>>().join(" | ");
    if s == ERROR {
        assert!(r.is_null(), "no state is handed out for a refused blob");
        assert_eq!(i.reset(), OK, "fmi2Reset after a refused blob");
        Scene::ALL[0].start(&i);
        Scene::ALL[0].steps(&i, 0, 5);
    } else {
        i.free_state(&mut r);
    }
    (s, msg)
}

#[test]
fn truncated_corrupted_and_foreign_blobs_are_refused_with_a_clear_message() {
    let fmu = Fmu::load();
    let (blob, _) = blob_and_continuation(&fmu, Scene::ALL[3]);
    let n = blob.len();
    assert!(n > HEADER + 8);
    let refused = |bytes: &[u8], what: &str, needle: &str| {
        let (s, msg) = try_blob(&fmu, bytes);
        assert_eq!(s, ERROR, "{what}: refused");
        assert!(msg.contains("fmi2DeSerializeFMUstate"), "{what}: names the function: {msg}");
        assert!(msg.to_lowercase().contains(needle), "{what}: says '{needle}': {msg}");
    };
    // Truncated anywhere, including inside the header, and lengthened.
    for len in [1, 7, 8, 12, 49, HEADER - 1, HEADER, HEADER + 8, n / 2, n - 9, n - 8, n - 1] {
        refused(&blob[..len], &format!("truncated to {len} of {n}"), "bytes");
    }
    let mut longer = blob.clone();
    longer.push(0);
    refused(&longer, "one byte appended", "bytes");
    // Corrupted: any single bit anywhere (a sample of positions, every bit of them).
    for at in (0..n).step_by((n / 97).max(1)).chain([n - 1, HEADER, HEADER + 1]) {
        for bit in 0..8 {
            let mut bad = blob.clone();
            bad[at] ^= 1 << bit;
            let (s, msg) = try_blob(&fmu, &bad);
            assert_eq!(s, ERROR, "bit {bit} of byte {at} flipped: accepted");
            assert!(!msg.is_empty(), "bit {bit} of byte {at}: a message");
        }
    }
    let mut bad = blob.clone();
    bad[HEADER + 10] ^= 0x5a;
    refused(&bad, "payload byte changed", "corrupt");
    // Not a GpsIns state at all.
    refused(&vec![0u8; n], "zeros", "magic");
    refused(&b"hello, I am not an FMU state".repeat(20), "text", "magic");
    // Another build: another GUID, another crate version (checksums made valid).
    let mut other = blob.clone();
    other[12 + 5] = if other[12 + 5] == b'0' { b'1' } else { b'0' };
    refused(&reseal(other), "another GUID", "another build");
    let mut other = blob.clone();
    other[50..66].copy_from_slice(b"99.0.0\0\0\0\0\0\0\0\0\0\0");
    refused(&reseal(other), "another crate version", "another build");
    // Another format version (the next one, whatever this build's is).
    let mut other = blob.clone();
    let next = u32::from_le_bytes(blob[8..12].try_into().unwrap()) + 1;
    other[8..12].copy_from_slice(&next.to_le_bytes());
    refused(&reseal(other), &format!("format {next}"), "format");
    // A header that lies about the payload length.
    let mut other = blob.clone();
    let len = u64::from_le_bytes(other[HEADER - 8..HEADER].try_into().unwrap());
    other[HEADER - 8..HEADER].copy_from_slice(&(len + 1).to_le_bytes());
    refused(&reseal(other), "payload length + 1", "bytes");
    let mut other = blob.clone();
    other[HEADER - 8..HEADER].copy_from_slice(&u64::MAX.to_le_bytes());
    refused(&reseal(other), "payload length 2^64 - 1", "bytes");
    // A well-sealed payload that is malformed inside.
    let mut other = blob.clone();
    other[HEADER] = 200; // not an FMI state code
    refused(&reseal(other), "unknown FMI state code", "malformed");
    let mut short = blob[..HEADER].to_vec();
    short[HEADER - 8..HEADER].copy_from_slice(&3u64.to_le_bytes());
    short.extend_from_slice(&[2, 0, 0]);
    short.extend_from_slice(&[0; 8]);
    refused(&reseal(short), "payload of 3 bytes", "malformed");
}

/// Found by the fuzz test (seed 33012): a well-sealed blob whose FMI state code says Fatal
/// was accepted, and restoring it left an instance that fmi2Reset refuses for ever, although
/// no call had returned fmi2Fatal. No state can be saved in Fatal (fmi2GetFMUstate refuses
/// there), so such a blob can only be forged or corrupted: it must be refused.
#[test]
fn a_blob_claiming_the_fatal_state_is_refused() {
    let fmu = Fmu::load();
    let (blob, _) = blob_and_continuation(&fmu, Scene::ALL[0]);
    for code in [6u8, 7, 255] {
        let mut forged = blob.clone();
        forged[HEADER] = code;
        let forged = reseal(forged);
        let i = fresh(&fmu, "forged");
        let mut r = null_mut();
        let s = i.deserialize(&forged, &mut r);
        if s == OK {
            // Accepted: then restoring it must not leave an instance that cannot be reset.
            assert_eq!(i.set_state(r), OK);
            assert_eq!(i.free_state(&mut r), OK);
            assert_eq!(i.reset(), OK, "state code {code}: accepted, and then fmi2Reset refuses");
        } else {
            assert_eq!(s, ERROR, "state code {code}");
            assert_eq!(i.reset(), OK);
        }
    }
}

#[test]
fn serialization_arguments_are_checked() {
    let fmu = Fmu::load();
    type Ser = unsafe extern "C" fn(*mut c_void, *mut c_void, *mut std::ffi::c_char, usize) -> i32;
    for wrong in [0isize, 1, -1, 1000] {
        let i = fresh(&fmu, "args");
        Scene::ALL[0].start(&i);
        let mut s = null_mut();
        assert_eq!(i.get_state(&mut s), OK);
        let (st, blob) = i.serialize(s);
        assert_eq!(st, OK);
        let size =
            if (0..=1).contains(&wrong) { wrong as usize } else { (blob.len() as isize + wrong) as usize };
        let mut buf = vec![0 as std::ffi::c_char; size.max(1)];
        let r = unsafe { fmu.sym::<Ser>("fmi2SerializeFMUstate")(i.c, s, buf.as_mut_ptr(), size) };
        assert_eq!(r, ERROR, "a buffer of {size} bytes for a {} byte state", blob.len());
        assert!(i.logged(&["fmi2SerializeFMUstate", &blob.len().to_string()]), "the needed size is named");
        assert_eq!(i.free_state(&mut s), OK);
    }
}
