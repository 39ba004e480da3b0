"""Estimate how late an IMU's time stamps are against GNSS time (the FMU's `imu_time_offset`)
offline, by matching the specific-force magnitude the IMU measured with the one the GNSS
velocities imply: |f| = |a - g| with a the GNSS acceleration and g gravity (NED, down).

Both are frame-free scalars, so no attitude is needed: a turn, a pull-up, a brake or a start
shows in both, and the offset is the time shift that lines them up best (largest correlation
over a grid of shifts, refined by a parabola through the best three)."""

from __future__ import annotations

import numpy as np

#: Largest offset searched (s) and the grid step (s).
MAX_OFFSET = 1.0
GRID = 0.01


def imu_offset(
    imu_t: np.ndarray,
    dvel: np.ndarray,
    fix_t: np.ndarray,
    fix_v_ned: np.ndarray,
    gravity: float = 9.80,
    max_offset: float = MAX_OFFSET,
) -> float:
    """The offset (s, positive when the IMU's stamps are late) of IMU samples stamped `imu_t`
    (N+1 communication points; sample k is the velocity increment `dvel[k]` over
    [imu_t[k], imu_t[k+1]]) against fixes at GNSS times `fix_t` with NED velocities
    `fix_v_ned` (M, 3).

    Raises ValueError when the data cannot tell: too few fixes, or no manoeuvre (the
    specific-force magnitude implied by the fixes does not vary).
    """
    imu_t = np.asarray(imu_t, float)
    dvel = np.asarray(dvel, float)
    fix_t = np.asarray(fix_t, float)
    v = np.asarray(fix_v_ned, float)
    if len(fix_t) < 10 or len(imu_t) != len(dvel) + 1:
        raise ValueError("need at least 10 fixes and one IMU time more than samples")
    # The GNSS side: specific force between consecutive fixes.
    dt_fix = np.diff(fix_t)
    a = np.diff(v, axis=0) / dt_fix[:, None]
    a[:, 2] -= gravity
    f_gnss = np.linalg.norm(a, axis=1)
    if np.std(f_gnss) < 1e-3:
        raise ValueError("no manoeuvre in the fixes: the offset cannot be seen")
    # The IMU side: the integral of |f| over IMU time, so any interval's mean is a difference.
    f_imu = np.linalg.norm(dvel, axis=1)  # |f| dt per sample
    integral = np.concatenate([[0.0], np.cumsum(f_imu)])
    shifts = np.arange(-max_offset, max_offset + GRID / 2, GRID)
    scores = np.full(len(shifts), -np.inf)
    for i, d in enumerate(shifts):
        # A fix interval [t_j, t_j+1] of GNSS time is [t_j + d, t_j+1 + d] of IMU time.
        lo, hi = fix_t[:-1] + d, fix_t[1:] + d
        ok = (lo >= imu_t[0]) & (hi <= imu_t[-1])
        if ok.sum() < 10:
            continue
        mean = (np.interp(hi[ok], imu_t, integral) - np.interp(lo[ok], imu_t, integral)) / dt_fix[
            ok
        ]
        scores[i] = np.corrcoef(mean, f_gnss[ok])[0, 1]
    best = int(np.argmax(scores))
    if not np.isfinite(scores[best]):
        raise ValueError("the IMU and the fixes do not overlap")
    if 0 < best < len(shifts) - 1 and np.all(np.isfinite(scores[best - 1 : best + 2])):
        y0, y1, y2 = scores[best - 1 : best + 2]
        curv = y0 - 2 * y1 + y2
        if curv < 0:
            return float(shifts[best] + GRID * 0.5 * (y0 - y2) / curv)
    return float(shifts[best])
