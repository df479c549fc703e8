"""Design maps of a sweep over hardware design axes (issue 22, item 3).

The axes are read from the results table alone (no config; old results work too): a design
axis is a variant parameter (:data:`~ladderjax.report.table.VARIANT_COLUMNS`) that takes more
than one value across the table's variants (:func:`design_axes`). A parameter whose values map
one-to-one onto an earlier axis's across the variants (the thumb following a finger-torque axis,
or two parameters changed together by hand) is not an axis of its own: it *follows* that axis.

Two maps are drawn:

* **Per pair of axes** (a sweep over two or more): the share of runs fully solved, and mounted,
  for each combination of the two axes' values (:func:`pair_grid`). A cell pools every run of
  the variants with those two values: the ladders x the seeds x the values of the other axes.
  One PNG per pair (:func:`pair_png_name`), cell text ``k/n``.
* **Per ladder, the smallest change on each axis that solves it** (:func:`least_change`). The
  *reference* variant is the one closest to stock (:func:`reference_variant`); along one axis the
  other axes are held at the reference's values, and the ladder's least change is the smallest
  ``|value - stock value|`` among the axis values that solve it (ties go to the larger value).
  A ladder is solved at a value when any of its seeds fully solved it (``solved_in="any"``, the
  default: a plan found proves that hardware can climb it in planning; the seeds differ only in
  the planner's randomness) or more than half of them did (``"majority"``). Drawn as one
  incline x spacing panel per axis (:data:`LEAST_CHANGE_PNG`), hatched where no value on the
  axis solves the ladder, grey where the axis's variants did not run it; and as a markdown table.

:func:`design_section` writes the figures and returns the report's markdown section ('' for a
table without a design axis).
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from itertools import combinations
from pathlib import Path
from typing import TYPE_CHECKING, Literal, NamedTuple

import numpy as np
import pandas as pd

from ladderjax.config.design_axes import NAME_PARTS
from ladderjax.errors import ConfigError, field_error
from ladderjax.report._figure import new_figure, save_figure
from ladderjax.report.heatmaps import cell_edges, ladder_axes
from ladderjax.report.markdown import markdown_table
from ladderjax.report.results_file import validate_results
from ladderjax.report.table import VARIANT_COLUMNS, column, variant_order
from ladderjax.variants.hardware import HardwareVariant, parameter_values

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

logger = logging.getLogger(__name__)

LEAST_CHANGE_PNG = "design_least_change.png"
SolvedIn = Literal["any", "majority"]
SOLVED_IN: tuple[SolvedIn, ...] = ("any", "majority")
PairOutcome = Literal["fully_solved", "mounted"]
_OUTCOME_WORDS: dict[str, str] = {"fully_solved": "fully solved", "mounted": "mounted"}

# Design values are rounded to 1e-9 in their unit (as the config's axes are); ladder
# coordinates as ladder_axes rounds them.
_VALUE_DECIMALS = 9
_LADDER_DECIMALS = 6

# How a parameter is written in the figures and tables: label, factor to the shown unit, unit.
_DISPLAY: dict[str, tuple[str, float, str]] = {
    "leg_pitch_extra_deg": ("leg pitch range widened", 1.0, "deg"),
    "shin_thickness_delta_m": ("shin front moved", 100.0, "cm"),
    "finger_torque_nm": ("finger torque", 1.0, "N m"),
    "thumb_torque_nm": ("thumb torque", 1.0, "N m"),
    "friction": ("friction", 1.0, ""),
    "joint_torque_scale": ("joint torque scale", 1.0, "x"),
    "torso_payload_kg": ("torso payload", 1.0, "kg"),
}


class TableAxis(NamedTuple):
    """One design axis found in a results table.

    Attributes:
        field: The variant parameter (a column of the table).
        values: Its distinct values across the variants, ascending (rounded to 1e-9).
        stock: Its stock value (:class:`~ladderjax.variants.hardware.HardwareVariant`'s
            default; the thumb's resolved).
        followers: Parameters whose values map one-to-one onto this axis's across the
            variants (drawn as this axis).
    """

    field: str
    values: np.ndarray
    stock: float
    followers: tuple[str, ...] = ()


class PairGrid(NamedTuple):
    """The share of runs reaching an outcome per combination of two axes' values.

    Attributes:
        field_a: First axis (rows of the arrays); ``field_b`` the second (columns).
        values_a: The first axis's values, ascending; ``values_b`` the second's.
        k: (len(values_a), len(values_b)) runs reaching ``outcome``.
        n: Runs of the cell (ladders x seeds x the other axes' values); 0 where no variant has
            that combination.
        share: ``k / n``; NaN where ``n`` is 0.
        outcome: ``fully_solved`` or ``mounted``.
    """

    field_a: str
    field_b: str
    values_a: np.ndarray
    values_b: np.ndarray
    k: np.ndarray
    n: np.ndarray
    share: np.ndarray
    outcome: str


class LeastChange(NamedTuple):
    """Per ladder, the smallest change on one axis that fully solves it.

    Attributes:
        field: The axis.
        stock: The axis's stock value; changes are ``value - stock``.
        values: The axis values of the line (the variants matching the reference on every
            other axis), ascending.
        held: The other axes' values the line is held at (field -> value).
        incline_deg: (n_incline,) row coordinates, ascending; ``rung_spacing_m`` the columns.
        value: (n_incline, n_spacing) the solving value with the least ``|value - stock|``
            (ties: the larger value); NaN where none solves it or it was not run.
        change: ``value - stock``.
        ran: Whether any variant of the line ran the ladder.
        solved_in: ``any`` or ``majority`` (of the ladder's seeds at that value).
    """

    field: str
    stock: float
    values: np.ndarray
    held: dict[str, float]
    incline_deg: np.ndarray
    rung_spacing_m: np.ndarray
    value: np.ndarray
    change: np.ndarray
    ran: np.ndarray
    solved_in: str

    @property
    def unsolved(self) -> np.ndarray:
        """Ladders the line ran and no value on the axis solves."""
        return self.ran & ~np.isfinite(self.value)


def _round(values: np.ndarray) -> np.ndarray:
    return np.round(np.asarray(values, dtype=np.float64), _VALUE_DECIMALS)


def _stock_values() -> dict[str, float]:
    return parameter_values(HardwareVariant())


def _variant_params(df: pd.DataFrame) -> pd.DataFrame:
    """One row per variant (table order): its name and its rounded parameters."""
    first = df.drop_duplicates("variant")
    params = {"variant": column(first, "variant").to_numpy()}
    for name in VARIANT_COLUMNS:
        params[name] = _round(column(first, name).to_numpy())
    return pd.DataFrame(params)


def _one_to_one(a: np.ndarray, b: np.ndarray) -> bool:
    pairs = {(float(x), float(y)) for x, y in zip(a, b, strict=True)}
    return len(pairs) == len(set(a.tolist())) == len(set(b.tolist()))


def _axes(df: pd.DataFrame) -> list[TableAxis]:
    """:func:`design_axes` of a validated table."""
    params = _variant_params(df)
    stock = _stock_values()
    kept: list[str] = []
    followers: dict[str, list[str]] = {}
    for name in VARIANT_COLUMNS:
        values = column(params, name).to_numpy()
        if len(np.unique(values)) < 2:
            continue
        leader = next((k for k in kept if _one_to_one(column(params, k).to_numpy(), values)), None)
        if leader is None:
            kept.append(name)
            followers[name] = []
        else:
            followers[leader].append(name)
    return [
        TableAxis(
            field=name,
            values=np.unique(column(params, name).to_numpy()),
            stock=float(stock[name]),
            followers=tuple(followers[name]),
        )
        for name in kept
    ]


def design_axes(df: pd.DataFrame) -> list[TableAxis]:
    """The table's design axes, in :data:`~ladderjax.report.table.VARIANT_COLUMNS` order.

    A variant parameter is an axis when it takes more than one value across the variants,
    unless its values map one-to-one onto an earlier axis's (it then follows that axis).

    Args:
        df: Results table (validated here).

    Returns:
        The axes; empty when every variant has the same parameters.

    Raises:
        ConfigError: Bad table.
    """
    return _axes(validate_results(df))


def _check_axis(axes: Sequence[TableAxis], field: str, name: str = "axis") -> TableAxis:
    for axis in axes:
        if axis.field == field:
            return axis
    raise field_error(ConfigError, name, field, f"one of {[a.field for a in axes]}")


def _check_solved_in(solved_in: str) -> None:
    if solved_in not in SOLVED_IN:
        raise field_error(ConfigError, "solved_in", solved_in, f"one of {list(SOLVED_IN)}")


def _pair(df: pd.DataFrame, a: TableAxis, b: TableAxis, outcome: str = "fully_solved") -> PairGrid:
    """:func:`pair_grid` of a validated table and two of its axes."""
    i = np.searchsorted(a.values, _round(column(df, a.field).to_numpy()))
    j = np.searchsorted(b.values, _round(column(df, b.field).to_numpy()))
    k = np.zeros((len(a.values), len(b.values)), dtype=np.int64)
    n = np.zeros_like(k)
    np.add.at(k, (i, j), column(df, outcome).to_numpy().astype(np.int64))
    np.add.at(n, (i, j), 1)
    with np.errstate(invalid="ignore", divide="ignore"):
        share = np.where(n > 0, k / np.maximum(n, 1), np.nan)
    return PairGrid(a.field, b.field, a.values, b.values, k, n, share, outcome)


def pair_grid(
    df: pd.DataFrame, field_a: str, field_b: str, outcome: PairOutcome = "fully_solved"
) -> PairGrid:
    """The share of runs reaching ``outcome`` per combination of two axes' values.

    A cell pools every run (row) of the variants with those two values: the ladders x the seeds
    x the values of the other axes.

    Args:
        df: Results table (validated here).
        field_a: One design axis (:func:`design_axes`); ``field_b`` another.
        outcome: ``fully_solved`` or ``mounted``.

    Raises:
        ConfigError: Bad table, a field that is not a design axis of it, the same field twice,
            or a bad outcome.
    """
    df = validate_results(df)
    axes = _axes(df)
    a = _check_axis(axes, field_a, "field_a")
    b = _check_axis(axes, field_b, "field_b")
    if field_a == field_b:
        raise field_error(ConfigError, "field_b", field_b, f"an axis other than {field_a}")
    if outcome not in _OUTCOME_WORDS:
        raise field_error(ConfigError, "outcome", outcome, f"one of {list(_OUTCOME_WORDS)}")
    return _pair(df, a, b, outcome)


def _reference(df: pd.DataFrame, axes: Sequence[TableAxis]) -> str:
    """:func:`reference_variant` of a validated table."""
    params = _variant_params(df)
    distance = np.zeros(len(params))
    for axis in axes:
        span = float(axis.values[-1] - axis.values[0])
        distance += np.abs(column(params, axis.field).to_numpy() - axis.stock) / span
    return str(params["variant"].iloc[int(np.argmin(distance))])


def reference_variant(df: pd.DataFrame) -> str:
    """The variant closest to stock: the least sum over the design axes of ``|value - stock|``
    divided by the axis's span (max - min of its values); the first in table order on a tie.

    For a full product of axes that contains every axis's stock value, it is the stock point.

    Raises:
        ConfigError: Bad table, or one without a design axis.
    """
    df = validate_results(df)
    axes = _axes(df)
    if not axes:
        raise field_error(ConfigError, "(table)", variant_order(df), "variants on a design axis")
    return _reference(df, axes)


def _least(
    df: pd.DataFrame, axes: Sequence[TableAxis], axis: TableAxis, solved_in: str
) -> LeastChange:
    """:func:`least_change` of a validated table, its axes, and one of them."""
    params = _variant_params(df)
    ref = params.loc[params["variant"] == _reference(df, axes)].iloc[0]
    held = {a.field: float(ref[a.field]) for a in axes if a.field != axis.field}
    on_line = np.ones(len(df), dtype=bool)
    for name, value in held.items():
        on_line &= _round(column(df, name).to_numpy()) == value
    rows = df.loc[on_line]
    values = np.unique(_round(column(rows, axis.field).to_numpy()))

    incline_deg, spacing_m = ladder_axes(df)
    i = np.searchsorted(incline_deg, np.round(column(rows, "incline_deg").to_numpy(), 6))
    j = np.searchsorted(spacing_m, np.round(column(rows, "rung_spacing_m").to_numpy(), 6))
    v = np.searchsorted(values, _round(column(rows, axis.field).to_numpy()))
    shape = (len(incline_deg), len(spacing_m), len(values))
    k = np.zeros(shape, dtype=np.int64)
    n = np.zeros(shape, dtype=np.int64)
    np.add.at(k, (i, j, v), column(rows, "fully_solved").to_numpy().astype(np.int64))
    np.add.at(n, (i, j, v), 1)
    solved = k > 0 if solved_in == "any" else 2 * k > n

    # Order the values by |change|, the larger value first on a tie; take the first solving one.
    order = np.lexsort((-values, np.abs(values - axis.stock)))
    solved_ordered = solved[:, :, order]
    any_solved = solved_ordered.any(axis=2)
    first = np.argmax(solved_ordered, axis=2)
    value = np.where(any_solved, values[order][first], np.nan)
    return LeastChange(
        field=axis.field,
        stock=axis.stock,
        values=values,
        held=held,
        incline_deg=incline_deg,
        rung_spacing_m=spacing_m,
        value=value,
        change=value - axis.stock,
        ran=n.sum(axis=2) > 0,
        solved_in=solved_in,
    )


def least_change(df: pd.DataFrame, field: str, solved_in: SolvedIn = "any") -> LeastChange:
    """Per ladder, the smallest change on axis ``field`` that fully solves it, the other axes
    held at the values of :func:`reference_variant`.

    Args:
        df: Results table (validated here).
        field: A design axis (:func:`design_axes`).
        solved_in: A ladder is solved at a value when ``any`` of its seeds fully solved it
            there, or a ``majority`` (more than half) of them (runs pooled over the variants
            of the line with that value).

    Raises:
        ConfigError: Bad table, ``field`` not a design axis of it, or bad ``solved_in``.
    """
    df = validate_results(df)
    _check_solved_in(solved_in)
    axes = _axes(df)
    return _least(df, axes, _check_axis(axes, field, "field"), solved_in)


# --- words ----------------------------------------------------------------------------------


def _display(field: str) -> tuple[str, float, str]:
    return _DISPLAY.get(field, (field, 1.0, ""))


def _number(value: float, field: str, signed: bool = False) -> str:
    _, factor, _ = _display(field)
    shown = round(float(value) * factor, 6) + 0.0  # no "-0"
    text = f"{shown:g}"
    return f"+{text}" if signed and shown > 0 else text


def _with_unit(value: float, field: str, signed: bool = False) -> str:
    unit = _display(field)[2]
    return f"{_number(value, field, signed)}{' ' + unit if unit else ''}"


def _axis_title(field: str) -> str:
    label, _, unit = _display(field)
    return f"{label} ({unit})" if unit else label


def pair_png_name(field_a: str, field_b: str) -> str:
    """The file name of the map of a pair of axes, e.g. ``design_map_legpitch_knees.png``."""

    def short(field: str) -> str:
        return NAME_PARTS.get(field, (field.replace("_", ""), 1.0, "", False))[0]

    return f"design_map_{short(field_a)}_{short(field_b)}.png"


def _least_text(lc: LeastChange, i: int, j: int) -> str:
    """A least-change cell in words: the signed change (and the value, for a nonzero stock)."""
    if not lc.ran[i, j]:
        return "not run"
    if not np.isfinite(lc.value[i, j]):
        return "none"
    change = _number(lc.change[i, j], lc.field, signed=True)
    if _round(np.array([lc.stock]))[0] == 0.0:
        return change
    return f"{change} (= {_number(lc.value[i, j], lc.field)})"


def _held_words(held: dict[str, float]) -> str:
    if not held:
        return "no other axis"
    return ", ".join(f"{name} = {_with_unit(v, name)}" for name, v in held.items())


# --- figures --------------------------------------------------------------------------------


def _fontsize(n_cells: int) -> int:
    return 8 if n_cells <= 30 else 6 if n_cells <= 80 else 4


def _draw_pair(ax: Axes, grid: PairGrid, reference: tuple[float, float]):
    from matplotlib import colormaps
    from matplotlib.colors import Normalize
    from matplotlib.patches import Rectangle

    cmap = colormaps["viridis"].with_extremes(bad="0.85")
    x = np.arange(len(grid.values_a), dtype=np.float64)
    y = np.arange(len(grid.values_b), dtype=np.float64)
    mesh = ax.pcolormesh(
        cell_edges(x, 0.5),
        cell_edges(y, 0.5),
        np.ma.masked_invalid(grid.share.T),
        cmap=cmap,
        norm=Normalize(0.0, 1.0),
        shading="flat",
    )
    fontsize = _fontsize(grid.share.size)
    for a in range(len(x)):
        for b in range(len(y)):
            if grid.n[a, b] == 0:
                continue
            ax.text(
                a,
                b,
                f"{grid.k[a, b]}/{grid.n[a, b]}",
                ha="center",
                va="center",
                fontsize=fontsize,
                color="white" if grid.share[a, b] < 0.6 else "black",
            )
    ref_a = int(np.searchsorted(grid.values_a, reference[0]))
    ref_b = int(np.searchsorted(grid.values_b, reference[1]))
    ax.add_patch(
        Rectangle(
            (ref_a - 0.5, ref_b - 0.5),
            1.0,
            1.0,
            fill=False,
            edgecolor="red",
            linewidth=1.5,
            clip_on=False,
        )
    )
    ax.set_xticks(x, [_number(v, grid.field_a) for v in grid.values_a], fontsize=8)
    ax.set_yticks(y, [_number(v, grid.field_b) for v in grid.values_b], fontsize=8)
    ax.set_xlabel(_axis_title(grid.field_a))
    ax.set_ylabel(_axis_title(grid.field_b))
    n_solved = int(grid.k.sum())
    n_runs = int(grid.n.sum())
    ax.set_title(
        f"share of runs {_OUTCOME_WORDS[grid.outcome]}\n{n_solved}/{n_runs} runs", fontsize=9
    )
    return mesh


def _pair_figure(df: pd.DataFrame, axes: Sequence[TableAxis], a: TableAxis, b: TableAxis) -> Figure:
    grids = [_pair(df, a, b, outcome) for outcome in _OUTCOME_WORDS]
    ref = _variant_params(df)
    ref = ref.loc[ref["variant"] == _reference(df, axes)].iloc[0]
    reference = (float(ref[a.field]), float(ref[b.field]))
    width = max(0.55 * len(a.values) + 1.6, 3.2)
    height = max(0.4 * len(b.values) + 1.6, 2.9)
    fig = new_figure(2 * width + 1.2, height + 0.8)
    panels = fig.subplots(1, 2, squeeze=False)[0]
    mesh = None
    for ax, grid in zip(panels, grids, strict=True):
        mesh = _draw_pair(ax, grid, reference)
    assert mesh is not None
    cbar = fig.colorbar(mesh, ax=list(panels), shrink=0.9)
    cbar.set_label("share of runs")
    others = [_display(x.field)[0] for x in axes if x.field not in (a.field, b.field)]
    pooled = "ladders x seeds" + (f" x values of {', '.join(others)}" if others else "")
    fig.suptitle(
        f"{_display(a.field)[0]} x {_display(b.field)[0]}: share of runs per pair of values\n"
        f"each cell pools its variants' runs ({pooled}), text k/n;\n"
        "outlined: the variant closest to stock",
        fontsize=9,
    )
    return fig


def pair_figure(df: pd.DataFrame, field_a: str, field_b: str) -> Figure:
    """The map of two axes: share of runs fully solved (left) and mounted (right) per
    combination of their values, cell text ``k/n``, the reference variant's cell outlined.

    Raises:
        ConfigError: See :func:`pair_grid`.
    """
    df = validate_results(df)
    axes = _axes(df)
    pair_grid(df, field_a, field_b)  # checks the fields
    return _pair_figure(df, axes, _check_axis(axes, field_a), _check_axis(axes, field_b))


def _draw_least(fig: Figure, ax: Axes, lc: LeastChange) -> None:
    from matplotlib import colormaps
    from matplotlib.colors import BoundaryNorm
    from matplotlib.patches import Rectangle

    _, factor, unit = _display(lc.field)
    levels = np.unique(np.round(np.abs(lc.values - lc.stock) * factor, 6))
    cmap = colormaps["viridis_r"].with_extremes(bad="0.85")
    norm = BoundaryNorm(cell_edges(levels, 0.5), cmap.N)
    spacing_cm = lc.rung_spacing_m * 100.0
    x_edges = cell_edges(spacing_cm, 0.5)
    y_edges = cell_edges(lc.incline_deg, 0.5)
    magnitude = np.round(np.abs(lc.change) * factor, 6)
    mesh = ax.pcolormesh(
        x_edges, y_edges, np.ma.masked_invalid(magnitude), cmap=cmap, norm=norm, shading="flat"
    )
    fontsize = _fontsize(lc.value.size)
    for i, incline in enumerate(lc.incline_deg):
        for j, spacing in enumerate(spacing_cm):
            if lc.unsolved[i, j]:
                ax.add_patch(
                    Rectangle(
                        (x_edges[j], y_edges[i]),
                        x_edges[j + 1] - x_edges[j],
                        y_edges[i + 1] - y_edges[i],
                        facecolor="white",
                        edgecolor="0.35",
                        hatch="///",
                        linewidth=0.0,
                    )
                )
            elif np.isfinite(lc.value[i, j]):
                shade = float(norm(magnitude[i, j])) / max(cmap.N - 1, 1)
                ax.text(
                    spacing,
                    incline,
                    _number(lc.change[i, j], lc.field, signed=True),
                    ha="center",
                    va="center",
                    fontsize=fontsize,
                    color="black" if shade < 0.4 else "white",
                )
    ax.set_xlim(x_edges[0], x_edges[-1])
    ax.set_ylim(y_edges[0], y_edges[-1])
    ax.set_xlabel("rung spacing (cm)")
    ax.set_ylabel("incline (deg)")
    ran = int(lc.ran.sum())
    at_stock = int(np.sum(np.isfinite(lc.change) & (np.round(lc.change * factor, 6) == 0.0)))
    solved = int(np.isfinite(lc.value).sum())
    ax.set_title(
        f"{_display(lc.field)[0]}: least change that solves\n"
        f"{solved}/{ran} ladders solved ({at_stock} at stock), "
        f"{int(lc.unsolved.sum())} by no value",
        fontsize=9,
    )
    cbar = fig.colorbar(mesh, ax=ax, shrink=0.9, ticks=levels)
    cbar.set_label(f"|change| from stock {_number(lc.stock, lc.field)}{' ' + unit if unit else ''}")


def _least_figure(changes: Sequence[LeastChange], solved_in: str) -> Figure:
    from matplotlib.patches import Patch

    fig = new_figure(4.0 * len(changes) + 0.4, 3.9)
    panels = fig.subplots(1, len(changes), squeeze=False)[0]
    for ax, lc in zip(panels, changes, strict=True):
        _draw_least(fig, ax, lc)
    fig.legend(
        handles=[
            Patch(facecolor="white", edgecolor="0.35", hatch="///", label="no value solves it"),
            Patch(facecolor="0.85", label="not run"),
        ],
        loc="outside lower center",
        ncols=2,
        fontsize=8,
    )
    seeds = "any seed" if solved_in == "any" else "a majority of seeds"
    fig.suptitle(
        f"Smallest change on each axis that fully solves each ladder (in {seeds})\n"
        "the other axes held at the variant closest to stock; cell text: the signed change",
        fontsize=9,
    )
    return fig


def least_change_figure(df: pd.DataFrame, solved_in: SolvedIn = "any") -> Figure:
    """One incline x spacing panel per design axis, coloured by the least ``|change|`` that
    fully solves the ladder (:func:`least_change`), hatched where none does.

    Raises:
        ConfigError: Bad table, one without a design axis, or bad ``solved_in``.
    """
    df = validate_results(df)
    _check_solved_in(solved_in)
    axes = _axes(df)
    if not axes:
        raise field_error(ConfigError, "(table)", variant_order(df), "variants on a design axis")
    return _least_figure([_least(df, axes, a, solved_in) for a in axes], solved_in)


# --- markdown -------------------------------------------------------------------------------


def least_change_table(df: pd.DataFrame, solved_in: SolvedIn = "any") -> pd.DataFrame:
    """:func:`least_change` of every design axis as one table: a row per ladder (incline,
    then spacing, ascending) with ``incline_deg``, ``rung_spacing_m`` and, per axis, the
    solving value (``<field>``) and its change from stock (``<field>_change``): NaN where no
    value solves it or the axis's line did not run it (``<field>_ran`` says which).

    Raises:
        ConfigError: Bad table or ``solved_in``.
    """
    df = validate_results(df)
    _check_solved_in(solved_in)
    axes = _axes(df)
    incline_deg, spacing_m = ladder_axes(df)
    ii, jj = np.meshgrid(np.arange(len(incline_deg)), np.arange(len(spacing_m)), indexing="ij")
    out: dict[str, np.ndarray] = {
        "incline_deg": incline_deg[ii.ravel()],
        "rung_spacing_m": spacing_m[jj.ravel()],
    }
    for axis in axes:
        lc = _least(df, axes, axis, solved_in)
        out[axis.field] = lc.value.ravel()
        out[f"{axis.field}_change"] = lc.change.ravel()
        out[f"{axis.field}_ran"] = lc.ran.ravel()
    return pd.DataFrame(out)


def _axes_words(axes: Sequence[TableAxis]) -> list[str]:
    lines = []
    for axis in axes:
        values = ", ".join(_number(v, axis.field) for v in axis.values)
        unit = _display(axis.field)[2]
        line = (
            f"- `{axis.field}`: {values}{' ' + unit if unit else ''} "
            f"(stock {_with_unit(axis.stock, axis.field)})"
        )
        if axis.followers:
            line += "; " + ", ".join(f"`{f}`" for f in axis.followers) + " follow(s) it"
        lines.append(line)
    return lines


def write_design_maps(
    df: pd.DataFrame, out_dir: str | Path, solved_in: SolvedIn = "any", dpi: int = 120
) -> tuple[str, list[Path]]:
    """Write the design maps into ``out_dir`` and return their markdown section and paths.

    Args:
        df: Results table (validated here).
        out_dir: Target folder (created when there is something to draw).
        solved_in: See :func:`least_change`.
        dpi: Resolution of the PNGs.

    Returns:
        The section (see :func:`design_section`) and the written PNGs: one per pair of axes
        (:func:`pair_png_name`), then :data:`LEAST_CHANGE_PNG`; ``('', [])`` for a table
        without a design axis.

    Raises:
        ConfigError: Bad table or ``solved_in``.
    """
    df = validate_results(df)
    _check_solved_in(solved_in)
    axes = _axes(df)
    if not axes:
        return "", []
    out = Path(out_dir)
    written: list[Path] = []
    n_variants = len(variant_order(df))
    n_seeds = len(np.unique(column(df, "seed").to_numpy()))
    reference = _reference(df, axes)
    lines = ["", "## Design maps", ""]
    lines.append(
        f"Design axes: the variant parameters that take more than one value across the "
        f"table's {n_variants} variants (a parameter whose values map one-to-one onto an "
        "earlier axis's follows it; the others are the same for every variant):"
    )
    lines += ["", *_axes_words(axes), ""]

    lines += ["### Share of runs solved per pair of axes", ""]
    pairs = list(combinations(axes, 2))
    if not pairs:
        lines += ["One design axis: no pair of axes to map.", ""]
    for a, b in pairs:
        path = save_figure(_pair_figure(df, axes, a, b), out / pair_png_name(a.field, b.field), dpi)
        written.append(path)
        logger.info("wrote %s", path)
        lines += [f"![{a.field} x {b.field}]({path.name})", ""]
    if pairs:
        lines += [
            "Each cell: every run (ladders x seeds, and every value of the other axes) of the "
            "variants with that pair of values, pooled; colour: the share fully solved (left) "
            "and mounted (right), text: runs k/n; grey: no variant has that pair. Outlined: "
            f"the variant closest to stock (`{reference}`).",
            "",
        ]

    changes = [_least(df, axes, axis, solved_in) for axis in axes]
    path = save_figure(_least_figure(changes, solved_in), out / LEAST_CHANGE_PNG, dpi)
    written.append(path)
    logger.info("wrote %s", path)
    seeds = (
        "any of its seeds fully solved it there"
        if solved_in == "any"
        else "more than half of its seeds fully solved it there"
    )
    lines += ["### Smallest change on each axis that solves each ladder", ""]
    lines.append(
        f"Reference: `{reference}`, the variant closest to stock (least sum over the axes of "
        "|value - stock| / the axis's span). Along each axis the other axes are held at the "
        f"reference's values; a ladder is solved at a value when {seeds} ({n_seeds} seed(s) in "
        "the table); its least change is the smallest |value - stock| among the solving "
        "values (ties: the larger value), given signed. none: no value on the axis solves it; "
        "not run: the axis's variants did not run it."
    )
    lines += ["", f"![least change]({path.name})", ""]
    for lc in changes:
        solved = int(np.isfinite(lc.value).sum())
        lines.append(
            f"- `{lc.field}` ({_held_words(lc.held)}): {solved}/{int(lc.ran.sum())} ladders "
            f"solved by some value of {', '.join(_number(v, lc.field) for v in lc.values)}; "
            f"{int(lc.unsolved.sum())} by none."
        )
    lines.append("")
    header = [
        "incline (deg)",
        "spacing (cm)",
        *(f"{_axis_title(lc.field)}: least change" for lc in changes),
    ]
    rows = []
    for i, incline in enumerate(changes[0].incline_deg):
        for j, spacing in enumerate(changes[0].rung_spacing_m):
            rows.append(
                [
                    f"{incline:g}",
                    f"{round(spacing * 100.0, 6):g}",
                    *(_least_text(lc, i, j) for lc in changes),
                ]
            )
    lines += [*markdown_table(header, rows), ""]
    return "\n".join(lines), written


def design_section(table: pd.DataFrame, out_dir: str | Path, solved_in: SolvedIn = "any") -> str:
    """The report's section "Design maps", writing its figures into ``out_dir``.

    Args:
        table: Results table (validated here).
        out_dir: Where the figures go (the folder of ``summary.md``: the markdown links them
            by file name).
        solved_in: See :func:`least_change`.

    Returns:
        Markdown starting with a blank line and ending with a newline, to append to the
        summary; '' when no variant parameter takes more than one value (nothing written).

    Raises:
        ConfigError: Bad table or ``solved_in``.
    """
    return write_design_maps(table, out_dir, solved_in)[0]
