//! The built gpsins.so driven through its C ABI: the normal calling sequence and misuse.

use fmu_tests::scene::IMU;
use fmu_tests::{Fmu, ERROR, OK, WARNING};
use gpsins::earth::wgs84::{E2, GAMMA_E, OMEGA_IE, SOMIGLIANA_K};

const DT: f64 = 0.01;

/// Increments of a level IMU at rest at latitude `lat_deg` heading north, under normal gravity.
fn at_rest(lat_deg: f64) -> [f64; 6] {
    let lat = lat_deg.to_radians();
    let w = OMEGA_IE;
    let s2 = lat.sin().powi(2);
    let g = GAMMA_E * (1.0 + SOMIGLIANA_K * s2) / (1.0 - E2 * s2).sqrt();
    [w * lat.cos() * DT, 0.0, -w * lat.sin() * DT, 0.0, 0.0, -g * DT]
}

#[test]
fn normal_sequence_at_rest_stays_put() {
    let fmu = Fmu::load();
    let i = fmu.instantiate("rest", &fmu.guid).expect("instantiate");
    assert_eq!(i.setup(0.0), OK);
    assert_eq!(i.enter_init(), OK);
    assert_eq!(i.set_reals(&["init_lat", "init_lon", "init_alt"], &[32.9, 13.2, 0.0]), OK);
    assert_eq!(i.exit_init(), OK);
    let imu = at_rest(32.9);
    let mut t = 0.0;
    for _ in 0..6000 {
        assert_eq!(i.set_reals(&IMU, &imu), OK);
        assert_eq!(i.step(t, DT), OK);
        t += DT;
    }
    let (s, v) = i.get_reals(&["nav_lat", "nav_lon", "nav_alt", "nav_vn", "nav_ve", "nav_vd", "nav_yaw"]);
    assert_eq!(s, OK);
    assert!((v[0] - 32.9).abs() * 111_000.0 < 0.01, "lat {}", v[0]);
    assert!((v[1] - 13.2).abs() * 93_000.0 < 0.01, "lon {}", v[1]);
    assert!(v[2].abs() < 0.01 && v[3..6].iter().all(|x| x.abs() < 1e-3), "{v:?}");
    assert!(v[6].abs() < 1e-6);
    let (s, st) = i.get_ints(&["nav_status"]);
    assert_eq!((s, st[0]), (OK, 2), "free inertial is coasting");
    assert_eq!(i.terminate(), OK);
    assert_eq!(i.reset(), OK);
    // After reset: instantiated again, so a step is misuse but setup works.
    assert_eq!(i.setup(5.0), OK);
}

#[test]
fn wrong_guid_and_type_are_refused() {
    let fmu = Fmu::load();
    assert!(fmu.instantiate("bad", "{00000000-0000-0000-0000-000000000000}").is_none());
}

#[test]
fn misuse_returns_error_with_a_message() {
    let fmu = Fmu::load();
    // Step before initialization.
    let i = fmu.instantiate("m1", &fmu.guid).unwrap();
    assert_eq!(i.step(0.0, DT), ERROR);
    assert!(i
        .messages()
        .iter()
        .any(|(s, c, m)| *s == ERROR && c == "logStatusError" && m.contains("fmi2DoStep")));

    // Unknown value reference, output set, fixed parameter after init, bad step sizes.
    let i = fmu.instantiate("m2", &fmu.guid).unwrap();
    assert_eq!(i.set_real_vrs(&[999_999], &[1.0]), ERROR);
    let i = fmu.instantiate("m3", &fmu.guid).unwrap();
    assert_eq!(i.set_reals(&["nav_lat"], &[1.0]), ERROR);
    let i = fmu.instantiate("m4", &fmu.guid).unwrap();
    assert_eq!(i.enter_init(), OK);
    assert_eq!(i.exit_init(), OK);
    assert_eq!(i.set_reals(&["init_lat"], &[10.0]), ERROR);
    assert!(i.messages().iter().any(|(_, _, m)| m.contains("init_lat") && m.contains("fixed")));
    for (t, h) in [(0.0, -0.01), (0.0, 0.0), (0.0, f64::NAN), (0.0, f64::INFINITY), (3.0, 0.01)] {
        let i = fmu.instantiate("m5", &fmu.guid).unwrap();
        assert_eq!(i.enter_init(), OK);
        assert_eq!(i.exit_init(), OK);
        assert_eq!(i.step(t, h), ERROR, "t={t} h={h}");
    }
    // A parameter out of range is refused at initialization, naming it and its range.
    let i = fmu.instantiate("m6", &fmu.guid).unwrap();
    assert_eq!(i.enter_init(), OK);
    assert_eq!(i.set_reals(&["init_lat"], &[95.0]), OK);
    assert_eq!(i.exit_init(), ERROR);
    assert!(i.messages().iter().any(|(_, _, m)| m.contains("init_lat") && m.contains("[-90, 90] deg")));
    // A mode this build does not run is refused, not silently run as another.
    let i = fmu.instantiate("m7", &fmu.guid).unwrap();
    assert_eq!(i.enter_init(), OK);
    assert_eq!(i.set_ints(&["mode"], &[9]), OK);
    assert_eq!(i.exit_init(), ERROR);
    // NULL component.
    type F = unsafe extern "C" fn(*mut std::ffi::c_void) -> i32;
    assert_eq!(unsafe { fmu.sym::<F>("fmi2Terminate")(std::ptr::null_mut()) }, ERROR);
}

