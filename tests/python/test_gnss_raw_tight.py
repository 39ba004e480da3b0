"""Tight coupling on the real log: the walk's IMU with the raw channels of its u-blox log."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from harness.gnss.channels import CoverageWindow
from harness.gnss_raw.compare import ned_errors
from harness.gnss_raw.gnss_only import fmu_gnss_fixes
from harness.gnss_raw.gps_time import WEEK_S
from harness.gnss_raw.observations import epoch_fix
from harness.gnss_raw.pipeline import front_end
from harness.gnss_raw.reference import Q_FIX, match_epochs, read_pos
from harness.gnss_raw.tight import GPS_ORIGIN_UNIX, coupled_run
from harness.gnss_raw.withheld import run_windows, window_errors, withheld

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "data" / "walk_0827"


@pytest.fixture(scope="module")
def fe():
    # GPS only: the figures below are those of the four GPS satellites.
    return front_end(DATA / "gnss_1730.ubx", systems=("GPS",))


@pytest.fixture(scope="module")
def ref():
    return read_pos(DATA / "gnss_1730_sf.pos")


def test_tight_coupling_follows_the_raw_fix_without_fault(fmu_path, fe, ref):
    run = coupled_run(fmu_path, fe, DATA, mode=3)
    for name in ("nav_lat", "nav_lon", "nav_alt"):
        assert np.isfinite(run.outputs[name]).all()
    assert (run.outputs["nav_status"] != 3).all()
    assert np.mean(run.outputs["sats_used"] == 4) > 0.95
    tc = run.summary(ref)
    assert tc.n > 300
    # The error is the satellites' own (1-7 m offsets per satellite through the whole log, no
    # redundancy with four): coupling cannot remove it, but must not add to it much (the
    # GNSS-only fix: 7.96 m with the dual-frequency ionosphere, 8.47 m with Klobuchar).
    assert tc.h_rmse < 1.15 * 7.96
    # The velocity is where the IMU helps: better than the FMU's own Doppler velocity.
    assert run.velocity_rmse(ref) < 0.85 * run.velocity_rmse(ref, "gnss")


def test_withheld_satellites_fused_without_fault(fmu_path, fe, ref):
    """Satellites set (withheld) and rise again: tight coupling fuses the ones left, coasts on
    none, and comes back, with no NaN or fault. (Which of TC and LC drifts less in the window
    depends on the receiver-clock and noise tuning on this log; the figures are in the report.)
    """
    tow0 = float(fe.epochs[0].tow)
    for n in (3, 0):
        run = coupled_run(fmu_path, withheld(fe, CoverageWindow(60.0, 80.0, n)), DATA, mode=3)
        t = run.t_gpst - (fe.epochs[0].week * WEEK_S + tow0 + GPS_ORIGIN_UNIX)
        inside = (t > 62.0) & (t < 79.0)
        assert (run.outputs["sats_used"][inside] <= n).all()
        assert (run.outputs["sats_used"][inside] == n).mean() > 0.9
        assert (run.outputs["sats_used"][t > 85.0] == 4).mean() > 0.9  # back to four
        assert np.isfinite(run.outputs["nav_lat"]).all() and (run.outputs["nav_status"] != 3).all()
        end, worst, drift = window_errors(run, ref, tow0, 60.0, 20.0)
        assert np.isfinite([end, worst, drift]).all() and worst < 30.0


# GPS and Galileo, the front end's default: ten satellites, two receiver time scales.


@pytest.fixture(scope="module")
def fe_both():
    return front_end(DATA / "gnss_1730.ubx")


def _gnss_errors(fixes, ref) -> np.ndarray:
    """NED errors of the FMU's GNSS-only fixes on the reference's fixed epochs."""
    i = match_epochs(fixes.tow, ref.tow)
    ok = (i >= 0) & fixes.valid
    ok[ok] = ref.quality[i[ok]] == Q_FIX
    j = i[ok]
    return ned_errors(
        fixes.lat[ok], fixes.lon[ok], fixes.alt[ok], ref.lat[j], ref.lon[j], ref.height[j]
    )


def _h_rmse(ned: np.ndarray, offset: np.ndarray | None = None) -> float:
    d = ned[:, :2] - (0.0 if offset is None else offset[:2])
    return float(np.sqrt(np.mean(np.sum(d**2, axis=1))))


def test_tight_coupling_on_gps_and_galileo_estimates_the_time_offset(fmu_path, fe_both, ref):
    assert fe_both.systems == ("GPS", "Galileo")
    run = coupled_run(fmu_path, fe_both, DATA, mode=3)
    for name in ("nav_lat", "nav_lon", "nav_alt", "nav_isb"):
        assert np.isfinite(run.outputs[name]).all()
    assert (run.outputs["nav_status"] != 3).all()
    assert np.mean(run.outputs["sats_used"] >= 8) > 0.9
    # The receiver's Galileo-minus-GPS offset: with the dual-frequency ionosphere it holds the
    # difference of the receiver's own L1/L2C and E1/E5a delays, and the least-squares fixes
    # put it at +2.5 m (spread 2.1 m; with Klobuchar -0.05 m, spread 0.6 m); the filter's
    # estimate settles near it instead of absorbing ranges.
    offsets = [epoch_fix(e.sats).system_offsets.get(1) for e in fe_both.epochs]
    lsq = np.mean([o for o in offsets if o is not None])
    assert 1.5 < lsq < 3.5
    late = run.t_gpst > run.t_gpst[0] + 30.0
    isb = run.outputs["nav_isb"][late]
    assert np.abs(isb - lsq).max() < 2.0 and np.std(isb) < 1.0, (isb.min(), isb.max())
    # Against the fixes' own FMU solution: every single-point solution of this log, RTKLIB's
    # too, sits metres off the reference (docs/gnss_raw.md); about its mean the coupled
    # solution is far steadier, and with the dual-frequency ionosphere (the default) it beats
    # the fix against the reference too (6.0 m against 6.8 m; with Klobuchar it did not: 8.50
    # against 8.36 m).
    fixes = fmu_gnss_fixes(fmu_path, fe_both)
    gnss = _gnss_errors(fixes, ref)
    tc = run.errors_at(ref)
    assert _h_rmse(tc, tc.mean(0)) < 0.75 * _h_rmse(gnss, gnss.mean(0))
    assert _h_rmse(tc) < _h_rmse(gnss)
    assert run.velocity_rmse(ref) < 0.85 * run.velocity_rmse(ref, "gnss")


def test_withheld_satellites_tight_drifts_at_most_half_of_loose(fmu_path, fe_both, ref):
    """The paper's experiment on the real log: 3, 2, 1, 0 satellites left for 20 s. Loose
    coupling on the FMU's own fix has no fix below four and coasts on the MEMS IMU; tight
    coupling fuses what is left. Its error at the window's end is at most half of LC's."""
    results = {(r.mode, r.n_sats): r for r in run_windows(fmu_path, fe_both, DATA, ref)}
    for n in (3, 2, 1, 0):
        tc, lc = results[(3, n)], results[(2, n)]
        assert np.isfinite([tc.end_error, lc.end_error]).all()
        assert tc.end_error <= 0.5 * lc.end_error, (n, tc, lc)
    assert results[(3, 3)].drift < results[(2, 3)].drift / 5.0
