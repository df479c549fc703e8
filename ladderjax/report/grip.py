"""The grip protocol's report (a table of ``ladderjax validate-grid``): planned vs completed in
physics per grip setting, and a heatmap of the finger torque each climb needs.

Counts are like the physics columns' (:mod:`.summary`): mounted = the first 3 primitives
completed in sequence, fully solved = all 7, out of the variant's runs. The torque a ladder
needs is the smallest ``grip_needed_nm`` of its runs (seeds): the weakest grip with which one of
its plans completes; a ladder whose searched runs all fail even at the search's top is marked.
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import TYPE_CHECKING, NamedTuple

import numpy as np
import pandas as pd

from ladderjax.report._figure import new_figure, save_figure
from ladderjax.report.failures import FAILURE_NOTE, failure_counts, failure_rows, shown_modes
from ladderjax.report.heatmaps import cell_edges, ladder_axes
from ladderjax.report.markdown import markdown_table
from ladderjax.report.table import (
    GRIP_SETTINGS,
    N_FULL_CYCLE,
    N_MOUNT,
    NO_PLAN,
    column,
    rows_of,
    variant_order,
)

if TYPE_CHECKING:
    from matplotlib.figure import Figure

logger = logging.getLogger(__name__)

GRIP_HEATMAP_PNG = "heatmaps_grip.png"
_KEY_DECIMALS = 6

GRIP_SUMMARY_COLUMNS: tuple[str, ...] = (
    "variant",
    "grip",
    "finger_nm",
    "thumb_nm",
    "n_runs",
    "n_rolled_out",
    "n_mounted",
    "n_grip_mounted",
    "n_fully_solved",
    "n_grip_fully_solved",
    "n_grip_success",
)
NEEDED_SUMMARY_COLUMNS: tuple[str, ...] = (
    "variant",
    "n_searched",
    "n_found",
    "n_above_hi",
    "median_needed_nm",
    "max_needed_nm",
)


def _torques(values: np.ndarray) -> str:
    v = np.unique(values)
    return f"{v[0]:g}" if len(v) == 1 else f"{v[0]:g}-{v[-1]:g}"


def grip_summary(df: pd.DataFrame) -> pd.DataFrame:
    """One row per (variant, grip setting) of a validated table with the grip columns.

    Returns:
        :data:`GRIP_SUMMARY_COLUMNS`: the setting's torques (N m; a range if they differ
        between rows), ``n_runs``, ``n_rolled_out`` (runs with a primitive planned),
        ``n_mounted`` / ``n_fully_solved`` planned, and with this grip in physics
        ``n_grip_mounted`` / ``n_grip_fully_solved`` (>= 3 / >= 7 completed) and
        ``n_grip_success`` (every planned primitive completed).
    """
    rows = []
    for variant in variant_order(df):
        runs = rows_of(df, variant)
        for grip in GRIP_SETTINGS:
            completed = column(runs, f"grip_{grip}_completed").to_numpy()
            rows.append(
                {
                    "variant": variant,
                    "grip": grip,
                    "finger_nm": _torques(column(runs, f"grip_{grip}_finger_nm").to_numpy()),
                    "thumb_nm": _torques(column(runs, f"grip_{grip}_thumb_nm").to_numpy()),
                    "n_runs": len(runs),
                    "n_rolled_out": int(
                        (column(runs, f"grip_{grip}_reason").to_numpy() != NO_PLAN).sum()
                    ),
                    "n_mounted": int(column(runs, "mounted").to_numpy().sum()),
                    "n_grip_mounted": int((completed >= N_MOUNT).sum()),
                    "n_fully_solved": int(column(runs, "fully_solved").to_numpy().sum()),
                    "n_grip_fully_solved": int((completed >= N_FULL_CYCLE).sum()),
                    "n_grip_success": int(column(runs, f"grip_{grip}_success").to_numpy().sum()),
                }
            )
    return pd.DataFrame(rows, columns=list(GRIP_SUMMARY_COLUMNS))


def needed_summary(df: pd.DataFrame) -> pd.DataFrame:
    """One row per variant: runs searched, found, above the search's top, and the median and
    largest torque found (N m; NaN when none was)."""
    rows = []
    for variant in variant_order(df):
        runs = rows_of(df, variant)
        state = column(runs, "grip_search").to_numpy()
        needed = column(runs, "grip_needed_nm").to_numpy()[state == "found"]
        rows.append(
            {
                "variant": variant,
                "n_searched": int((state != "not_searched").sum()),
                "n_found": int((state == "found").sum()),
                "n_above_hi": int((state == "above_hi").sum()),
                "median_needed_nm": float(np.median(needed)) if needed.size else float("nan"),
                "max_needed_nm": float(needed.max()) if needed.size else float("nan"),
            }
        )
    return pd.DataFrame(rows, columns=list(NEEDED_SUMMARY_COLUMNS))


def _count(n: int, total: int) -> str:
    return f"{n}/{total} ({100.0 * n / total:.1f}%)" if total else "0/0"


def grip_markdown(df: pd.DataFrame, images: bool = True) -> list[str]:
    """The section "Planned vs completed per grip setting" (lines, ending with a blank one) of
    a validated table with the grip columns; ``images`` links :data:`GRIP_HEATMAP_PNG`."""
    lines = ["## Planned vs completed per grip setting", ""]
    lines += markdown_table(
        [
            "variant",
            "grip",
            "fingers / thumbs (N m)",
            "runs rolled out",
            "mounted (planned)",
            "mounted (physics)",
            "fully solved (planned)",
            "fully solved (physics)",
            "plan completed in full",
        ],
        [
            [
                r.variant,
                r.grip,
                f"{r.finger_nm} / {r.thumb_nm}",
                _count(r.n_rolled_out, r.n_runs),
                _count(r.n_mounted, r.n_runs),
                _count(r.n_grip_mounted, r.n_runs),
                _count(r.n_fully_solved, r.n_runs),
                _count(r.n_grip_fully_solved, r.n_runs),
                _count(r.n_grip_success, r.n_runs),
            ]
            for r in grip_summary(df).itertuples(index=False)
        ],
    )
    settings = "; ".join(f"{name}: {doc}" for name, doc in GRIP_SETTINGS.items())
    lines += [
        "",
        f"`ladderjax validate-grid`: every planned run rolled out in physics with each grip "
        f"({settings}), its own variant otherwise; counted like the planned primitives.",
        "",
    ]
    lines += grip_failure_markdown(df)
    lines += ["### Finger torque a climb needs", ""]

    def nm(v: float) -> str:
        return "-" if not np.isfinite(v) else f"{v:.3g}"

    lines += markdown_table(
        ["variant", "runs searched", "found", "failing at the top", "median (N m)", "max (N m)"],
        [
            [
                r.variant,
                r.n_searched,
                r.n_found,
                r.n_above_hi,
                nm(r.median_needed_nm),
                nm(r.max_needed_nm),
            ]
            for r in needed_summary(df).itertuples(index=False)
        ],
    )
    lines += [
        "",
        "Found by bisection: the smallest finger torque limit (thumbs in proportion) with which "
        "the plan completes in physics, to the protocol's tolerance "
        "(grip_protocol/resolved_config.json); failing at the top: even the search's upper end "
        "does not complete it.",
        "",
    ]
    if images:
        lines += [f"![grip heatmap]({GRIP_HEATMAP_PNG})", ""]
    return lines


def grip_failure_markdown(df: pd.DataFrame) -> list[str]:
    """The section "First failure modes per grip setting" (lines, ending with a blank one)."""
    per_grip = {grip: failure_counts(df, f"grip_{grip}") for grip in GRIP_SETTINGS}
    counts = pd.concat(list(per_grip.values()), ignore_index=True)
    modes = shown_modes(counts)
    rows = []
    for grip, table in per_grip.items():
        for cells in failure_rows(table, modes):
            rows.append([cells[0], grip, *cells[1:]])
    order = {v: i for i, v in enumerate(variant_order(df))}
    rows.sort(key=lambda r: order[str(r[0])])  # variant-major, grips in GRIP_SETTINGS order
    lines = ["### First failure modes per grip setting", ""]
    lines += markdown_table(["variant", "grip", "runs rolled out", *modes], rows)
    return [*lines, "", FAILURE_NOTE, ""]


class NeededGrid(NamedTuple):
    """One variant's torque heatmap data.

    Attributes:
        variant: Variant name.
        incline_deg: (n_incline,) row coordinates; ``rung_spacing_cm`` (n_spacing,) columns.
        needed_nm: (n_incline, n_spacing) smallest torque found over the ladder's runs; NaN
            where none was found.
        above_hi: Ladders searched whose every searched run failed at the search's top.
        searched: Ladders with at least one run searched.
    """

    variant: str
    incline_deg: np.ndarray
    rung_spacing_cm: np.ndarray
    needed_nm: np.ndarray
    above_hi: np.ndarray
    searched: np.ndarray


def needed_grid(df: pd.DataFrame, variant: str) -> NeededGrid:
    """The torque heatmap of ``variant`` on the ladder axes of the whole (validated) table."""
    incline_deg, spacing_m = ladder_axes(df)
    runs = rows_of(df, variant)
    i = np.searchsorted(incline_deg, np.round(runs["incline_deg"].to_numpy(), _KEY_DECIMALS))
    j = np.searchsorted(spacing_m, np.round(runs["rung_spacing_m"].to_numpy(), _KEY_DECIMALS))
    state = column(runs, "grip_search").to_numpy()
    needed = column(runs, "grip_needed_nm").to_numpy()
    shape = (len(incline_deg), len(spacing_m))
    best = np.full(shape, np.inf)
    found = state == "found"
    np.minimum.at(best, (i[found], j[found]), needed[found])
    searched = np.zeros(shape, dtype=bool)
    searched[i[state != "not_searched"], j[state != "not_searched"]] = True
    has_found = np.isfinite(best)
    return NeededGrid(
        variant=variant,
        incline_deg=incline_deg,
        rung_spacing_cm=spacing_m * 100.0,
        needed_nm=np.where(has_found, best, np.nan),
        above_hi=searched & ~has_found,
        searched=searched,
    )


def grip_heatmap_figure(df: pd.DataFrame, annotate: bool = False) -> Figure:
    """The torque a climb needs per ladder, one panel per variant (a validated table with the
    grip columns). Grey: not searched; red: searched, failing even at the search's top."""
    from matplotlib import colormaps
    from matplotlib.colors import ListedColormap, Normalize

    names = variant_order(df)
    grids = [needed_grid(df, name) for name in names]
    found = np.concatenate([g.needed_nm[np.isfinite(g.needed_nm)] for g in grids])
    top = float(found.max()) if found.size else 1.0
    norm = Normalize(0.0, max(top, 1e-3))
    cmap = colormaps["viridis"].with_extremes(bad="0.85")
    red = ListedColormap(["tab:red"])
    fig = new_figure(3.2 * len(names) + 1.2, 3.5)
    axes = np.atleast_1d(fig.subplots(1, len(names), squeeze=False)[0])
    mesh = None
    for ax, g in zip(axes, grids, strict=True):
        x, y = cell_edges(g.rung_spacing_cm, 0.5), cell_edges(g.incline_deg, 0.5)
        mesh = ax.pcolormesh(x, y, np.ma.masked_invalid(g.needed_nm), cmap=cmap, norm=norm)
        if g.above_hi.any():
            ax.pcolormesh(x, y, np.ma.masked_where(~g.above_hi, g.above_hi * 1.0), cmap=red)
        if annotate:
            for a, incline in enumerate(g.incline_deg):
                for b, spacing in enumerate(g.rung_spacing_cm):
                    if np.isfinite(g.needed_nm[a, b]):
                        ax.text(
                            spacing,
                            incline,
                            f"{g.needed_nm[a, b]:.2g}",
                            ha="center",
                            va="center",
                            fontsize=7,
                        )
        ax.set_xlabel("rung spacing (cm)")
        n_found = int(np.isfinite(g.needed_nm).sum())
        ax.set_title(
            f"{g.variant}\n{n_found}/{int(g.searched.sum())} searched ladders complete",
            fontsize=9,
        )
    axes[0].set_ylabel("incline (deg)")
    assert mesh is not None
    fig.colorbar(mesh, ax=list(axes), shrink=0.9).set_label("finger torque needed (N m)")
    fig.suptitle(
        "Finger torque a planned climb needs in physics\n(min over seeds; grey: not searched, "
        "red: fails at the search's top)",
        fontsize=9,
    )
    return fig


def plot_grip_heatmap(
    df: pd.DataFrame, path_png: str | Path, annotate: bool = False, dpi: int = 120
) -> Path:
    """Draw :func:`grip_heatmap_figure` and write it as PNG; returns the path."""
    path = save_figure(grip_heatmap_figure(df, annotate), path_png, dpi)
    logger.info("wrote %s", path)
    return path
