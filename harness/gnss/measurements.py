"""Raw GNSS measurements (pseudorange, pseudorange rate, satellite state) at the GNSS epochs.

Per epoch, for the antenna at the truth position plus the lever arm:
    pr  = c tau + clock bias + errors          (tau from the light-time solution, Sagnac included)
    prr = d(c tau)/dt + clock drift + noise
and the satellite position and velocity reported are ECEF at transmission time, in the
transmission-time frame (NOT rotated): the receiver applies the Earth-rotation correction.
The measurements fill 12 channels (see `harness.gnss.channels`); an unused channel holds zeros
and valid False.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from harness.geodesy import ecef_to_geodetic, elevation_azimuth
from harness.gnss.antenna import antenna_states
from harness.gnss.channels import assign_channels
from harness.gnss.clock import simulate_clock
from harness.gnss.config import GnssConfig
from harness.gnss.constants import N_CHANNELS
from harness.gnss.constellation import Constellation, nominal_constellation
from harness.gnss.errors import simulate_errors
from harness.gnss.light_time import range_rate, solve_light_time
from harness.gnss.truth_input import TruthLike

FloatArray = NDArray[np.float64]


@dataclass(eq=False)
class RawMeasurements:
    """Raw measurements at m GNSS epochs on N_CHANNELS channels, plus truth for analysis.

    Attributes:
        t: (m,) epoch times (s from the start of the flight).
        index: (m,) index of each epoch in the truth arrays.
        epoch: (m,) epoch counter 1..m (the FMU's `gnss_epoch`).
        t_gps: (m,) epoch times since the constellation epoch (s).
        valid: (m, 12) the channel holds a measurement.
        prn: (m, 12) PRN on the channel (0 if unused).
        pr: (m, 12) pseudorange (m).
        prr: (m, 12) pseudorange rate (m/s).
        sat_pos: (m, 12, 3) satellite ECEF position at transmission time, not rotated (m).
        sat_vel: (m, 12, 3) satellite ECEF velocity at transmission time (m/s).
        elevation: (m, 12) true elevation at the antenna (rad).
        pr_error: (m, 12) pseudorange error added, clock excluded (m).
        prr_error: (m, 12) pseudorange-rate error added, clock excluded (m/s).
        clock_bias: (m,) true receiver clock bias (m).
        clock_drift: (m,) true receiver clock drift (m/s).
        antenna_pos: (m, 3) true antenna ECEF position (m).
        antenna_vel: (m, 3) true antenna ECEF velocity (m/s).
        n_visible: (m,) satellites above the mask before any limit.
    """

    t: FloatArray
    index: NDArray[np.int64]
    epoch: NDArray[np.int64]
    t_gps: FloatArray
    valid: NDArray[np.bool_]
    prn: NDArray[np.int64]
    pr: FloatArray
    prr: FloatArray
    sat_pos: FloatArray
    sat_vel: FloatArray
    elevation: FloatArray
    pr_error: FloatArray
    prr_error: FloatArray
    clock_bias: FloatArray
    clock_drift: FloatArray
    antenna_pos: FloatArray
    antenna_vel: FloatArray
    n_visible: NDArray[np.int64]

    def __len__(self) -> int:
        return int(self.t.size)

    def used(self, k: int) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """The valid channels of epoch k: sat_pos (n, 3), sat_vel (n, 3), pr (n,), prr (n,)."""
        v = self.valid[k]
        return self.sat_pos[k, v], self.sat_vel[k, v], self.pr[k, v], self.prr[k, v]

    def fmu_inputs(self) -> dict[str, NDArray[np.generic]]:
        """The FMU's raw-measurement inputs (`gnss_epoch`, `svK_*`), by name, one per epoch."""
        out: dict[str, NDArray[np.generic]] = {"gnss_epoch": self.epoch}
        for c in range(N_CHANNELS):
            k = c + 1
            out[f"sv{k}_valid"] = self.valid[:, c]
            out[f"sv{k}_prn"] = self.prn[:, c]
            out[f"sv{k}_pr"] = self.pr[:, c]
            out[f"sv{k}_prr"] = self.prr[:, c]
            for i, axis in enumerate("xyz"):
                out[f"sv{k}_{axis}"] = self.sat_pos[:, c, i]
                out[f"sv{k}_v{axis}"] = self.sat_vel[:, c, i]
        return out


def gnss_epoch_indices(t: ArrayLike, interval: float) -> NDArray[np.int64]:
    """Indices of the truth epochs nearest to t[0] + k * interval, k = 0, 1, ... (no repeats)."""
    t = np.asarray(t, float)
    if t.size == 0:
        return np.zeros(0, np.int64)
    if interval <= 0.0:
        raise ValueError("interval must be positive")
    targets = t[0] + interval * np.arange(int(np.floor((t[-1] - t[0]) / interval + 1e-9)) + 1)
    right = (
        np.clip(np.searchsorted(t, targets), 1, t.size - 1)
        if t.size > 1
        else np.zeros(targets.size, int)
    )
    left = np.maximum(right - 1, 0)
    nearest = np.where(np.abs(t[left] - targets) <= np.abs(t[right] - targets), left, right)
    return np.unique(nearest).astype(np.int64)


def spawn_generators(seed: int, n: int) -> list[np.random.Generator]:
    """n independent generators derived from one seed (clock first, then the error terms)."""
    return [np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(n)]


def simulate_raw(
    truth: TruthLike,
    config: GnssConfig | None = None,
    seed: int = 0,
    constellation: Constellation | None = None,
) -> RawMeasurements:
    """Simulate the raw measurements of a flight.

    Args:
        truth: the truth trajectory (see `TruthLike`).
        config: simulation settings (defaults: `GnssConfig()`).
        seed: seed of every random process (clock and each error term get their own stream).
        constellation: the satellites (default: the nominal 24-slot constellation).

    Returns:
        the measurements; see `RawMeasurements`.
    """
    config = config or GnssConfig()
    constellation = constellation or nominal_constellation()
    rng_clock, *rng_errors = spawn_generators(seed, 6)

    index = gnss_epoch_indices(truth.t, config.interval)
    t = np.asarray(truth.t, float)[index]
    t_gps = config.start_gps_seconds + t
    r_ant, v_ant = antenna_states(truth, index, config.lever_arm)
    lat, lon, _ = ecef_to_geodetic(r_ant)

    sol = solve_light_time(constellation, t_gps, r_ant)
    rate = range_rate(constellation, t_gps, r_ant, v_ant)
    el_all, _ = elevation_azimuth(r_ant, sol.sat_pos_rx, lat, lon)
    bias, drift = simulate_clock(t, config.clock, rng_clock)
    pr_err_all, prr_err_all = simulate_errors(t, el_all, config.errors, tuple(rng_errors))

    mask = np.radians(config.elevation_mask_deg)
    sat = assign_channels(t, el_all, mask, config.schedule, N_CHANNELS)
    valid = sat >= 0
    rows = np.arange(t.size)[:, None]
    s = np.where(valid, sat, 0)

    def pick(values: FloatArray) -> FloatArray:
        """Per-channel values of a per-satellite array, zero on unused channels."""
        chosen = values[rows, s]
        keep = valid.reshape(valid.shape + (1,) * (chosen.ndim - 2))
        return np.where(keep, chosen, 0.0)

    pr_error, prr_error = pick(pr_err_all), pick(prr_err_all)
    return RawMeasurements(
        t=t,
        index=index,
        epoch=np.arange(1, t.size + 1, dtype=np.int64),
        t_gps=t_gps,
        valid=valid,
        prn=np.where(valid, constellation.prn[s], 0),
        pr=np.where(valid, pick(sol.range) + bias[:, None] + pr_error, 0.0),
        prr=np.where(valid, pick(rate) + drift[:, None] + prr_error, 0.0),
        sat_pos=pick(sol.sat_pos),
        sat_vel=pick(sol.sat_vel),
        elevation=pick(el_all),
        pr_error=pr_error,
        prr_error=prr_error,
        clock_bias=bias,
        clock_drift=drift,
        antenna_pos=r_ant,
        antenna_vel=v_ant,
        n_visible=np.sum(el_all >= mask, axis=1).astype(np.int64),
    )
