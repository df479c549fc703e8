"""Counts of the first failure modes of a validated table (``<prefix>_failure_mode`` columns:
``physics`` of ``sweep --validate``, ``grip_<setting>`` of ``validate-grid``), per variant.

A mode is the first failure in time of one rollout (ladderjax.physics.failure); rows not rolled
out (:data:`NO_PLAN`) are not counted, rows of tables written before the columns (which they
lack) count as ``unknown``.
"""

from __future__ import annotations

import pandas as pd

from ladderjax.report.table import (
    FAILURE_MODES,
    FAILURE_UNKNOWN,
    NO_PLAN,
    column,
    failure_column,
    rows_of,
    variant_order,
)

MODE_COUNTS: tuple[str, ...] = (*FAILURE_MODES, FAILURE_UNKNOWN)
FAILURE_NOTE = (
    "First failure mode of each rollout, the first in time (ladderjax/physics/failure.py): "
    "`lower_leg_on_ladder` a shin or knee hit a rung or stringer (>= 20 N) in the failing "
    "primitive before its failure; `landed_off_target` a moving hand or foot ended its "
    "primitive, under load, over 0.03 m off its hold; `foot_slipped` / `hand_slipped` a holding "
    "limb's contact moved over 0.03 m; `tipped_back` the torso pitched over 10 deg back or moved "
    "over 0.10 m away from the ladder, or the robot fell backwards; `unstable` a non-finite or "
    "too fast state; `other` the rest; `unknown` a table written before the column. Runs not "
    "rolled out are not counted."
)


def failure_counts(df: pd.DataFrame, prefix: str) -> pd.DataFrame:
    """One row per variant (table order) of a validated table with ``<prefix>_reason`` (the
    physics or a grip setting's columns), whether or not it has ``<prefix>_failure_mode``.

    Returns:
        ``variant``, ``n_rolled_out`` (rows whose reason is not :data:`NO_PLAN`) and the count
        of each of :data:`MODE_COUNTS` among them.
    """
    rows = []
    for variant in variant_order(df):
        runs = rows_of(df, variant)
        rolled = column(runs, f"{prefix}_reason").to_numpy() != NO_PLAN
        modes = failure_column(runs, f"{prefix}_failure_mode").to_numpy()[rolled]
        rows.append(
            {
                "variant": variant,
                "n_rolled_out": int(rolled.sum()),
                **{mode: int((modes == mode).sum()) for mode in MODE_COUNTS},
            }
        )
    return pd.DataFrame(rows, columns=["variant", "n_rolled_out", *MODE_COUNTS])


def shown_modes(counts: pd.DataFrame) -> list[str]:
    """The modes a table of counts shows: ``completed`` and those seen."""
    return [
        m for m in MODE_COUNTS if m == FAILURE_MODES[0] or column(counts, m).to_numpy().sum() > 0
    ]


def failure_rows(
    counts: pd.DataFrame, modes: list[str], lead: list[str] | None = None
) -> list[list[object]]:
    """Markdown rows: ``lead`` cells (default: the variant), rolled out, then each mode."""
    out: list[list[object]] = []
    for i, r in enumerate(counts.itertuples(index=False)):
        first = [r.variant] if lead is None else [lead[i]]
        out.append([*first, r.n_rolled_out, *(int(getattr(r, m)) for m in modes)])
    return out
