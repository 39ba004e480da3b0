"""Klobuchar scaled to the epoch's dual-frequency delays (`iono_scaling`) for the single-frequency
satellites of a system that mixes the two models: the fit on synthetic delays (exact, noisy),
its guards, the ranges it gives in one epoch of the front end, and on the real walk log with
the second code of some satellites taken away."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

import harness.gnss_raw.iono_scaling as scaling
import harness.gnss_raw.observations as obs
import harness.gnss_raw.pipeline as pipeline
from harness.gnss.constants import C
from harness.gnss_raw.drops import DropCounter
from harness.gnss_raw.dual_frequency import F_L1, F_L2, SECOND_BANDS, gamma
from harness.gnss_raw.gnss_only import fmu_gnss_fixes
from harness.gnss_raw.iono_scaling import K_RANGE, MIN_LEVER_M, fit_scale, lever, weight
from harness.gnss_raw.klobuchar import DEFAULT_COEFFICIENTS, klobuchar_delay, obliquity_factor
from harness.gnss_raw.ubx_log import RawEpoch, RawMeasurement, read_ubx

ROOT = Path(__file__).resolve().parents[2]
UBX = ROOT / "data" / "walk_0827" / "gnss_1730.ubx"

#: Elevations (deg) of a full sky, and Klobuchar's delays there for a 3 m vertical delay.
SKY = np.radians([15.0, 22.0, 30.0, 40.0, 52.0, 65.0, 80.0, 88.0])
K_SKY = [3.0 * obliquity_factor(e) for e in SKY]


def test_the_obliquity_factor_and_the_weights():
    # F = 1 + 16 (0.53 - E)^3, E in semicircles (IS-GPS-200 20.3.3.5.2.5).
    assert obliquity_factor(math.radians(90.0)) == pytest.approx(1.0 + 16.0 * 0.03**3, rel=1e-9)
    assert obliquity_factor(math.radians(15.0)) == pytest.approx(2.4258, abs=1e-4)
    assert weight(math.radians(15.0)) == pytest.approx(1.0 / 2.4258**2, rel=1e-4)
    # Klobuchar's night-time delay is 5 ns times F.
    k = klobuchar_delay(0.0, 0.0, math.radians(15.0), 0.0, 0.0, DEFAULT_COEFFICIENTS)
    assert k == pytest.approx(C * 5e-9 * 2.4258, rel=1e-4)


def test_the_fit_recovers_k_and_b_from_exact_delays():
    assert lever(K_SKY, [weight(e) for e in SKY]) == pytest.approx(2.41, abs=0.01)
    for k, b in ((1.8, -2.5), (0.6, 1.2), (2.0, 0.0)):
        fit = fit_scale([k * x + b for x in K_SKY], K_SKY, SKY)
        assert fit.both and not fit.clamped and fit.n == len(SKY)
        assert fit.k == pytest.approx(k, abs=1e-12) and fit.b == pytest.approx(b, abs=1e-11)
        # A single-frequency satellite at 10 deg gets the model's delay, b with its sign.
        kj = 3.0 * obliquity_factor(math.radians(10.0))
        assert fit.delay(kj) == pytest.approx(k * kj + b, abs=1e-11)


def test_the_fit_on_noisy_delays_has_the_documented_scatter():
    """Residual sd sigma_0 F (the weights' model), sigma_0 = 0.5 m: over 400 epochs k and b
    are unbiased and scatter as sd(k) = sigma_0 / sqrt(S_xx) = 0.21, sd(b) = sigma_0
    sqrt(1 / sum w + x_w^2 / S_xx)."""
    rng = np.random.default_rng(11)
    k0, b0, s0 = 1.8, -2.5, 0.5
    f = np.array([obliquity_factor(e) for e in SKY])
    w = 1.0 / f**2
    x = np.array(K_SKY)
    fits = [fit_scale(k0 * x + b0 + rng.normal(0.0, s0 * f), x, SKY) for _ in range(400)]
    ks, bs = np.array([q.k for q in fits]), np.array([q.b for q in fits])
    assert all(q.both and not q.clamped for q in fits)
    sxx = lever(x, w) ** 2
    xw = np.sum(w * x) / np.sum(w)
    sd_k, sd_b = s0 / math.sqrt(sxx), s0 * math.sqrt(1.0 / np.sum(w) + xw**2 / sxx)
    assert sd_k == pytest.approx(0.207, abs=0.001) and sd_b == pytest.approx(0.81, abs=0.01)
    assert abs(ks.mean() - k0) < 3 * sd_k / 20 and abs(bs.mean() - b0) < 3 * sd_b / 20
    assert np.std(ks) == pytest.approx(sd_k, rel=0.15)
    assert np.std(bs) == pytest.approx(sd_b, rel=0.15)
    # The prediction for a satellite among them is better than either parameter.
    kj = 3.0 * obliquity_factor(math.radians(35.0))
    pred = np.array([q.delay(kj) for q in fits])
    assert np.std(pred - (k0 * kj + b0)) < 0.5 * sd_b  # 0.32 m expected


def test_too_few_satellites_or_too_little_spread_fit_k_alone():
    # Two satellites (the spread would do): k alone, b = 0, the weighted ratio (hand).
    e2, x2, y2 = SKY[[0, 7]], [K_SKY[0], K_SKY[7]], [12.0, 5.0]
    fit = fit_scale(y2, x2, e2)
    w = [weight(e) for e in e2]
    hand = (w[0] * x2[0] * y2[0] + w[1] * x2[1] * y2[1]) / (w[0] * x2[0] ** 2 + w[1] * x2[1] ** 2)
    assert not fit.both and fit.b == 0.0 and fit.n == 2
    assert fit.k == pytest.approx(hand, rel=1e-12)
    # One satellite: the ratio; it reproduces that satellite's delay.
    one = fit_scale([7.0], [3.5], [math.radians(40.0)])
    assert not one.both and one.k == pytest.approx(2.0) and one.delay(3.5) == pytest.approx(7.0)
    # Five satellites near the zenith: their Klobuchar delays hardly differ; k alone takes b
    # in: k = 1.5 + 2 / 3.03 (the mean of K), nearly.
    near = np.radians([70.0, 74.0, 78.0, 82.0, 86.0])
    xs = [3.0 * obliquity_factor(e) for e in near]
    assert lever(xs, [weight(e) for e in near]) < 0.1 * MIN_LEVER_M
    fit = fit_scale([1.5 * x + 2.0 for x in xs], xs, near)
    assert not fit.both and fit.b == 0.0 and fit.k == pytest.approx(2.154, abs=0.001)
    # Just enough lever (2.41 m): both; without the 15 deg satellite (1.91 m): k alone.
    assert fit_scale([x + 1.0 for x in K_SKY], K_SKY, SKY).both
    assert not fit_scale([x + 1.0 for x in K_SKY[1:]], K_SKY[1:], SKY[1:]).both
    assert fit_scale([], [], []) is None


def test_k_is_clamped_and_b_fitted_with_k_held():
    lo, hi = K_RANGE
    assert (lo, hi) == (0.2, 5.0)
    fit = fit_scale([8.0 * x - 1.0 for x in K_SKY], K_SKY, SKY)
    assert fit.both and fit.clamped and fit.k == hi
    w = np.array([weight(e) for e in SKY])
    x, y = np.array(K_SKY), 8.0 * np.array(K_SKY) - 1.0
    assert fit.b == pytest.approx(np.sum(w * (y - hi * x)) / np.sum(w), rel=1e-12)
    low = fit_scale([0.1 * K_SKY[0]], [K_SKY[0]], [SKY[0]])
    assert low.clamped and low.k == lo and low.b == 0.0
    neg = fit_scale([-3.0, 5.0], K_SKY[:2], SKY[:2])  # a wild code delay
    assert lo <= neg.k <= hi


# --------------------------------------------------------------------------------------------
# One epoch of the front end: the ranges of both models carry the same receiver term.


RECEIVER = np.array([6378137.0, 0.0, 0.0])
POSITIONS = {
    1: np.array([15600e3, 7540e3, 20140e3]),
    2: np.array([18760e3, 2750e3, 18610e3]),
    3: np.array([17610e3, 14630e3, 13480e3]),
    4: np.array([19170e3, 610e3, 18390e3]),
    5: np.array([26000e3, -3000e3, 1500e3]),
    6: np.array([14000e3, -12000e3, 17000e3]),
}


@pytest.fixture
def one_epoch(monkeypatch):
    """correct_epoch on six GPS satellites at a stand-in geometry (satellite clocks and T_GD
    zero), receiver delays d1 = 4 m on L1, d2 = 9 m on L2 (b = 5 / (gamma - 1) = 7.729 m), the
    ionosphere 2.2 times Klobuchar's; satellites 1-4 have L2C."""

    def state(eph, tow, pr):
        return tow, SimpleNamespace(pos=POSITIONS[eph.prn], vel=np.zeros(3), clock=0.0, drift=0.0)

    monkeypatch.setattr(obs, "transmission_state", state)
    ephs = {
        p: SimpleNamespace(prn=p, system="GPS", sf1=SimpleNamespace(tgd=0.0), group_delay=0.0)
        for p in POSITIONS
    }

    class Store:
        iono = None

        def select(self, prn, tow, causal, system):
            return ephs[prn], ""

    tow, k_true, d1, d2 = 100.0, 2.2, 4.0, 9.0
    g = gamma(F_L1, F_L2)
    # Klobuchar's delay of each satellite where the front end sees it from (a first pass).
    rho = {p: float(np.linalg.norm(pos - RECEIVER)) for p, pos in POSITIONS.items()}
    first = RawEpoch(2381, tow, tuple(_m(p, 0, rho[p]) for p in POSITIONS))
    em, _ = obs.correct_epoch(first, Store(), DropCounter(), RECEIVER, iono="klobuchar")
    klob = {s.prn: s.iono for s in em.sats}
    meas = []
    for p in POSITIONS:
        i1 = k_true * klob[p]
        meas.append(_m(p, 0, rho[p] + d1 + i1))
        if p <= 4:
            meas.append(_m(p, 3, rho[p] + d2 + g * i1))
    epoch = RawEpoch(2381, tow, tuple(meas))

    def run(iono="auto"):
        em, _ = obs.correct_epoch(epoch, Store(), DropCounter(), RECEIVER, iono=iono)
        return _by(em), {p: s.pr + s.tropo - rho[p] for p, s in _by(em).items()}

    return SimpleNamespace(run=run, klob=klob, k=k_true, b=(d2 - d1) / (g - 1.0), d1=d1)


def _m(sv, sig, pr):
    return RawMeasurement("GPS", sv, sig, pr, 0.0, 45.0, True, 5000)


def _by(em):
    return {s.prn: s for s in em.sats}


def test_scaled_klobuchar_ranges_carry_the_receiver_term_of_the_dual_ones(one_epoch, monkeypatch):
    """What the model is for: every range, dual-frequency or scaled Klobuchar, is rho + d1 - b
    (one receiver term for the clock to take). Plain Klobuchar leaves (k - 1) K_j + b in the
    single-frequency ones. (The four satellites' lever is short: the guard is lowered here, it
    is tested above.)"""
    monkeypatch.setattr(scaling, "MIN_LEVER_M", 0.0)
    sats, resid = one_epoch.run()
    common = one_epoch.d1 - one_epoch.b
    assert one_epoch.b == pytest.approx(7.729, abs=1e-3)
    for p in (1, 2, 3, 4):
        assert sats[p].iono_model == "dual code" and sats[p].scale is None
        assert resid[p] == pytest.approx(common, abs=1e-3)
    for p in (5, 6):
        s = sats[p]
        assert s.iono_model == "scaled" and s.scale.both and s.scale.n == 4
        assert s.scale.k == pytest.approx(one_epoch.k, abs=1e-4)
        assert s.scale.b == pytest.approx(one_epoch.b, abs=1e-3)
        assert s.iono == pytest.approx(one_epoch.k * one_epoch.klob[p] + one_epoch.b, abs=1e-3)
        assert resid[p] == pytest.approx(common, abs=1e-3)
    # Plain Klobuchar (what auto did before): metres apart from the others.
    monkeypatch.setattr(obs, "_scale_fits", lambda *a: {})
    _, plain = one_epoch.run()
    for p in (5, 6):
        off = plain[p] - common
        assert off == pytest.approx((one_epoch.k - 1.0) * one_epoch.klob[p] + one_epoch.b, abs=1e-3)
        assert abs(off) > 9.0


def test_with_the_guard_k_alone_and_the_other_models_untouched(one_epoch):
    """The four satellites' lever is under `MIN_LEVER_M`: k alone, which takes b in (7.7 m
    against Klobuchar's night-time 1.5-3.5 m: a ratio over 5, clamped)."""
    sats, _ = one_epoch.run()
    for p in (5, 6):
        fit = sats[p].scale
        assert sats[p].iono_model == "scaled k" and not fit.both and fit.b == 0.0
        assert fit.clamped and fit.k == K_RANGE[1] and fit.n == 4
        assert sats[p].iono == pytest.approx(K_RANGE[1] * one_epoch.klob[p], abs=1e-3)
    for mode in ("dual", "klobuchar"):
        sats, _ = one_epoch.run(mode)
        assert all(s.scale is None for s in sats.values())
        assert {s.iono_model for s in sats.values()} <= {"dual code", "klobuchar"}


# --------------------------------------------------------------------------------------------
# The walk's log with the second code of some GPS satellites taken away.


def _without_second_code(log, removed):
    """The log with no second-frequency measurement of the satellites `removed`."""

    def keep(m):
        if (m.gnss, m.sv) not in removed:
            return True
        return not any(m.signal in band.signals for band in SECOND_BANDS.get(m.gnss, ()))

    epochs = [
        dataclasses.replace(e, measurements=tuple(m for m in e.measurements if keep(m)))
        for e in log.epochs
    ]
    return dataclasses.replace(log, epochs=epochs)


def _front_end(log, removed, plain=False):
    """The default front end (GPS and Galileo, auto) on the log less those second codes;
    `plain`: the removed satellites get plain Klobuchar (the front end before the scaling)."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(pipeline, "read_ubx", lambda path: _without_second_code(log, removed))
        if plain:
            mp.setattr(obs, "_scale_fits", lambda *a: {})
        return pipeline.front_end(UBX)


def _north_east(fixes) -> np.ndarray:
    lat = np.radians(fixes.lat)
    return np.c_[lat * 6.371e6, np.radians(fixes.lon) * 6.371e6 * np.cos(lat)]


def _shift(fixes, base) -> float:
    """Horizontal RMS (m) of the fix's move from `base`'s on the epochs both have."""
    ok = fixes.valid & base.valid
    d = _north_east(fixes)[ok] - _north_east(base)[ok]
    return float(np.sqrt(np.mean(np.sum(d**2, axis=1))))


def test_on_the_walk_scaled_klobuchar_moves_the_fix_less_than_plain(fmu_path):
    """The walk has the second code on every satellite; each GPS satellite in turn, then two,
    loses it. Horizontal RMS (m) of the FMU's GNSS-only fix's move from the all-dual fix,
    plain Klobuchar -> scaled (k alone: four GPS satellites never give the lever for k and b;
    k 0.7-3.2 over the epochs, median 1.7-2.4):
        G10 0.720 -> 1.053 (its measured delay is 1.4 times Klobuchar's, the others' 2),
        G23 1.701 -> 1.029, G27 1.423 -> 0.604, G32 3.433 -> 1.837; mean 1.819 -> 1.131;
        G27 and G32: 4.620 -> 2.871.
    The remaining move is the satellites' own departure from any smooth model (G32's delay is
    4-5 m above G10's at a similar elevation and Klobuchar delay)."""
    log = read_ubx(UBX)
    full = _front_end(log, set())
    assert all(s.scale is None for ch in full.plan for s in ch if s is not None)
    base = fmu_gnss_fixes(fmu_path, full)
    assert base.valid.sum() > 500
    shifts = {}
    for removed in ({10}, {23}, {27}, {32}, {27, 32}):
        sats = {("GPS", p) for p in removed}
        scaled = _front_end(log, sats)
        plain = _front_end(log, sats, plain=True)
        on = [s for ch in scaled.plan for s in ch if s is not None and s.prn in removed]
        assert on and all(s.system == "GPS" and s.iono_model == "scaled k" for s in on)
        shifts[tuple(sorted(removed))] = [
            _shift(fmu_gnss_fixes(fmu_path, fe), base) for fe in (plain, scaled)
        ]
    singles = np.array([shifts[(p,)] for p in (10, 23, 27, 32)])
    assert singles[:, 0].mean() == pytest.approx(1.819, abs=0.05)
    assert singles[:, 1].mean() < 0.7 * singles[:, 0].mean(), shifts
    assert shifts[(27, 32)][1] < 0.7 * shifts[(27, 32)][0], shifts
    # The report says it.
    lines = "\n".join(scaled.report())
    assert "Klobuchar scaled to the epoch's dual-frequency delays on" in lines
    assert "k and b fitted on 0, k alone on" in lines
