"""The grip protocol over a results folder (ladderjax.sweep.grip_protocol, ``validate-grid``)
and its report (ladderjax.report.grip).

The results folder is synthetic, built once for the module: three rows of the stock variant, two
with the stored tiny plans of ``tests/data`` (``hold_lean_back``: the closed fingers must pull the
robot toward the ladder; ``plan_place_hands``: placeHands planned) and one with nothing planned.
Neither plan is a full climb, so the search runs with ``search="planned"`` (the torque the
planned prefix needs); the MuJoCo C engine and short timings (no retiming, 2 s end hold) keep
it to seconds. The oracle of every physics column is
``validate_plans`` run directly at the same torques.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from matplotlib.image import imread

from ladderjax.cli import main
from ladderjax.errors import ConfigError
from ladderjax.physics.settings import PhysicsSettings
from ladderjax.physics.validate import validate_plans
from ladderjax.planner.plan_file import load_plan
from ladderjax.report import read_results, summary_markdown, validate_results, write_report
from ladderjax.report.grip import grip_summary, needed_grid, needed_summary
from ladderjax.report.table import GRIP_COLUMNS, NO_PLAN, PLAN_COLUMNS
from ladderjax.sweep import grip_protocol
from ladderjax.sweep.grip_protocol import GripProtocol, run_grip_protocol
from ladderjax.variants.hardware import HardwareVariant, parameter_values

DATA = Path(__file__).parent / "data"
PHYSICS = PhysicsSettings(primitive_duration_s=None, end_hold_s=2.0)
PROTOCOL = GripProtocol(PHYSICS, tol_nm=0.05, search="planned")
# (plan in tests/data or None, incline_deg, seed): the rows of the synthetic table.
ROWS = (("hold_lean_back", 75.0, 0), ("plan_place_hands", 75.0, 1), (None, 80.0, 0))


def _row(plan: str | None, incline_deg: float, seed: int) -> dict[str, object]:
    n = 0 if plan is None else int(load_plan(DATA / plan).n_planned)
    return {
        "variant": "stock",
        **parameter_values(HardwareVariant()),
        "incline_deg": incline_deg,
        "rung_spacing_m": 0.25,
        "seed": seed,
        "n_planned": n,
        "mounted": n >= 3,
        "fully_solved": n >= 7,
        "plan_time_s": 1.0,
        "attempts": 1,
        "blocking_primitive": "placeLFoot" if n else "placeHands",
        "blocking_stage": "destination",
        "blocking_constraint": "equilibrium",
        "blocking_detail": "",
        **{c.name: 0 for c in PLAN_COLUMNS if c.name.startswith("rejected_")},
        "plan_path": f"plans/stock/{plan or 'unplanned'}.json",
    }


def _make_folder(out: Path) -> Path:
    (out / "plans" / "stock").mkdir(parents=True)
    for plan, _, _ in ROWS:
        if plan is not None:
            for suffix in (".json", ".npz"):
                shutil.copy(DATA / f"{plan}{suffix}", out / "plans" / "stock" / f"{plan}{suffix}")
    table = pd.DataFrame([_row(*r) for r in ROWS])
    validate_results(table).to_parquet(out / "results.parquet", index=False)
    return out


@pytest.fixture(scope="module")
def done(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, grip_protocol.GripProtocolResult]:
    folder = _make_folder(tmp_path_factory.mktemp("sweep"))
    return folder, run_grip_protocol(folder, PROTOCOL, threads=2)


def _plan(folder: Path, table: pd.DataFrame, i: int):
    return load_plan(folder / str(table["plan_path"].iloc[i]))


def test_columns_match_validate_at_each_grip(done) -> None:
    folder, result = done
    table = result.table
    assert [c.name for c in GRIP_COLUMNS] == list(table.columns[-len(GRIP_COLUMNS) :])
    assert result.n_rows == 3 and result.n_run == 2 and result.n_resumed == 0
    assert (folder / "results_grip.parquet").is_file() and (folder / "results_grip.csv").is_file()
    pd.testing.assert_frame_equal(read_results(folder / "results_grip.csv"), table)
    for i in range(2):
        plan = _plan(folder, table, i)
        base = HardwareVariant()
        variants = [
            HardwareVariant(name="s", finger_torque_nm=10.0, thumb_torque_nm=20.0),
            HardwareVariant(name="r", finger_torque_nm=0.8, thumb_torque_nm=1.6),
        ]
        assert base.finger_torque_nm == 0.8  # the plan's own variant is the real hand
        oracle = validate_plans([plan], variants, PHYSICS)[0]
        for name, o in zip(("strong", "real"), oracle, strict=True):
            assert table[f"grip_{name}_completed"].iloc[i] == o.primitives_completed
            assert table[f"grip_{name}_success"].iloc[i] == o.success
            assert table[f"grip_{name}_reason"].iloc[i] == o.reason
    unplanned = table.iloc[2]
    assert unplanned["grip_strong_reason"] == NO_PLAN and unplanned["grip_real_reason"] == NO_PLAN
    assert unplanned["grip_search"] == "not_searched" and unplanned["grip_rollouts"] == 0
    resolved = json.loads((folder / "grip_protocol" / "resolved_config.json").read_text())
    config = resolved["config"]["protocol"]
    assert config["physics"]["friction"] == 2.0 and config["tol_nm"] == 0.05
    assert config["strong_finger_nm"] == 10.0 and config["real_thumb_nm"] == 1.6
    assert config["backend"] == "mujoco" and resolved["config"]["max_rollouts_per_row"] >= 2
    assert result.n_rollouts == int(table["grip_rollouts"].sum())


def test_found_torque_is_bracketed(done) -> None:
    """At the found torque the plan completes; at the bracket's lower end it does not (unless
    that is the search's own lower end, assumed to fail), by validate run directly."""
    folder, result = done
    table = result.table
    checked = []
    for i in range(2):
        row = table.iloc[i]
        if row["grip_search"] != "found":
            assert row["grip_search"] == "above_hi" and not row["grip_strong_success"]
            continue
        hi, lo = float(row["grip_needed_nm"]), float(row["grip_needed_lo_nm"])
        assert 0.0 <= lo < hi <= 10.0 and hi - lo <= PROTOCOL.tol_nm
        assert row["grip_rollouts"] <= PROTOCOL.max_rollouts
        torques = [hi] if lo == 0.0 else [hi, lo]
        variants = [
            HardwareVariant(name=f"t{t:g}", finger_torque_nm=t, thumb_torque_nm=2.0 * t)
            for t in torques
        ]
        outcomes = validate_plans([_plan(folder, table, i)], variants, PHYSICS)[0]
        assert outcomes[0].success
        if lo > 0.0:
            assert not outcomes[1].success
        checked.append(lo)
    assert max(checked) > 0.0  # a simulated failure at a lower end was checked
    # The lean-back hold needs the fingers to pull, weaker than the real hand (test_physics).
    hold = table.iloc[0]
    assert hold["grip_search"] == "found" and 0.05 < hold["grip_needed_nm"] < 0.8


