"""The report of a sweep's results table: schema checks, summary and attribution counts against
hand counts, heatmap images, the report folder, and the notebook executed end to end.

Every table here is synthetic and built in this file: 4 inclines x 3 rung spacings x 2 variants,
with the primitives planned per ladder written out below as literal matrices (and, for the
physics columns of ``sweep --validate``, the primitives completed in physics).
"""

from __future__ import annotations

from pathlib import Path

import nbformat
import numpy as np
import pandas as pd
import pytest
from jupyter_client.kernelspec import KernelSpecManager
from matplotlib.image import imread
from nbclient import NotebookClient

from ladderjax import cli
from ladderjax.errors import ConfigError
from ladderjax.report import (
    NO_PLAN,
    PHYSICS_COLUMNS,
    PHYSICS_SUMMARY_COLUMNS,
    PRIMITIVE_NAMES,
    RESULT_COLUMNS,
    SUMMARY_COLUMNS,
    UNATTRIBUTED,
    attribution_table,
    heatmap_grid,
    merge_results,
    plot_heatmaps,
    read_results,
    summary_markdown,
    summary_table,
    validate_results,
    write_report,
    write_results,
)
from ladderjax.report.table import BLOCKING_CONSTRAINTS, GRIP_COLUMNS, N_FULL_CYCLE, N_MOUNT

NOTEBOOK = Path(__file__).resolve().parents[1] / "notebooks" / "heatmaps.ipynb"

INCLINES_DEG = (70.0, 77.0, 84.0, 90.0)
SPACINGS_M = (0.20, 0.27, 0.35)
# Primitives planned per ladder: rows = inclines, columns = spacings. 9 = two rungs beyond the
# first cycle (clipped to 7 in the heatmaps); the stock 0 at (90 deg, 35 cm) has no blocking entry.
N_PLANNED = {
    "stock": [[7, 7, 3], [7, 5, 2], [3, 2, 0], [1, 0, 0]],
    "legpitch+10": [[9, 7, 7], [7, 7, 4], [7, 3, 1], [3, 2, 0]],
}
PARAMS = {
    "stock": {"leg_pitch_extra_deg": 0.0},
    "legpitch+10": {"leg_pitch_extra_deg": 10.0},
}
STOCK_PARAMS = {
    "leg_pitch_extra_deg": 0.0,
    "shin_thickness_delta_m": 0.0,
    "finger_torque_nm": 0.8,
    "thumb_torque_nm": 1.6,
    "friction": 0.4,
    "joint_torque_scale": 1.0,
    "torso_payload_kg": 0.0,
}


def _constraint(i: int, j: int) -> str:
    """The synthetic blocking constraint of a failed ladder (row i, column j)."""
    if j == 2:
        return "env_collision"
    return "equilibrium" if i >= 2 else "joint_limit"


def _row(variant: str, i: int, j: int, n: int, seed: int = 0) -> dict[str, object]:
    failed = n < 7
    unattributed = variant == "stock" and (i, j) == (3, 2)
    constraint = _constraint(i, j) if failed and not unattributed else ""
    if n > 7:
        constraint = "contact"  # a failure after the first cycle: not counted as a failure
    detail = {"env_collision": "Body_RKP_shin0 / ladder_rung2", "": ""}.get(constraint, "RHP")
    return {
        "variant": variant,
        **STOCK_PARAMS,
        **PARAMS[variant],
        "incline_deg": INCLINES_DEG[i],
        "rung_spacing_m": SPACINGS_M[j],
        "seed": seed,
        "n_planned": n,
        "mounted": n >= 3,
        "fully_solved": n >= 7,
        "plan_time_s": 0.5 + 0.25 * i + 0.1 * j + 0.01 * n,
        "attempts": 1 + i + j,
        "blocking_primitive": (PRIMITIVE_NAMES[n] if n < 7 else "moveLHand") if constraint else "",
        "blocking_stage": "destination" if constraint else "",
        "blocking_constraint": constraint,
        "blocking_detail": detail,
        **{f"rejected_{c}": (3 + i if c == constraint else j) for c in BLOCKING_CONSTRAINTS},
        "plan_path": f"plans/{variant}_{i}_{j}_{seed}.npz",
    }


