"""The study's mistuned-filter section: the small Monte Carlo, its figure, table, conclusion."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from harness.montecarlo.config import SCENARIOS
from harness.report import mistuned as page
from harness.report.mistuned_text import conclusion, intro
from harness.report.page import table_html
from harness.study import mistuned_mc
from harness.truth import load_or_fly

#: The Monte Carlo figure's file name.
FIGURE = "mistuned_nees.png"


@dataclass
class MistunedSection:
    """What the section adds to the study: page section, console table, summary meta."""

    sections: list[tuple[str, str, list[str]]] = field(default_factory=list)
    tables: list[tuple[str, list[str], list[list[object]]]] = field(default_factory=list)
    meta: dict[str, object] = field(default_factory=dict)


def mistuned_section(fmu: str | Path, out: Path, progress: bool = False) -> MistunedSection:
    """Fly (or load) the short route and run the mistuned campaigns on it."""
    tr = load_or_fly(SCENARIOS[mistuned_mc.SCENARIO], progress=progress)
    campaigns = mistuned_mc.mistuned_campaigns(fmu, tr)
    page.campaign_figure(out / FIGURE, campaigns, mistuned_mc.SETTLED_S)
    rows = page.campaign_rows(campaigns)
    text = (
        intro(campaigns, mistuned_mc.SETTLED_S, tr.duration_s)
        + table_html(page.CAMPAIGN_HEADER, rows)
        + conclusion(campaigns)
    )
    title = f"Robustness to a mistuned filter (Medium, {mistuned_mc.RUNS} runs per tuning)"
    return MistunedSection(
        sections=[(title, text, [FIGURE])],
        tables=[(title, page.CAMPAIGN_HEADER, rows)],
        meta={"mistuned": [dict(zip(page.CAMPAIGN_HEADER, r, strict=True)) for r in rows]},
    )
