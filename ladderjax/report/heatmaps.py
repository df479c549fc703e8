"""Heatmaps of primitives planned per ladder, like the paper's batch-planning figures.

x = rung spacing (cm), y = incline (deg), cell = primitives planned in sequence, of the 7 of the
mount and the first climbing cycle: values above 7 (extra rungs) are clipped at 7 and the figure
says how many were; with several seeds a cell is their mean. One panel per variant, side by side,
on one shared colour scale; optionally a second row of differences from a baseline variant.

The same figure draws the primitives completed in physics (``value="physics_completed"``, a
table of ``sweep --validate``) instead of those planned.
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, NamedTuple

import numpy as np
import pandas as pd

from ladderjax.errors import ConfigError, field_error
from ladderjax.report._figure import new_figure, save_figure
from ladderjax.report.results_file import validate_results
from ladderjax.report.table import N_FULL_CYCLE, has_physics, rows_of, variant_order

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.colors import Colormap, Normalize
    from matplotlib.figure import Figure

logger = logging.getLogger(__name__)

# Ladder coordinates are floats from a grid generator; rounding makes equal ladders equal keys.
_KEY_DECIMALS = 6


class HeatmapValue(NamedTuple):
    """The words of a heatmap of one count: the colour bar's label, the figure's title, what a
    panel's title calls the ladders whose cell is 7 (one seed; several seeds), and the runs
    whose count is clipped at 7."""

    label: str
    title: str
    reached: str
    reached_by_all: str
    clipped: str


# Columns a heatmap can draw (primitive counts on the paper's 0-7 scale).
HEATMAP_VALUES: dict[str, HeatmapValue] = {
    "n_planned": HeatmapValue(
        "primitives planned (of 7)",
        "Primitives planned per ladder (mount + first climbing cycle)",
        "fully solved",
        "solved by all",
        "planned extra rungs",
    ),
    "physics_completed": HeatmapValue(
        "primitives completed in physics (of 7)",
        "Primitives completed in physics per ladder (mount + first climbing cycle)",
        "completed in physics",
        "completed in physics by all",
        "completed extra rungs in physics",
    ),
}


class HeatmapGrid(NamedTuple):
    """One variant's heatmap data.

    Attributes:
        variant: Variant name.
        incline_deg: (n_incline,) row coordinates, ascending.
        rung_spacing_cm: (n_spacing,) column coordinates, ascending.
        n_planned: (n_incline, n_spacing) mean over seeds of ``min(n_planned, 7)`` (of
            ``min(physics_completed, 7)`` when ``value`` is that); NaN where the variant has
            no run of that ladder.
        n_seeds: Most runs (seeds) of any one cell.
        n_clipped: Runs whose count exceeded 7 (clipped).
        value: The column counted: ``n_planned`` or ``physics_completed``.
    """

    variant: str
    incline_deg: np.ndarray
    rung_spacing_cm: np.ndarray
    n_planned: np.ndarray
    n_seeds: int
    n_clipped: int
    value: str = "n_planned"


def ladder_axes(df: pd.DataFrame) -> tuple[np.ndarray, np.ndarray]:
    """The table's distinct inclines (deg) and rung spacings (m), ascending, keys rounded."""
    incline_deg = np.unique(np.round(df["incline_deg"].to_numpy(), _KEY_DECIMALS))
    spacing_m = np.unique(np.round(df["rung_spacing_m"].to_numpy(), _KEY_DECIMALS))
    return incline_deg, spacing_m


def checked_variants(df: pd.DataFrame, variants: Sequence[str] | None) -> list[str]:
    """``variants`` (the table's, in order, for ``None``), each checked to be in the table."""
    known = variant_order(df)
    if variants is None:
        return known
    if isinstance(variants, str):
        variants = [variants]
    for name in variants:
        if name not in known:
            raise field_error(ConfigError, "variants", name, f"one of {known}")
    if not variants:
        raise field_error(ConfigError, "variants", [], f"at least one of {known}")
    return list(variants)


def _check_value(df: pd.DataFrame, value: str) -> None:
    if value not in HEATMAP_VALUES:
        raise field_error(ConfigError, "value", value, f"one of {list(HEATMAP_VALUES)}")
    if value == "physics_completed" and not has_physics(df):
        raise field_error(
            ConfigError, "value", value, "n_planned: the table has no physics columns (--validate)"
        )