def test_rerun_resumes_without_rollouts(done, monkeypatch: pytest.MonkeyPatch) -> None:
    folder, first = done
    calls: list[int] = []
    real = grip_protocol.grip_columns

    def counting(*args, **kwargs):
        calls.append(1)
        return real(*args, **kwargs)

    monkeypatch.setattr(grip_protocol, "grip_columns", counting)
    rows = sorted((folder / "grip_protocol" / "rows").glob("*.json"))
    assert len(rows) == 2
    mtimes = [p.stat().st_mtime_ns for p in rows]
    again = run_grip_protocol(folder, PROTOCOL)
    assert again.n_resumed == 2 and again.n_run == 0 and again.n_rollouts == 0
    assert sum(calls) == 1  # the unplanned row's columns only, no rollout
    assert [p.stat().st_mtime_ns for p in rows] == mtimes
    pd.testing.assert_frame_equal(again.table, first.table)


def test_other_settings_redo_the_rows(tmp_path: Path, done) -> None:
    folder, _ = done
    copy = shutil.copytree(folder, tmp_path / "copy")
    other = GripProtocol(PHYSICS, search="fully_solved")
    redone = run_grip_protocol(copy, other)
    assert redone.n_run == 2 and redone.n_resumed == 0 and redone.n_rollouts == 4
    assert np.all(redone.table["grip_search"].to_numpy() == "not_searched")
    assert run_grip_protocol(copy, other).n_resumed == 2


