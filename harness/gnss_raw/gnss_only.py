"""The FMU's GNSS-only fix (`gnss_*` outputs) on the real epochs.

The FMU runs free-inertial (mode 0, no filter) on an ideal IMU at rest at the front end's
first fix, so its INS, the least-squares starting point, stays within the walk's 130 m; the
fix itself depends on the channels only. The FMU's mask is the front end's, so both see the
same satellites.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from harness.cosim import CosimRun, imu_only, run_fmu
from harness.cosim.held import merge
from harness.geodesy import ecef_to_geodetic
from harness.gnss_raw.fmu_feed import epoch_steps, gnss_inputs
from harness.gnss_raw.pipeline import FrontEnd
from harness.sensors.stationary import stationary_imu

#: Communication step (s) of the GNSS-only run.
STEP_S = 0.01
#: Outputs read.
OUTPUTS = ("gnss_valid", "gnss_lat", "gnss_lon", "gnss_alt", "gnss_sats", "gnss_hdop", "nav_status")


@dataclass(eq=False)
class FmuFixes:
    """The FMU's GNSS-only fix after each epoch (NaN where it computed none)."""

    tow: np.ndarray
    lat: np.ndarray
    lon: np.ndarray
    alt: np.ndarray
    sats: np.ndarray
    run: CosimRun

    @property
    def valid(self) -> np.ndarray:
        """Epochs with a fix."""
        return np.isfinite(self.lat)


def fmu_gnss_fixes(fmu: str | Path, fe: FrontEnd, step: float = STEP_S) -> FmuFixes:
    """Drive the FMU with the front end's channels; its GNSS-only fix at every epoch."""
    tow = fe.tow
    t0 = float(tow[0])
    steps = epoch_steps(tow, t0, step)
    n = int(steps[-1]) + 2
    lat, lon, alt = (float(v) for v in ecef_to_geodetic(fe.first_position))
    imu = stationary_imu(lat, lon, alt, np.zeros(3), n, step)
    inputs = merge(
        step,
        imu_only(imu.dtheta, imu.dvel, step, fmu=fmu),
        gnss_inputs(fe.plan, tow, t0, step, n),
    )
    params = {
        "mode": 0,
        "align": 0,
        "init_lat": math.degrees(lat),
        "init_lon": math.degrees(lon),
        "init_alt": alt,
        "elevation_mask": fe.mask_deg,
    }
    run = run_fmu(fmu, params, inputs, outputs=OUTPUTS, start_time=0.0)
    row = steps + 1  # outputs after the step that fused the epoch
    ok = run["gnss_valid"][row] > 0.5
    pick = lambda name: np.where(ok, run[name][row], np.nan)  # noqa: E731
    return FmuFixes(
        tow, pick("gnss_lat"), pick("gnss_lon"), pick("gnss_alt"), pick("gnss_sats"), run
    )
