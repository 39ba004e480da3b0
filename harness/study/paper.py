"""Run the paper study end to end and write the report folder."""

from __future__ import annotations

import time
from pathlib import Path

from harness.report import write_page, write_summary
from harness.report.page import table_html
from harness.report.reference import reference_figures
from harness.study import gnss_only, loose, tight
from harness.study.ins_errors_section import ins_error_section
from harness.study.ins_free import error_free_figures, error_free_run
from harness.study.mistuned_section import mistuned_section
from harness.truth import FlightSettings, load_or_fly

#: Figures shown in the console table and on the page.
KEY_FIGURES = (
    "rmse_horizontal",
    "max_horizontal",
    "rmse_down",
    "rmse_vn",
    "rmse_ve",
    "rmse_roll",
    "rmse_pitch",
    "rmse_yaw",
)


def run_study(
    fmu: str | Path, out: str | Path, settings: FlightSettings | None = None, progress: bool = True
) -> dict[str, object]:
    """Fly (or load) the route, run every section, write the report; return a digest."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    tr = load_or_fly(settings, progress=progress)
    t_truth = time.perf_counter() - t0
    results = []
    sections = []

    sections.append(
        (
            "Reference trajectory (paper Figs. 3-6)",
            "<p>The JSBSim c172x flight of the paper's five segments: east, right turn, "
            "south, right turn, west, at constant height. Turns are shaded in the time "
            "histories.</p>",
            reference_figures(out, tr),
        )
    )

    free = error_free_run(fmu, tr, progress=progress)
    results.append(free)
    figs = error_free_figures(out, tr, free)
    sections.append(
        (
            "Stand-alone INS without errors (paper Fig. 7)",
            "<p>Ideal increments from JSBSim, exact initial state, gravity model 1 "
            "(JSBSim's J2 + centrifugal). Differences come only from the mechanization "
            "and the sampling of the truth.</p>",
            figs,
        )
    )

    ins = ins_error_section(fmu, tr, out, progress=progress)
    results.extend(ins.results)
    sections.extend(ins.sections)

    gnss_rows, gnss_sections = gnss_only.run_section(fmu, tr, out, progress=progress)
    sections.extend(gnss_sections)

    lc_runs, lc_sections = loose.run_section(fmu, tr, out, progress=progress)
    results.extend(lc_runs)
    sections.extend(lc_sections)

    tc_runs, tc_sections = tight.run_section(fmu, tr, out, lc_runs, progress=progress)
    results.extend(tc_runs)
    sections.extend(tc_sections)

    mis = mistuned_section(fmu, out, progress=progress)
    sections.extend(mis.sections)

    rows = [row for r in results for row in r.rows()] + gnss_rows
    table = [[r.name] + [r.figures[k][0] for k in KEY_FIGURES] for r in results]
    header = ["run"] + [f"{k} ({results[0].figures[k][1]})" for k in KEY_FIGURES]
    sections.insert(0, ("Summary", table_html(header, table), []))
    meta = {
        "fmu": str(fmu),
        "truth": tr.meta,
        "duration_s": tr.duration_s,
        "wall_s": time.perf_counter() - t0,
        "truth_wall_s": t_truth,
        **ins.meta,
        **mis.meta,
    }
    write_summary(out / "summary.json", rows, meta)
    write_page(out / "index.html", "GpsIns: the paper study", sections)
    return {
        "header": header,
        "table": table,
        "tables": ins.tables + mis.tables,
        "out": str(out),
        "wall_s": meta["wall_s"],
    }
