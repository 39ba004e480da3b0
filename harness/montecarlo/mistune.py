"""A deliberately mistuned filter: the sensor sigmas it is told, multiplied by one factor.

The simulator's error model is what the matched filter is told (`harness.fmu_params`,
`ImuErrorModel.fmu_parameters`); a mistuned run multiplies the 1-sigma parameters of one or
both sensors by `factor` (x0.3: the filter believes its sensors 3.3 times better than they are,
x3: worse). Correlation times are left alone: a factor on a Gauss-Markov sigma scales its
driving noise by factor^2 as well. The receiver-clock noise is not a GNSS error sigma but the
oscillator's, so it stays matched; so do the initial-state sigmas (`init_*_sd`).

The IMU and the GNSS sigmas are scaled separately, never together by default: one factor on
every sigma (and on the initial covariance) leaves the Kalman gain unchanged, so it would only
rescale the reported covariance; what hurts a real filter is the wrong ratio between what it
believes of the INS and of the GNSS.
"""

from __future__ import annotations

import math

#: FMU parameters of each sensor that a mistuning multiplies: white noise densities and bias
#: 1-sigma of the IMU; white pseudorange and pseudorange-rate noise and the correlated
#: pseudorange error of the GNSS.
SIGMAS: dict[str, tuple[str, ...]] = {
    "imu": ("imu_gyro_noise", "imu_gyro_bias_sd", "imu_accel_noise", "imu_accel_bias_sd"),
    "gnss": ("gnss_pr_sd", "gnss_prr_sd", "gnss_pr_bias_sd"),
}


def mistune_scales(
    factor: float, sensors: tuple[str, ...] = ("imu",)
) -> tuple[tuple[str, float], ...]:
    """(parameter, factor) pairs for `CampaignConfig.scales` that mistune `sensors` by `factor`."""
    if not (math.isfinite(factor) and factor > 0.0):
        raise ValueError(f"a mistuning factor must be positive and finite, got {factor!r}")
    unknown = [s for s in sensors if s not in SIGMAS]
    if unknown or not sensors:
        raise ValueError(f"unknown sensors {unknown}; expected some of {list(SIGMAS)}")
    return tuple((name, float(factor)) for s in sensors for name in SIGMAS[s])


def mistuned(
    params: dict[str, float], factor: float, sensors: tuple[str, ...] = ("imu",)
) -> dict[str, float]:
    """A copy of the FMU parameters `params` with the sigmas of `sensors` times `factor`."""
    out = dict(params)
    for name, f in mistune_scales(factor, sensors):
        if name not in out:
            raise KeyError(f"cannot mistune {name!r}: not among the filter's parameters")
        out[name] *= f
    return out
