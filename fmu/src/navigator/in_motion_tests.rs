use super::*;

#[test]
fn never_at_rest_the_tilt_comes_from_the_gnss_acceleration() {
    // Accelerating at 2 m/s^2 along a 40 deg track, pitched and rolled: the specific force
    // alone would put the pitch 0.2 rad off.
    let e = Euler { roll: 0.03, pitch: 0.05, yaw: 40f64.to_radians() };
    let c_bn = dcm_from_euler(&e);
    let dir = Vector3::new(e.yaw.cos(), e.yaw.sin(), 0.0);
    let (a_n, g_n) = (dir * 2.0, Vector3::new(0.0, 0.0, 9.8));
    let f_b = c_bn.transpose() * (a_n - g_n);
    let mut m = InMotion::default();
    let dt = 0.01;
    for k in 0..=200 {
        if k % 100 == 0 {
            m.on_fix(&(a_n * (k as f64 * dt)));
        }
        assert_eq!(m.can_level(), k >= 100, "step {k}");
        m.add(&ImuIncrement::from_rates(Vector3::zeros(), f_b, dt), true);
    }
    let v = a_n * 2.0;
    let got = euler_from_dcm(&m.attitude(&v, &g_n).to_rotation_matrix().into_inner());
    assert!((got.roll - e.roll).abs() < 1e-9 && (got.pitch - e.pitch).abs() < 1e-9, "{got:?}");
    assert!((got.yaw - e.yaw).abs() < 1e-12);
    assert!(m.leveled_in_motion().is_some_and(|dt| (dt - 1.0).abs() < 1e-9));
}
