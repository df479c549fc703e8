"""Design maps (issue 22, item 3) on synthetic results tables whose answers are known: the axes
found in a table, a pair map's cells against hand counts, the least change per ladder (solved
only from some value on, at stock, by none, not run, by any seed or a majority), the empty
section of a table without axes, and the written PNGs.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from matplotlib.image import imread

from ladderjax.errors import ConfigError
from ladderjax.report.design_maps import (
    LEAST_CHANGE_PNG,
    design_axes,
    design_section,
    least_change,
    least_change_table,
    pair_grid,
    pair_png_name,
    reference_variant,
    write_design_maps,
)
from ladderjax.report.table import BLOCKING_CONSTRAINTS
from ladderjax.variants.hardware import HardwareVariant, parameter_values

STOCK = parameter_values(HardwareVariant())  # every variant column at its stock value
INCLINES_DEG = (70.0, 80.0, 90.0)
SPACINGS_M = (0.20, 0.30)
LADDERS = list(itertools.product(INCLINES_DEG, SPACINGS_M))

# n_planned of a run: (variant parameters, incline, spacing, seed) -> primitives planned.
Rule = Callable[[dict[str, float], float, float, int], int]


def _row(name: str, params: dict[str, float], incline: float, spacing: float, seed: int, n: int):
    return {
        "variant": name,
        **STOCK,
        **params,
        "incline_deg": incline,
        "rung_spacing_m": spacing,
        "seed": seed,
        "n_planned": n,
        "mounted": n >= 3,
        "fully_solved": n >= 7,
        "plan_time_s": 1.0,
        "attempts": 1,
        "blocking_primitive": "" if n >= 7 else "moveLHand",
        "blocking_stage": "" if n >= 7 else "destination",
        "blocking_constraint": "" if n >= 7 else "joint_limit",
        "blocking_detail": "",
        **{f"rejected_{c}": 0 for c in BLOCKING_CONSTRAINTS},
        "plan_path": "",
    }


def _name(params: dict[str, float]) -> str:
    return "_".join(f"{k[:4]}{v:g}" for k, v in params.items()) or "stock"


def _table(
    variants: list[dict[str, float]],
    rule: Rule,
    seeds: int = 1,
    ladders: list[tuple[float, float]] | None = None,
) -> pd.DataFrame:
    rows = [
        _row(_name(p), p, incline, spacing, seed, rule(p, incline, spacing, seed))
        for p in variants
        for incline, spacing in ladders or LADDERS
        for seed in range(seeds)
    ]
    return pd.DataFrame(rows)


def _product(**axes: list[float]) -> list[dict[str, float]]:
    names = list(axes)
    return [dict(zip(names, point, strict=True)) for point in itertools.product(*axes.values())]


# --- axes -------------------------------------------------------------------------------------


def test_axes_are_the_parameters_that_vary() -> None:
    variants = _product(leg_pitch_extra_deg=[20.0, 0.0, 10.0], shin_thickness_delta_m=[0.0, -0.01])
    axes = design_axes(_table(variants, lambda p, a, s, k: 7))
    assert [a.field for a in axes] == ["leg_pitch_extra_deg", "shin_thickness_delta_m"]
    assert axes[0].values.tolist() == [0.0, 10.0, 20.0]  # ascending
    assert axes[1].values.tolist() == [-0.01, 0.0]
    assert [a.stock for a in axes] == [0.0, 0.0]
    assert all(a.followers == () for a in axes)


def test_axes_of_hand_made_variants_and_followers() -> None:
    # The paper's three variants (an old table, no axes config): two axes, 3 of their 4 points.
    old = [{}, {"leg_pitch_extra_deg": 10.0}, {"shin_thickness_delta_m": -0.015}]
    axes = design_axes(_table(old, lambda p, a, s, k: 7))
    assert [(a.field, a.values.tolist()) for a in axes] == [
        ("leg_pitch_extra_deg", [0.0, 10.0]),
        ("shin_thickness_delta_m", [-0.015, 0.0]),
    ]
    # The thumb following a finger-torque axis is not an axis of its own.
    fingers = [{"finger_torque_nm": f, "thumb_torque_nm": f} for f in (0.8, 2.0, 4.0)]
    axes = design_axes(_table(fingers, lambda p, a, s, k: 7))
    assert [(a.field, a.followers, a.stock) for a in axes] == [
        ("finger_torque_nm", ("thumb_torque_nm",), 0.8)
    ]
    # A single variant: no axis.
    assert design_axes(_table([{}], lambda p, a, s, k: 7)) == []


# --- pair maps --------------------------------------------------------------------------------


def _three_axis_rule(p: dict[str, float], incline: float, spacing: float, seed: int) -> int:
    """Some pattern depending on every axis, the ladder and the seed."""
    score = p["leg_pitch_extra_deg"] / 10.0 - 100.0 * p["shin_thickness_delta_m"]
    score += p["finger_torque_nm"] / 4.0 + seed - (incline - 70.0) / 10.0 + 3.0 * spacing
    return 7 if score >= 1.5 else 4 if score >= 0.5 else 1


def test_pair_cells_equal_hand_counts() -> None:
    legs, shins, fingers = [0.0, 10.0], [0.0, -0.01, -0.02], [0.8, 4.0]
    variants = _product(
        leg_pitch_extra_deg=legs, shin_thickness_delta_m=shins, finger_torque_nm=fingers
    )
    df = _table(variants, _three_axis_rule, seeds=2)
    grid = pair_grid(df, "leg_pitch_extra_deg", "shin_thickness_delta_m")
    assert grid.values_a.tolist() == [0.0, 10.0]
    assert grid.values_b.tolist() == [-0.02, -0.01, 0.0]
    mounted = pair_grid(df, "leg_pitch_extra_deg", "shin_thickness_delta_m", "mounted")
    for a, leg in enumerate(grid.values_a):
        for b, shin in enumerate(grid.values_b):
            # By hand: every finger value x ladder x seed of this (leg, shin).
            counts = [
                _three_axis_rule(
                    {
                        "leg_pitch_extra_deg": leg,
                        "shin_thickness_delta_m": shin,
                        "finger_torque_nm": f,
                    },
                    incline,
                    spacing,
                    seed,
                )
                for f in fingers
                for incline, spacing in LADDERS
                for seed in range(2)
            ]
            assert grid.n[a, b] == mounted.n[a, b] == len(counts) == 2 * 6 * 2
            assert grid.k[a, b] == sum(c >= 7 for c in counts)
            assert mounted.k[a, b] == sum(c >= 3 for c in counts)
            assert grid.share[a, b] == pytest.approx(grid.k[a, b] / len(counts))
    # The hand count of one cell, written out: leg 0, shin 0, so score = f/4 + seed - (i-70)/10
    # + 3 s >= 1.5; f = 0.8: seed 0 never (at most 0.2 + 0.9), seed 1 at (70, *); f = 4: seed 0
    # at (70, *), seed 1 at (70, *) and (80, *).
    assert grid.k[0, 2] == 0 + 2 + 2 + 4
    # A combination no variant has is empty, not zero.
    df_old = _table(
        [{}, {"leg_pitch_extra_deg": 10.0}, {"shin_thickness_delta_m": -0.015}],
        lambda p, a, s, k: 7,
    )
    old = pair_grid(df_old, "leg_pitch_extra_deg", "shin_thickness_delta_m")
    assert old.n.tolist() == [[6, 6], [0, 6]]
    assert np.isnan(old.share[1, 0]) and old.share[0, 0] == 1.0


def test_pair_grid_rejects_bad_fields() -> None:
    variants = _product(leg_pitch_extra_deg=[0.0, 10.0], shin_thickness_delta_m=[0.0, -0.01])
    df = _table(variants, lambda p, a, s, k: 7)
    with pytest.raises(ConfigError, match="finger_torque_nm"):
        pair_grid(df, "finger_torque_nm", "leg_pitch_extra_deg")
    with pytest.raises(ConfigError, match="field_b"):
        pair_grid(df, "leg_pitch_extra_deg", "leg_pitch_extra_deg")


# --- least change -----------------------------------------------------------------------------

LEGS = [0.0, 5.0, 10.0, 15.0, 20.0]
SHINS = [0.0, -0.01, -0.02, -0.03]


def _ladder_rule(p: dict[str, float], incline: float, spacing: float, seed: int) -> int:
    """Known least changes, ladder by ladder (leg pitch l in deg, shin s in m):

    (70, 0.2) solved at stock: least change 0 on both axes.
    (70, 0.3) solved only at l >= 10 (any shin): leg 10; shin: none (at l = 0).
    (80, 0.2) solved only at s <= -0.02 (any leg): shin -0.02; leg: none.
    (80, 0.3) solved at l = 5 or 15 only, with s = 0: leg 5; shin: none.
    (90, 0.2) never solved: none on both.
    (90, 0.3) solved only with both l >= 10 and s <= -0.01: none on both lines.
    """
    leg, shin = p["leg_pitch_extra_deg"], p["shin_thickness_delta_m"]
    solved = {
        (70.0, 0.2): True,
        (70.0, 0.3): leg >= 10.0,
        (80.0, 0.2): shin <= -0.02 + 1e-12,
        (80.0, 0.3): leg in (5.0, 15.0) and shin == 0.0,
        (90.0, 0.2): False,
        (90.0, 0.3): leg >= 10.0 and shin <= -0.01 + 1e-12,
    }[(incline, spacing)]
    return 7 if solved else 5


EXPECTED_LEG = {(70.0, 0.2): 0.0, (70.0, 0.3): 10.0, (80.0, 0.3): 5.0}
EXPECTED_SHIN = {(70.0, 0.2): 0.0, (80.0, 0.2): -0.02}


def _expected(expected: dict[tuple[float, float], float]) -> np.ndarray:
    grid = np.full((len(INCLINES_DEG), len(SPACINGS_M)), np.nan)
    for (incline, spacing), value in expected.items():
        grid[INCLINES_DEG.index(incline), SPACINGS_M.index(spacing)] = value
    return grid


def test_least_change_per_ladder() -> None:
    variants = _product(leg_pitch_extra_deg=LEGS, shin_thickness_delta_m=SHINS)
    df = _table(variants, _ladder_rule)
    assert reference_variant(df) == _name(
        {"leg_pitch_extra_deg": 0.0, "shin_thickness_delta_m": 0.0}
    )
    leg = least_change(df, "leg_pitch_extra_deg")
    assert leg.held == {"shin_thickness_delta_m": 0.0}
    assert leg.values.tolist() == LEGS
    np.testing.assert_array_equal(leg.value, _expected(EXPECTED_LEG))
    np.testing.assert_array_equal(leg.change, _expected(EXPECTED_LEG))
    assert leg.ran.all()
    assert leg.unsolved.tolist() == [[False, False], [True, False], [True, True]]
    shin = least_change(df, "shin_thickness_delta_m")
    assert shin.held == {"leg_pitch_extra_deg": 0.0}
    np.testing.assert_allclose(shin.value, _expected(EXPECTED_SHIN))
    assert shin.unsolved.tolist() == [[False, True], [False, True], [True, True]]

    table = least_change_table(df)
    assert len(table) == 6
    row = table.loc[(table["incline_deg"] == 70.0) & (table["rung_spacing_m"] == 0.3)].iloc[0]
    assert row["leg_pitch_extra_deg"] == 10.0
    assert np.isnan(row["shin_thickness_delta_m"]) and bool(row["shin_thickness_delta_m_ran"])


def test_least_change_from_a_nonzero_stock_and_not_run_ladders() -> None:
    # Finger torque (stock 0.8) without a stock-valued variant: changes from 0.8; the ladder
    # (90, 0.3) is not run by any variant; (90, 0.2) only at 10 N m.
    def rule(p: dict[str, float], incline: float, spacing: float, seed: int) -> int:
        need = {(70.0, 0.2): 2.0, (70.0, 0.3): 4.0, (80.0, 0.2): 99.0, (80.0, 0.3): 1.0}
        return 7 if p["finger_torque_nm"] >= need.get((incline, spacing), 10.0) else 4

    variants = [{"finger_torque_nm": f} for f in (1.0, 2.0, 4.0, 10.0)]
    df = _table(variants, rule, ladders=LADDERS[:-1])
    lc = least_change(df, "finger_torque_nm")
    assert lc.held == {}
    expected = _expected({(70.0, 0.2): 2.0, (70.0, 0.3): 4.0, (80.0, 0.3): 1.0, (90.0, 0.2): 10.0})
    np.testing.assert_allclose(lc.value, expected)
    np.testing.assert_allclose(lc.change, expected - 0.8)
    assert lc.ran.tolist() == [[True, True], [True, True], [True, False]]
    assert lc.unsolved.tolist() == [[False, False], [True, False], [False, False]]


def test_least_change_any_seed_or_majority() -> None:
    # On (70, 0.2): leg 5 solves in 1 of 3 seeds, leg 10 in 2 of 3, leg 20 in 3 of 3.
    def rule(p: dict[str, float], incline: float, spacing: float, seed: int) -> int:
        solving_seeds = {0.0: 0, 5.0: 1, 10.0: 2, 20.0: 3}[p["leg_pitch_extra_deg"]]
        return 7 if seed < solving_seeds and (incline, spacing) == (70.0, 0.2) else 3

    variants = [{"leg_pitch_extra_deg": v} for v in (0.0, 5.0, 10.0, 20.0)]
    df = _table(variants, rule, seeds=3)
    assert least_change(df, "leg_pitch_extra_deg").value[0, 0] == 5.0
    assert least_change(df, "leg_pitch_extra_deg", "majority").value[0, 0] == 10.0
    assert np.isnan(least_change(df, "leg_pitch_extra_deg").value[0, 1])
    with pytest.raises(ConfigError, match="solved_in"):
        least_change(df, "leg_pitch_extra_deg", "all")  # type: ignore[arg-type]


def test_least_change_tie_goes_to_the_larger_value() -> None:
    def rule(p: dict[str, float], incline: float, spacing: float, seed: int) -> int:
        return 7 if p["leg_pitch_extra_deg"] != 0.0 else 0

    df = _table([{"leg_pitch_extra_deg": v} for v in (-5.0, 0.0, 5.0)], rule)
    assert (least_change(df, "leg_pitch_extra_deg").value == 5.0).all()


# --- section and figures ----------------------------------------------------------------------


def test_section_is_empty_without_axes(tmp_path: Path) -> None:
    df = _table([{}], lambda p, a, s, k: 7, seeds=2)
    assert design_section(df, tmp_path / "out") == ""
    assert not (tmp_path / "out").exists()


def _png_ok(path: Path) -> None:
    assert path.is_file() and path.stat().st_size > 1000
    image = imread(path)
    assert image.ndim == 3 and image.shape[0] > 100 and image.shape[1] > 100
    assert float(np.std(image[..., :3])) > 0.01  # not blank


def test_section_writes_the_figures(tmp_path: Path) -> None:
    variants = _product(leg_pitch_extra_deg=LEGS, shin_thickness_delta_m=SHINS)
    df = _table(variants, _ladder_rule, seeds=2)
    text, written = write_design_maps(df, tmp_path)
    pair_png = pair_png_name("leg_pitch_extra_deg", "shin_thickness_delta_m")
    assert pair_png == "design_map_legpitch_knees.png"
    assert [p.name for p in written] == [pair_png, LEAST_CHANGE_PNG]
    for path in written:
        _png_ok(path)
    assert text.startswith("\n## Design maps\n") and text.endswith("\n")
    assert f"]({pair_png})" in text and f"]({LEAST_CHANGE_PNG})" in text
    # The least-change table's rows, in words.
    assert "| 70 | 30 | +10 | none |" in text
    assert "| 80 | 20 | none | -2 |" in text
    assert "| 70 | 20 | 0 | 0 |" in text
    assert design_section(df, tmp_path / "again") == text
    assert sorted(p.name for p in (tmp_path / "again").iterdir()) == sorted(
        [pair_png, LEAST_CHANGE_PNG]
    )


def test_section_of_one_axis_and_of_three(tmp_path: Path) -> None:
    def rule(p: dict[str, float], incline: float, spacing: float, seed: int) -> int:
        return 7 if p["finger_torque_nm"] >= 4.0 or incline < 75.0 else 2

    one = _table([{"finger_torque_nm": f} for f in (0.8, 4.0)], rule, ladders=LADDERS[:-1])
    text, written = write_design_maps(one, tmp_path / "one")
    assert [p.name for p in written] == [LEAST_CHANGE_PNG]
    _png_ok(written[0])
    assert "no pair of axes" in text
    assert "| 80 | 20 | +3.2 (= 4) |" in text and "| 90 | 30 | not run |" in text

    variants = _product(
        leg_pitch_extra_deg=[0.0, 10.0],
        shin_thickness_delta_m=[0.0, -0.01],
        finger_torque_nm=[0.8, 4.0],
    )
    _, written = write_design_maps(_table(variants, _three_axis_rule), tmp_path / "three")
    assert [p.name for p in written] == [
        "design_map_legpitch_knees.png",
        "design_map_legpitch_fingers.png",
        "design_map_knees_fingers.png",
        LEAST_CHANGE_PNG,
    ]
    for path in written:
        _png_ok(path)
