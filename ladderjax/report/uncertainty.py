"""Success with uncertainty in the report: solved shares with Wilson 95% intervals per variant
(a markdown section, with which variants the seeds can tell apart) and their figure.

Top row: per variant, the share of its runs (ladders x seeds) fully solved and mounted, each
with its Wilson interval (:mod:`.intervals`). Bottom row: one heatmap per variant of the share
of a ladder's seeds that fully solved it (cell text ``k/n`` on small grids). The primitives
heatmaps (:mod:`.heatmaps`) show the *mean primitives planned* over seeds, which is not this
share (a ladder half its seeds solve and one all seeds reach 6 of 7 on can have the same
mean), hence the separate panels.
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from itertools import combinations
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from ladderjax.report._figure import new_figure, save_figure
from ladderjax.report.heatmaps import cell_edges, checked_variants
from ladderjax.report.intervals import (
    OUTCOMES,
    intervals_overlap,
    ladder_success,
    variant_success,
)
from ladderjax.report.results_file import validate_results
from ladderjax.report.table import variant_order

if TYPE_CHECKING:
    from matplotlib.figure import Figure

logger = logging.getLogger(__name__)

INTERVALS_PNG = "intervals.png"
_OUTCOME_LABELS = {"fully_solved": "fully solved", "mounted": "mounted"}
WITHIN = "within the intervals: not distinguishable with these seeds"
APART = "the intervals do not overlap: distinguishable with these seeds"


def compared_pairs(variants: Sequence[str], baseline: str = "stock") -> list[tuple[str, str]]:
    """The pairs of variants the report compares: each other variant against ``baseline``
    when it is among ``variants`` (as the difference heatmaps do), else every pair."""
    names = list(variants)
    if baseline in names:
        return [(v, baseline) for v in names if v != baseline]
    return list(combinations(names, 2))


def _compared(rows: pd.DataFrame, a: str, b: str, outcome: str) -> str:
    """``fully solved 5/36 vs 2/36: <WITHIN or APART>`` for one outcome of variants ``a`` and
    ``b`` of :func:`variant_success` indexed by variant."""

    def value(variant: str, col: str) -> float:
        return float(rows.at[variant, col])

    overlap = intervals_overlap(
        value(a, f"{outcome}_low"),
        value(a, f"{outcome}_high"),
        value(b, f"{outcome}_low"),
        value(b, f"{outcome}_high"),
    )
    k_a, n_a, k_b, n_b = (int(value(v, c)) for v in (a, b) for c in (f"n_{outcome}", "n_runs"))
    return f"{_OUTCOME_LABELS[outcome]} {k_a}/{n_a} vs {k_b}/{n_b}: {WITHIN if overlap else APART}"


def _share(k: int, n: int, low: float, high: float) -> str:
    return f"{k}/{n} ({100.0 * k / n:.1f}%) [{100.0 * low:.1f}%, {100.0 * high:.1f}%]"


def intervals_markdown(
    df: pd.DataFrame, baseline: str = "stock", images: bool = True, confidence: float = 0.95
) -> list[str]:
    """The section "Success with 95% intervals" (lines, ending with a blank one).

    Per variant: fully solved and mounted runs ``k/n``, share, and Wilson interval; then one
    line per compared pair (:func:`compared_pairs`) saying, for the fully solved and for the
    mounted share, whether their intervals overlap (:data:`WITHIN`) or not (:data:`APART`).

    Args:
        df: Results table (validated here).
        baseline: The variant the others are compared with, when in the table.
        images: Link :data:`INTERVALS_PNG`.
        confidence: Coverage of the intervals, in (0, 1).

    Raises:
        ConfigError: Bad table or confidence.
    """
    df = validate_results(df)
    table = variant_success(df, confidence)
    pct = f"{100 * confidence:g}%"
    lines = [f"## Success with {pct} intervals", ""]
    lines.append(f"| variant | runs | fully solved [{pct} interval] | mounted [{pct} interval] |")
    lines.append("|---|---|---|---|")
    for r in table.itertuples(index=False):
        full = _share(r.n_fully_solved, r.n_runs, r.fully_solved_low, r.fully_solved_high)
        mounted = _share(r.n_mounted, r.n_runs, r.mounted_low, r.mounted_high)
        lines.append(f"| {r.variant} | {r.n_runs} | {full} | {mounted} |")
    lines += [
        "",
        f"Wilson score intervals ({pct}) of the share of a variant's runs (ladders x seeds), "
        "each run one trial. The ladders are a fixed grid, not a sample: an interval says how "
        "well these seeds pin the share down on this grid.",
        "",
    ]
    rows = table.set_index("variant")
    pairs = compared_pairs(variant_order(df), baseline)
    if not pairs:
        lines.append("One variant: nothing to compare.")
    for a, b in pairs:
        verdicts = "; ".join(_compared(rows, a, b, outcome) for outcome in OUTCOMES)
        lines.append(f"- {a} vs {b}: {verdicts}.")
    if pairs:
        lines += [
            "",
            "Overlapping intervals are a conservative test: intervals that do not overlap mean "
            "a difference; overlapping ones do not prove there is none.",
        ]
    if images:
        lines += ["", f"![solved shares with intervals]({INTERVALS_PNG})"]
    return [*lines, ""]


def _share_grid(
    ladders: pd.DataFrame, variant: str, incline_deg: np.ndarray, spacing_m: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(share, k, n) of fully solved seeds per (incline, spacing) cell; NaN share where none."""
    rows = ladders.loc[ladders["variant"].to_numpy() == variant]
    i = np.searchsorted(incline_deg, rows["incline_deg"].to_numpy())
    j = np.searchsorted(spacing_m, rows["rung_spacing_m"].to_numpy())
    k = np.zeros((len(incline_deg), len(spacing_m)), dtype=np.int64)
    n = np.zeros_like(k)
    k[i, j] = rows["n_fully_solved"].to_numpy()
    n[i, j] = rows["n_runs"].to_numpy()
    with np.errstate(invalid="ignore", divide="ignore"):
        share = np.where(n > 0, k / np.maximum(n, 1), np.nan)
    return share, k, n