def test_a_killed_run_resumes_its_missing_row(tmp_path: Path, done) -> None:
    folder, first = done
    copy = shutil.copytree(folder, tmp_path / "copy")
    rows = sorted((copy / "grip_protocol" / "rows").glob("*.json"))
    rows[0].unlink()
    (copy / "results_grip.parquet").unlink()
    again = run_grip_protocol(copy, PROTOCOL)
    assert again.n_run == 1 and again.n_resumed == 1
    pd.testing.assert_frame_equal(again.table, first.table)


def test_command_writes_the_columns(tmp_path: Path, capsys) -> None:
    folder = _make_folder(tmp_path / "sweep")
    assert main(["validate-grid", str(folder), "--threads", "2"]) == 0
    out = capsys.readouterr().out
    assert "3 rows (2 rolled out now" in out and "results_grip.parquet" in out
    table = read_results(folder / "results_grip.parquet")
    assert [c.name for c in GRIP_COLUMNS] == list(table.columns[-len(GRIP_COLUMNS) :])
    # No row is a full climb: the default search (fully planned climbs) runs on none.
    assert np.all(table["grip_search"].to_numpy() == "not_searched")
    assert (table["grip_rollouts"].to_numpy() == [2, 2, 0]).all()
    assert np.all(table["grip_strong_finger_nm"].to_numpy() == 10.0)
    assert np.all(table["grip_real_thumb_nm"].to_numpy() == 1.6)
    assert main(["report", str(folder)]) == 0
    summary = (folder / "report" / "summary.md").read_text()
    assert "## Planned vs completed per grip setting" in summary
    assert (folder / "report" / "heatmaps_grip.png").is_file()


@pytest.mark.parametrize(
    ("argv", "expected"),
    [
        (["validate-grid", "{missing}"], "RESULTS_DIR = "),
        (["validate-grid", "{empty}"], "a folder with results.parquet or .csv"),
        (["validate-grid", "{sweep}", "--friction", "nan"], "--friction = nan"),
        (["validate-grid", "{sweep}", "--friction", "-1"], "--friction = -1.0"),
        (["validate-grid", "{sweep}", "--tol-nm", "0"], "--tol-nm = 0.0"),
        (["validate-grid", "{sweep}", "--hi-nm", "200"], "--hi-nm = 200.0"),
        (["validate-grid", "{sweep}", "--lo-nm", "5", "--hi-nm", "1"], "--lo-nm = 5.0"),
        (["validate-grid", "{sweep}", "--real-finger-nm", "inf"], "--real-finger-nm = inf"),
        (["validate-grid", "{sweep}", "--per-round", "0"], "--per-round = 0"),
        (["validate-grid", "{sweep}", "--threads", "0"], "--threads = 0"),
        (["validate-grid", "{sweep}", "--servo-saturation", "2"], "--servo-saturation = 2.0"),
        (["validate-grid", "{noplan}"], "results.plan_path = "),
        (["validate-grid", "{badtable}"], "results.n_planned"),
    ],
)
def test_bad_inputs_are_one_line_errors(tmp_path: Path, capsys, argv, expected) -> None:
    sweep = _make_folder(tmp_path / "sweep")
    (tmp_path / "empty").mkdir()
    noplan = _make_folder(tmp_path / "noplan")
    (noplan / "plans" / "stock" / "hold_lean_back.json").unlink()
    badtable = tmp_path / "badtable"
    badtable.mkdir()
    pd.DataFrame([{**_row(*ROWS[0]), "n_planned": -1}]).to_csv(badtable / "results.csv")
    paths = {"missing": tmp_path / "nope", "empty": tmp_path / "empty", "sweep": sweep}
    paths |= {"noplan": noplan, "badtable": badtable}
    argv = [a.format(**{k: str(v) for k, v in paths.items()}) for a in argv]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and expected in err, err
    assert not (sweep / "results_grip.parquet").exists()


