"""Per-variant summary of a sweep, and the report folder (heatmaps, attribution, summary.md).

"Fully solved" is the paper's: all 7 primitives of the mount and the first climbing cycle
planned; "mounted": the first 3. Percentages are over the variant's runs (ladders x seeds).

A table with the physics columns (``sweep --validate``) gets, per variant, what was planned
beside what was completed in physics (the same counts of ``physics_completed``: primitives
executed in sequence from the start), and a heatmap of the completed primitives; a table
without them gives the report it always gave. A table with the grip protocol's columns
(``ladderjax validate-grid``) adds planned vs completed per grip setting and the heatmap of the
finger torque each climb needs (:mod:`.grip`).
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from ladderjax.report.attribution import attribution_table, plot_attribution
from ladderjax.report.design_maps import design_section
from ladderjax.report.drilldown import runs_markdown
from ladderjax.report.failures import FAILURE_NOTE, failure_counts, failure_rows, shown_modes
from ladderjax.report.grip import GRIP_HEATMAP_PNG, grip_markdown, plot_grip_heatmap
from ladderjax.report.heatmaps import plot_heatmaps
from ladderjax.report.markdown import markdown_table
from ladderjax.report.results_file import merge_results, read_results, validate_results
from ladderjax.report.table import (
    N_FULL_CYCLE,
    N_MOUNT,
    NO_PLAN,
    VARIANT_COLUMNS,
    column,
    has_grip,
    has_physics,
    ladder_count,
    rows_of,
    variant_order,
)
from ladderjax.report.uncertainty import INTERVALS_PNG, intervals_markdown, plot_intervals

logger = logging.getLogger(__name__)

HEATMAPS_PNG = "heatmaps.png"
PHYSICS_HEATMAPS_PNG = "heatmaps_physics.png"
ATTRIBUTION_PNG = "attribution.png"
SUMMARY_MD = "summary.md"

SUMMARY_COLUMNS: tuple[str, ...] = (
    "variant",
    "n_ladders",
    "n_seeds",
    "n_runs",
    "n_fully_solved",
    "fully_solved_pct",
    "n_mounted",
    "mounted_pct",
    "mean_n_planned",
    "median_plan_time_s",
)
# Added to SUMMARY_COLUMNS for a table with the physics columns.
PHYSICS_SUMMARY_COLUMNS: tuple[str, ...] = (
    "n_validated",
    "mean_physics_completed",
    "n_physics_fully_solved",
    "physics_fully_solved_pct",
    "n_physics_mounted",
    "physics_mounted_pct",
    "n_physics_success",
    "n_physics_fell",
)


def _physics_summary(runs: pd.DataFrame) -> dict[str, object]:
    """The physics columns of one variant's summary row."""
    n_runs = len(runs)
    completed = column(runs, "physics_completed").to_numpy()
    n_full = int((completed >= N_FULL_CYCLE).sum())
    n_mounted = int((completed >= N_MOUNT).sum())
    return {
        "n_validated": int((column(runs, "physics_reason").to_numpy() != NO_PLAN).sum()),
        "mean_physics_completed": float(completed.mean()),
        "n_physics_fully_solved": n_full,
        "physics_fully_solved_pct": 100.0 * n_full / n_runs,
        "n_physics_mounted": n_mounted,
        "physics_mounted_pct": 100.0 * n_mounted / n_runs,
        "n_physics_success": int(column(runs, "physics_success").to_numpy().sum()),
        "n_physics_fell": int(column(runs, "physics_fell").to_numpy().sum()),
    }


