"""GNSS-only fixes at the GNSS epochs: the FMU's `gnss_*` outputs, the harness solver's answer on
the same measurements, and their errors against the antenna truth.

The master sets the measurement of epoch k with the IMU step that starts at truth index
`raw.index[k]`; the FMU solves it in that step, so its outputs describe it at row index + 1 of
the run. An epoch at the very last truth sample has no step after it and is never solved.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from harness.cosim import CosimRun
from harness.gnss import RawMeasurements, ecef_to_geodetic, ecef_to_ned_matrix, solve_fix
from harness.gnss.errors import iono_obliquity
from harness.scoring import NavErrors, nav_errors


@dataclass(eq=False)
class GnssFixes:
    """One GNSS-only solution per epoch.

    Attributes:
        epoch: (m,) index of each epoch in the raw measurements.
        t: (m,) epoch times (s from the start of the flight).
        valid: (m,) a fix was computed at this epoch.
        lat, lon: (m,) antenna latitude, longitude (deg).
        alt: (m,) antenna ellipsoidal height (m).
        v_ned: (m, 3) antenna NED velocity (m/s).
        pdop, hdop, vdop: (m,) dilutions of precision.
        sats: (m,) satellites in the fix.
    """

    epoch: NDArray[np.int64]
    t: NDArray[np.float64]
    valid: NDArray[np.bool_]
    lat: NDArray[np.float64]
    lon: NDArray[np.float64]
    alt: NDArray[np.float64]
    v_ned: NDArray[np.float64]
    pdop: NDArray[np.float64]
    hdop: NDArray[np.float64]
    vdop: NDArray[np.float64]
    sats: NDArray[np.int64]

    def select(self, mask: NDArray[np.bool_]) -> GnssFixes:
        """The fixes at the epochs where `mask` is true."""
        return GnssFixes(*(getattr(self, f)[mask] for f in self.__dataclass_fields__))


def solved_epochs(raw: RawMeasurements, n_steps: int) -> NDArray[np.int64]:
    """Indices of the epochs a run of `n_steps` steps solves (those with a step after them)."""
    return np.flatnonzero(raw.index < n_steps)


def fmu_fixes(run: CosimRun, raw: RawMeasurements) -> GnssFixes:
    """The FMU's GNSS-only outputs at the epochs of `raw` (read at row index + 1 of `run`)."""
    epoch = solved_epochs(raw, len(run.t) - 1)
    rows = raw.index[epoch] + 1
    o = {name: np.asarray(values)[rows] for name, values in run.outputs.items()}
    return GnssFixes(
        epoch=epoch,
        t=raw.t[epoch],
        valid=o["gnss_valid"].astype(bool),
        lat=o["gnss_lat"],
        lon=o["gnss_lon"],
        alt=o["gnss_alt"],
        v_ned=np.column_stack([o["gnss_vn"], o["gnss_ve"], o["gnss_vd"]]),
        pdop=o["gnss_pdop"],
        hdop=o["gnss_hdop"],
        vdop=o["gnss_vdop"],
        sats=o["gnss_sats"].astype(np.int64),
    )


def sigma_uere(raw: RawMeasurements, epoch: NDArray[np.int64]) -> float:
    """RMS of the simulated pseudorange errors (clock excluded) over the tracked channels of
    the epochs `epoch` (m)."""
    valid = raw.valid[epoch]
    return float(np.sqrt(np.mean(np.square(raw.pr_error[epoch][valid]))))


def fmu_weights(elevation: NDArray[np.float64], pr_sd: float, pr_bias_sd: float) -> np.ndarray:
    """Pseudorange 1-sigma (m) the FMU weights with, from its parameters `gnss_pr_sd` (white)
    and `gnss_pr_bias_sd` (correlated, at zenith, times the IS-GPS-200 obliquity factor)."""
    return np.sqrt(pr_sd**2 + (pr_bias_sd * iono_obliquity(elevation)) ** 2)


def solver_fixes(
    raw: RawMeasurements, epoch: NDArray[np.int64], pr_sd: float, pr_bias_sd: float
) -> GnssFixes:
    """The harness's own least-squares solver (`harness.gnss.solve_fix`) on the epochs `epoch`,
    weighted as the FMU weights (see `fmu_weights`)."""
    m = len(epoch)
    out = GnssFixes(
        epoch=np.asarray(epoch, np.int64),
        t=raw.t[epoch],
        valid=np.zeros(m, bool),
        lat=np.zeros(m),
        lon=np.zeros(m),
        alt=np.zeros(m),
        v_ned=np.zeros((m, 3)),
        pdop=np.zeros(m),
        hdop=np.zeros(m),
        vdop=np.zeros(m),
        sats=np.zeros(m, np.int64),
    )
    start = None
    for i, k in enumerate(epoch):
        sigma = fmu_weights(raw.elevation[k, raw.valid[k]], pr_sd, pr_bias_sd)
        fix = solve_fix(*raw.used(k), sigma_pr=sigma, initial=start)
        if fix.valid:  # a receiver starts from its last fix: faster, not different
            start = np.append(fix.position, fix.clock_bias)
        out.valid[i] = fix.valid
        out.lat[i], out.lon[i], out.alt[i] = np.degrees(fix.lat), np.degrees(fix.lon), fix.alt
        out.v_ned[i] = fix.v_ned
        out.pdop[i], out.hdop[i], out.vdop[i] = fix.pdop, fix.hdop, fix.vdop
        out.sats[i] = fix.n_sats
    return out


def antenna_truth(
    raw: RawMeasurements, epoch: NDArray[np.int64]
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """True antenna latitude, longitude (rad), height (m) and NED velocity (m/s) at `epoch`."""
    lat, lon, alt = ecef_to_geodetic(raw.antenna_pos[epoch])
    v_ned = np.einsum("kij,kj->ki", ecef_to_ned_matrix(lat, lon), raw.antenna_vel[epoch])
    return lat, lon, alt, v_ned


def fix_errors(fixes: GnssFixes, raw: RawMeasurements) -> NavErrors:
    """Errors of the fixes against the antenna truth (attitude errors are zero: a fix has
    none)."""
    lat, lon, alt, v_ned = antenna_truth(raw, fixes.epoch)
    zeros = np.zeros((len(fixes.epoch), 3))
    return nav_errors(
        fixes.t, fixes.lat, fixes.lon, fixes.alt, fixes.v_ned, zeros, lat, lon, alt, v_ned, zeros
    )


def fix_difference(a: GnssFixes, b: GnssFixes) -> tuple[np.ndarray, np.ndarray]:
    """Per-epoch distance between the positions (m) and the velocities (m/s) of two solutions
    of the same epochs."""
    lat, lon = np.radians(b.lat), np.radians(b.lon)
    zeros = np.zeros((len(b.epoch), 3))
    e = nav_errors(a.t, a.lat, a.lon, a.alt, a.v_ned, zeros, lat, lon, b.alt, b.v_ned, zeros)
    return np.linalg.norm(e.pos_ned, axis=1), np.linalg.norm(e.vel_ned, axis=1)