#[test]
fn non_finite_imu_sample_is_refused_and_counted_without_pollution() {
    let fmu = Fmu::load();
    let run = |poison: bool| {
        let i = fmu.instantiate("nan", &fmu.guid).unwrap();
        i.enter_init();
        i.set_reals(&["init_lat"], &[45.0]);
        assert_eq!(i.exit_init(), OK);
        let imu = at_rest(45.0);
        let mut t = 0.0;
        for k in 0..500 {
            let mut x = imu;
            if poison && k == 200 {
                x[4] = f64::NAN;
            }
            i.set_reals(&IMU, &x);
            let s = i.step(t, DT);
            assert_eq!(s, if poison && k == 200 { WARNING } else { OK });
            if poison && k == 200 {
                assert_eq!(i.get_ints(&["nav_status", "imu_refused"]).1, vec![3, 1]);
            }
            t += DT;
        }
        let out = i.get_reals(&["nav_lat", "nav_alt", "nav_vn", "nav_vd"]).1;
        assert!(out.iter().all(|x| x.is_finite()));
        assert_eq!(i.get_ints(&["nav_status"]).1[0], 2, "fault clears once inputs are good");
        out
    };
    let clean = run(false);
    let poisoned = run(true);
    // The refused sample was replaced by the last good one, which at rest is the same sample.
    assert_eq!(clean, poisoned);
}

type StateFn = unsafe extern "C" fn(*mut std::ffi::c_void, *mut *mut std::ffi::c_void) -> i32;
type SizeFn = unsafe extern "C" fn(*mut std::ffi::c_void, *mut std::ffi::c_void, *mut usize) -> i32;
type SerFn = unsafe extern "C" fn(*mut std::ffi::c_void, *mut std::ffi::c_void, *mut u8, usize) -> i32;
type DeFn = unsafe extern "C" fn(*mut std::ffi::c_void, *const u8, usize, *mut *mut std::ffi::c_void) -> i32;
type SetStateFn = unsafe extern "C" fn(*mut std::ffi::c_void, *mut std::ffi::c_void) -> i32;

/// Steps of a turning, accelerating IMU (not at rest, so the state really evolves).
fn run_steps(i: &fmu_tests::Instance, t0: f64, n: usize) -> Vec<f64> {
    let mut t = t0;
    for k in 0..n {
        let a = (k as f64 * 0.01).sin();
        i.set_reals(&IMU, &[1e-4 * a, 2e-5, 3e-4, 0.02 * a, 0.01, -0.0979]);
        assert_eq!(i.step(t, DT), OK);
        t += DT;
    }
    i.get_reals(&[
        "nav_lat", "nav_lon", "nav_alt", "nav_vn", "nav_ve", "nav_vd", "nav_roll", "nav_yaw", "nav_sd_n",
    ])
    .1
}

#[test]
fn serialized_state_continues_bit_identically_in_a_fresh_instance() {
    let fmu = Fmu::load();
    let a = fmu.instantiate("a", &fmu.guid).unwrap();
    a.enter_init();
    a.set_reals(&["init_lat", "init_alt", "init_vn"], &[32.9, 1200.0, 50.0]);
    a.set_ints(&["mode"], &[2]);
    assert_eq!(a.exit_init(), OK);
    run_steps(&a, 0.0, 300);
    let (get, size_of, ser, de, set, free) = unsafe {
        (
            fmu.sym::<StateFn>("fmi2GetFMUstate"),
            fmu.sym::<SizeFn>("fmi2SerializedFMUstateSize"),
            fmu.sym::<SerFn>("fmi2SerializeFMUstate"),
            fmu.sym::<DeFn>("fmi2DeSerializeFMUstate"),
            fmu.sym::<SetStateFn>("fmi2SetFMUstate"),
            fmu.sym::<StateFn>("fmi2FreeFMUstate"),
        )
    };
    let mut state = std::ptr::null_mut();
    assert_eq!(unsafe { get(a.c, &mut state) }, OK);
    let mut n = 0usize;
    assert_eq!(unsafe { size_of(a.c, state, &mut n) }, OK);
    let mut blob = vec![0u8; n];
    assert_eq!(unsafe { ser(a.c, state, blob.as_mut_ptr(), n) }, OK);
    let expected = run_steps(&a, 3.0, 500);

    let b = fmu.instantiate("b", &fmu.guid).unwrap();
    let mut restored = std::ptr::null_mut();
    assert_eq!(unsafe { de(b.c, blob.as_ptr(), n, &mut restored) }, OK);
    assert_eq!(unsafe { set(b.c, restored) }, OK);
    let got = run_steps(&b, 3.0, 500);
    assert_eq!(
        got.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
        expected.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
    );

    // Truncated, corrupted and wrong-size blobs are refused with a message.
    let c = fmu.instantiate("c", &fmu.guid).unwrap();
    let mut s2 = std::ptr::null_mut();
    assert_eq!(unsafe { de(c.c, blob.as_ptr(), n - 1, &mut s2) }, ERROR);
    let c = fmu.instantiate("c2", &fmu.guid).unwrap();
    let mut bad = blob.clone();
    bad[n / 2] ^= 0x40;
    assert_eq!(unsafe { de(c.c, bad.as_ptr(), n, &mut s2) }, ERROR);
    assert!(c.messages().iter().any(|(_, _, m)| m.contains("corrupted")));
    let mut small = vec![0u8; n - 3];
    assert_eq!(unsafe { ser(a.c, state, small.as_mut_ptr(), n - 3) }, ERROR);
    unsafe {
        free(b.c, &mut restored);
    }
    assert!(restored.is_null());
}
