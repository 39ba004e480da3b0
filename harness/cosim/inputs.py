"""What the master sets at each communication point, as arrays over the whole run."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from harness.interface import DEFAULT_FMU, interface


@dataclass
class StepInputs:
    """Inputs for N communication steps of length `dt`.

    Attributes:
        dt: communication step = IMU interval (s); with `times`, their typical step only.
        real: name -> (N,) values of Real inputs; row k is set at t_k (IMU over [t_k, t_k+1]).
        integer: name -> (N,) values of Integer inputs (e.g. the GNSS epoch counters).
        boolean: name -> (N,) values of Boolean inputs.
        times: (N+1,) communication points for variable steps (step k is times[k+1] -
            times[k]), or None for a constant `dt` from the run's start time.
    """

    dt: float
    real: dict[str, np.ndarray] = field(default_factory=dict)
    integer: dict[str, np.ndarray] = field(default_factory=dict)
    boolean: dict[str, np.ndarray] = field(default_factory=dict)
    times: np.ndarray | None = None

    @property
    def n_steps(self) -> int:
        """Number of communication steps."""
        for group in (self.real, self.integer, self.boolean):
            for v in group.values():
                return len(v)
        return 0

    def check(self) -> None:
        """Raise ValueError unless every input has the same length and reals are finite-typed."""
        n = self.n_steps
        for group in (self.real, self.integer, self.boolean):
            for name, v in group.items():
                if len(v) != n:
                    raise ValueError(f"input {name} has {len(v)} samples, expected {n}")
        if not (self.dt > 0 and np.isfinite(self.dt)):
            raise ValueError(f"communication step {self.dt} must be positive and finite")
        if self.times is not None:
            steps = np.diff(self.times)
            if len(self.times) != n + 1 or not np.all(np.isfinite(self.times)):
                raise ValueError(f"{len(self.times)} communication points for {n} steps")
            if len(steps) and not steps.min() > 0:
                k = int(np.argmin(steps))
                raise ValueError(f"step {k} at t={self.times[k]} has length {steps[k]}")

    def points(self, start_time: float = 0.0) -> np.ndarray:
        """The N+1 communication points, as the driver steps them."""
        if self.times is not None:
            return np.asarray(self.times, dtype=float)
        return start_time + np.arange(self.n_steps + 1) * self.dt


def imu_only(
    dtheta: np.ndarray,
    dvel: np.ndarray,
    dt: float,
    rates: bool = False,
    fmu: str | Path = DEFAULT_FMU,
) -> StepInputs:
    """Inputs carrying only the IMU, as increments (default) or as mean rates; the names are
    the FMU's `imu_increments` or `imu_rates` group (angular columns, then specific force)."""
    names = interface(fmu).names("imu_rates" if rates else "imu_increments")
    data = np.hstack([dtheta, dvel]) / (dt if rates else 1.0)
    return StepInputs(dt=dt, real={n: data[:, i] for i, n in enumerate(names)})