def heatmap_grid(df: pd.DataFrame, variant: str, value: str = "n_planned") -> HeatmapGrid:
    """Heatmap data of one variant, on the ladder axes of the whole table.

    Args:
        df: Results table (validated here).
        variant: Variant name.
        value: The count drawn: ``n_planned`` or ``physics_completed`` (physics columns).

    Returns:
        The grid; every variant of one table gets the same axes.

    Raises:
        ConfigError: The table does not fit the schema, ``variant`` is not in it, or it has
            no column ``value``.
    """
    df = validate_results(df)
    checked_variants(df, [variant])
    _check_value(df, value)
    return _grid(df, variant, value)


def _grid(df: pd.DataFrame, variant: str, value: str = "n_planned") -> HeatmapGrid:
    """:func:`heatmap_grid` of a validated table."""
    incline_deg, spacing_m = ladder_axes(df)
    rows = rows_of(df, variant)
    i = np.searchsorted(incline_deg, np.round(rows["incline_deg"].to_numpy(), _KEY_DECIMALS))
    j = np.searchsorted(spacing_m, np.round(rows["rung_spacing_m"].to_numpy(), _KEY_DECIMALS))
    n_planned = rows[value].to_numpy()
    total = np.zeros((len(incline_deg), len(spacing_m)))
    count = np.zeros_like(total)
    np.add.at(total, (i, j), np.minimum(n_planned, N_FULL_CYCLE))
    np.add.at(count, (i, j), 1.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.where(count > 0, total / count, np.nan)
    return HeatmapGrid(
        variant=variant,
        incline_deg=incline_deg,
        rung_spacing_cm=spacing_m * 100.0,
        n_planned=mean,
        n_seeds=int(count.max()),
        n_clipped=int((n_planned > N_FULL_CYCLE).sum()),
        value=value,
    )


def cell_edges(centers: np.ndarray, half_width_if_single: float) -> np.ndarray:
    """Cell edges around ascending cell centres (midpoints; half a step beyond the ends)."""
    if len(centers) == 1:
        return np.array([centers[0] - half_width_if_single, centers[0] + half_width_if_single])
    mid = (centers[1:] + centers[:-1]) / 2.0
    return np.concatenate(
        [[centers[0] - (mid[0] - centers[0])], mid, [centers[-1] + (centers[-1] - mid[-1])]]
    )


def _draw(
    ax: Axes,
    grid: HeatmapGrid,
    values: np.ndarray,
    cmap: Colormap,
    norm: Normalize,
    annotate: bool,
):
    x_edges = cell_edges(grid.rung_spacing_cm, 0.5)
    y_edges = cell_edges(grid.incline_deg, 0.5)
    mesh = ax.pcolormesh(
        x_edges, y_edges, np.ma.masked_invalid(values), cmap=cmap, norm=norm, shading="flat"
    )
    ax.set_xlim(x_edges[0], x_edges[-1])
    ax.set_ylim(y_edges[0], y_edges[-1])
    ax.set_xlabel("rung spacing (cm)")
    if annotate:
        n_cells = values.size
        fontsize = 8 if n_cells <= 60 else 5
        for i, incline in enumerate(grid.incline_deg):
            for j, spacing in enumerate(grid.rung_spacing_cm):
                v = values[i, j]
                if not np.isfinite(v):
                    continue
                shade = float(norm(v))
                ax.text(
                    spacing,
                    incline,
                    f"{v:.0f}" if v == round(v) else f"{v:.1f}",
                    ha="center",
                    va="center",
                    fontsize=fontsize,
                    color="white" if shade < 0.6 else "black",
                )
    return mesh


def heatmap_figure(
    df: pd.DataFrame,
    variants: Sequence[str] | None = None,
    *,
    annotate: bool = False,
    difference: bool = False,
    baseline: str = "stock",
    panel_size_in: tuple[float, float] = (3.2, 2.9),
    value: str = "n_planned",
) -> Figure:
    """The heatmaps as a matplotlib Figure (Agg canvas; display it in a notebook).

    Args:
        df: Results table (validated here).
        variants: Variants to draw, in order; default every variant, in table order.
        annotate: Write each cell's value in it.
        difference: Add a row of panels ``variant - baseline`` (cells of primitives planned).
        baseline: The variant the differences are taken from.
        panel_size_in: Size of one panel, inches (width, height).
        value: The count drawn: ``n_planned`` or ``physics_completed`` (primitives completed
            in physics; a table with the physics columns).

    Returns:
        The figure.

    Raises:
        ConfigError: Bad table, unknown variant, ``difference`` without ``baseline`` in it,
            or no column ``value``.
    """
    from matplotlib import colormaps
    from matplotlib.colors import BoundaryNorm, Normalize

    df = validate_results(df)
    names = checked_variants(df, variants)
    _check_value(df, value)
    what = HEATMAP_VALUES[value]
    if difference and baseline not in variant_order(df):
        raise field_error(ConfigError, "baseline", baseline, f"one of {variant_order(df)}")
    grids = [_grid(df, name, value) for name in names]
    n_seeds = max(g.n_seeds for g in grids)
    n_clipped = sum(g.n_clipped for g in grids)

    cmap = colormaps["viridis"].with_extremes(bad="0.85")
    whole = all(np.allclose(g.n_planned[np.isfinite(g.n_planned)] % 1.0, 0.0) for g in grids)
    if whole:
        # One colour per primitive count, like the paper's figures.
        norm: Normalize = BoundaryNorm(np.arange(-0.5, N_FULL_CYCLE + 1.0), cmap.N)
    else:
        norm = Normalize(0.0, float(N_FULL_CYCLE))

    n_rows = 2 if difference else 1
    width_in = panel_size_in[0] * len(names) + 1.2
    fig = new_figure(width_in, panel_size_in[1] * n_rows + 0.6)
    axes = np.atleast_2d(fig.subplots(n_rows, len(names), squeeze=False))

    mesh = None
    for k, grid in enumerate(grids):
        ax = axes[0, k]
        mesh = _draw(ax, grid, grid.n_planned, cmap, norm, annotate)
        solved = int(np.sum(grid.n_planned == N_FULL_CYCLE))
        ladders = int(np.sum(np.isfinite(grid.n_planned)))
        # With several seeds a cell is 7 only when every seed solved it.
        if grid.n_seeds > 1:
            solved_by = f"{what.reached_by_all} {grid.n_seeds} seeds"
        else:
            solved_by = what.reached
        ax.set_title(f"{grid.variant}\n{solved}/{ladders} ladders {solved_by}", fontsize=9)
    axes[0, 0].set_ylabel("incline (deg)")
    assert mesh is not None
    cbar = fig.colorbar(mesh, ax=list(axes[0, :]), shrink=0.9, ticks=range(N_FULL_CYCLE + 1))
    cbar.set_label(what.label)

    if difference:
        base = _grid(df, baseline, value)
        diffs = [g.n_planned - base.n_planned for g in grids]
        finite = [np.abs(d[np.isfinite(d)]) for d in diffs]
        limit = max([1.0, *(float(a.max()) for a in finite if a.size)])
        diff_cmap = colormaps["RdBu"].with_extremes(bad="0.85")
        diff_norm = Normalize(-limit, limit)
        diff_mesh = None
        for k, (grid, diff) in enumerate(zip(grids, diffs, strict=True)):
            ax = axes[1, k]
            if grid.variant == baseline:
                ax.set_axis_off()
                ax.text(
                    0.5,
                    0.5,
                    f"{baseline}\n(baseline)",
                    ha="center",
                    va="center",
                    transform=ax.transAxes,
                )
                continue
            if diff_mesh is None:  # the row's first difference panel
                ax.set_ylabel("incline (deg)")
            diff_mesh = _draw(ax, grid, diff, diff_cmap, diff_norm, annotate)
            ax.set_title(f"{grid.variant} - {baseline}", fontsize=9)
        if diff_mesh is not None:
            dbar = fig.colorbar(diff_mesh, ax=list(axes[1, :]), shrink=0.9)
            dbar.set_label(f"difference from {baseline}")

    title = what.title
    if n_seeds > 1:
        title += f", mean over {n_seeds} seeds"
    if n_clipped:
        title += f"\nclipped at 7 in {n_clipped} runs that {what.clipped}"
        logger.info("heatmaps: %s clipped at 7 in %d runs", value, n_clipped)
    fig.suptitle(title, fontsize=10)
    return fig


def plot_heatmaps(
    df: pd.DataFrame,
    path_png: str | Path,
    variants: Sequence[str] | None = None,
    *,
    annotate: bool = False,
    difference: bool = False,
    baseline: str = "stock",
    dpi: int = 120,
    value: str = "n_planned",
) -> Path:
    """Draw :func:`heatmap_figure` and write it as PNG.

    Args:
        df: Results table (validated here).
        path_png: Target file; its folder is created.
        variants: Variants to draw, in order; default every variant.
        annotate: Write each cell's value in it.
        difference: Add a row of differences from ``baseline``.
        baseline: The variant the differences are taken from.
        dpi: Resolution of the PNG.
        value: The count drawn: ``n_planned`` or ``physics_completed``.

    Returns:
        ``path_png`` as a Path.

    Raises:
        ConfigError: See :func:`heatmap_figure`.
    """
    fig = heatmap_figure(
        df, variants, annotate=annotate, difference=difference, baseline=baseline, value=value
    )
    path = save_figure(fig, path_png, dpi)
    logger.info("wrote %s", path)
    return path
