"""Tropospheric delay: Saastamoinen's zenith delays in a standard atmosphere, mapped to the
elevation by 1 / sin(elevation) (Saastamoinen's own obliquity, the form RTKLIB's single-point
solution uses).

Standard atmosphere at height h (m) above the ellipsoid (h < 0 taken as 0):
    P = 1013.25 (1 - 2.2557e-5 h)^5.2568 hPa, T = 15 - 6.5e-3 h + 273.16 K,
    e = 0.7 * 6.108 exp((17.15 T - 4684) / (T - 38.45)) hPa (70 % relative humidity).
Zenith hydrostatic delay (Davis et al. 1985 form of Saastamoinen 1972):
    ZHD = 0.0022768 P / (1 - 0.00266 cos 2 lat - 0.00028 h_km) m,
zenith wet delay ZWD = 0.002277 (1255 / T + 0.05) e m.
"""

from __future__ import annotations

import math

#: Relative humidity of the standard atmosphere.
HUMIDITY = 0.7


def standard_atmosphere(height: float) -> tuple[float, float, float]:
    """Pressure (hPa), temperature (K) and water-vapour pressure (hPa) at `height` (m)."""
    h = max(height, 0.0)
    pressure = 1013.25 * (1.0 - 2.2557e-5 * h) ** 5.2568
    temperature = 15.0 - 6.5e-3 * h + 273.16
    vapour = HUMIDITY * 6.108 * math.exp((17.15 * temperature - 4684.0) / (temperature - 38.45))
    return pressure, temperature, vapour


def zenith_delays(lat: float, height: float) -> tuple[float, float]:
    """Hydrostatic and wet zenith delays (m) at geodetic `lat` (rad) and `height` (m)."""
    pressure, temperature, vapour = standard_atmosphere(height)
    h_km = max(height, 0.0) / 1000.0
    zhd = 0.0022768 * pressure / (1.0 - 0.00266 * math.cos(2.0 * lat) - 0.00028 * h_km)
    zwd = 0.002277 * (1255.0 / temperature + 0.05) * vapour
    return zhd, zwd


def tropo_delay(lat: float, height: float, elevation: float) -> float:
    """Slant tropospheric delay (m) at `elevation` (rad > 0); 0 for heights outside the model
    (below -100 m or above 10 km, where the standard atmosphere does not apply)."""
    if not -100.0 <= height <= 1.0e4 or elevation <= 0.0:
        return 0.0
    zhd, zwd = zenith_delays(lat, height)
    return (zhd + zwd) / math.sin(elevation)
