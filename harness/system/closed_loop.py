"""Navigation in the loop: the paper's route flown with the guidance on GpsIns's solution.

For each mode the true track's cross-track error from the route (the leg the guidance flies)
is set beside the navigation error: horizontal, and its cross-track part (what the guidance
cannot see). A run with the guidance on the truth gives the control error alone.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from harness.study.tight import DEGRADED
from harness.system.description import Scenario
from harness.system.master import SystemRun, run_system
from harness.system.route_waypoints import LocalPlane, cross_track, waypoints
from harness.truth import paper_route
from harness.truth.jsbsim_flight import FT

#: Time windows (s) of the report: full sky, the degraded schedule with satellites, the outage.
WINDOWS = {
    "gnss": (0.0, DEGRADED[0].t_start),
    "degraded": (DEGRADED[0].t_start, DEGRADED[-1].t_start),
    "outage": (DEGRADED[-1].t_start, math.inf),
}
#: Seconds after a change of leg left out of the straight-leg figures (the turn itself).
SETTLE_S = 40.0


@dataclass
class LoopErrors:
    """Per-step errors of one system run (N+1 values each, metres).

    Attributes:
        t: time (s).
        xte_true: cross-track error of the true position from the active leg (+ right).
        xte_seen: the same for the position the guidance steered by.
        nav_horizontal: horizontal navigation error |nav - truth|.
        nav_cross: cross-track part of the navigation error (xte_seen - xte_true).
        straight: the step lies on a leg more than SETTLE_S after the last leg change.
    """

    t: np.ndarray
    xte_true: np.ndarray
    xte_seen: np.ndarray
    nav_horizontal: np.ndarray
    nav_cross: np.ndarray
    straight: np.ndarray


def loop_errors(run: SystemRun) -> LoopErrors:
    """The cross-track and navigation errors of a run, in the guidance's local plane."""
    s = run.scenario
    lat0, lon0 = run.truth["lat"][0], run.truth["lon"][0]
    plane = LocalPlane(math.degrees(lat0), math.degrees(lon0), s.flight.alt_ft * FT)
    speed = s.flight.airspeed_kt * 1852.0 / 3600.0
    points = waypoints(paper_route(), speed)
    segment = run.guidance["segment"].astype(int)
    true_ne = plane.to_plane(run.truth["lat"], run.truth["lon"])
    nav_ne = plane.to_plane(np.radians(run.nav["nav_lat"]), np.radians(run.nav["nav_lon"]))
    xte_true = cross_track(points, segment, true_ne)
    xte_nav = cross_track(points, segment, nav_ne)
    seen = xte_true if s.source == 0 else xte_nav
    change = np.flatnonzero(np.diff(segment)) + 1
    last_change = np.full(segment.size, -np.inf)
    for c in change:
        last_change[c:] = run.t[c]
    return LoopErrors(
        t=run.t,
        xte_true=xte_true,
        xte_seen=seen,
        nav_horizontal=np.linalg.norm(nav_ne - true_ne, axis=1),
        nav_cross=xte_nav - xte_true,
        straight=run.t - last_change > SETTLE_S,
    )


def _rms(x: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(x)))) if x.size else float("nan")


def window_figures(e: LoopErrors) -> dict[str, dict[str, float]]:
    """Per window: RMS and largest true cross-track error on the straight legs, RMS horizontal
    navigation error and its cross-track part there, and the values at the window's end."""
    out = {}
    for name, (t0, t1) in WINDOWS.items():
        m = (e.t >= t0) & (e.t < t1) & e.straight
        if not m.any():
            continue
        last = np.flatnonzero((e.t >= t0) & (e.t < t1))[-1]
        out[name] = {
            "xte_true_rms_m": _rms(e.xte_true[m]),
            "xte_true_max_m": float(np.max(np.abs(e.xte_true[m]))),
            "nav_horizontal_rms_m": _rms(e.nav_horizontal[m]),
            "nav_cross_rms_m": _rms(e.nav_cross[m]),
            "control_rms_m": _rms(e.xte_seen[m]),
            "xte_true_end_m": float(abs(e.xte_true[last])),
            "nav_horizontal_end_m": float(e.nav_horizontal[last]),
        }
    return out


def closed_loop_runs(
    fmus: dict[str, Path],
    modes: tuple[str, ...] = ("INS", "LC", "TC"),
    base: Scenario | None = None,
    with_truth: bool = True,
    progress: bool = False,
) -> dict[str, SystemRun]:
    """The route with guidance on the navigation of each mode (degraded coverage), and, with
    `with_truth`, on the truth (TC's filter in the loop but not steering)."""
    base = base or Scenario()
    runs = {
        m: run_system(dataclasses.replace(base, mode=m, source=1), fmus, progress) for m in modes
    }
    if with_truth:
        runs["truth"] = run_system(dataclasses.replace(base, mode="TC", source=0), fmus, progress)
    return runs
