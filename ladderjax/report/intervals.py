"""Solved shares with Wilson score intervals, per variant and per (variant, ladder).

A run (one row of the results table: variant x ladder x planner seed) is one trial; it succeeds
when it is fully solved (all 7 primitives of the mount and first climbing cycle planned) or
mounted (the first 3). The share of a variant's runs that succeed gets a Wilson score interval
(Wilson 1927; Newcombe 1998, method 3): unlike the normal ("Wald") interval it stays inside
[0, 1] and is not empty at 0/n or n/n, which are common here.

Treating every run as an independent trial is right across planner seeds of one ladder. Across
the ladders of a grid it is a simplification: the ladders are a chosen grid, not a random
sample, so a per-variant interval says how well the seeds pin down the share on *this* grid.
Two variants whose intervals overlap are reported as not distinguishable; overlap of two 95%
intervals is a conservative test (non-overlap implies a difference at better than 5%).
"""

from __future__ import annotations

from typing import Literal

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike
from scipy.stats import norm

from ladderjax.errors import ConfigError, field_error
from ladderjax.report.results_file import validate_results
from ladderjax.report.table import LADDER_KEY, column, variant_order

# Ladder coordinates are floats from a grid generator; rounding makes equal ladders equal keys
# (as the heatmaps do).
_KEY_DECIMALS = 6

# What a run can achieve, each a bool column of the results table.
Outcome = Literal["fully_solved", "mounted"]
OUTCOMES: tuple[Outcome, ...] = ("fully_solved", "mounted")


def _outcome_columns(outcome: str) -> tuple[str, ...]:
    return (f"n_{outcome}", f"{outcome}_share", f"{outcome}_low", f"{outcome}_high")


# Columns of the success tables, after the key columns: runs, then per outcome its count, share
# and the Wilson interval's ends.
SUCCESS_COLUMNS: tuple[str, ...] = ("n_runs", *(c for o in OUTCOMES for c in _outcome_columns(o)))


def _first_bad(values: np.ndarray, bad: np.ndarray) -> float:
    return float(values[bad].flat[0])


def wilson_interval(
    successes: ArrayLike, trials: ArrayLike, confidence: float = 0.95
) -> tuple[np.ndarray, np.ndarray]:
    """Wilson score interval of a binomial share ``successes / trials``, elementwise.

    With ``p = k / n`` and ``z`` the normal quantile at ``(1 + confidence) / 2``::

        centre = (p + z^2 / (2 n)) / (1 + z^2 / n)
        half   = z / (1 + z^2 / n) * sqrt(p (1 - p) / n + z^2 / (4 n^2))

    and the interval is ``[centre - half, centre + half]`` (clipped to [0, 1] against
    rounding; at ``k = 0`` the low end is exactly 0, at ``k = n`` the high end exactly 1).

    Args:
        successes: Counts ``k``, integers >= 0; any shape broadcastable with ``trials``.
        trials: Counts ``n``, integers >= ``successes``. ``n = 0`` gives a NaN interval
            (no runs: nothing is known about the share), not an error.
        confidence: Coverage of the interval, in (0, 1).

    Returns:
        ``(low, high)``: float64 arrays of the broadcast shape (0-d for scalar inputs).

    Raises:
        ConfigError: A count is negative, not finite or not whole; ``successes > trials``;
            ``confidence`` is not in (0, 1). One line, naming the first bad value.
    """
    confidence = float(confidence)
    if not 0.0 < confidence < 1.0:
        raise field_error(ConfigError, "confidence", confidence, "a number in (0, 1)")
    k, n = np.broadcast_arrays(
        np.asarray(successes, dtype=np.float64), np.asarray(trials, dtype=np.float64)
    )
    for name, values in (("successes", k), ("trials", n)):
        bad = ~np.isfinite(values) | (values < 0) | (values != np.round(values))
        if bad.any():
            raise field_error(ConfigError, name, _first_bad(values, bad), "whole numbers >= 0")
    over = k > n
    if over.any():
        raise field_error(
            ConfigError,
            "successes",
            _first_bad(k, over),
            f"<= trials ({_first_bad(n, over):g} at that position)",
        )
    z = float(norm.ppf(0.5 + confidence / 2.0))
    z2 = z * z
    with np.errstate(invalid="ignore", divide="ignore"):
        p = k / n
        scale = 1.0 / (1.0 + z2 / n)
        centre = (p + z2 / (2.0 * n)) * scale
        half = z * scale * np.sqrt(p * (1.0 - p) / n + z2 / (4.0 * n * n))
    low = np.where(k == 0, 0.0, np.clip(centre - half, 0.0, 1.0))
    high = np.where(k == n, 1.0, np.clip(centre + half, 0.0, 1.0))
    empty = n == 0
    return np.where(empty, np.nan, low), np.where(empty, np.nan, high)


