"""From a heatmap cell to its run: the report's links to each cell's plan and recording.

``ladderjax report RESULTS_DIR`` draws one heatmap cell per (variant, ladder); the section
:func:`runs_markdown` writes into ``summary.md`` has the same cells as markdown tables, one per
variant (rows: incline, top = steepest as in the heatmaps; columns: rung spacing), each cell
the primitives planned of each seed's run linked to its plan file (``.json``, with the arrays
beside it in ``.npz``) and, where one was written next to the plan (``ladderjax plan --rrd``,
:func:`ladderjax.viz.record_cell`), to its rerun recording (``.rrd``). Links are relative to
the report folder, so the folder can move with the results.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pandas as pd

from ladderjax.report.table import column, variant_order

RRD_SUFFIX = ".rrd"


def plan_json(results_dir: Path, plan_path: str) -> Path | None:
    """The plan file a row's ``plan_path`` names (``.json``), or None when the row has none."""
    if not plan_path:
        return None
    path = results_dir / plan_path
    return path if path.suffix == ".json" else path.with_suffix(".json")


def recording_of(plan_file: Path) -> Path:
    """Where a plan's rerun recording sits: beside the plan, ``.rrd``."""
    return plan_file.with_suffix(RRD_SUFFIX)


def _link(target: Path, report_dir: Path) -> str:
    return Path(os.path.relpath(target, report_dir)).as_posix()


def _cell(runs: pd.DataFrame, results_dir: Path, report_dir: Path) -> str:
    parts = []
    ordered = runs.sort_values("seed")
    for n_planned, plan_path in zip(ordered["n_planned"], ordered["plan_path"], strict=True):
        text = f"{int(n_planned)}"
        plan = plan_json(results_dir, str(plan_path))
        if plan is None or not plan.is_file():
            parts.append(text)
            continue
        part = f"[{text}]({_link(plan, report_dir)})"
        rrd = recording_of(plan)
        if rrd.is_file():
            part += f" [rrd]({_link(rrd, report_dir)})"
        parts.append(part)
    return " ".join(parts) if parts else "-"


def runs_markdown(df: pd.DataFrame, results_dir: str | Path, report_dir: str | Path) -> str:
    """The report's section linking every cell of the heatmaps to its runs.

    Args:
        df: A validated results table.
        results_dir: The folder its ``plan_path`` column is relative to.
        report_dir: The folder the markdown is written into (links are relative to it).

    Returns:
        Markdown starting with a blank line: a table per variant whose cells hold, per seed,
        the primitives planned linked to the plan (and `rrd` to its recording); a cell with no
        run is ``-``; a run whose plan file is missing shows its count without a link.
    """
    results_dir, report_dir = Path(results_dir), Path(report_dir)
    inclines = sorted(set(column(df, "incline_deg").astype(float)), reverse=True)
    spacings = sorted(set(column(df, "rung_spacing_m").astype(float)))
    seeds = sorted(set(int(s) for s in column(df, "seed")))
    lines = [
        "",
        "## Runs: plans and recordings per cell",
        "",
        "Each cell as in the heatmaps: primitives planned per seed "
        f"({', '.join(map(str, seeds))}), linked to the run's plan (`.json`, arrays in `.npz`)"
        "; `rrd`: its rerun recording, where one was written beside the plan "
        "(`ladderjax.viz.record_cell` writes one; open it with `rerun FILE.rrd`).",
    ]
    incline_of = column(df, "incline_deg").to_numpy(float)
    spacing_of = column(df, "rung_spacing_m").to_numpy(float)
    for variant in variant_order(df):
        mine = (column(df, "variant") == variant).to_numpy()
        lines += [
            "",
            f"### {variant}",
            "",
            "| incline \\ spacing | " + " | ".join(f"{s * 100:g} cm" for s in spacings) + " |",
            "|---|" + "---|" * len(spacings),
        ]
        for incline in inclines:
            cells = []
            for spacing in spacings:
                on = mine & np.isclose(incline_of, incline) & np.isclose(spacing_of, spacing)
                cells.append(_cell(df.loc[on], results_dir, report_dir))
            lines.append(f"| {incline:g} deg | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"
