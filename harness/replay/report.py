"""The replay's report section: figures, table, summary rows (the study's JSON layout)."""

from __future__ import annotations

import html
from pathlib import Path

import numpy as np

from harness.logs.gpst import gpst_text
from harness.replay.score import Score
from harness.report.figures import _save, plt
from harness.report.page import table_html, write_page
from harness.report.summary import write_summary
from harness.scoring.errors import radii


def _ne(lat: np.ndarray, lon: np.ndarray, lat0: float, lon0: float) -> np.ndarray:
    rm, rn = radii(np.radians(lat0))
    return np.column_stack(
        [np.radians(lat - lat0) * rm, np.radians(lon - lon0) * rn * np.cos(np.radians(lat0))]
    )


def _shade(ax, windows: np.ndarray, t0: float) -> None:
    for k, (a, b) in enumerate(windows):
        ax.axvspan(a - t0, b - t0, color="orange", alpha=0.2, label="outage" if k == 0 else None)


def track_figure(path: Path, replay, score: Score) -> Path:
    """Reference, GNSS fed and FMU tracks (east/north m) with the outage stretches marked."""
    ref, g = replay.sources.reference, replay.sources.gnss
    lat0, lon0 = float(ref.lat[0]), float(ref.lon[0])
    nav = _ne(replay.outputs["nav_lat"], replay.outputs["nav_lon"], lat0, lon0)
    fig, ax = plt.subplots(figsize=(7, 6))
    gne = _ne(g.lat, g.lon, lat0, lon0)
    ax.plot(gne[:, 1], gne[:, 0], ".", color="0.6", ms=3, label="GNSS (all fed qualities)")
    rne = _ne(ref.lat, ref.lon, lat0, lon0)
    ax.plot(rne[:, 1], rne[:, 0], "k.", ms=3, label="reference (fixed RTK)")
    ax.plot(nav[:, 1], nav[:, 0], "b-", lw=1, label="FMU")
    out = replay.outages.inside(replay.t_gpst)
    ax.plot(np.where(out, nav[:, 1], np.nan), np.where(out, nav[:, 0], np.nan), "r-", lw=1.5,
            label="FMU in outages")  # fmt: skip
    ax.set_xlabel("east (m)")
    ax.set_ylabel("north (m)")
    ax.set_title(f"{replay.config.name}: track")
    ax.axis("equal")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return _save(fig, path)


def error_figure(path: Path, replay, score: Score) -> Path:
    """Horizontal and vertical error against time with the 3-sigma envelope, outage ends."""
    t0 = float(replay.sources.gnss.time[0])
    t = score.t - t0
    h = np.hypot(score.err[:, 0], score.err[:, 1])
    sd_h = np.hypot(score.sd[:, 0], score.sd[:, 1])
    fig, axes = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    ax = axes[0]
    _shade(ax, replay.outages.windows, t0)
    ax.plot(t, h, "b.", ms=3, label="horizontal error")
    ax.plot(t, 3 * sd_h, "r-", lw=1, label="3 sigma (sqrt(sd_n^2 + sd_e^2))")
    if len(score.ends):
        ax.plot(score.ends[:, 0] - t0, score.ends[:, 1], "kv", label="outage end")
    ax.set_ylabel("horizontal (m)")
    ax.set_yscale("log")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    ax = axes[1]
    _shade(ax, replay.outages.windows, t0)
    ax.plot(t, -score.err[:, 2], "b.", ms=3, label="height error")
    ax.plot(t, 3 * score.sd[:, 2], "r-", lw=1, label="+-3 sigma")
    ax.plot(t, -3 * score.sd[:, 2], "r-", lw=1)
    ax.set_ylabel("vertical (m)")
    ax.set_xlabel(f"s after the first fix ({gpst_text(t0)} GPST)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return _save(fig, path)


def summary_rows(replay, score: Score) -> list[dict]:
    """One row per figure, and one per outage end, as the study's summary rows."""
    run = f"replay_{replay.config.name}"
    base = {"run": run, "outages": replay.outages.spec, "outside_fmu": sorted(replay.outside)}
    rows = [{**base, "metric": k, "value": v, "unit": u} for k, (v, u) in score.figures.items()]
    t0 = float(replay.sources.gnss.time[0])
    for k, (te, he) in enumerate(score.ends):
        rows.append({**base, "metric": f"outage_end_h_{k + 1}", "value": float(he), "unit": "m",
                     "t_after_first_fix": float(te - t0)})  # fmt: skip
    return rows


def write_section(out: str | Path, replay, score: Score) -> tuple[str, str, list[str]]:
    """Write the figures and `replay_<name>.json` under `out`; return the page section."""
    out = Path(out)
    name = replay.config.name
    figs = [
        track_figure(out / f"replay_{name}_track.png", replay, score).name,
        error_figure(out / f"replay_{name}_error.png", replay, score).name,
    ]
    meta = {
        "data_set": str(replay.config.path),
        "outages": replay.outages.spec,
        "outage_windows_after_first_fix": (
            replay.outages.windows - float(replay.sources.gnss.time[0])
        ).tolist(),
        "notes": replay.notes,
        "parameters": replay.params,
    }
    write_summary(out / f"replay_{name}.json", summary_rows(replay, score), meta)
    table = table_html(
        ["figure", "value", "unit"], [[k, v, u] for k, (v, u) in score.figures.items()]
    )
    ends = table_html(
        ["outage end (s after first fix)", "horizontal error (m)"],
        [[float(te - float(replay.sources.gnss.time[0])), float(he)] for te, he in score.ends],
    )
    notes = "".join(f"<li>{html.escape(n)}</li>" for n in replay.notes)
    warn = (
        f"<p><b>Done by the harness (--outside), not by the FMU: {sorted(replay.outside)}; "
        "these are not a user's figures.</b></p>"
        if replay.outside
        else ""
    )
    text = warn + (
        f"<p>{html.escape(str(replay.config.path))}, outages {html.escape(replay.outages.spec)}"
        f" (times after the first fix). Scored against the fixed-RTK epochs.</p>"
        f"{table}{ends}<ul>{notes}</ul>"
    )
    return (f"Real log: {name}", text, figs)


def write_report(out: str | Path, replay, score: Score) -> Path:
    """A page of its own with the replay's section (`out/replay.html`)."""
    section = write_section(out, replay, score)
    return write_page(Path(out) / "replay.html", f"GpsIns replay: {replay.config.name}", [section])