def _with_intervals(counts: pd.DataFrame, confidence: float) -> pd.DataFrame:
    """Add share and interval columns after each outcome's count column."""
    n = counts["n_runs"].to_numpy()
    for outcome in OUTCOMES:
        k = counts[f"n_{outcome}"].to_numpy()
        low, high = wilson_interval(k, n, confidence)
        counts[f"{outcome}_share"] = k / n
        counts[f"{outcome}_low"] = low
        counts[f"{outcome}_high"] = high
    return counts


def _counts(df: pd.DataFrame, keys: list[str]) -> pd.DataFrame:
    work = pd.DataFrame({"variant": column(df, "variant").astype(str).to_numpy()})
    for key in LADDER_KEY:
        work[key] = np.round(column(df, key).to_numpy(dtype=np.float64), _KEY_DECIMALS)
    for outcome in OUTCOMES:
        work[outcome] = column(df, outcome).to_numpy(dtype=bool)
    counts = work.groupby(keys, sort=False).agg(
        n_runs=("fully_solved", "size"),
        n_fully_solved=("fully_solved", "sum"),
        n_mounted=("mounted", "sum"),
    )
    return counts.astype(np.int64).reset_index()


def variant_success(df: pd.DataFrame, confidence: float = 0.95) -> pd.DataFrame:
    """Per variant (table order): runs, fully solved and mounted counts, shares, intervals.

    Args:
        df: Results table (validated here).
        confidence: Coverage of the Wilson intervals, in (0, 1).

    Returns:
        Columns ``variant`` then :data:`SUCCESS_COLUMNS`: ``n_runs`` (ladders x seeds),
        and per outcome (``fully_solved``, ``mounted``) ``n_<outcome>``, ``<outcome>_share``,
        ``<outcome>_low``, ``<outcome>_high`` (:func:`wilson_interval` of the count over
        ``n_runs``).

    Raises:
        ConfigError: Bad table or confidence.
    """
    df = validate_results(df)
    counts = _counts(df, ["variant"])
    counts = counts.set_index("variant").loc[variant_order(df)].reset_index()
    return _with_intervals(counts, confidence).reindex(columns=["variant", *SUCCESS_COLUMNS])


def ladder_success(df: pd.DataFrame, confidence: float = 0.95) -> pd.DataFrame:
    """Per (variant, ladder): the same columns as :func:`variant_success`, over the seeds.

    Args:
        df: Results table (validated here).
        confidence: Coverage of the Wilson intervals, in (0, 1).

    Returns:
        Columns ``variant``, ``incline_deg``, ``rung_spacing_m`` (rounded to 1e-6) then
        :data:`SUCCESS_COLUMNS`; ``n_runs`` is the ladder's seeds. Rows by variant in table
        order, then ladders in order of first appearance.

    Raises:
        ConfigError: Bad table or confidence.
    """
    df = validate_results(df)
    counts = _counts(df, ["variant", *LADDER_KEY])
    order = {v: i for i, v in enumerate(variant_order(df))}
    counts = counts.sort_values("variant", key=lambda s: s.map(order), kind="stable")
    counts = counts.reset_index(drop=True)
    columns = ["variant", *LADDER_KEY, *SUCCESS_COLUMNS]
    return _with_intervals(counts, confidence).reindex(columns=columns)


def intervals_overlap(low_a: float, high_a: float, low_b: float, high_b: float) -> bool:
    """Whether the closed intervals ``[low_a, high_a]`` and ``[low_b, high_b]`` share a point."""
    return bool(low_a <= high_b and low_b <= high_a)