def _summary(df: pd.DataFrame) -> pd.DataFrame:
    """:func:`summary_table` of a validated table."""
    physics = has_physics(df)
    rows = []
    for variant in variant_order(df):
        runs = rows_of(df, variant)
        n_runs = len(runs)
        n_full = int(column(runs, "fully_solved").to_numpy().sum())
        n_mounted = int(column(runs, "mounted").to_numpy().sum())
        times_s = column(runs, "plan_time_s").to_numpy(dtype=np.float64)
        rows.append(
            {
                "variant": variant,
                "n_ladders": ladder_count(runs),
                "n_seeds": len(np.unique(column(runs, "seed").to_numpy())),
                "n_runs": n_runs,
                "n_fully_solved": n_full,
                "fully_solved_pct": 100.0 * n_full / n_runs,
                "n_mounted": n_mounted,
                "mounted_pct": 100.0 * n_mounted / n_runs,
                "mean_n_planned": float(column(runs, "n_planned").to_numpy().mean()),
                "median_plan_time_s": float(np.nanmedian(times_s))
                if np.isfinite(times_s).any()
                else float("nan"),
                **(_physics_summary(runs) if physics else {}),
            }
        )
    columns = SUMMARY_COLUMNS + (PHYSICS_SUMMARY_COLUMNS if physics else ())
    return pd.DataFrame(rows, columns=list(columns))


def summary_table(df: pd.DataFrame) -> pd.DataFrame:
    """One row per variant (table order) with the columns of :data:`SUMMARY_COLUMNS` (and
    :data:`PHYSICS_SUMMARY_COLUMNS` when the table has the physics columns).

    Args:
        df: Results table (validated here).

    Returns:
        ``n_ladders`` distinct ladders, ``n_seeds`` distinct seeds, ``n_runs`` rows;
        ``n_fully_solved`` / ``n_mounted`` runs and their percentage of ``n_runs``;
        ``mean_n_planned`` (not clipped: extra rungs count); ``median_plan_time_s`` (NaN
        times ignored). With physics: ``n_validated`` runs rolled out (a plan with nothing
        planned is not); ``mean_physics_completed`` over every run (0 for those not
        validated); ``n_physics_fully_solved`` / ``n_physics_mounted`` runs with at least 7 / 3
        primitives completed in physics and their percentage of ``n_runs``;
        ``n_physics_success`` runs whose every planned primitive completed (the plan
        executed in full, no fall); ``n_physics_fell`` runs where the robot fell.

    Raises:
        ConfigError: Bad table.
    """
    return _summary(validate_results(df))


def _markdown_table(header: Sequence[str], rows: Sequence[Sequence[object]]) -> str:
    return "\n".join(markdown_table(header, rows))


def _count(n: int, total: int) -> str:
    return f"{n}/{total} ({100.0 * n / total:.1f}%)"


def _range(values: np.ndarray, unit: str, scale: float = 1.0) -> str:
    v = np.unique(np.round(values * scale, 6))
    if len(v) == 1:
        return f"{v[0]:g} {unit}"
    return f"{v[0]:g}-{v[-1]:g} {unit} ({len(v)} values)"


def _physics_markdown(summary: pd.DataFrame) -> list[str]:
    """The section "Planned vs completed in physics" (lines, ending with a blank one)."""
    lines = ["## Planned vs completed in physics", ""]
    lines.append(
        _markdown_table(
            [
                "variant",
                "runs validated",
                "mean primitives planned",
                "mean primitives completed in physics",
                "mounted (planned)",
                "mounted (physics)",
                "fully solved (planned)",
                "fully solved (physics)",
                "plan completed in full",
                "fell",
            ],
            [
                [
                    r.variant,
                    _count(r.n_validated, r.n_runs),
                    f"{r.mean_n_planned:.2f}",
                    f"{r.mean_physics_completed:.2f}",
                    _count(r.n_mounted, r.n_runs),
                    _count(r.n_physics_mounted, r.n_runs),
                    _count(r.n_fully_solved, r.n_runs),
                    _count(r.n_physics_fully_solved, r.n_runs),
                    _count(r.n_physics_success, r.n_runs),
                    _count(r.n_physics_fell, r.n_runs),
                ]
                for r in summary.itertuples(index=False)
            ],
        )
    )
    lines += [
        "",
        "Completed in physics: primitives executed in sequence from the start when the plan is "
        "rolled out in physics (position servos and closing fingers, the run's own variant "
        "with the physics friction, 2.0 by default, in place of its planning friction; "
        "`ladderjax sweep --validate`), counted like those planned: mounted = the first 3 "
        "completed, fully solved = all 7. A run with nothing planned is not rolled out and "
        f"counts 0 ({NO_PLAN!r}). Plan completed in full: every planned primitive completed, "
        "the whole plan simulated, no fall.",
        "",
    ]
    return lines


