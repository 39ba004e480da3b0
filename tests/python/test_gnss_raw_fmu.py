"""The FMU's GNSS-only fix on the real log's raw channels, beside RTKLIB's single-point solution
of the same log and against the receiver's RTK fixes."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from harness.gnss_raw import rtklib
from harness.gnss_raw.fmu_feed import channel_values
from harness.gnss_raw.gnss_only import fmu_gnss_fixes
from harness.gnss_raw.pipeline import front_end
from harness.gnss_raw.reference import read_pos
from harness.gnss_raw.scoring import score
from harness.gnss_raw.tight import coupled_run

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "data" / "walk_0827"


@pytest.fixture(scope="module")
def fe():
    # GPS only: the figures below are those of the four GPS satellites; Klobuchar, the model
    # of the RTKLIB solution it is compared with.
    return front_end(DATA / "gnss_1730.ubx", systems=("GPS",), iono="klobuchar")


def test_fmu_gnss_only_fix_equals_rtklib_spp(fmu_path, fe, tmp_path):
    if not rtklib.available():
        pytest.fail("RTKLIB (convbin, rnx2rtkp) not found: apt-get install rtklib (.ci/run does)")
    fixes = fmu_gnss_fixes(fmu_path, fe)
    assert np.isfinite(fixes.run["gnss_lat"]).all() and (fixes.run["nav_status"] != 3).all()
    # A fix wherever four satellites are on the channels, none where G23's pseudorange is invalid.
    four = np.array([sum(s is not None for s in ch) == 4 for ch in fe.plan])
    assert (fixes.valid == four).all() and four.sum() == 528
    assert (fixes.sats[fixes.valid] == 4).all()
    obs, nav = rtklib.to_rinex(DATA / "gnss_1730.ubx", tmp_path)
    spp = read_pos(rtklib.spp(obs, nav, tmp_path / "spp.pos", fe.mask_deg))
    s = score(fe, fixes, read_pos(DATA / "gnss_1730_sf.pos"), spp)
    assert s.fmu.n >= 340
    assert s.fmu.h_rmse <= 1.1 * s.rtklib.h_rmse
    assert (s.fmu_minus_rtklib < [0.01, 0.01, 0.02]).all(), s.fmu_minus_rtklib
    assert 7.0 < s.fmu.h_rmse < 10.0  # the four-satellite geometry's error on this log


def test_fmu_dual_frequency_fix_against_rtklib_iono_free_spp(fmu_path, tmp_path):
    """GPS L1/L2C: the FMU's fix on the code-only dual-frequency ranges is rnx2rtkp's
    ionosphere-free single point solution (the same model) to centimetres; carrier-smoothed
    (the default) it stays within 1.1 times RTKLIB's error on the same epochs, and both lose
    the Klobuchar north bias (rnx2rtkp's Klobuchar solution: +4.1 m)."""
    if not rtklib.available():
        pytest.fail("RTKLIB (convbin, rnx2rtkp) not found: apt-get install rtklib (.ci/run does)")
    obs, nav = rtklib.to_rinex(DATA / "gnss_1730.ubx", tmp_path)
    spp = read_pos(rtklib.spp(obs, nav, tmp_path / "spp.pos", 15.0, dual=True))
    ref = read_pos(DATA / "gnss_1730_sf.pos")
    codes = front_end(DATA / "gnss_1730.ubx", systems=("GPS",), iono="dual", smoothing=False)
    s = score(codes, fmu_gnss_fixes(fmu_path, codes), ref, spp)
    assert s.fmu.n >= 340
    assert (s.fmu_minus_rtklib < [0.01, 0.01, 0.03]).all(), s.fmu_minus_rtklib
    assert abs(s.rtklib.mean_n) < 1.0
    smoothed = front_end(DATA / "gnss_1730.ubx", systems=("GPS",))
    s = score(smoothed, fmu_gnss_fixes(fmu_path, smoothed), ref, spp)
    assert s.fmu.h_rmse <= 1.1 * s.rtklib.h_rmse
    assert abs(s.fmu.mean_n) < 1.5


def test_galileo_channels_reach_the_fmu_as_their_own_time_scale(fmu_path):
    """GPS and Galileo through the real FMU: every channel carries its satellite's system, and
    raising every Galileo range by 20 m (a receiver whose Galileo time is 67 ns off GPS's)
    moves neither the GNSS-only fix nor, beyond decimetres, the tight solution: the fix
    solves for the offset, the filter estimates it (`nav_isb`)."""
    both = front_end(DATA / "gnss_1730.ubx")
    values = channel_values(both.plan)
    for k in range(12):
        for e, channels in enumerate(both.plan):
            s = channels[k]
            code = 0 if s is None else {"GPS": 0, "Galileo": 1}[s.system]
            assert values[f"sv{k + 1}_system"][e] == code
    assert any((values[f"sv{k}_system"] == 1).any() for k in range(1, 13))
    raised = dataclasses.replace(
        both,
        plan=[
            [
                None
                if s is None
                else dataclasses.replace(s, pr=s.pr + 20.0)
                if s.system == "Galileo"
                else s
                for s in channels
            ]
            for channels in both.plan
        ],
    )
    a, b = fmu_gnss_fixes(fmu_path, both), fmu_gnss_fixes(fmu_path, raised)
    assert (a.valid == b.valid).all() and a.valid.sum() > 500
    lat = np.radians(a.lat[a.valid])
    dn = np.radians(b.lat[a.valid] - a.lat[a.valid]) * 6.371e6
    de = np.radians(b.lon[a.valid] - a.lon[a.valid]) * 6.371e6 * np.cos(lat)
    assert np.abs(dn).max() < 0.01 and np.abs(de).max() < 0.01
    assert np.abs(b.alt[a.valid] - a.alt[a.valid]).max() < 0.01
    run_a = coupled_run(fmu_path, both, DATA, mode=3)
    run_b = coupled_run(fmu_path, raised, DATA, mode=3)
    late = run_a.t_gpst > run_a.t_gpst[0] + 30.0
    shift = run_b.outputs["nav_isb"][late] - run_a.outputs["nav_isb"][late]
    assert np.abs(shift - 20.0).max() < 0.5, (shift.min(), shift.max())
    dlat = np.radians(run_b.outputs["nav_lat"][late] - run_a.outputs["nav_lat"][late]) * 6.371e6
    assert np.abs(dlat).max() < 0.3