def _table(variants: tuple[str, ...] = ("stock", "legpitch+10")) -> pd.DataFrame:
    rows = [
        _row(v, i, j, N_PLANNED[v][i][j])
        for v in variants
        for i in range(len(INCLINES_DEG))
        for j in range(len(SPACINGS_M))
    ]
    return pd.DataFrame(rows)


def _cells(variant: str) -> list[tuple[int, int, int]]:
    return [(i, j, n) for i, row in enumerate(N_PLANNED[variant]) for j, n in enumerate(row)]


@pytest.fixture
def results() -> pd.DataFrame:
    return _table()


def _error_line(df: pd.DataFrame) -> str:
    with pytest.raises(ConfigError) as info:
        validate_results(df)
    message = str(info.value)
    assert "\n" not in message
    return message


# --- schema -------------------------------------------------------------------------------------


def test_schema_columns_match_fixture(results: pd.DataFrame) -> None:
    assert [c.name for c in RESULT_COLUMNS if not c.optional] == list(results.columns)
    # The optional groups: the physics columns (sweep --validate), the grip protocol's.
    assert [c for c in RESULT_COLUMNS if c.optional] == [*PHYSICS_COLUMNS, *GRIP_COLUMNS]


def test_the_tables_scale_is_the_planners_primitives() -> None:
    """The table's primitive names and its mount / full-climb counts are the planner's."""
    from ladderjax.planner.primitives import CLIMB, MOUNT, PRIMITIVES

    assert tuple(p.name for p in PRIMITIVES) == PRIMITIVE_NAMES
    assert (len(MOUNT), len(MOUNT) + len(CLIMB)) == (N_MOUNT, N_FULL_CYCLE)


def test_validate_accepts_and_fixes_dtypes(results: pd.DataFrame) -> None:
    results["incline_deg"] = results["incline_deg"].astype("int64")
    results["seed"] = results["seed"].astype("float64")
    table = validate_results(results)
    assert table["incline_deg"].dtype == np.float64
    assert table["seed"].dtype == np.int64
    assert table["mounted"].dtype == np.bool_
    assert len(table) == 24


@pytest.mark.parametrize("name", ["variant", "n_planned", "blocking_constraint", "plan_path"])
def test_validate_rejects_missing_column(results: pd.DataFrame, name: str) -> None:
    message = _error_line(results.drop(columns=[name]))
    assert f"results.{name}" in message and "missing" in message


@pytest.mark.parametrize(
    ("name", "values"),
    [
        ("n_planned", "seven"),
        ("friction", "0.4"),
        ("mounted", 1),
        ("variant", 3),
        ("seed", 0.5),
        ("incline_deg", np.inf),
    ],
)
def test_validate_rejects_wrong_dtype(results: pd.DataFrame, name: str, values: object) -> None:
    results[name] = values
    assert f"results.{name}" in _error_line(results)


def test_validate_rejects_inconsistent_values(results: pd.DataFrame) -> None:
    bad = results.copy()
    bad.loc[bad["n_planned"] == 0, "mounted"] = True
    assert "results.mounted" in _error_line(bad)
    bad = results.copy()
    bad.loc[0, "blocking_constraint"] = "collision"
    assert "results.blocking_constraint" in _error_line(bad)
    assert "'collision'" in _error_line(bad)
    bad = results.copy()
    bad.loc[0, "blocking_stage"] = "ik"
    assert "results.blocking_stage" in _error_line(bad)
    assert "seed" in _error_line(pd.concat([results, results.iloc[:1]]))
    bad = results.copy()
    bad.loc[0, "friction"] = 2.0
    assert "results.friction" in _error_line(bad)
    bad = results.copy()
    bad.loc[0, "n_planned"] = -1
    assert "results.n_planned" in _error_line(bad)


