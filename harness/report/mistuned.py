"""The report's mistuned-filter section: the tables, the small Monte Carlo figure, and the
conclusion for a user, written from the figures of the runs."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

#: Blocks of the consistency figures and tables, with their titles.
BLOCK_TITLES = {"pos": "position", "vel": "velocity", "att": "attitude"}

#: Accuracy columns (keys of the `accuracy()` dictionaries) and their headers.
ACCURACY = {
    "pos_h": "pos h (m)",
    "pos_v": "pos v (m)",
    "vel_h": "vel h (m/s)",
    "vel_v": "vel v (m/s)",
    "tilt": "tilt (deg)",
    "yaw": "yaw (deg)",
}

#: Header of the Monte Carlo table.
CAMPAIGN_HEADER = (
    ["mode", "filter told"]
    + list(ACCURACY.values())
    + [f"ANEES {b} [95 % bounds] (epochs below/above)" for b in BLOCK_TITLES]
    + ["inside 3 sigma pos/vel/att (%)"]
)

#: Share of settled epochs beyond one bound that flags a block: four times the 2.5 % that a
#: consistent filter leaves on each side (with a few runs the bounds are wide, so the time
#: mean alone rarely leaves them; the share of epochs does).
SHARE_FLAG = 0.10


def verdict(campaign, block: str) -> str:
    """'overconfident' if more than `SHARE_FLAG` of the block's settled epochs have the ANEES
    above its 95 % upper bound, 'underconfident' if below the lower one, else 'consistent'."""
    s = campaign.settled(block)
    if s["above"] > SHARE_FLAG:
        return "overconfident"
    if s["below"] > SHARE_FLAG:
        return "underconfident"
    return "consistent"


_MARK = {"consistent": "", "overconfident": " HIGH", "underconfident": " LOW"}


def campaign_rows(campaigns) -> list[list[object]]:
    """One row per mode and tuning: mean RMSE, settled ANEES per block against its bounds,
    share inside 3 sigma."""
    out = []
    for c in campaigns:
        cells = []
        for b in BLOCK_TITLES:
            s = c.settled(b)
            cells.append(
                f"{s['mean']:.2f} [{s['lower']:.2f}, {s['upper']:.2f}]{_MARK[verdict(c, b)]} "
                f"({100 * s['below']:.0f}/{100 * s['above']:.0f} %)"
            )
        inside = "/".join(f"{100 * c.inside_3sigma(b):.1f}" for b in BLOCK_TITLES)
        a = c.accuracy()
        out.append([c.mode, c.told] + [a[k] for k in ACCURACY] + cells + [inside])
    return out


def campaign_figure(path: Path, campaigns, settled_s: float) -> Path:
    """ANEES of each block over time (rows) per mode (columns), one line per tuning, with the
    95 % chi-square bounds; the settled part starts at `settled_s`."""
    modes = sorted({c.mode for c in campaigns})
    fig, axes = plt.subplots(
        3, len(modes), figsize=(5.5 * len(modes), 7.5), sharex=True, squeeze=False
    )
    for j, mode in enumerate(modes):
        mine = [c for c in campaigns if c.mode == mode]
        for i, (block, title) in enumerate(BLOCK_TITLES.items()):
            ax = axes[i, j]
            for c in mine:
                ax.semilogy(c.t, c.blocks[block]["average"], lw=1, label=c.told)
            b = mine[0].blocks[block]
            ax.plot(mine[0].t, b["lower"], "k--", lw=0.8, label="95 % bounds")
            ax.plot(mine[0].t, b["upper"], "k--", lw=0.8)
            ax.axvline(settled_s, color="grey", lw=0.8)
            ax.set_ylabel(f"{title} ANEES", fontsize=8)
            ax.grid(True, which="both", alpha=0.3)
        axes[0, j].set_title(f"{mode}, Medium, {len(mine[0].outcomes)} runs per tuning")
        axes[-1, j].set_xlabel("time (s)")
    axes[0, -1].legend(fontsize=7, loc="upper right", ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path
