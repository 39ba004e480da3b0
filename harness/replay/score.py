"""A replay scored against the reference solution.

At each reference epoch t_j the FMU is read at the first communication point after it (at most
one IMU step later; a fix fed at t_j has been fused there), and the reference is carried to that
point by its own velocity. Errors are in metres in the local north/east/down of the reference (the
lat/lon difference scaled by the WGS84 radii of curvature). The FMU's position is at the IMU and
the reference at the antenna: the data set's lever arm must be small (it is for the walk).

Figures, as in the study's summary rows:
- `outage_end_h_rms`, `outage_end_h_max`: horizontal error at the last reference epoch of each
  outage (the error the outage built up), over the outages that have one;
- `outside_h_rms`, `outside_h_max`: horizontal error at reference epochs outside every outage
  (and after the FMU's alignment);
- `inside_3sigma`: share of reference epochs inside outages whose horizontal error is within
  the reported 3 sigma on both axes (|dn| <= 3 sd_n and |de| <= 3 sd_e);
- `v_rms`: vertical error RMS after alignment.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from harness.scoring.errors import radii


@dataclass
class Score:
    """Errors at the reference epochs and the figures.

    Attributes:
        t: (R,) GPST of the scored reference epochs.
        err: (R, 3) north, east, down error (m), FMU minus reference.
        sd: (R, 3) the FMU's reported 1-sigma (m).
        in_outage: (R,) the epoch lies in an outage.
        ends: (K, 2) time and horizontal error at each scored outage's end.
        figures: name -> (value, unit).
    """

    t: np.ndarray
    err: np.ndarray
    sd: np.ndarray
    in_outage: np.ndarray
    ends: np.ndarray
    figures: dict[str, tuple[float, str]]


def _rms(x: np.ndarray) -> float:
    return float(np.sqrt(np.mean(x**2))) if len(x) else float("nan")


def _max(x: np.ndarray) -> float:
    return float(np.max(x)) if len(x) else float("nan")


def score(replay) -> Score:
    """Score a `Replay` against its reference."""
    ref, out, t = replay.sources.reference, replay.outputs, replay.t_gpst
    aligned = t[np.flatnonzero(out["nav_status"] != 0)[0]] if np.any(out["nav_status"]) else t[-1]
    keep = (ref.time >= max(t[0], aligned)) & (ref.time <= t[-1])
    keep &= ref.time < t[-1]
    rt = ref.time[keep]
    row = np.searchsorted(t, rt, side="right")
    at = {k: out[k][row] for k in out}
    lead = (t[row] - rt)[:, None]
    v = np.nan_to_num(ref.vel[keep] * [1.0, 1.0, -1.0])  # NED
    rm, rn = radii(np.radians(ref.lat[keep]))
    h_ref = ref.height[keep]
    err = (
        np.column_stack(
            [
                np.radians(at["nav_lat"] - ref.lat[keep]) * (rm + h_ref),
                np.radians(at["nav_lon"] - ref.lon[keep])
                * (rn + h_ref)
                * np.cos(np.radians(ref.lat[keep])),
                -(at["nav_alt"] - h_ref),
            ]
        )
        - v * lead
    )
    sd = np.column_stack([at["nav_sd_n"], at["nav_sd_e"], at["nav_sd_d"]])
    inside = replay.outages.inside(rt)
    h = np.hypot(err[:, 0], err[:, 1])
    ends = []
    for a, b in replay.outages.windows:
        m = np.flatnonzero((rt >= a) & (rt < b))
        if len(m) and b - rt[m[-1]] < 1.0:  # a reference epoch within 1 s of the outage's end
            ends.append((rt[m[-1]], h[m[-1]]))
    ends = np.array(ends).reshape(-1, 2)
    within = (np.abs(err[:, 0]) <= 3 * sd[:, 0]) & (np.abs(err[:, 1]) <= 3 * sd[:, 1])
    figures = {
        "outage_end_h_rms": (_rms(ends[:, 1]), "m"),
        "outage_end_h_max": (_max(ends[:, 1]), "m"),
        "outages_scored": (float(len(ends)), ""),
        "outside_h_rms": (_rms(h[~inside]), "m"),
        "outside_h_max": (_max(h[~inside]), "m"),
        "inside_3sigma": (float(np.mean(within[inside])) if inside.any() else float("nan"), ""),
        "v_rms": (_rms(err[:, 2]), "m"),
        "h_max": (_max(h), "m"),
        "aligned_at": (float(aligned - t[0]), "s"),
        "reference_epochs": (float(len(rt)), ""),
    }
    return Score(rt, err, sd, inside, ends, figures)
