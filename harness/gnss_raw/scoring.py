"""The FMU's GNSS-only fixes and RTKLIB's single-point solution against the RTK reference, on
the epochs all three have (reference fixed, Q = 1), and the pseudorange residuals at the
reference position.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from harness.geodesy import geodetic_to_ecef, rotate_z
from harness.gnss.constants import C
from harness.gnss_raw.compare import ErrorSummary, ned_errors
from harness.gnss_raw.gnss_only import FmuFixes
from harness.gnss_raw.orbit import OMEGA_E
from harness.gnss_raw.pipeline import FrontEnd
from harness.gnss_raw.reference import Q_FIX, PosFile, match_epochs


@dataclass(frozen=True)
class GnssOnlyScore:
    """FMU and RTKLIB against the reference on the same epochs.

    Attributes:
        fmu, rtklib: error summaries against the reference.
        fmu_minus_rtklib: largest |FMU - RTKLIB| north, east, down (m).
        residual_mean: satellite ("G10", "E07") -> mean pseudorange residual at the reference
            position (m), each epoch's common part of each system (receiver clock, and the
            Galileo one's offset) removed.
        residual_rms: RMS of those residuals over all satellites and epochs (m).
    """

    fmu: ErrorSummary
    rtklib: ErrorSummary | None
    fmu_minus_rtklib: np.ndarray | None
    residual_mean: dict[str, float]
    residual_rms: float
    others: dict[str, ErrorSummary] = field(default_factory=dict)

    def lines(self) -> list[str]:
        """Printable summary."""
        out = [self.fmu.line("FMU gnss_* vs RTK reference")]
        if self.rtklib is not None:
            out.append(self.rtklib.line("rnx2rtkp SPP vs RTK ref."))
            out += [s.line(name) for name, s in self.others.items()]
            out.append(
                f"ratio FMU / RTKLIB horizontal RMSE: {self.fmu.h_rmse / self.rtklib.h_rmse:.4f}"
            )
            d = self.fmu_minus_rtklib
            out.append(f"max |FMU - RTKLIB| N {d[0]:.4f} E {d[1]:.4f} D {d[2]:.4f} m")
        means = ", ".join(f"{p} {v:+.2f}" for p, v in sorted(self.residual_mean.items()))
        out.append(f"pseudorange residuals at the reference (clock removed): mean {means} m,")
        out.append(f"  RMS {self.residual_rms:.2f} m")
        return out


def score(
    fe: FrontEnd,
    fixes: FmuFixes,
    ref: PosFile,
    spp: PosFile | None,
    qualities: tuple[int, ...] = (Q_FIX,),
    others: dict[str, PosFile] | None = None,
) -> GnssOnlyScore:
    """Errors on the epochs where the FMU has a fix, the reference has one of `qualities`
    (default fixed RTK) and (if given) RTKLIB has a solution, and every one of `others` (more
    RTKLIB solutions, by name) too."""
    others = others or {}
    j = match_epochs(fixes.tow, ref.tow)
    use = fixes.valid & (j >= 0)
    use &= np.isin(ref.quality[np.maximum(j, 0)], qualities)
    if spp is not None:
        k = match_epochs(fixes.tow, spp.tow)
        use &= k >= 0
    ko = {name: match_epochs(fixes.tow, p.tow) for name, p in others.items()}
    for kk in ko.values():
        use &= kk >= 0
    if not use.any():
        raise ValueError(
            f"no epoch with an FMU fix, a reference of quality {list(qualities)} and an RTKLIB"
            " solution (a float reference is quality 2)"
        )
    jr = j[use]
    ref_llh = (ref.lat[jr], ref.lon[jr], ref.height[jr])
    fmu_llh = (fixes.lat[use], fixes.lon[use], fixes.alt[use])
    fmu = ErrorSummary.of(ned_errors(*fmu_llh, *ref_llh))
    rtk = diff = None
    if spp is not None:
        ks = k[use]
        spp_llh = (spp.lat[ks], spp.lon[ks], spp.height[ks])
        rtk = ErrorSummary.of(ned_errors(*spp_llh, *ref_llh))
        diff = np.abs(ned_errors(*fmu_llh, *spp_llh)).max(axis=0)
    summaries = {}
    for name, p in others.items():
        ks = ko[name][use]
        summaries[name] = ErrorSummary.of(ned_errors(p.lat[ks], p.lon[ks], p.height[ks], *ref_llh))
    means, rms = residuals(fe, ref, qualities)
    return GnssOnlyScore(fmu, rtk, diff, means, rms, summaries)


def residuals(
    fe: FrontEnd, ref: PosFile, qualities: tuple[int, ...] = (Q_FIX,)
) -> tuple[dict[str, float], float]:
    """Mean per satellite and overall RMS of pr_c - range(reference) - the epoch's mean over
    the satellites of the same system, on the reference epochs of `qualities`."""
    j = match_epochs(fe.tow, ref.tow)
    per_sat: dict[str, list[float]] = {}
    for e, jj in zip(fe.epochs, j, strict=True):
        if jj < 0 or ref.quality[jj] not in qualities:
            continue
        r0 = geodetic_to_ecef(np.radians(ref.lat[jj]), np.radians(ref.lon[jj]), ref.height[jj])
        for system in fe.systems:
            sats = [s for s in e.sats if s.system == system]
            if len(sats) < 2:
                continue
            res = []
            for s in sats:
                tau = np.linalg.norm(s.pos - r0) / C
                res.append(s.pr - np.linalg.norm(rotate_z(s.pos, OMEGA_E * tau) - r0))
            common = np.mean(res)
            for s, r in zip(sats, res, strict=True):
                per_sat.setdefault(s.sat_id, []).append(r - common)
    every = np.concatenate([np.array(v) for v in per_sat.values()])
    return {p: float(np.mean(v)) for p, v in per_sat.items()}, float(np.sqrt(np.mean(every**2)))
