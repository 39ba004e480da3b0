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
        # per-step terms as plain floats: b dt exactly as numpy's bias * dt gives it
        self._bias_dt = (self.bias * dt).tolist() if self.biased else None
        self._noise = self.noise.tolist() if self.noise is not None else None
        self._sum = [0.0, 0.0, 0.0]
        self._counts = [0, 0, 0]

    def apply(self, k: int, true) -> list[float]:
        """The measured increment of interval k from the true one (3 floats)."""
        if not 0 <= k < self.n:
            raise IndexError(f"IMU interval {k} outside the drawn 0..{self.n - 1}")
        if self.scaled:  # numpy's product, as the batch model computes it
            x = (np.asarray(true, dtype=float).reshape(1, 3) @ self.matrix.T)[0].tolist()
        else:
            x = [float(v) for v in true]
        if self._bias_dt is not None:
            b = self._bias_dt[k]
            x = [x[0] + b[0], x[1] + b[1], x[2] + b[2]]
        if self._noise is not None:
            w = self._noise[k]
            x = [x[0] + w[0], x[1] + w[1], x[2] + w[2]]
        if self.lsb > 0.0:
            # quantize_increments: the change of the rounded running sum (np.rint and round
            # both round half to even)
            for i in range(3):
                self._sum[i] = self._sum[i] + x[i]
                counts = round(self._sum[i] / self.lsb)
                x[i] = float(counts - self._counts[i]) * self.lsb
                self._counts[i] = counts
        return x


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

    def apply(self, k: int, dtheta, dvel) -> tuple[list[float], list[float]]:
        """Measured (dtheta, dvel) of interval k (3 floats each)."""
        return self.gyro.apply(k, dtheta), self.accel.apply(k, dvel)