def _physics_failure_markdown(df: pd.DataFrame) -> list[str]:
    """The section "First failure modes in physics" (lines, ending with a blank one)."""
    counts = failure_counts(df, "physics")
    modes = shown_modes(counts)
    lines = ["### First failure modes in physics", ""]
    lines.append(
        _markdown_table(["variant", "runs rolled out", *modes], failure_rows(counts, modes))
    )
    return [*lines, "", FAILURE_NOTE, ""]


def summary_markdown(
    df: pd.DataFrame, images: bool = True, source: str = "", baseline: str = "stock"
) -> str:
    """The report as markdown: summary, success with 95% intervals, (planned vs completed in
    physics,) variants, heatmaps, failure attribution.

    Args:
        df: Results table (validated here).
        images: Link ``heatmaps.png``, ``intervals.png`` and ``attribution.png`` (and
            ``heatmaps_physics.png`` with physics columns) beside the markdown file.
        source: Where the results came from, named in the text (e.g. the results file).
        baseline: The variant the others' solved shares are compared with, when in the
            table (else every pair is compared).

    Returns:
        The markdown text, ending in a newline.

    Raises:
        ConfigError: Bad table.
    """
    df = validate_results(df)
    summary = _summary(df)
    n_seeds = len(np.unique(column(df, "seed").to_numpy()))
    lines = ["# Ladder-climbing sweep report", ""]
    origin = f"`{source}`: " if source else ""
    lines.append(
        f"{origin}{len(df)} runs; {len(summary)} variants; ladders: incline "
        f"{_range(df['incline_deg'].to_numpy(), 'deg')}, rung spacing "
        f"{_range(df['rung_spacing_m'].to_numpy(), 'cm', 100.0)}; {n_seeds} seed(s)."
    )
    lines += ["", "## Summary", ""]
    lines.append(
        _markdown_table(
            [
                "variant",
                "ladders",
                "fully solved",
                "mounted",
                "mean primitives planned",
                "median plan time (s)",
            ],
            [
                [
                    r.variant,
                    r.n_ladders,
                    _count(r.n_fully_solved, r.n_runs),
                    _count(r.n_mounted, r.n_runs),
                    f"{r.mean_n_planned:.2f}",
                    f"{r.median_plan_time_s:.2f}",
                ]
                for r in summary.itertuples(index=False)
            ],
        )
    )
    lines += [
        "",
        "Fully solved: all 7 primitives of the mount and first climbing cycle planned; mounted: "
        "the first 3 (placeHands, placeLFoot, placeRFoot). Counts are out of the variant's runs "
        "(ladders x seeds).",
        "",
    ]
    lines += intervals_markdown(df, baseline=baseline, images=images)
    physics = has_physics(df)
    if physics:
        lines += _physics_markdown(summary)
        lines += _physics_failure_markdown(df)
    if has_grip(df):
        lines += grip_markdown(df, images=images)
    lines += ["## Variants", ""]
    params = df.drop_duplicates("variant")[["variant", *VARIANT_COLUMNS]]
    lines.append(
        _markdown_table(
            ["variant", *VARIANT_COLUMNS],
            [[r[0], *(f"{v:g}" for v in r[1:])] for r in params.itertuples(index=False)],
        )
    )
    if images:
        lines += ["", "## Primitives planned per ladder", "", f"![heatmaps]({HEATMAPS_PNG})"]
        if physics:
            lines += [
                "",
                "## Primitives completed in physics per ladder",
                "",
                f"![physics heatmaps]({PHYSICS_HEATMAPS_PNG})",
            ]
    lines += ["", "## Failure attribution", ""]
    attribution = attribution_table(df, "constraint")
    if attribution.empty:
        lines.append("Every run was fully solved.")
    else:
        wide = attribution.pivot(index="variant", columns="blocking_constraint", values="n_blocked")
        categories = list(dict.fromkeys(attribution["blocking_constraint"]))
        wide = wide.reindex(index=variant_order(df), columns=categories)
        lines.append("Runs not fully solved, by the constraint that blocked them:")
        lines.append("")
        lines.append(
            _markdown_table(
                ["variant", *categories],
                [[v, *(int(n) for n in wide.loc[v])] for v in wide.index],
            )
        )
    if images:
        lines += ["", f"![attribution]({ATTRIBUTION_PNG})"]
    return "\n".join(lines) + "\n"