def intervals_figure(
    df: pd.DataFrame,
    variants: Sequence[str] | None = None,
    *,
    confidence: float = 0.95,
    panel_size_in: tuple[float, float] = (3.2, 2.9),
) -> Figure:
    """Solved shares with Wilson intervals per variant, and per-ladder solved share heatmaps.

    Args:
        df: Results table (validated here).
        variants: Variants to draw, in order; default every variant, in table order.
        confidence: Coverage of the intervals, in (0, 1).
        panel_size_in: Size of one heatmap panel, inches (width, height).

    Returns:
        The figure (Agg canvas).

    Raises:
        ConfigError: Bad table, unknown variant or bad confidence.
    """
    from matplotlib import colormaps
    from matplotlib.colors import Normalize

    df = validate_results(df)
    names = checked_variants(df, variants)
    per_variant = variant_success(df, confidence).set_index("variant").loc[names]
    ladders = ladder_success(df, confidence)
    incline_deg = np.unique(ladders["incline_deg"].to_numpy())
    spacing_m = np.unique(ladders["rung_spacing_m"].to_numpy())

    n_cols = len(names)
    fig = new_figure(max(panel_size_in[0] * n_cols + 1.2, 5.0), 2 * panel_size_in[1] + 0.8)
    grid_spec = fig.add_gridspec(2, n_cols)
    bars = fig.add_subplot(grid_spec[0, :])
    x = np.arange(n_cols, dtype=np.float64)
    width = 0.36
    for offset, outcome in zip((-width / 2, width / 2), OUTCOMES, strict=True):
        share = per_variant[f"{outcome}_share"].to_numpy()
        low = per_variant[f"{outcome}_low"].to_numpy()
        high = per_variant[f"{outcome}_high"].to_numpy()
        bars.bar(x + offset, share, width, label=_OUTCOME_LABELS[outcome], alpha=0.75)
        bars.errorbar(
            x + offset,
            share,
            yerr=np.vstack([share - low, high - share]),
            fmt="none",
            ecolor="black",
            capsize=4,
        )
    labels = [
        f"{v}\n{int(r.n_fully_solved)}/{int(r.n_runs)} fully solved"
        for v, r in zip(names, per_variant.itertuples(index=False), strict=True)
    ]
    bars.set_xticks(x, labels, fontsize=8)
    bars.set_ylim(0.0, 1.05)
    bars.set_ylabel("share of runs")
    bars.legend(fontsize=8, loc="upper right")
    bars.set_title(
        f"Share of runs (ladders x seeds) with Wilson {100 * confidence:g}% intervals", fontsize=9
    )

    cmap = colormaps["viridis"].with_extremes(bad="0.85")
    share_norm = Normalize(0.0, 1.0)
    x_edges = cell_edges(spacing_m * 100.0, 0.5)
    y_edges = cell_edges(incline_deg, 0.5)
    mesh = None
    for c, variant in enumerate(names):
        ax = fig.add_subplot(grid_spec[1, c])
        share, k, n = _share_grid(ladders, variant, incline_deg, spacing_m)
        mesh = ax.pcolormesh(
            x_edges, y_edges, np.ma.masked_invalid(share), cmap=cmap, norm=share_norm
        )
        if share.size <= 60:
            for i, incline in enumerate(incline_deg):
                for j, spacing in enumerate(spacing_m):
                    if n[i, j] == 0:
                        continue
                    ax.text(
                        spacing * 100.0,
                        incline,
                        f"{k[i, j]}/{n[i, j]}",
                        ha="center",
                        va="center",
                        fontsize=7,
                        color="white" if share[i, j] < 0.6 else "black",
                    )
        ax.set_xlabel("rung spacing (cm)")
        if c == 0:
            ax.set_ylabel("incline (deg)")
        ax.set_title(f"{variant}: share of seeds fully solving", fontsize=9)
    assert mesh is not None
    cbar = fig.colorbar(mesh, ax=fig.axes[1:], shrink=0.9)
    cbar.set_label("share of seeds fully solved")
    return fig


def plot_intervals(
    df: pd.DataFrame,
    path_png: str | Path,
    variants: Sequence[str] | None = None,
    *,
    confidence: float = 0.95,
    dpi: int = 120,
) -> Path:
    """Draw :func:`intervals_figure` and write it as PNG.

    Args:
        df: Results table (validated here).
        path_png: Target file; its folder is created.
        variants: Variants to draw, in order; default every variant.
        confidence: Coverage of the intervals, in (0, 1).
        dpi: Resolution of the PNG.

    Returns:
        ``path_png`` as a Path.

    Raises:
        ConfigError: See :func:`intervals_figure`.
    """
    fig = intervals_figure(df, variants, confidence=confidence)
    path = save_figure(fig, path_png, dpi)
    logger.info("wrote %s", path)
    return path
