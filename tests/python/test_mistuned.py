"""A mistuned filter is caught by two-sided consistency: told the IMU (or GNSS) sigmas x3 of
the truth it is underconfident (ANEES below the chi-square lower bound), told x0.3 it is
overconfident, and matched it lies inside both bounds (issue 14, robustness to a mistuned
filter). Monte Carlo on the short route: one run's errors are too correlated for bounds."""

from __future__ import annotations

import argparse

import pytest

from harness.montecarlo import cli as mc_cli
from harness.montecarlo.config import SCENARIOS, CampaignConfig
from harness.montecarlo.consistency import chi2_bounds
from harness.montecarlo.job import fmu_parameters
from harness.montecarlo.mistune import SIGMAS, mistune_scales, mistuned
from harness.study.mistuned_mc import SCENARIO, mistuned_campaigns

#: Runs per tuning: the 95 % bounds of an 8-run ANEES (3 dof) are 1.55-4.92.
RUNS = 8


def _settled(c, block: str) -> tuple[float, float, float]:
    """ANEES time mean over the settled epochs (`mistuned_mc.SETTLED_S` on), and its bounds."""
    s = c.settled(block)
    return s["mean"], s["lower"], s["upper"]


@pytest.fixture(scope="module")
def imu_campaigns(fmu_path, short_flight):
    """LC and TC, IMU sigmas told x0.3, x1 and x3, the same 8 draws for each."""
    tunings = ((None, 1.0), ("imu", 0.3), ("imu", 3.0))
    found = mistuned_campaigns(fmu_path, short_flight, runs=RUNS, tunings=tunings)
    return {(c.mode, c.factor): c for c in found}


@pytest.fixture(scope="module")
def gnss_campaigns(fmu_path, short_flight):
    """LC, GNSS sigmas told x0.3 and x3, on the same draws as `imu_campaigns`."""
    tunings = (("gnss", 0.3), ("gnss", 3.0))
    found = mistuned_campaigns(fmu_path, short_flight, RUNS, tunings, modes=("LC",))
    return {c.factor: c for c in found}


def test_bounds_are_those_of_eight_runs():
    lo, hi = chi2_bounds(RUNS, 3)
    assert (round(float(lo), 2), round(float(hi), 2)) == (1.55, 4.92)


@pytest.mark.parametrize("mode", ["LC", "TC"])
def test_matched_filter_is_inside_both_bounds(imu_campaigns, mode):
    c = imu_campaigns[(mode, 1.0)]
    for block in ("pos", "vel", "att"):
        mean, lo, hi = _settled(c, block)
        assert lo < mean < hi, (mode, block, mean, lo, hi)
        assert c.inside_3sigma(block) >= 0.98, (mode, block)


@pytest.mark.parametrize("mode", ["LC", "TC"])
def test_imu_told_x3_is_underconfident(imu_campaigns, mode):
    c = imu_campaigns[(mode, 3.0)]
    mean, lo, _ = _settled(c, "att")
    assert mean < lo, f"{mode} attitude ANEES {mean:.2f} not below its lower bound {lo:.2f}"
    # The one-sided check every sigma-inflating filter passes: it cannot tell.
    assert c.inside_3sigma("att") >= 0.98


@pytest.mark.parametrize("mode", ["LC", "TC"])
def test_imu_told_x03_is_overconfident(imu_campaigns, mode):
    c = imu_campaigns[(mode, 0.3)]
    mean, _, hi = _settled(c, "att")
    assert mean > hi, f"{mode} attitude ANEES {mean:.2f} not above its upper bound {hi:.2f}"
    assert c.inside_3sigma("att") < 0.95
    # Velocity leans the same way (above the matched filter's) without always leaving the
    # bounds: the GNSS velocity holds it.
    assert _settled(c, "vel")[0] > _settled(imu_campaigns[(mode, 1.0)], "vel")[0]


def test_gnss_mistuning_is_caught_on_each_side(gnss_campaigns):
    mean, _, hi = _settled(gnss_campaigns[0.3], "pos")
    assert mean > hi, f"GNSS x0.3: position ANEES {mean:.2f} not above {hi:.2f}"
    # Told the GNSS x3, the position ANEES of these short runs stays inside its bounds (2.3:
    # the slow correlated pseudorange error dominates it), but the velocity's (0.5) does not.
    mean, lo, _ = _settled(gnss_campaigns[3.0], "vel")
    assert mean < lo, f"GNSS x3: velocity ANEES {mean:.2f} not below {lo:.2f}"


def test_the_study_section_flies_the_tests_route(short_flight):
    # The figures these tests check are those of the study's section (same route and cache).
    assert SCENARIOS[SCENARIO].to_dict() == short_flight.meta["settings"]


def test_mistuning_multiplies_exactly_the_sensor_sigmas(short_flight):
    from harness.montecarlo.draws import LevelSigmas, draw_run
    from harness.sensors import apply_init_errors

    sigmas = LevelSigmas.of_level("medium", 1.0, 5.0)
    init = apply_init_errors(short_flight.at(0), draw_run(1, 0, sigmas).init)
    matched = fmu_parameters(CampaignConfig(runs=1), "TC", init)
    for sensors in (("imu",), ("gnss",), ("imu", "gnss")):
        cfg = CampaignConfig(runs=1, scales=mistune_scales(0.3, sensors))
        told = fmu_parameters(cfg, "TC", init)
        scaled = {n for s in sensors for n in SIGMAS[s]}
        assert told == mistuned(matched, 0.3, sensors)
        for name, value in matched.items():
            expected = 0.3 * value if name in scaled else value
            assert told[name] == pytest.approx(expected, rel=1e-15), name
    with pytest.raises(ValueError, match="positive"):
        mistune_scales(0.0)
    with pytest.raises(ValueError, match="unknown sensors"):
        mistune_scales(3.0, ("baro",))


def test_montecarlo_mistune_option():
    p = argparse.ArgumentParser()
    mc_cli.add_parser(p.add_subparsers(dest="cmd"))
    args = p.parse_args(["montecarlo", "--mistune", "0.3"])
    assert mc_cli.campaign_scales(args) == mistune_scales(0.3, ("imu",))
    args = p.parse_args(
        "montecarlo --mistune 3 --mistune-sensors imu,gnss --scale gate_sigma=2".split()
    )
    assert mc_cli.campaign_scales(args) == (("gate_sigma", 2.0),) + mistune_scales(
        3.0, ("imu", "gnss")
    )
    assert mc_cli.campaign_scales(p.parse_args(["montecarlo"])) == ()
    for bad in (["--mistune", "-1"], ["--mistune", "x"], ["--mistune-sensors", "baro"]):
        with pytest.raises(SystemExit):
            p.parse_args(["montecarlo", *bad])