def test_bad_settings_name_the_field() -> None:
    for kwargs, field in (
        ({"search": "all"}, "search"),
        ({"backend": "warp"}, "backend"),
        ({"strong_finger_nm": float("nan")}, "strong_finger_nm"),
        ({"per_round": True}, "per_round"),
    ):
        with pytest.raises(ConfigError, match=f"^{field} = "):
            GripProtocol(**kwargs)  # type: ignore[arg-type]


def _synthetic_grip(done) -> pd.DataFrame:
    """The module's joined table, with a row whose search failed at the top and one more
    ladder (the report's counts against hand counts of the table)."""
    _, result = done
    table = result.table.copy()
    extra = table.iloc[[0]].copy()
    extra["incline_deg"] = 85.0
    extra["grip_search"] = "above_hi"
    extra["grip_needed_nm"] = np.nan
    extra["grip_needed_lo_nm"] = 10.0
    extra["grip_strong_success"] = False
    extra["grip_strong_completed"] = 0
    extra["grip_strong_failure_mode"] = "other"  # a failure mode is 'completed' only on success
    return validate_results(pd.concat([table, extra], ignore_index=True))


def test_report_tables_count_the_columns(done) -> None:
    table = _synthetic_grip(done)
    summary = grip_summary(table).set_index("grip")
    for grip in ("strong", "real"):
        row = summary.loc[grip]
        completed = table[f"grip_{grip}_completed"].to_numpy()
        assert row["n_runs"] == len(table)
        assert row["n_rolled_out"] == np.sum(table[f"grip_{grip}_reason"].to_numpy() != NO_PLAN)
        assert row["n_grip_mounted"] == int((completed >= 3).sum())
        assert row["n_grip_success"] == np.sum(table[f"grip_{grip}_success"].to_numpy())
    needed = needed_summary(table).iloc[0]
    found = table.loc[table["grip_search"] == "found", "grip_needed_nm"].to_numpy()
    assert needed["n_found"] == len(found) and needed["n_above_hi"] == 1
    assert needed["median_needed_nm"] == pytest.approx(np.median(found))
    grid = needed_grid(table, "stock")
    assert list(grid.incline_deg) == [75.0, 80.0, 85.0]
    assert grid.needed_nm[0, 0] == pytest.approx(found.min())  # two seeds: the smaller
    assert np.isnan(grid.needed_nm[1, 0]) and not grid.searched[1, 0]  # nothing planned
    assert grid.above_hi[2, 0] and not grid.above_hi[0, 0]
    text = summary_markdown(table)
    assert "## Planned vs completed per grip setting" in text
    assert "| stock | strong | 10 / 20 |" in text and "| stock | real | 0.8 / 1.6 |" in text
    assert "![grip heatmap](heatmaps_grip.png)" in text


def test_report_draws_the_heatmap_only_with_the_columns(done, tmp_path: Path) -> None:
    table = _synthetic_grip(done)
    written = write_report(table, tmp_path / "grip", difference=False)
    names = [p.name for p in written]
    assert names == [
        "heatmaps.png",
        "heatmaps_grip.png",
        "intervals.png",
        "attribution.png",
        "summary.md",
    ]
    image = imread(written[1])
    assert image.shape[0] > 100 and np.ptp(image[..., :3]) > 0.5
    plain = table.drop(columns=[c.name for c in GRIP_COLUMNS])
    plain_written = write_report(plain, tmp_path / "plain", difference=False)
    assert [p.name for p in plain_written] == [
        "heatmaps.png",
        "intervals.png",
        "attribution.png",
        "summary.md",
    ]
    assert "grip" not in plain_written[-1].read_text().lower()


def test_grip_columns_come_together(done) -> None:
    table = _synthetic_grip(done)
    with pytest.raises(ConfigError, match="grip columns come together"):
        validate_results(table.drop(columns=["grip_rollouts"]))
    bad = table.copy()
    bad.loc[0, "grip_needed_nm"] = np.nan  # 'found' without a torque
    with pytest.raises(ConfigError, match=r"results\.grip_needed_nm"):
        validate_results(bad)
    bad = table.copy()
    bad.loc[0, "grip_real_completed"] = 5  # more than planned
    with pytest.raises(ConfigError, match=r"results\.grip_real_completed = 5"):
        validate_results(bad)
