"""Failure attribution: which constraint (and which primitive) stops each variant.

Counts the runs that did not plan the full mount + first climbing cycle (``n_planned < 7``),
grouped by the planner's ``blocking_constraint``, ``blocking_primitive``, ``blocking_stage`` or
``blocking_detail``. A failed run with no blocking entry (e.g. the time limit hit before any
rejection was recorded) counts under :data:`UNATTRIBUTED`.
"""

from __future__ import annotations

import logging
from collections import Counter
from pathlib import Path
from typing import TYPE_CHECKING, Literal

import numpy as np
import pandas as pd

from ladderjax.errors import ConfigError, field_error
from ladderjax.report._figure import new_figure, save_figure
from ladderjax.report.results_file import validate_results
from ladderjax.report.table import (
    BLOCKING_CONSTRAINTS,
    BLOCKING_STAGES,
    N_FULL_CYCLE,
    PRIMITIVE_NAMES,
    column,
    variant_order,
)

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

logger = logging.getLogger(__name__)

AttributionBy = Literal["constraint", "primitive", "stage", "detail"]
UNATTRIBUTED = "(unattributed)"
_COLUMN: dict[str, str] = {
    "constraint": "blocking_constraint",
    "primitive": "blocking_primitive",
    "stage": "blocking_stage",
    "detail": "blocking_detail",
}
# Categories in a fixed order (so colours and rows are stable between reports).
_CANONICAL: dict[str, tuple[str, ...]] = {
    "constraint": BLOCKING_CONSTRAINTS,
    "primitive": PRIMITIVE_NAMES,
    "stage": BLOCKING_STAGES,
    "detail": (),
}


def _attribution(df: pd.DataFrame, by: AttributionBy) -> pd.DataFrame:
    """:func:`attribution_table` of a validated table."""
    column_name = _COLUMN[by]
    failed = column(df, "n_planned").to_numpy() < N_FULL_CYCLE
    variant = column(df, "variant").to_numpy()
    labels = [c if c else UNATTRIBUTED for c in column(df, column_name).to_numpy()[failed]]
    counts = Counter(zip(variant[failed].tolist(), labels, strict=True))
    by_count = [c for c, _ in Counter(labels).most_common()]
    categories = [c for c in _CANONICAL[by] if c in by_count]
    categories += [c for c in by_count if c not in categories and c != UNATTRIBUTED]
    if UNATTRIBUTED in by_count:
        categories.append(UNATTRIBUTED)
    rows = [
        (v, c, counts[(v, c)], int(np.sum(failed & (variant == v))), int(np.sum(variant == v)))
        for v in variant_order(df)
        for c in categories
    ]
    out = pd.DataFrame(rows, columns=["variant", column_name, "n_blocked", "n_failed", "n_runs"])
    return out.astype(
        {
            "variant": "str",
            column_name: "str",
            "n_blocked": "int64",
            "n_failed": "int64",
            "n_runs": "int64",
        }
    )


def attribution_table(df: pd.DataFrame, by: AttributionBy = "constraint") -> pd.DataFrame:
    """Runs not fully solved, per variant and blocking category (tidy, zeros included).

    Args:
        df: Results table (validated here).
        by: Group by ``blocking_constraint`` (``constraint``), ``blocking_primitive``
            (``primitive``), ``blocking_stage`` (``stage``) or ``blocking_detail``
            (``detail``).

    Returns:
        One row per (variant, category) with columns ``variant``, the blocking column (e.g.
        ``blocking_constraint``), ``n_blocked`` (runs with ``n_planned < 7`` blocked by it),
        ``n_failed`` (all such runs of the variant) and ``n_runs`` (all runs of the variant).
        Variants in table order; categories in canonical order (the planner's order of
        constraints, the primitives' order), then others by count, then
        :data:`UNATTRIBUTED`. Empty (no rows) when every run was fully solved.

    Raises:
        ConfigError: Bad table or unknown ``by``.
    """
    if by not in _COLUMN:
        raise field_error(ConfigError, "by", by, f"one of {list(_COLUMN)}")
    return _attribution(validate_results(df), by)


def _stacked_bars(ax: Axes, table: pd.DataFrame, by: str, variants: list[str]) -> None:
    from matplotlib import colormaps

    column = _COLUMN[by]
    wide = table.pivot(index="variant", columns=column, values="n_blocked")
    categories = list(dict.fromkeys(table[column]))
    wide = wide.reindex(index=variants, columns=categories).fillna(0)
    cmap = colormaps["tab10"]
    x = np.arange(len(variants))
    bottom = np.zeros(len(variants))
    # Canonical categories keep their colour from report to report; others follow them.
    canonical = _CANONICAL[by]
    others = [c for c in categories if c not in canonical]
    for category in categories:
        heights = wide[category].to_numpy(dtype=float)
        k = (
            canonical.index(category)
            if category in canonical
            else len(canonical) + others.index(category)
        )
        color = "0.6" if category == UNATTRIBUTED else cmap(k % cmap.N)
        ax.bar(x, heights, bottom=bottom, label=category, color=color, width=0.7)
        bottom += heights
    ax.set_xticks(x, variants, rotation=30, ha="right", fontsize=8)
    ax.set_ylabel("runs not fully solved")
    ax.set_title(f"blocked by {by}", fontsize=10)
    if categories:
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.0, 1.0), frameon=False)


def attribution_figure(df: pd.DataFrame) -> Figure:
    """Stacked bars per variant: failed runs by blocking constraint and by blocking primitive.

    Args:
        df: Results table (validated here).

    Returns:
        The figure (Agg canvas).

    Raises:
        ConfigError: Bad table.
    """
    df = validate_results(df)
    variants = variant_order(df)
    fig = new_figure(max(7.0, 1.4 * len(variants) + 5.0), 3.8)
    axes = fig.subplots(1, 2)
    for ax, by in zip(axes, ("constraint", "primitive"), strict=True):
        _stacked_bars(ax, _attribution(df, by), by, variants)
    n_runs = len(df)
    n_failed = int(np.sum(column(df, "n_planned").to_numpy() < N_FULL_CYCLE))
    fig.suptitle(f"Failure attribution: {n_failed} of {n_runs} runs not fully solved", fontsize=10)
    return fig


def plot_attribution(df: pd.DataFrame, path_png: str | Path, dpi: int = 120) -> Path:
    """Draw :func:`attribution_figure` and write it as PNG.

    Args:
        df: Results table (validated here).
        path_png: Target file; its folder is created.
        dpi: Resolution of the PNG.

    Returns:
        ``path_png`` as a Path.

    Raises:
        ConfigError: Bad table.
    """
    path = save_figure(attribution_figure(df), path_png, dpi)
    logger.info("wrote %s", path)
    return path
