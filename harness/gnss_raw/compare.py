"""Position errors against a reference, in the reference's local NED frame, and their summary."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from harness.geodesy import ecef_to_ned_matrix, geodetic_to_ecef


def ned_errors(lat, lon, h, ref_lat, ref_lon, ref_h) -> np.ndarray:
    """(n, 3) north, east, down error (m) of positions (deg, deg, m) against a reference."""
    r = geodetic_to_ecef(np.radians(lat), np.radians(lon), np.asarray(h, float))
    r0 = geodetic_to_ecef(np.radians(ref_lat), np.radians(ref_lon), np.asarray(ref_h, float))
    c = ecef_to_ned_matrix(np.radians(ref_lat), np.radians(ref_lon))
    return np.einsum("...ij,...j->...i", c, r - r0)


@dataclass(frozen=True)
class ErrorSummary:
    """Horizontal RMSE and max, mean north/east/up error (m) over n epochs."""

    n: int
    h_rmse: float
    h_max: float
    mean_n: float
    mean_e: float
    mean_u: float

    @classmethod
    def of(cls, ned: np.ndarray) -> ErrorSummary:
        """Summary of (n, 3) NED errors."""
        h = np.hypot(ned[:, 0], ned[:, 1])
        return cls(
            n=len(ned),
            h_rmse=float(np.sqrt(np.mean(h**2))),
            h_max=float(h.max()),
            mean_n=float(ned[:, 0].mean()),
            mean_e=float(ned[:, 1].mean()),
            mean_u=float(-ned[:, 2].mean()),
        )

    def line(self, name: str) -> str:
        """One printable line."""
        return (
            f"{name:28s} n={self.n:4d}  horizontal RMSE {self.h_rmse:7.3f} m"
            f"  max {self.h_max:7.3f} m"
            f"  mean N {self.mean_n:+7.3f} E {self.mean_e:+7.3f} U {self.mean_u:+7.3f} m"
        )
