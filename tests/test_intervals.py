"""Success with uncertainty: Wilson intervals against published values and a numerical
inversion of the score test, the success tables against hand counts of a synthetic table, the
summary's section and its overlap sentence, and the intervals figure.

The synthetic tables reuse the rows of ``tests/test_report.py`` (4 inclines x 3 spacings, two
variants) and build seeds on top of them.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from matplotlib.image import imread
from scipy.optimize import brentq
from scipy.stats import norm
from test_report import INCLINES_DEG, N_PLANNED, SPACINGS_M, _row, _table

from ladderjax.errors import ConfigError
from ladderjax.report import (
    intervals_markdown,
    ladder_success,
    plot_intervals,
    summary_markdown,
    variant_success,
    wilson_interval,
)
from ladderjax.report.uncertainty import APART, WITHIN, compared_pairs

# 95% Wilson (score) intervals as published: Newcombe (1998), Stat. Med. 17:857, Table I
# (method 3), and Agresti & Coull (1998); (k, n) -> (low, high), 4 decimals.
PUBLISHED = {
    (0, 10): (0.0, 0.2775),
    (1, 10): (0.0179, 0.4042),
    (5, 10): (0.2366, 0.7634),
    (10, 10): (0.7225, 1.0),
    (81, 263): (0.2553, 0.3662),
}


def _score_inversion(k: int, n: int, confidence: float) -> tuple[float, float]:
    """The Wilson interval by its definition, not its closed form: the shares p whose score
    statistic |k/n - p| / sqrt(p (1 - p) / n) is at most z, found by root finding."""
    z = norm.ppf(0.5 + confidence / 2.0)
    phat = k / n

    def excess(p: float) -> float:
        return abs(phat - p) / np.sqrt(p * (1.0 - p) / n) - z

    def root(a: float, b: float) -> float:
        p = brentq(excess, a, b, xtol=1e-14)
        assert isinstance(p, float)
        return p

    eps = 1e-15
    low = 0.0 if k == 0 else root(eps, min(phat, 1.0 - eps))
    high = 1.0 if k == n else root(max(phat, eps), 1.0 - eps)
    return low, high


# --- wilson_interval ----------------------------------------------------------------------------


def test_wilson_matches_published_table() -> None:
    k, n = np.array(list(PUBLISHED)).T
    low, high = wilson_interval(k, n)
    expected = np.array(list(PUBLISHED.values()))
    assert low.shape == high.shape == (len(PUBLISHED),)
    assert np.allclose(low, expected[:, 0], atol=5e-5, rtol=0.0)
    assert np.allclose(high, expected[:, 1], atol=5e-5, rtol=0.0)
    # Exact ends at 0/n and n/n.
    assert low[0] == 0.0 and high[3] == 1.0


@pytest.mark.parametrize("confidence", [0.8, 0.95, 0.99])
@pytest.mark.parametrize("k, n", [(0, 3), (1, 3), (2, 3), (3, 3), (7, 20), (81, 263), (1, 1)])
def test_wilson_equals_inverted_score_test(k: int, n: int, confidence: float) -> None:
    low, high = wilson_interval(k, n, confidence)
    assert low.shape == ()
    assert (float(low), float(high)) == pytest.approx(_score_inversion(k, n, confidence), abs=1e-10)


def test_wilson_broadcasts_and_empty_is_nan() -> None:
    low, high = wilson_interval(np.array([[0, 0], [2, 0]]), np.array([3, 0]))
    assert low.shape == (2, 2)
    assert np.isnan(low[:, 1]).all() and np.isnan(high[:, 1]).all()
    assert float(low[1, 0]) == pytest.approx(_score_inversion(2, 3, 0.95)[0], abs=1e-10)
    assert low[0, 0] == 0.0 and np.isfinite(high[0, 0])
    # Wider at higher confidence, narrower with more trials at the same share.
    assert wilson_interval(5, 10, 0.99)[0] < wilson_interval(5, 10, 0.9)[0]
    assert wilson_interval(50, 100)[0] > wilson_interval(5, 10)[0]


@pytest.mark.parametrize(
    "args, match",
    [
        ((-1, 10), "successes = -1.0"),
        ((3, [10, -2]), "trials = -2.0"),
        ((11, 10), "successes = 11.0 is not allowed; expected <= trials"),
        ((1.5, 10), "successes = 1.5"),
        ((1, np.nan), "trials = nan"),
        ((1, 10, 1.0), "confidence = 1.0"),
        ((1, 10, 0.0), "confidence = 0.0"),
        ((1, 10, 95), "confidence = 95.0"),
    ],
)
def test_wilson_rejects_bad_input_in_one_line(args: tuple, match: str) -> None:
    with pytest.raises(ConfigError, match=match) as info:
        wilson_interval(*args)
    assert "\n" not in str(info.value)


def test_wilson_error_on_large_array_stays_one_line() -> None:
    k = np.zeros(1000)
    k[500] = 7
    with pytest.raises(ConfigError) as info:
        wilson_interval(k, np.full(1000, 5))
    assert "\n" not in str(info.value) and "successes = 7.0" in str(info.value)


# --- success tables -----------------------------------------------------------------------------


def _seeded(n_seeds: int) -> pd.DataFrame:
    """:func:`_table` with ``n_seeds`` seeds; seed s of legpitch+10 plans one primitive fewer
    for s odd (so some ladders are solved by some seeds only)."""
    tables = []
    for seed in range(n_seeds):
        rows = []
        for v in N_PLANNED:
            for i in range(len(INCLINES_DEG)):
                for j in range(len(SPACINGS_M)):
                    n = N_PLANNED[v][i][j]
                    if v == "legpitch+10" and seed % 2 == 1:
                        n = max(n - 1, 0) if n <= 7 else n
                    rows.append(_row(v, i, j, n, seed))
        tables.append(pd.DataFrame(rows))
    return pd.concat(tables, ignore_index=True)


def test_variant_success_equals_hand_counts() -> None:
    table = variant_success(_seeded(3))
    # Hand counts of N_PLANNED: stock >= 7 at 3 ladders, >= 3 at 6, on every seed. legpitch+10:
    # seeds 0 and 2 as written (>= 7: 6, >= 3: 9); seed 1 one fewer (>= 7: 1 (the 9) + 0; the 7s
    # become 6; >= 3: the 9, 7s -> 6 (5 of them), 4 -> 3, 3s -> 2: 7).
    assert table["variant"].tolist() == ["stock", "legpitch+10"]
    assert table["n_runs"].tolist() == [36, 36]
    assert table["n_fully_solved"].tolist() == [9, 6 + 1 + 6]
    assert table["n_mounted"].tolist() == [18, 9 + 7 + 9]
    low, high = wilson_interval(np.array([9, 13]), 36)
    assert np.allclose(table["fully_solved_low"], low)
    assert np.allclose(table["fully_solved_high"], high)
    assert np.allclose(table["mounted_share"], [18 / 36, 25 / 36])


def test_ladder_success_counts_seeds_per_ladder() -> None:
    table = ladder_success(_seeded(2))
    assert len(table) == 2 * len(INCLINES_DEG) * len(SPACINGS_M)
    assert (table["n_runs"].to_numpy() == 2).all()
    per = table.set_index(["variant", "incline_deg", "rung_spacing_m"])
    # legpitch+10 at (70 deg, 27 cm) plans 7 on seed 0, 6 on seed 1: 1 of 2.
    cell = per.loc[("legpitch+10", 70.0, 0.27)]
    assert (cell["n_fully_solved"], cell["n_mounted"]) == (1, 2)
    assert cell["fully_solved_share"] == 0.5
    # The 9 (70 deg, 20 cm) stays fully solved on both seeds; stock 0 at (90, 35) never mounts.
    assert per.loc[("legpitch+10", 70.0, 0.20), "n_fully_solved"] == 2
    assert per.loc[("stock", 90.0, 0.35), "n_mounted"] == 0
    assert per.loc[("stock", 90.0, 0.35), "mounted_high"] == pytest.approx(
        _score_inversion(0, 2, 0.95)[1], abs=1e-10
    )
    # Totals agree with the per-variant table.
    totals = table.groupby("variant", sort=False)[["n_runs", "n_fully_solved"]].sum()
    assert totals.loc["legpitch+10", "n_fully_solved"] == 6 + 1


# --- summary and figure -------------------------------------------------------------------------


def _by_seeds(
    solved: dict[str, tuple[int, int]], mounted: dict[str, int] | None = None
) -> pd.DataFrame:
    """One ladder; per variant (k, n): n seeds of which the first k are fully solved, and the
    first ``mounted[variant]`` (default k) mounted."""
    m = mounted or {}
    rows = [
        _row(v, 0, 0, 7 if seed < k else 3 if seed < m.get(v, k) else 2, seed)
        for v, (k, n) in solved.items()
        for seed in range(n)
    ]
    return pd.DataFrame(rows)


def test_summary_says_when_variants_are_within_the_intervals() -> None:
    apart = summary_markdown(_by_seeds({"stock": (0, 20), "legpitch+10": (20, 20)}))
    within = summary_markdown(_by_seeds({"stock": (1, 3), "legpitch+10": (2, 3)}))
    for text in (apart, within):
        assert "## Success with 95% intervals" in text
    assert "| stock | 20 | 0/20 (0.0%) [0.0%, 16.1%] |" in apart
    assert "| legpitch+10 | 20 | 20/20 (100.0%) [83.9%, 100.0%] |" in apart
    assert (
        f"- legpitch+10 vs stock: fully solved 20/20 vs 0/20: {APART}; "
        f"mounted 20/20 vs 0/20: {APART}."
    ) in apart
    assert WITHIN not in apart
    assert (
        f"- legpitch+10 vs stock: fully solved 2/3 vs 1/3: {WITHIN}; mounted 2/3 vs 1/3: {WITHIN}."
    ) in within
    assert APART not in within
    # The same fully solved shares, the mounted ones apart: each outcome has its verdict.
    mixed = summary_markdown(
        _by_seeds({"stock": (1, 20), "legpitch+10": (2, 20)}, mounted={"legpitch+10": 20})
    )
    assert (
        f"- legpitch+10 vs stock: fully solved 2/20 vs 1/20: {WITHIN}; "
        f"mounted 20/20 vs 1/20: {APART}."
    ) in mixed
    # The section sits after the summary, before the variants, and links the figure.
    assert within.index("## Summary") < within.index("## Success") < within.index("## Variants")
    assert "![solved shares with intervals](intervals.png)" in within
    assert "intervals.png" not in summary_markdown(_table(), images=False)


def test_pairs_against_baseline_or_all() -> None:
    assert compared_pairs(["a", "stock", "b"]) == [("a", "stock"), ("b", "stock")]
    assert compared_pairs(["a", "b", "c"]) == [("a", "b"), ("a", "c"), ("b", "c")]
    assert compared_pairs(["a", "b"], baseline="b") == [("a", "b")]
    df = _by_seeds({"stock": (0, 20), "legpitch+10": (20, 20)})
    lines = intervals_markdown(
        df.assign(variant=np.where(df["variant"].to_numpy() == "stock", "s", "l"))
    )
    assert (
        f"- s vs l: fully solved 0/20 vs 20/20: {APART}; mounted 0/20 vs 20/20: {APART}." in lines
    )
    single = intervals_markdown(_by_seeds({"stock": (1, 3)}))
    assert "One variant: nothing to compare." in single


def test_intervals_png_shows_the_data(tmp_path: Path) -> None:
    a = imread(plot_intervals(_seeded(2), tmp_path / "a.png"))
    a_again = imread(plot_intervals(_seeded(2), tmp_path / "a_again.png"))
    b = imread(plot_intervals(_seeded(1), tmp_path / "b.png"))
    assert (tmp_path / "a.png").stat().st_size > 5_000
    assert a.std() > 0.05 and np.array_equal(a, a_again)
    assert a.shape == b.shape and np.abs(a - b).max() > 0.1
    with pytest.raises(ConfigError, match="variants = 'tall'"):
        plot_intervals(_table(), tmp_path / "c.png", variants=["tall"])
