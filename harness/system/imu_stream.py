"""The harness's IMU error model applied one interval at a time.

`ImuErrorModel.apply` corrupts a whole record at once. A sensor FMU sees one interval per step,
so this draws the very same realization up front (the same generators, spawned the same way,
for the run's number of steps) and applies it per step in the same order of operations:
quantize((I + S + M) true + b dt + noise) with the residual carried from step to step. The
output equals `apply` on the whole record bit for bit (tests/python/test_system_cosim.py).
"""

from __future__ import annotations

import numpy as np

from harness.sensors import ImuErrorModel
from harness.sensors.gauss_markov import gauss_markov
from harness.sensors.triad import TriadErrors


class _TriadStream:
    """One triad's errors drawn as `corrupt_triad` draws them, applied one row at a time."""

    def __init__(self, n: int, dt: float, e: TriadErrors, rng: np.random.Generator) -> None:
        bias_rng, scale_rng, misalign_rng, gm_rng, noise_rng = rng.spawn(5)
        turn_on = np.asarray(e.bias, dtype=float)
        if e.bias_sd > 0.0:
            turn_on = turn_on + e.bias_sd * bias_rng.standard_normal(3)
        scale = np.asarray(e.scale, dtype=float)
        if e.scale_sd > 0.0:
            scale = scale + e.scale_sd * scale_rng.standard_normal(3)
        misalign = np.asarray(e.misalign, dtype=float)
        if e.misalign_sd > 0.0:
            misalign = misalign.copy()
            misalign[~np.eye(3, dtype=bool)] += e.misalign_sd * misalign_rng.standard_normal(6)
        self.matrix = np.eye(3) + np.diag(scale) + misalign
        self.scaled = bool(np.any(scale) or np.any(misalign))
        self.bias = np.broadcast_to(turn_on, (n, 3)).copy()
        if e.gm_sd > 0.0:
            self.bias += gauss_markov(n, dt, e.gm_sd, e.gm_tau, gm_rng)
        self.biased = bool(np.any(self.bias))
        self.noise = None
        if e.noise_density > 0.0:
            self.noise = e.noise_density * np.sqrt(dt) * noise_rng.standard_normal((n, 3))
        self.dt, self.lsb, self.n = dt, e.lsb, n
        self._sum = np.zeros((1, 3))
        self._counts = np.zeros((1, 3), dtype=np.int64)

    def apply(self, k: int, true: np.ndarray) -> np.ndarray:
        """The measured increment of interval k from the true one."""
        if not 0 <= k < self.n:
            raise IndexError(f"IMU interval {k} outside the drawn 0..{self.n - 1}")
        x = np.array(true, dtype=float).reshape(1, 3)
        if self.scaled:
            x = x @ self.matrix.T
        if self.biased:
            x = x + self.bias[k : k + 1] * self.dt
        if self.noise is not None:
            x = x + self.noise[k : k + 1]
        if self.lsb > 0.0:
            # quantize_increments: the change of the rounded running sum
            self._sum = np.cumsum(np.vstack([self._sum, x]), axis=0)[1:]
            counts = np.rint(self._sum / self.lsb).astype(np.int64)
            x = (counts - self._counts) * self.lsb
            self._counts = counts
        return x[0]


class ImuStream:
    """`ImuErrorModel.apply` for a run of `n` intervals of `dt`, one interval per call.

    Args:
        model: the error model.
        n: number of intervals the run will have (the draws depend on it).
        dt: interval (s).
        seed: the seed `apply` would be given.
    """

    def __init__(self, model: ImuErrorModel, n: int, dt: float, seed: int) -> None:
        gyro_rng, accel_rng = np.random.default_rng(seed).spawn(2)
        self.gyro = _TriadStream(n, dt, model.gyro_si(), gyro_rng)
        self.accel = _TriadStream(n, dt, model.accel_si(), accel_rng)

    def apply(self, k: int, dtheta: np.ndarray, dvel: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Measured (dtheta, dvel) of interval k."""
        return self.gyro.apply(k, dtheta), self.accel.apply(k, dvel)
