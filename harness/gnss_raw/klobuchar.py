"""Klobuchar ionospheric delay of GPS L1, IS-GPS-200 20.3.3.5.2.5 (Figure 20-4).

The coefficients come from subframe 4 page 18. That page is broadcast once every 12.5 min, so
a short log may not hold it; `DEFAULT_COEFFICIENTS` is then used, the set RTKLIB falls back
to (broadcast on 2004-01-01), so that a comparison with RTKLIB uses the same model.
"""

from __future__ import annotations

import math

from harness.gnss.constants import C
from harness.gnss_raw.lnav import PI_SC

#: (alpha, beta) used when the log has no ionosphere page (RTKLIB's default set).
DEFAULT_COEFFICIENTS = (
    (0.1118e-07, -0.7451e-08, -0.5961e-07, 0.1192e-06),
    (0.1167e06, -0.2294e06, -0.1311e06, 0.1049e07),
)


def obliquity_factor(elevation: float) -> float:
    """Klobuchar's slant factor F = 1 + 16 (0.53 - E)^3 (E the elevation in semicircles): the
    slant delay over the vertical one at the pierce point; 1.0 near the zenith, 2.4 at 15 deg,
    3.4 on the horizon."""
    return 1.0 + 16.0 * (0.53 - elevation / PI_SC) ** 3


def klobuchar_delay(
    lat: float,
    lon: float,
    elevation: float,
    azimuth: float,
    tow: float,
    coefficients: tuple[tuple[float, ...], tuple[float, ...]] = DEFAULT_COEFFICIENTS,
) -> float:
    """L1 ionospheric delay (m) for a user at geodetic `lat`, `lon` (rad) seeing a satellite at
    `elevation`, `azimuth` (rad) at GPS time `tow` (s of week). Positive: the pseudorange is
    that much too long."""
    alpha, beta = coefficients
    el = elevation / PI_SC  # semicircles
    psi = 0.0137 / (el + 0.11) - 0.022
    phi_i = lat / PI_SC + psi * math.cos(azimuth)
    phi_i = min(max(phi_i, -0.416), 0.416)
    lam_i = lon / PI_SC + psi * math.sin(azimuth) / math.cos(phi_i * PI_SC)
    phi_m = phi_i + 0.064 * math.cos((lam_i - 1.617) * PI_SC)
    t = (4.32e4 * lam_i + tow) % 86400.0
    f = obliquity_factor(elevation)
    per = max(sum(b * phi_m**n for n, b in enumerate(beta)), 72000.0)
    amp = max(sum(a * phi_m**n for n, a in enumerate(alpha)), 0.0)
    x = 2.0 * math.pi * (t - 50400.0) / per
    if abs(x) >= 1.57:
        return C * f * 5.0e-9
    return C * f * (5.0e-9 + amp * (1.0 - x * x / 2.0 + x**4 / 24.0))
