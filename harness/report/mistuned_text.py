"""The words of the mistuned-filter section: what it compares, and what a user should conclude,
written from the figures (every number is one of this run of the study)."""

from __future__ import annotations

import numpy as np

from harness.montecarlo.consistency import nees
from harness.report.mistuned import BLOCK_TITLES, SHARE_FLAG, verdict


def intro(campaigns, settled_s: float, duration_s: float) -> str:
    """What the section compares and how consistency is judged (HTML)."""
    matched = [c for c in campaigns if c.sensor is None]
    runs = len(matched[0].outcomes)
    single = [
        float(np.mean(nees(o.modes[c.mode].err, o.modes[c.mode].sd)["pos"]))
        for c in matched
        for o in c.outcomes
    ]
    return (
        "<p>Every other aided result of this study tells the filter the simulator's exact "
        "error model. Here it is told, at the Medium level of Table II, the IMU sigmas (gyro "
        "and accelerometer noise densities and bias 1-sigma) x0.3 and x3 of the truth, or the "
        "GNSS sigmas (white pseudorange and pseudorange-rate noise, correlated pseudorange "
        "error) x0.3 and x3; one sensor at a time, because one factor on every sigma would "
        "leave the Kalman gain unchanged and only rescale the reported covariance: what hurts "
        "is the wrong ratio of what the filter believes of the INS and of the GNSS.</p>"
        f"<p>{runs} Monte Carlo runs per tuning (the draws of <code>python -m harness "
        "montecarlo</code>, the same for every tuning) on the short version of the route "
        f"({duration_s:.0f} s, the same five legs). A single run cannot be judged against "
        "bounds: its errors are correlated over the flight (the matched filter's single-run "
        f"position NEES ranges {min(single):.2f}-{max(single):.2f} over these "
        f"{len(single)} runs). Consistency per block (position NED, velocity NED, "
        "roll/pitch/yaw): the share of samples inside 3 sigma, which only an overconfident "
        "filter fails, and the ANEES (3 expected) against its two-sided chi-square 95 % "
        "bounds, which an underconfident filter (sigmas too large) fails as well. From "
        f"t = {settled_s:.0f} s (after the first turn; before it the matched initial "
        "covariance dominates): the time mean, the bounds, and in brackets the share of epochs "
        f"below/above them; LOW (HIGH) marks more than {100 * SHARE_FLAG:.0f} % of them below "
        "(above), four times what a consistent filter leaves on each side.</p>"
    )


def _campaign(campaigns, mode: str, told: str):
    return next(c for c in campaigns if c.mode == mode and c.told == told)


def _change(campaigns, mode: str, told: str, key: str) -> float:
    """Relative change of an accuracy figure against the matched filter."""
    new = _campaign(campaigns, mode, told).accuracy()[key]
    return new / _campaign(campaigns, mode, "matched").accuracy()[key] - 1.0


def _case(campaigns, told: str) -> str:
    """One tuning's accuracy change and consistency verdicts, both modes."""
    parts = []
    for mode in ("LC", "TC"):
        c = _campaign(campaigns, mode, told)
        flagged = []
        for blk, title in BLOCK_TITLES.items():
            if verdict(c, blk) != "consistent":
                s = c.settled(blk)
                flagged.append(
                    f"{title} {verdict(c, blk)} (ANEES {s['mean']:.2f}, {100 * s['below']:.0f} "
                    f"% of epochs below and {100 * s['above']:.0f} % above the bounds, "
                    f"{100 * c.inside_3sigma(blk):.1f} % inside 3 sigma)"
                )
        change = ", ".join(
            f"{name} {100 * _change(campaigns, mode, told, key):+.0f} %"
            for key, name in (
                ("pos_h", "horizontal position"),
                ("vel_h", "velocity"),
                ("yaw", "yaw"),
            )
        )
        verdicts = "; ".join(flagged) if flagged else "every block consistent"
        m = _campaign(campaigns, mode, "matched")
        ratios = ", ".join(
            f"{title} {c.settled(b)['mean']:.2f} (matched {m.settled(b)['mean']:.2f})"
            for b, title in BLOCK_TITLES.items()
        )
        parts.append(f"{mode}: {change} RMSE against matched; {verdicts}; ANEES {ratios}")
    return ". ".join(parts)


def conclusion(campaigns) -> str:
    """What a user should conclude (HTML paragraphs)."""
    imu = [_change(campaigns, m, t, "pos_h") for m in ("LC", "TC") for t in ("IMU x0.3", "IMU x3")]
    worst = max(imu, key=abs)
    moves = "moves the position accuracy little" if abs(worst) < 0.2 else "moves the accuracy"
    missed = [
        f"{c.mode} {c.told}"
        for c in campaigns
        if c.sensor is not None and all(verdict(c, b) == "consistent" for b in BLOCK_TITLES)
    ]
    few = (
        f"<p>Not flagged with {len(campaigns[0].outcomes)} runs: {', '.join(missed)} (bounds "
        f"{campaigns[0].settled('att')['lower']:.2f}-{campaigns[0].settled('att')['upper']:.2f}"
        "); with 8 runs the tests (<code>tests/python/test_mistuned.py</code>) find the IMU x3 "
        "attitude ANEES below its lower bound.</p>"
        if missed
        else ""
    )
    return (
        "".join(
            f"<p><b>{t}.</b> {_case(campaigns, t)}.</p>"
            for t in ("IMU x3", "IMU x0.3", "GNSS x3", "GNSS x0.3")
        )
        + few
        + f"<p><b>What to conclude.</b> Within a factor 3 either way the IMU tuning {moves} "
        f"(at most {100 * worst:+.0f} % horizontal); what it moves is the covariance, i.e. "
        "the <code>nav_sd_*</code> outputs, which are only as true as the sigmas the filter "
        "is told. An optimistic tuning gives sigmas that exclude the error; a pessimistic one "
        "gives sigmas too large to be useful for integrity or for weighting downstream. "
        "The GNSS tuning moves the accuracy as well (the rows above). A pessimistic tuning "
        "never shows in the one-sided check (inside 3 sigma), which it passes by construction: "
        "judge a "
        "tuning by two-sided consistency on data with a known truth (e.g. <code>python -m "
        "harness montecarlo --mistune F</code>), and when the sensor figures are uncertain, "
        "prefer the large side for the IMU. The consistency results elsewhere in this "
        "report rest on a matched model: they show that the filter agrees with the model it "
        "is told, not that it is robust to a wrong one.</p>"
    )
