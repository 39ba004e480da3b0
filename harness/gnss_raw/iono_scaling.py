"""Klobuchar scaled to the epoch's measured ionosphere, for the single-frequency satellites of a
system whose other satellites have a dual-frequency delay (`--iono auto`).

Why. A code P_f = rho + c dt_r + d_f + I_f + ... carries the receiver's own delay d_f of that
signal. The dual-frequency L1 delay of satellite i, as applied (smoothed, less c B_i:
`dual_frequency`), is then

    D_i = I_i + b,   b = (d_2 - d_1) / (gamma - 1)

with the same b for every satellite of the system tracked on that pair (the receiver's
inter-frequency code bias, scaled by 1 / (gamma - 1) like the satellite's), and the range
P1 - D_i = rho + c dt_r + (d_1 - b) + ...: the constant d_1 - b goes into the receiver clock
when every satellite has it. A satellite j with Klobuchar instead gets P1 - K_j = rho + c dt_r
+ d_1 + (I_j - K_j): no -b, and Klobuchar's own error I_j - K_j (half the delay is typical; on
the walk the measured delay is 1.5-2.6 times Klobuchar's default set). Both differ from what
the clock took from the others, so they land in the position.

The model. Klobuchar's slant delay K_i = F_i V(pierce point i, local time) is a vertical delay
mapped by the obliquity factor F_i = 1 + 16 (0.53 - E_i)^3 (E_i elevation in semicircles); today's
ionosphere is taken as k times it, so on the slant delays

    D_i ~ k K_i + b   (least squares over the epoch's dual-frequency satellites i of the system)
    applied to a single-frequency satellite j:  iono_j = k K_j + b

which gives j the same -b in its range as the others (b is added with the sign it has in every
D_i) and Klobuchar scaled to the day. The fit is on slant delays (the model's and the
measurement's own quantity); b is a constant in slant, k multiplies the vertical delay through
the mapping F, so the two are told apart by the satellites' spread in K (mostly their spread in
elevation).

Weights: w_i = 1 / F_i^2. The residual D_i - k K_i - b is the real ionosphere's departure from
Klobuchar's shape at pierce point i (a vertical error mapped by F_i, the largest part: on the
walk 1-2 m zenith-equivalent about the fit at one epoch) and code multipath left after the
levelling (also larger low); its standard deviation is taken as sigma_0 F_i. With
x_w, y_w the weighted means and S_xx = sum w (K - x_w)^2:

    k = sum w (K - x_w)(D - y_w) / S_xx,   b = y_w - k x_w,   sd(k) = sigma_0 / sqrt(S_xx)

Every delay is used as applied: carrier-levelled or, where the carriers are unusable, from the
codes alone.

Guards (one rule):
  - k and b: at least `MIN_SATS` (3) dual-frequency satellites (one degree of freedom left to
    see a misfit) and sqrt(S_xx) >= `MIN_LEVER_M` (2 m; the weighted spread in K times the
    square root of the weighted number of satellites): sd(k) <= sigma_0 / 2 m, a quarter for a
    0.5 m zenith misfit. (The walk's epochs have at most 0.67 m with its four GPS satellites
    and 1.96 m with its six Galileo ones, a low one among them, for a misfit of 1.9 and 1.1 m
    (medians): a two-parameter fit there would scatter k by 1-3 from epoch to epoch.)
  - else, with at least one: k alone, b = 0: k = sum w K D / sum w K^2 (the ratio of measured to
    Klobuchar's delay, b taken into it; exact at a satellite whose K is the others').
  - none: plain Klobuchar (no fit).
  - k clamped to `K_RANGE` (0.2 .. 5); when the two-parameter fit is clamped, b is fitted again
    with k held: b = y_w - k x_w.
A system's single-frequency satellites all get the same fit; a system without one is not
fitted at all, so its ranges are those of the dual-frequency or Klobuchar model alone.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from harness.gnss_raw.klobuchar import obliquity_factor

#: Fewest dual-frequency satellites for fitting k and b.
MIN_SATS = 3
#: Least sqrt(sum w (K - x_w)^2) (m) for fitting k and b.
MIN_LEVER_M = 2.0
#: The range k is clamped to.
K_RANGE = (0.2, 5.0)


@dataclass(frozen=True)
class ScaleFit:
    """D ~ k K + b fitted on one epoch's dual-frequency satellites of one system.

    Attributes:
        k: the scale of Klobuchar's delay.
        b: the common term (m; 0 when k alone was fitted).
        n: dual-frequency satellites fitted.
        both: k and b fitted (False: k alone, b = 0).
        clamped: k was clamped to `K_RANGE`.
    """

    k: float
    b: float
    n: int
    both: bool
    clamped: bool = False

    def delay(self, klobuchar: float) -> float:
        """k K + b (m) for a satellite whose Klobuchar delay is K (m)."""
        return self.k * klobuchar + self.b


def weight(elevation: float) -> float:
    """1 / F^2, F Klobuchar's obliquity factor at `elevation` (rad)."""
    return 1.0 / obliquity_factor(elevation) ** 2


def lever(klobuchar: Sequence[float], weights: Sequence[float]) -> float:
    """sqrt(sum w (K - x_w)^2) (m), x_w the weighted mean of K."""
    pts = list(zip(weights, klobuchar, strict=True))
    mean = math.fsum(w * x for w, x in pts) / math.fsum(weights)
    return math.sqrt(math.fsum(w * (x - mean) ** 2 for w, x in pts))


def _clamp(k: float) -> tuple[float, bool]:
    lo, hi = K_RANGE
    return min(max(k, lo), hi), not lo <= k <= hi


def fit_scale(
    measured: Sequence[float], klobuchar: Sequence[float], elevations: Sequence[float]
) -> ScaleFit | None:
    """k and b (or k alone) fitted to the dual-frequency delays `measured` (m, as applied) of
    satellites whose Klobuchar delays are `klobuchar` (m), at `elevations` (rad), by the rule
    of the module docstring; None without any satellite."""
    n = len(measured)
    if n == 0:
        return None
    w = [weight(e) for e in elevations]
    pts = list(zip(w, klobuchar, measured, strict=True))
    if n >= MIN_SATS and lever(klobuchar, w) >= MIN_LEVER_M:
        sw = math.fsum(w)
        xm = math.fsum(wi * x for wi, x, _ in pts) / sw
        ym = math.fsum(wi * y for wi, _, y in pts) / sw
        sxx = math.fsum(wi * (x - xm) ** 2 for wi, x, _ in pts)
        sxy = math.fsum(wi * (x - xm) * (y - ym) for wi, x, y in pts)
        k, clamped = _clamp(sxy / sxx)
        return ScaleFit(k, ym - k * xm, n, True, clamped)
    sxx = math.fsum(wi * x * x for wi, x, _ in pts)
    if sxx == 0.0:  # Klobuchar zero everywhere (satellites on the horizon): nothing to scale
        return None
    k, clamped = _clamp(math.fsum(wi * x * y for wi, x, y in pts) / sxx)
    return ScaleFit(k, 0.0, n, False, clamped)
