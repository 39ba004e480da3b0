"""The co-simulation's report: cross-track error beside navigation error, per mode, and speed."""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from harness.report.page import table_html, write_page  # noqa: E402
from harness.study.tight import DEGRADED  # noqa: E402
from harness.system.closed_loop import LoopErrors, window_figures  # noqa: E402
from harness.system.master import SystemRun  # noqa: E402

_COLOURS = {
    "INS": "tab:red",
    "LC": "tab:blue",
    "TC": "tab:green",
    "UC": "tab:purple",
    "truth": "black",
}


def _coverage(ax) -> None:
    for w in DEGRADED:
        ax.axvline(w.t_start, color="grey", lw=0.6, ls=":")


def figure(errors: dict[str, LoopErrors], path: Path) -> Path:
    """True cross-track error (top) and horizontal navigation error (bottom) over time."""
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(10, 7), sharex=True)
    for name, e in errors.items():
        c = _COLOURS.get(name, None)
        label = "guidance on truth (TC filter)" if name == "truth" else f"guidance on {name}"
        top.plot(e.t, e.xte_true, color=c, lw=0.9, label=label)
        if name != "truth":
            bottom.plot(e.t, e.nav_horizontal, color=c, lw=0.9, label=f"{name} horizontal")
            bottom.plot(
                e.t,
                np.abs(e.nav_cross),
                color=c,
                lw=0.6,
                ls="--",
                label=f"{name} |cross-track part|",
            )
    top.set_ylabel("true cross-track error (m, + right)")
    top.set_yscale("symlog", linthresh=10.0)
    bottom.set_ylabel("navigation error (m)")
    bottom.set_yscale("log")
    bottom.set_ylim(bottom=0.1)
    bottom.set_xlabel(
        "time (s); dotted: coverage changes to 6, 3, 1, 0 satellites\n"
        "(the +-400 m spikes above are the leg changes: the error is taken from the active leg)"
    )
    for ax in (top, bottom):
        _coverage(ax)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, ncol=2, loc="upper left")
    top.set_title("Paper route flown with the guidance on GpsIns's solution (degraded coverage)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def summary(runs: dict[str, SystemRun], errors: dict[str, LoopErrors], extra: dict) -> dict:
    """JSON-ready figures per run and window, with the run times."""
    out = {"runs": {}, **extra}
    for name, r in runs.items():
        out["runs"][name] = {
            "mode": r.scenario.mode,
            "source": "truth" if r.scenario.source == 0 else "navigation",
            "duration_s": r.scenario.duration_s,
            "wall_s": round(r.wall_s, 2),
            "cpu_s": round(r.cpu_s, 2),
            "total_wall_s": round(r.total_wall_s, 2),
            "total_cpu_s": round(r.total_cpu_s, 2),
            "windows": window_figures(errors[name]),
        }
    return out


def table(digest: dict) -> tuple[list[str], list[list[object]]]:
    """Header and rows: per run and window the true cross-track and navigation RMS (m)."""
    header = [
        "run",
        "window",
        "true XTE rms",
        "true XTE max",
        "nav horiz rms",
        "nav cross rms",
        "XTE at end",
        "nav err at end",
    ]
    rows = []
    for name, r in digest["runs"].items():
        for w, f in r["windows"].items():
            rows.append(
                [
                    name,
                    w,
                    f["xte_true_rms_m"],
                    f["xte_true_max_m"],
                    f["nav_horizontal_rms_m"],
                    f["nav_cross_rms_m"],
                    f["xte_true_end_m"],
                    f["nav_horizontal_end_m"],
                ]
            )
    return header, rows


def write_report(
    out: Path, runs: dict[str, SystemRun], errors: dict[str, LoopErrors], extra: dict
) -> dict:
    """summary.json, the figure and index.html in `out`; returns the summary."""
    out.mkdir(parents=True, exist_ok=True)
    digest = summary(runs, errors, extra)
    (out / "summary.json").write_text(json.dumps(digest, indent=1))
    np.savez_compressed(
        out / "series.npz",
        **{
            f"{name}_{field}": getattr(e, field)
            for name, e in errors.items()
            for field in ("t", "xte_true", "xte_seen", "nav_horizontal", "nav_cross", "straight")
        },
    )
    figure(errors, out / "cosim_xte.png")
    header, rows = table(digest)
    speed = "".join(
        f"<li>{n}: {r['total_cpu_s']} s CPU, {r['total_wall_s']} s wall for {r['duration_s']} s "
        f"flown, of which stepping {r['cpu_s']} s CPU</li>"
        for n, r in digest["runs"].items()
    )
    text = (
        "<p>JSBSim c172x (aircraft FMU), the harness's sensors (sensor FMU), GpsIns and a waypoint "
        "guidance stepped together by <code>gpsins cosim</code>. Figures on straight legs, "
        f"{40:.0f} s after a leg change; windows: full sky, degraded coverage, the final outage."
        "</p>" + table_html(header, rows) + f"<ul>{speed}</ul>"
        f"<pre>{json.dumps({k: v for k, v in extra.items()}, indent=1)}</pre>"
    )
    write_page(
        out / "index.html",
        "GpsIns in the loop",
        [("Cross-track and navigation error", text, ["cosim_xte.png"])],
    )
    return digest
