"""A small Monte Carlo of the mistuned filter for the study: a few runs of the campaign draws
(`harness.montecarlo`) per tuning, on the short version of the paper's route (a few seconds in
all), run on the study's process pool (no Dask cluster to start), and scored by the ANEES per
epoch against its chi-square bounds. Independent draws are what give those bounds: one run's
errors are correlated over the whole flight (its position error is one draw of the ionosphere)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from harness.montecarlo.config import CampaignConfig
from harness.montecarlo.consistency import BLOCKS
from harness.montecarlo.fmu_blob import FmuBlob
from harness.montecarlo.job import RunOutcome, run_job
from harness.montecarlo.mistune import mistune_scales
from harness.montecarlo.summary import mode_consistency
from harness.study.parallel import parallel_map
from harness.truth import Trajectory

#: The tunings compared: (sensor whose sigmas are scaled, factor); (None, 1) is matched.
TUNINGS: tuple[tuple[str | None, float], ...] = (
    (None, 1.0),
    ("imu", 0.3),
    ("imu", 3.0),
    ("gnss", 0.3),
    ("gnss", 3.0),
)
#: Runs per tuning, modes, Table II level and scenario (`harness.montecarlo.config.SCENARIOS`).
RUNS = 3
MODES = ("LC", "TC")
LEVEL = "medium"
SCENARIO = "short"
#: Start of the settled part of the short route (s): after the first turn (35-75 s) and 45 s
#: of straight flight; before it the attitude covariance is still the (matched) initial one,
#: whatever the tuning. Time means and shares of epochs are taken from here on.
SETTLED_S = 120.0


@dataclass
class MistunedCampaign:
    """The campaign of one tuning and mode.

    Attributes:
        sensor: "imu" or "gnss", whose sigmas the filter is told x factor; None if matched.
        factor: the sigmas told to the filter, relative to the truth.
        mode: LC or TC.
        t: (K,) epochs of the series (s).
        blocks: per block ("pos", "vel", "att") the `consistency` result (average, bounds).
        outcomes: the runs.
    """

    sensor: str | None
    factor: float
    mode: str
    t: np.ndarray
    blocks: dict[str, dict[str, Any]]
    outcomes: list[RunOutcome]

    @property
    def told(self) -> str:
        """What the filter was told: 'matched', or e.g. 'IMU x0.3'."""
        return "matched" if self.sensor is None else f"{self.sensor.upper()} x{self.factor:g}"

    def settled(self, block: str) -> dict[str, float]:
        """Over the settled epochs: time mean of the block's ANEES, its 95 % bounds, and the
        shares of epochs with the ANEES below and above them."""
        c, sel = self.blocks[block], self.t >= SETTLED_S
        average, lower, upper = c["average"][sel], c["lower"][sel], c["upper"][sel]
        return {
            "mean": float(np.mean(average)),
            "lower": float(lower[0]),
            "upper": float(upper[0]),
            "below": float(np.mean(average < lower)),
            "above": float(np.mean(average > upper)),
        }

    def inside_3sigma(self, block: str) -> float:
        """Share of (run, epoch, axis) samples of the block inside 3 sigma."""
        cols = BLOCKS[block]
        z = np.concatenate([o.modes[self.mode].err / o.modes[self.mode].sd for o in self.outcomes])
        return float(np.mean(np.abs(z[:, cols]) <= 3.0))

    def accuracy(self) -> dict[str, float]:
        """Mean over the runs of the RMSE: horizontal and vertical position (m), horizontal and
        vertical velocity (m/s), tilt and yaw (deg)."""
        f = [{k: v for k, (v, _) in o.modes[self.mode].figures.items()} for o in self.outcomes]
        return {
            "pos_h": float(np.mean([x["rmse_horizontal"] for x in f])),
            "pos_v": float(np.mean([x["rmse_down"] for x in f])),
            "vel_h": float(np.mean([math.hypot(x["rmse_vn"], x["rmse_ve"]) for x in f])),
            "vel_v": float(np.mean([x["rmse_vd"] for x in f])),
            "tilt": float(np.mean([math.hypot(x["rmse_roll"], x["rmse_pitch"]) for x in f])),
            "yaw": float(np.mean([x["rmse_yaw"] for x in f])),
        }


def campaign_config(
    sensor: str | None, factor: float, runs: int = RUNS, modes: tuple[str, ...] = MODES
) -> CampaignConfig:
    """The campaign of one tuning: Medium draws of the short route, `sensor`'s sigmas told x
    factor (matched if `sensor` is None)."""
    scales = () if sensor is None else mistune_scales(factor, (sensor,))
    return CampaignConfig(runs=runs, modes=modes, level=LEVEL, scenario=SCENARIO, scales=scales)


def mistuned_campaigns(
    fmu: str | Path,
    tr: Trajectory,
    runs: int = RUNS,
    tunings: tuple[tuple[str | None, float], ...] = TUNINGS,
    modes: tuple[str, ...] = MODES,
) -> list[MistunedCampaign]:
    """Run `runs` campaign draws per tuning on `tr` (the truth of `SCENARIO`), every tuning on
    the same draws; one `MistunedCampaign` per tuning and mode."""
    blob = FmuBlob.read(fmu)
    blob.local_path()  # written once here: the forked workers inherit it (and no temp folders)
    configs = [campaign_config(sensor, factor, runs, modes) for sensor, factor in tunings]
    calls = [((k, cfg, tr, blob), {}) for cfg in configs for k in range(runs)]
    outcomes = parallel_map(run_job, calls)
    out = []
    for i, (sensor, factor) in enumerate(tunings):
        mine = outcomes[i * runs : (i + 1) * runs]
        for mode in modes:
            blocks = mode_consistency(mine, mode)
            t = mine[0].modes[mode].t
            out.append(MistunedCampaign(sensor, factor, mode, t, blocks, mine))
    return out