def write_report(
    results: str | Path | Sequence[str | Path] | pd.DataFrame,
    out_dir: str | Path,
    *,
    difference: bool | None = None,
    baseline: str = "stock",
    annotate: bool = False,
) -> list[Path]:
    """Write ``heatmaps.png``, ``intervals.png`` (solved shares with Wilson 95% intervals),
    ``attribution.png`` and ``summary.md`` into ``out_dir`` (and
    ``heatmaps_physics.png``, primitives completed in physics, for a table with the physics
    columns; ``heatmaps_grip.png``, the finger torque each climb needs, for a table with the
    grip protocol's columns).

    Args:
        results: A results file (``.parquet`` / ``.csv``, see
            :func:`~ladderjax.report.results_file.read_results`), several (one table, see
            :func:`~ladderjax.report.results_file.merge_results`: e.g. the seeds of two
            sweeps), or a table.
        out_dir: Target folder; created.
        difference: Add the heatmaps' row of differences from ``baseline``; default: when
            ``baseline`` is in the table beside another variant.
        baseline: The variant the differences are taken from, and the others' solved
            shares compared with in the summary.
        annotate: Write each heatmap cell's value in it.

    Returns:
        The written paths: heatmaps, (physics heatmaps,) (grip heatmap,) intervals,
        attribution, summary.

    Raises:
        ConfigError: Bad file or table, or ``difference`` without ``baseline`` in the table.
    """
    if isinstance(results, pd.DataFrame):
        df, source = validate_results(results), ""
    elif isinstance(results, str | Path):
        df, source = read_results(results), str(results)
    else:  # the plan paths of a merged table are relative to the first file's folder
        df, source = merge_results(results), " + ".join(f"{p}" for p in results)
        source = source if len(results) > 1 else str(results[0])
    if difference is None:
        variants = variant_order(df)
        difference = baseline in variants and len(variants) > 1
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    heatmaps = plot_heatmaps(
        df, out / HEATMAPS_PNG, annotate=annotate, difference=difference, baseline=baseline
    )
    written = [heatmaps]
    if has_physics(df):
        written.append(
            plot_heatmaps(
                df,
                out / PHYSICS_HEATMAPS_PNG,
                annotate=annotate,
                difference=difference,
                baseline=baseline,
                value="physics_completed",
            )
        )
    if has_grip(df):
        written.append(plot_grip_heatmap(df, out / GRIP_HEATMAP_PNG, annotate=annotate))
    written.append(plot_intervals(df, out / INTERVALS_PNG))
    written.append(plot_attribution(df, out / ATTRIBUTION_PNG))
    summary = out / SUMMARY_MD
    markdown = summary_markdown(df, images=True, source=source, baseline=baseline)
    # Design maps (shares per pair of design axes, least change per ladder) when variants differ.
    markdown += design_section(df, out)
    if not isinstance(results, pd.DataFrame):  # files: the first one's folder finds the plans
        first = results if isinstance(results, str | Path) else results[0]
        markdown += runs_markdown(df, Path(first).parent, out)
    summary.write_text(markdown)
    logger.info("wrote %s", summary)
    return [*written, summary]