@pytest.mark.parametrize("suffix", [".parquet", ".csv"])
def test_results_round_trip(results: pd.DataFrame, tmp_path: Path, suffix: str) -> None:
    path = write_results(results, tmp_path / "sub" / f"results{suffix}")
    back = read_results(path)
    pd.testing.assert_frame_equal(back, validate_results(results))
    n_empty = int(np.sum(results["blocking_constraint"].to_numpy() == ""))
    assert n_empty == 9 and int(np.sum(back["blocking_constraint"].to_numpy() == "")) == n_empty


def _seed_table(seed: int) -> pd.DataFrame:
    df = _table()
    df["seed"] = seed
    df["plan_path"] = [p.replace("_0.npz", f"_{seed}.npz") for p in df["plan_path"]]
    return df


def test_merged_results_are_one_table_with_plans_found_from_the_first_folder(
    tmp_path: Path,
) -> None:
    """Seed 0 in one sweep folder, seed 1 in another (``sweep --first-seed 1``): merged, the rows
    are both tables', the second's plan paths rebased onto the first folder, and the report's
    drill-down links the second folder's plans; a problem in both folders is refused."""
    first, second = tmp_path / "seed0", tmp_path / "more" / "seed1"
    write_results(_seed_table(0), first / "results.csv")
    write_results(_seed_table(1), second / "results.parquet")
    plan = second / "plans" / "stock_0_0_1.json"
    plan.parent.mkdir(parents=True)
    plan.write_text("{}")
    merged = merge_results([first / "results.csv", second / "results.parquet"])
    assert len(merged) == 2 * len(_table())
    assert sorted(set(merged["seed"])) == [0, 1]
    ones = merged[merged["seed"] == 1]
    assert set(ones["plan_path"]) == {f"../more/seed1/{p}" for p in _seed_table(1)["plan_path"]}
    assert (first / ones["plan_path"].iloc[0]).parent.resolve() == plan.parent.resolve()
    zeros = pd.DataFrame(merged[merged["seed"] == 0]).reset_index(drop=True)
    pd.testing.assert_frame_equal(zeros, read_results(first / "results.csv"))

    paths = write_report([first / "results.csv", second / "results.parquet"], tmp_path / "rep")
    summary = next(p for p in paths if p.name == "summary.md").read_text()
    assert "(../more/seed1/plans/stock_0_0_1.json)" in summary
    assert "seed0/results.csv + " in summary
    # The command line: folders, the report beside the first by default.
    assert cli.main(["report", str(first), str(second)]) == 0
    assert "(../../more/seed1/plans/stock_0_0_1.json)" in (first / "report/summary.md").read_text()

    write_results(_seed_table(0), tmp_path / "again" / "results.csv")
    with pytest.raises(ConfigError, match="one row per key") as info:
        merge_results([first / "results.csv", tmp_path / "again" / "results.csv"])
    assert "\n" not in str(info.value)
    with pytest.raises(ConfigError, match="at least one"):
        merge_results([])


