"""Pseudorange rate from the measured Doppler of GPS L1.

u-blox reports Doppler positive for an approaching satellite, the RINEX convention: the range
shrinks, so the pseudorange rate is prr = -lambda_L1 * D, lambda_L1 = c / 1575.42 MHz. The
satellite clock drift is then removed as from the pseudorange: prr + c * d(dt_sv)/dt.
"""

from __future__ import annotations

from harness.gnss.constants import C

#: GPS L1 carrier frequency (Hz).
F_L1 = 1575.42e6
#: GPS L1 wavelength (m).
LAMBDA_L1 = C / F_L1


def pseudorange_rate(doppler_hz: float, sat_clock_drift: float) -> float:
    """Pseudorange rate (m/s) corrected for the satellite clock drift (s/s)."""
    return -LAMBDA_L1 * doppler_hz + C * sat_clock_drift