def test_report_of_an_unfinished_sweep_reads_its_committed_chunks(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A sweep folder with committed chunks but no table yet (a sweep cut off): ``report``
    writes their rows as ``results_partial.csv`` (said in one line) and reports them; with more
    chunks the next report sees them too; a folder with neither is one error line."""
    from ladderjax.sweep.store import write_chunk

    rows = _table().to_dict("records")
    folder = tmp_path / "cut"
    write_chunk(folder, rows[:5], key=0)
    assert cli.main(["report", str(folder)]) == 0
    assert "no table yet" in capsys.readouterr().err
    partial = read_results(folder / cli.PARTIAL_TABLE)
    first_five = validate_results(_table().iloc[:5].reset_index(drop=True))
    pd.testing.assert_frame_equal(partial, first_five)
    assert (folder / "report" / "summary.md").is_file()
    write_chunk(folder, rows[5:], key=5)
    assert cli.main(["report", str(folder)]) == 0
    again = read_results(folder / cli.PARTIAL_TABLE)
    pd.testing.assert_frame_equal(again, validate_results(_table()))
    capsys.readouterr()
    (tmp_path / "empty").mkdir()
    assert cli.main(["report", str(tmp_path / "empty")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "committed chunks" in err


def test_read_results_rejects_bad_paths(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match=r"results path .*\.parquet or \.csv"):
        read_results(tmp_path / "results.json")
    with pytest.raises(ConfigError, match="existing file"):
        read_results(tmp_path / "missing.parquet")
    (tmp_path / "short.csv").write_text("variant,seed\nstock,0\n")
    with pytest.raises(ConfigError, match=r"short\.csv: results\.leg_pitch_extra_deg"):
        read_results(tmp_path / "short.csv")


# --- summary and attribution against hand counts -------------------------------------------------


def test_summary_equals_hand_counts(results: pd.DataFrame) -> None:
    summary = summary_table(results).set_index("variant")
    assert list(summary.index) == ["stock", "legpitch+10"]
    for variant in N_PLANNED:
        ns = [n for _, _, n in _cells(variant)]
        full = sum(1 for n in ns if n >= 7)
        mounted = sum(1 for n in ns if n >= 3)
        row = summary.loc[variant]
        assert (row["n_ladders"], row["n_seeds"], row["n_runs"]) == (12, 1, 12)
        assert row["n_fully_solved"] == full and row["n_mounted"] == mounted
        assert row["fully_solved_pct"] == pytest.approx(100.0 * full / 12)
        assert row["mounted_pct"] == pytest.approx(100.0 * mounted / 12)
        assert row["mean_n_planned"] == pytest.approx(sum(ns) / 12)
    # stock: 3 of 12 fully solved, 6 of 12 mounted; legpitch+10: 6 and 9.
    assert summary.loc["stock", "n_fully_solved"] == 3
    assert summary.loc["legpitch+10", "n_mounted"] == 9
    text = summary_markdown(results)
    assert "| stock | 12 | 3/12 (25.0%) | 6/12 (50.0%) |" in text
    assert "| legpitch+10 | 12 | 6/12 (50.0%) | 9/12 (75.0%) |" in text
    assert "![heatmaps](heatmaps.png)" in text and "![attribution](attribution.png)" in text


def test_attribution_equals_hand_counts(results: pd.DataFrame) -> None:
    by_constraint = attribution_table(results, "constraint")
    by_primitive = attribution_table(results, "primitive")
    for variant in N_PLANNED:
        expected_c: dict[str, int] = {}
        expected_p: dict[str, int] = {}
        failed = 0
        for i, j, n in _cells(variant):
            if n >= 7:
                continue
            failed += 1
            unattributed = variant == "stock" and (i, j) == (3, 2)
            c = UNATTRIBUTED if unattributed else _constraint(i, j)
            p = UNATTRIBUTED if unattributed else PRIMITIVE_NAMES[n]
            expected_c[c] = expected_c.get(c, 0) + 1
            expected_p[p] = expected_p.get(p, 0) + 1
        rows_c = by_constraint[by_constraint["variant"] == variant]
        rows_p = by_primitive[by_primitive["variant"] == variant]
        got_c = dict(zip(rows_c["blocking_constraint"], rows_c["n_blocked"], strict=True))
        got_p = dict(zip(rows_p["blocking_primitive"], rows_p["n_blocked"], strict=True))
        got_c = {c: n for c, n in got_c.items() if n}
        got_p = {p: n for p, n in got_p.items() if n}
        assert got_c == expected_c
        assert got_p == expected_p
        assert set(rows_c["n_failed"]) == {failed} and set(rows_c["n_runs"]) == {12}
    # Zeros are kept (tidy: every variant x category) and the 'contact' failure of the run that
    # planned 9 (after the first cycle) is not counted.
    assert len(by_constraint) == 2 * by_constraint["blocking_constraint"].nunique()
    assert "contact" not in set(by_constraint["blocking_constraint"])
    assert list(by_constraint["blocking_constraint"])[-1] == UNATTRIBUTED
    with pytest.raises(ConfigError, match="by = 'rung'"):
        attribution_table(results, "rung")  # type: ignore[arg-type]


# --- heatmaps ------------------------------------------------------------------------------------


def test_heatmap_grid_means_seeds_and_clips(results: pd.DataFrame) -> None:
    second = results.copy()
    second["seed"] = 1
    second["n_planned"] = np.minimum(second["n_planned"] + 1, 7)
    second["mounted"] = second["n_planned"] >= 3
    second["fully_solved"] = second["n_planned"] >= 7
    grid = heatmap_grid(pd.concat([results, second]), "legpitch+10")
    assert grid.incline_deg.tolist() == list(INCLINES_DEG)
    assert np.allclose(grid.rung_spacing_cm, [20.0, 27.0, 35.0])
    n = np.array(N_PLANNED["legpitch+10"], dtype=float)
    assert np.allclose(grid.n_planned, (np.minimum(n, 7) + np.minimum(n + 1, 7)) / 2)
    assert (grid.n_seeds, grid.n_clipped) == (2, 1)
    with pytest.raises(ConfigError, match="variants = 'tall'"):
        heatmap_grid(results, "tall")


def test_heatmap_pngs_show_the_data(results: pd.DataFrame, tmp_path: Path) -> None:
    both = plot_heatmaps(results, tmp_path / "both.png", difference=True, annotate=True)
    assert both.stat().st_size > 5_000
    stock = results.loc[results["variant"].to_numpy() == "stock"]
    other = results.loc[results["variant"].to_numpy() == "legpitch+10"].assign(variant="stock")
    other = other.assign(**STOCK_PARAMS)
    a = imread(plot_heatmaps(stock, tmp_path / "a.png"))
    a_again = imread(plot_heatmaps(stock, tmp_path / "a_again.png"))
    b = imread(plot_heatmaps(other, tmp_path / "b.png"))
    assert (tmp_path / "a.png").stat().st_size > 5_000
    assert a.shape == b.shape and a.std() > 0.05
    assert np.array_equal(a, a_again)
    assert np.abs(a - b).max() > 0.1 and (np.abs(a - b).max(axis=-1) > 0.1).mean() > 0.01
    with pytest.raises(ConfigError, match="baseline = 'stock'"):
        plot_heatmaps(other.assign(variant="x"), tmp_path / "c.png", difference=True)


def test_write_report(results: pd.DataFrame, tmp_path: Path) -> None:
    path = write_results(results, tmp_path / "results.parquet")
    written = write_report(path, tmp_path / "report")
    assert [p.name for p in written] == [
        "heatmaps.png",
        "intervals.png",
        "attribution.png",
        "summary.md",
    ]
    assert all(p.is_file() and p.stat().st_size > 1_000 for p in written)
    text = written[-1].read_text()
    assert str(path) in text and "| legpitch+10 | 10 |" in text


# --- physics columns (sweep --validate) -----------------------------------------------------------

# Primitives completed in physics per ladder (<= N_PLANNED; 0 where nothing was planned).
PHYSICS_COMPLETED = {
    "stock": [[2, 7, 3], [1, 5, 0], [3, 0, 0], [1, 0, 0]],
    "legpitch+10": [[9, 4, 7], [2, 7, 4], [0, 3, 1], [1, 2, 0]],
}


def _physics_table() -> pd.DataFrame:
    """The table of :func:`_table` with the physics columns of a validated sweep."""
    df = _table()
    rows = []
    for r in df.itertuples(index=False):
        i, j = INCLINES_DEG.index(r.incline_deg), SPACINGS_M.index(r.rung_spacing_m)
        n, done = int(r.n_planned), PHYSICS_COMPLETED[str(r.variant)][i][j]
        assert done <= n
        success = n > 0 and done == n
        fell = n > 0 and not success and (i + j) % 2 == 0
        if n == 0:
            reason = NO_PLAN
        elif success:
            reason = ""
        else:
            reason = f"{(PRIMITIVE_NAMES * 2)[done]}[0]: left_hand slipped 0.1 m (> 0.03 m)"
        rows.append(
            {
                "physics_completed": done,
                "physics_success": success,
                "physics_reason": reason,
                "physics_fell": fell,
                "physics_diverged": False,
                "physics_peak_torque_fraction": 0.1 * (i + j) + 0.05 if n else np.nan,
            }
        )
    return pd.concat([df, pd.DataFrame(rows)], axis=1)


def _physics_cells(variant: str) -> list[tuple[int, int]]:
    """(planned, completed) of each ladder of ``variant``."""
    return [
        (n, PHYSICS_COMPLETED[variant][i][j])
        for i, row in enumerate(N_PLANNED[variant])
        for j, n in enumerate(row)
    ]


def test_physics_columns_are_optional_as_a_group(tmp_path: Path) -> None:
    physics = _physics_table()
    table = validate_results(physics)
    assert table["physics_completed"].dtype == np.int64
    assert table["physics_success"].dtype == np.bool_
    assert np.isnan(table["physics_peak_torque_fraction"]).sum() == 4  # the n_planned 0 runs
    assert "physics_completed" not in validate_results(_table()).columns  # plain: still valid
    message = _error_line(physics.drop(columns=["physics_fell"]))
    assert "results.physics_fell" in message and "missing" in message
    assert "come together" in message
    bad = physics.copy()
    over = int(np.argmax(bad["n_planned"].to_numpy() == 3))
    bad.loc[over, "physics_completed"] = 4
    message = _error_line(bad)
    assert "results.physics_completed = 4" in message and "<= n_planned (n_planned = 3)" in message
    bad = physics.copy()
    ok = int(np.argmax(bad["physics_success"].to_numpy() & (bad["n_planned"].to_numpy() > 1)))
    assert bool(bad.loc[ok, "physics_success"])
    bad.loc[ok, "physics_completed"] -= 1
    assert "n_planned on success" in _error_line(bad)
    bad = physics.copy()
    bad["physics_reason"] = bad["physics_reason"].where(bad["n_planned"] > 0, None)
    assert "results.physics_reason" in _error_line(bad)
    for suffix in (".parquet", ".csv"):
        back = read_results(write_results(physics, tmp_path / f"physics{suffix}"))
        pd.testing.assert_frame_equal(back, table)
        n_success = int(np.sum(table["physics_reason"].to_numpy() == ""))
        assert int(np.sum(back["physics_reason"].to_numpy() == "")) == n_success > 0


def test_physics_summary_equals_hand_counts() -> None:
    physics = _physics_table()
    summary = summary_table(physics).set_index("variant")
    assert list(summary.columns) == [*SUMMARY_COLUMNS[1:], *PHYSICS_SUMMARY_COLUMNS]
    assert list(summary_table(_table()).columns) == list(SUMMARY_COLUMNS)  # plain: as before
    text = summary_markdown(physics)
    for variant in N_PLANNED:
        cells = _physics_cells(variant)
        done = [d for _, d in cells]
        row = summary.loc[variant]
        assert row["n_validated"] == sum(1 for n, _ in cells if n > 0)
        assert row["mean_physics_completed"] == pytest.approx(sum(done) / 12)
        assert row["n_physics_mounted"] == sum(1 for d in done if d >= 3)
        assert row["n_physics_fully_solved"] == sum(1 for d in done if d >= 7)
        assert row["physics_mounted_pct"] == pytest.approx(100 * row["n_physics_mounted"] / 12)
        assert row["n_physics_success"] == sum(1 for n, d in cells if 0 < n == d)
        # Physics never completes more than was planned.
        assert row["mean_physics_completed"] <= row["mean_n_planned"]
        assert row["n_physics_mounted"] <= row["n_mounted"]
        validated = sum(1 for n, _ in cells if n > 0)
        mounted = sum(1 for n, _ in cells if n >= 3)
        mounted_physics = sum(1 for d in done if d >= 3)
        line = (
            f"| {variant} | {validated}/12 ({100 * validated / 12:.1f}%) | "
            f"{sum(n for n, _ in cells) / 12:.2f} | {sum(done) / 12:.2f} | "
            f"{mounted}/12 ({100 * mounted / 12:.1f}%) | "
            f"{mounted_physics}/12 ({100 * mounted_physics / 12:.1f}%) |"
        )
        assert line in text, line
    assert "## Planned vs completed in physics" in text
    assert "![physics heatmaps](heatmaps_physics.png)" in text
    plain = summary_markdown(_table())
    assert "physics" not in plain.lower()
    # The plain report's lines all appear, in order, in the physics one.
    lines = iter(text.splitlines())
    assert all(any(line == other for other in lines) for line in plain.splitlines())


def test_write_report_with_physics(tmp_path: Path) -> None:
    physics = _physics_table()
    path = write_results(physics, tmp_path / "results.parquet")
    written = write_report(path, tmp_path / "report", difference=False)
    names = [
        "heatmaps.png",
        "heatmaps_physics.png",
        "intervals.png",
        "attribution.png",
        "summary.md",
    ]
    assert [p.name for p in written] == names
    assert all(p.is_file() and p.stat().st_size > 1_000 for p in written)
    planned, completed = imread(written[0]), imread(written[1])
    assert planned.shape == completed.shape and np.abs(planned - completed).max() > 0.1
    for variant in N_PLANNED:
        grid = heatmap_grid(physics, variant, "physics_completed")
        expected = np.minimum(np.array(PHYSICS_COMPLETED[variant], dtype=float), 7)
        assert np.array_equal(grid.n_planned, expected) and grid.value == "physics_completed"
        assert grid.n_clipped == sum(1 for _, d in _physics_cells(variant) if d > 7)
    assert "mean primitives completed in physics" in written[-1].read_text()
    with pytest.raises(ConfigError, match="value = 'physics_completed'"):
        heatmap_grid(_table(), "stock", "physics_completed")
    plain = write_report(_table(), tmp_path / "plain", difference=False)
    assert [p.name for p in plain] == [
        "heatmaps.png",
        "intervals.png",
        "attribution.png",
        "summary.md",
    ]


# --- notebook ------------------------------------------------------------------------------------


def test_notebook_executes(results: pd.DataFrame, tmp_path: Path) -> None:
    specs = KernelSpecManager().find_kernel_specs()
    assert "python3" in specs, f"no Jupyter kernel 'python3' (found {sorted(specs)})"
    nb = nbformat.read(NOTEBOOK, as_version=4)
    assert all(not c.get("outputs") for c in nb.cells if c.cell_type == "code")
    first = nb.cells[0]
    assert first.cell_type == "code" and first.source.lstrip().startswith(("#", "RESULTS"))
    assert "RESULTS = " in first.source
    path = write_results(results, tmp_path / "results.parquet")
    first.source = f"RESULTS = {str(path)!r}"
    NotebookClient(
        nb, kernel_name="python3", timeout=120, resources={"metadata": {"path": str(tmp_path)}}
    ).execute()
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs]
    assert not [o for o in outputs if o.output_type == "error"]
    images = [o for o in outputs if "image/png" in o.get("data", {})]
    assert len(images) >= 2
    markdown = [o["data"]["text/markdown"] for o in outputs if "text/markdown" in o.get("data", {})]
    assert any("| stock | 12 | 3/12 (25.0%) | 6/12 (50.0%) |" in m for m in markdown)
