"""The sweep runner (``ladderjax sweep``): table, plans, resolved config, kill + resume, errors.

What is tested here, on 2 ladders x 2 variants x 2 seeds with tiny planner settings (4 samples,
mount only, one attempt, a time limit that does not bind, so rows are deterministic). The
session's reference sweep (``tests/conftest.py``: planned for real once, 4 problems per chunk,
as ``ladderjax sweep`` runs it) is the uninterrupted sweep; continuous batching plans for real
on its grid planner; the tests of the driver's mechanics (kill and resume, out of memory,
validation of a resumed chunk) plan with its saved plans (``sweep_inputs.StoredPlans``) and
count what they plan:

- the table passes ``validate_results`` (parquet and CSV alike), has one row per (variant,
  ladder, seed), each row's plan loads with ``load_plan``, agrees with it and re-checks
  feasible configuration by configuration, the resolved
  config beside it records seeds and settings, and ``ladderjax report`` reads the folder;
- a sweep of seed 0 (its 4 problems) run as a subprocess with one problem per chunk, killed
  with SIGKILL in the middle of its second chunk, then resumed with 4 problems per chunk,
  plans exactly the 3 problems left and ends with the uninterrupted run's rows of seed 0 row
  for row, timing aside: committed chunks are not redone, no row is lost or duplicated, and a
  half-written temporary file of the killed run is not taken for results;
- continuous batching (``--window 3``, one problem per chunk) gives the lockstep table and
  plans;
- an out-of-memory error halves the chunk until it fits (a planner stub that raises XLA's
  ``RESOURCE_EXHAUSTED``);
- bad inputs (missing file, unknown variant key or name, empty grid, incline 120 deg, spacing
  0, a non-empty folder without ``--resume``, ``--resume`` with other inputs) end with one line
  on stderr naming the field and status 2, and write nothing;
- ``--validate``: the small sweep's plans, validated in physics by the runner (4 per chunk, 2
  rollout threads), get physics columns that equal ``validate_plan`` of each saved plan run
  alone (the oracle), never more primitives completed than planned, and ``not validated`` for
  a plan with nothing planned; its planning columns are the small sweep's; resuming with
  another ``--validate`` or physics backend fails naming the field, and the report of the
  folder draws the physics heatmap; a validated sweep that lost a chunk resumes by planning
  and validating exactly that chunk, to the uninterrupted table.
"""

from __future__ import annotations

import dataclasses
import io
import json
import math
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import sweep_inputs
from sweep_inputs import GRID_YAML, TIMING_COLUMNS, TINY_SETTINGS

from ladderjax.cli import main
from ladderjax.physics import validate_plan
from ladderjax.planner.plan import PrimitiveStatus
from ladderjax.planner.plan_file import load_plan
from ladderjax.report.results_file import read_results
from ladderjax.report.table import NO_PLAN, PHYSICS_COLUMNS, PHYSICS_FAILURE_COLUMNS
from ladderjax.sweep import (
    Execution,
    GridPlanner,
    OutOfMemoryError,
    ProgressBar,
    SweepPhysics,
    SweepProgress,
    launch_sweep,
    load_sweep,
    run_sweep,
    split_chunks,
    sweep_problems,
    validate_chunk,
)
from ladderjax.sweep.continuous import timing_line

ROOT = Path(__file__).resolve().parents[1]
TINY = (*sweep_inputs.TINY, "--batch", "16", "--seeds", "2")
N_ROWS = 8  # 2 variants x 2 ladders x 2 seeds


def sweep_args(inputs: Path, out: Path, *extra: str) -> list[str]:
    return sweep_inputs.sweep_args(inputs, out, TINY, *extra)


@pytest.fixture(scope="module")
def inputs(tiny_inputs: Path) -> Path:
    return tiny_inputs


@pytest.fixture(scope="module")
def small_sweep(reference_sweep: Path) -> Path:
    """The session's reference sweep (``tests/conftest.py``): uninterrupted, 4 problems per
    chunk, planned for real (the planner compiles there, once)."""
    return reference_sweep


def files_of(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in folder.rglob("*") if p.is_file()}


def test_small_sweep_writes_a_valid_table_plans_and_resolved_config(
    small_sweep: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    table = read_results(small_sweep / "results.parquet")  # validate_results inside
    csv = read_results(small_sweep / "results.csv")
    pd.testing.assert_frame_equal(table, csv)
    keys = set(table[["variant", "incline_deg", "rung_spacing_m", "seed"]].itertuples(index=False))
    expected = {
        (v, 90.0, sp, seed)
        for v in ("stock", "legpitch+10")
        for sp in (0.30, 0.35)
        for seed in (0, 1)
    }
    assert len(table) == N_ROWS and keys == expected
    assert table["variant"].tolist()[:4] == ["stock"] * 4  # config order, variant-major
    for row in table.itertuples(index=False):
        plan = load_plan(small_sweep / str(row.plan_path))
        assert plan.seed == row.seed and plan.variant["name"] == row.variant
        assert (plan.ladder["incline_deg"], plan.ladder["rung_spacing_m"]) == (
            row.incline_deg,
            row.rung_spacing_m,
        )
        assert plan.n_planned == row.n_planned and plan.attempts == row.attempts == 1
        assert len(plan.primitives) == 3  # rungs 0: the mount only
        fail = plan.first_failure()
        assert row.blocking_primitive == ("" if fail is None else fail.name)
        if fail is not None:  # the plan's structured failure is the row's, field by field
            assert (row.blocking_stage, row.blocking_constraint, row.blocking_detail) == (
                fail.stage if fail.stage != "cutoff" else "",
                fail.constraint,
                fail.element,
            )
    resolved = json.loads((small_sweep / "resolved_config.json").read_text())
    config = resolved["config"]
    assert config["command"] == "sweep"
    assert config["inputs"]["seeds"] == [0, 1]
    assert config["inputs"]["settings"]["n_samples"] == 4
    assert config["inputs"]["settings"]["max_attempts"] == 1
    assert [v["name"] for v in config["inputs"]["variants"]] == ["stock", "legpitch+10"]
    assert [lad["rung_spacing_m"] for lad in config["inputs"]["ladders"]] == [0.30, 0.35]
    assert config["execution"]["chunk"] == 4
    assert resolved["versions"]["mujoco"] == "3.17.0"
    assert not [p for p in small_sweep.rglob(".*")]  # no temporary file left
    assert sorted(p.name for p in (small_sweep / "chunks").iterdir()) == [
        "chunk-00000.parquet",  # seed 0
        "chunk-00001.parquet",  # seed 1 (a chunk holds one seed)
    ]
    # `ladderjax report` reads the folder the sweep wrote.
    capsys.readouterr()
    assert main(["report", str(small_sweep), "--out", str(small_sweep.parent / "report")]) == 0
    assert (small_sweep.parent / "report" / "summary.md").is_file()


def test_sweep_rows_plans_recheck_feasible(small_sweep: Path) -> None:
    """Every configuration of every row's plan passes the feasibility check again (a fresh
    context on the row's own variant model), at the stance the plan says it holds."""
    import jax.numpy as jnp
    import numpy as np
    from mujoco import mjx

    from ladderjax.feasibility.check import batched_check, make_context
    from ladderjax.feasibility.holds import Stance
    from ladderjax.models.grid import compile_grid
    from ladderjax.physics.model import ladder_from_dict, variant_from_dict

    table = read_results(small_sweep / "results.parquet")
    chunk = 64  # fixed batch: one compiled check for every plan
    check = None
    n_checked = 0
    for row in table.itertuples(index=False):
        plan = load_plan(small_sweep / str(row.plan_path))
        grid = compile_grid([ladder_from_dict(plan.ladder)], [variant_from_dict(plan.variant)])
        model = grid.models[0]
        if check is None:
            check = batched_check(make_context(model))
        m = mjx.put_model(model)
        for s in range(0, plan.qpos.shape[0], chunk):
            idx = np.arange(s, min(s + chunk, plan.qpos.shape[0]))
            pad = np.concatenate([idx, np.full(chunk - idx.size, idx[0])])
            st = Stance(*(np.asarray(f)[plan.stance_id[pad]] for f in plan.stances))
            res = check(m, st, jnp.asarray(plan.qpos[pad]))
            ok = np.asarray(res.feasible)[: idx.size]
            assert ok.all(), (row.plan_path, idx[~ok])
            n_checked += idx.size
    assert n_checked >= len(table)  # at least the start configuration of every plan


# A sweep of seed 0, one problem per chunk, planned by the reference's saved plans; the stub
# kills its process (SIGKILL) while it plans problem 1, after problem 0's chunk is committed.
KILLED_SWEEP = r"""
import sys
from pathlib import Path

sys.path.insert(0, sys.argv[1])  # tests/, for sweep_inputs
import sweep_inputs
from ladderjax.sweep import run_sweep

inputs, reference, out, log = map(Path, sys.argv[2:6])
spec = sweep_inputs.tiny_spec(inputs, seeds=(0,))
run_sweep(spec, out, chunk_size=1, planner=sweep_inputs.StoredPlans(reference, spec, log, kill=1))
"""


def test_killed_sweep_resumes_to_the_uninterrupted_table(
    small_sweep: Path, inputs: Path, tmp_path: Path
) -> None:
    """Seed 0 only (4 problems): a sweep process killed with SIGKILL in the middle of its
    second chunk (one problem per chunk), then resumed with 4 problems per chunk: the resume
    plans exactly the 3 problems with no committed row, in one chunk, keeps the committed
    chunk, ignores a half-written temporary file, and ends with the uninterrupted sweep's rows
    of seed 0 (planning stubbed by its saved plans: the mechanics are under test here)."""
    out, log = tmp_path / "killed", tmp_path / "log"
    log.mkdir()
    cmd = [sys.executable, "-c", KILLED_SWEEP, str(ROOT / "tests"), str(inputs), str(small_sweep)]
    done = subprocess.run([*cmd, str(out), str(log)], capture_output=True, text=True, timeout=300)
    assert done.returncode == -signal.SIGKILL, done.stderr[-3000:]
    assert (log / "killed").is_file()
    assert not (out / "results.parquet").exists()
    before = {k: v for k, v in files_of(out).items() if k.startswith("chunks/")}
    assert list(before) == ["chunks/chunk-00000.parquet"]  # problem 0's chunk, committed
    n_rows = N_ROWS // 2
    # What a kill in the middle of a write leaves: a temporary file, never read as results.
    torn = out / "chunks" / ".chunk-00099.parquet.tmp1"
    torn.write_bytes(b"PAR1 half a file")

    spec = sweep_inputs.tiny_spec(inputs, seeds=(0,))
    stub = sweep_inputs.StoredPlans(small_sweep, spec)
    seen: list[SweepProgress] = []
    # The chunk size is no input: it may change.
    result = run_sweep(spec, out, chunk_size=4, resume=True, planner=stub, progress=seen.append)
    assert stub.calls == [[1, 2, 3]]  # the problems with no committed row, once each
    assert (result.n_resumed, result.n_planned, result.n_rows) == (1, 3, n_rows)
    assert seen[0].last.startswith("1 done before")
    after = files_of(out)
    assert all(after[k] == v for k, v in before.items())  # committed chunks not redone
    assert not torn.exists()
    chunk_rows = sum(len(pd.read_parquet(out / k)) for k in after if k.startswith("chunks/"))
    assert chunk_rows == n_rows  # every problem planned once, killed run and resume together
    resumed = read_results(out / "results.parquet")
    reference = read_results(small_sweep / "results.parquet")
    reference = reference.query("seed == 0").reset_index(drop=True)
    assert len(reference) == n_rows
    pd.testing.assert_frame_equal(
        resumed.drop(columns=TIMING_COLUMNS), reference.drop(columns=TIMING_COLUMNS)
    )
    for path in resumed["plan_path"]:
        assert load_plan(out / str(path)).n_planned >= 0


@pytest.mark.parametrize(("window", "overlap"), [(3, False), (2, True)])
def test_continuous_batching_gives_the_lockstep_table(
    small_sweep: Path,
    inputs: Path,
    reference_planner: GridPlanner,
    tmp_path: Path,
    window: int,
    overlap: bool,
) -> None:
    """``--window 3`` with one problem per chunk (seed 0: 4 problems), planned for real:
    three problems share each round of engine evaluations and the fourth joins as one
    finishes (issue 20's continuous batching); and ``--window 2 --overlap``: the problems in
    two groups whose rounds alternate, one advancing on the host while the engine evaluates
    the other's (a worker thread). The table and every plan equal the lockstep sweep's (4
    problems per chunk, both seeds). On the reference's grid planner (one engine for the
    session), through the command's library call."""
    out = tmp_path / "continuous"
    spec = sweep_inputs.tiny_spec(inputs, seeds=(0,))
    execution = Execution(
        chunk=1, window=window, overlap=overlap, batch=sweep_inputs.REFERENCE_BATCH
    )
    launch_sweep(spec, out, execution, planner=reference_planner)
    got = read_results(out / "results.parquet")
    reference = read_results(small_sweep / "results.parquet")
    reference = reference.query("seed == 0").reset_index(drop=True)
    pd.testing.assert_frame_equal(
        got.drop(columns=TIMING_COLUMNS), reference.drop(columns=TIMING_COLUMNS)
    )
    assert len(list((out / "chunks").glob("chunk-*.parquet"))) == N_ROWS // 2  # one per problem
    for path in got["plan_path"]:
        plan, ref = load_plan(out / str(path)), load_plan(small_sweep / str(path))
        np.testing.assert_allclose(plan.qpos, ref.qpos, rtol=0, atol=1e-9, err_msg=str(path))
        assert [p.state for p in plan.primitives] == [p.state for p in ref.primitives]
    record = json.loads((out / "resolved_config.json").read_text())["config"]
    assert (record["execution"]["window"], record["execution"]["overlap"]) == (window, overlap)
    # Where the time went (timing.json, rewritten at each commit): the reference planner was
    # built before this sweep, so its models and seed sets are not counted; every program's
    # padded rows are whole batches, its real rows fewer.
    timing = json.loads((out / "timing.json").read_text())
    assert timing["chunks_committed"] == N_ROWS // 2
    assert timing["models_s"] == timing["seeds_s"] == 0.0 <= timing["warm_up_s"]
    programs = timing["programs"]
    assert {"ik", "check"} <= set(programs), programs
    for use in programs.values():
        assert 0 < use["rows"] <= use["padded_rows"] == use["calls"] * timing["padded_batch"]
        assert use["fill"] == pytest.approx(use["rows"] / use["padded_rows"])
        assert use["seconds"] > 0.0
    assert timing["requests"] >= timing["rounds"] >= 1
    assert 0.0 < timing["engine_s"] <= timing["elapsed_s"]
    spent = timing["warm_up_s"] + timing["engine_s"]
    assert timing["host_s"] == pytest.approx(timing["elapsed_s"] - spent)
    line = timing_line(timing)  # what `ladderjax sweep` prints from it
    assert line.startswith(f"time: {timing['elapsed_s']:.1f} s = models 0.0 s")
    assert f"ik {programs['ik']['seconds']:.1f} s at" in line and "rounds)" in line


def test_out_of_memory_halves_the_chunk(small_sweep: Path, inputs: Path, tmp_path: Path) -> None:
    spec = sweep_inputs.tiny_spec(inputs)
    stub = sweep_inputs.StoredPlans(small_sweep, spec, oom_above=1)
    seen: list[SweepProgress] = []
    (tmp_path / "oom").mkdir()  # an empty folder is as good as a new one
    result = run_sweep(
        spec,
        tmp_path / "oom",
        chunk_size=4,
        planner=stub,
        progress=seen.append,
    )
    # 4 fails, 2 fails, then one problem per chunk for the rest (seed 0 and seed 1).
    assert [len(c) for c in stub.calls] == [4, 2, *[1] * N_ROWS]
    assert sorted(i for c in stub.calls if len(c) == 1 for i in c) == list(range(N_ROWS))
    assert result.chunk_size == 1 and result.n_planned == N_ROWS
    assert seen[-1].done == seen[-1].total == N_ROWS
    assert any("out of memory" in p.last for p in seen)
    table = read_results(result.results_parquet)
    reference = read_results(small_sweep / "results.parquet")
    pd.testing.assert_frame_equal(table, reference)  # the same plans give the same rows

    with pytest.raises(OutOfMemoryError, match="--batch"):
        run_sweep(
            spec,
            tmp_path / "oom1",
            chunk_size=2,
            planner=sweep_inputs.StoredPlans(small_sweep, spec, oom_above=0),
        )


def test_chunks_hold_one_seed_and_the_progress_bar_prints_plain_lines(inputs: Path) -> None:
    spec = load_sweep(
        inputs / "hw.yaml", inputs / "grid.yaml", ["legpitch+10"], (0, 1, 2), TINY_SETTINGS
    )
    problems = sweep_problems(spec)
    assert [p.seed for p in problems] == [0, 0, 1, 1, 2, 2]
    chunks = split_chunks(problems, 3)
    assert [[p.index for p in c] for c in chunks] == [[0, 1], [2, 3], [4, 5]]
    assert all(len({p.seed for p in c}) == 1 for c in chunks)

    stream = io.StringIO()  # not a terminal: plain lines
    bar = ProgressBar(stream)
    bar(SweepProgress(done=2, total=8, resumed=0, elapsed_s=30.0, chunk_size=2, last="x"))
    bar(SweepProgress(done=8, total=8, resumed=0, elapsed_s=120.0, chunk_size=2))
    text = stream.getvalue()
    lines = text.splitlines()
    assert len(lines) == 2 and "\r" not in text
    assert "2/8" in lines[0] and "ETA 1:30" in lines[0] and lines[0].endswith("x")
    assert "8/8" in lines[1] and "ETA 0:00" in lines[1]
    terminal = io.StringIO()  # a terminal: one line, redrawn, ended when done
    bar = ProgressBar(terminal, tty=True)
    bar(SweepProgress(done=0, total=8, resumed=0, elapsed_s=1.0, chunk_size=2))
    bar(SweepProgress(done=8, total=8, resumed=0, elapsed_s=9.0, chunk_size=2))
    text = terminal.getvalue()
    assert text.count("\r") == 2 and text.count("\n") == 1 and text.endswith("\n")
    assert "ETA ?" in text  # no rate before the first chunk


BAD_INPUTS = [
    # (case, file to write: (name, text) or None, extra args, words the one line must hold)
    ("missing file", None, ["--ladders", "{tmp}/nope.yaml"], ["nope.yaml", "no such file"]),
    (
        "unknown variant key",
        ("hw.yaml", "variants:\n  - name: stock\n    leg_pich: 3\n"),
        [],
        ["hw.yaml", "variants[0].leg_pich", "unknown key"],
    ),
    ("unknown variant name", None, ["--variant", "nope"], ["hw.yaml", "'nope'", "stock"]),
    (
        "empty grid",
        ("grid.yaml", "incline_deg: []\nrung_spacing_m: [0.25]\n"),
        [],
        ["grid.yaml", "incline_deg", "[]"],
    ),
    (
        "incline 120 deg",
        ("grid.yaml", "incline_deg: [120]\nrung_spacing_m: [0.25]\n"),
        [],
        ["grid.yaml", "incline_deg = 120.0"],
    ),
    (
        "spacing 0",
        ("grid.yaml", "incline_deg: [75]\nrung_spacing_m: [0]\n"),
        [],
        ["grid.yaml", "rung_spacing_m = 0.0"],
    ),
    ("chunk 0", None, ["--chunk", "0"], ["--chunk = 0"]),
    (
        "physics flag without --validate",
        None,
        ["--physics-backend", "mjx"],
        ["--physics-backend = 'mjx'", "--validate"],
    ),
    (
        "feed-forward without --validate",
        None,
        ["--physics-feedforward"],
        ["--physics-feedforward = True", "--validate"],
    ),
    (
        "servo saturation without --validate",
        None,
        ["--physics-servo-saturation", "0.02"],
        ["--physics-servo-saturation = 0.02", "--validate"],
    ),
    (
        "servo saturation out of range",
        None,
        ["--validate", "--physics-servo-saturation", "0"],
        ["--physics-servo-saturation = 0.0", "[0.001, 1]"],
    ),
    (
        "physics threads 0",
        None,
        ["--validate", "--physics-threads", "0"],
        ["--physics-threads = 0"],
    ),
    ("too many rungs", None, ["--rungs", "9"], ["rungs", "ladder inc90_sp0.300"]),
]


@pytest.mark.parametrize(
    ("case", "file", "extra", "words"), BAD_INPUTS, ids=[b[0] for b in BAD_INPUTS]
)
def test_bad_input_is_one_line_error_and_writes_nothing(
    inputs: Path,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    case: str,
    file: tuple[str, str] | None,
    extra: list[str],
    words: list[str],
) -> None:
    for name in ("hw.yaml", "grid.yaml"):
        (tmp_path / name).write_text((inputs / name).read_text())
    if file is not None:
        (tmp_path / file[0]).write_text(file[1])
    out = tmp_path / "out"
    args = sweep_args(tmp_path, out, *(a.format(tmp=tmp_path) for a in extra))
    capsys.readouterr()
    assert main(args) == 2, case
    err = capsys.readouterr().err.strip()
    assert err.startswith("ladderjax: error:") and "\n" not in err and "Traceback" not in err
    for word in words:
        assert word in err, (case, err)
    assert not out.exists()


def test_bad_input_from_the_real_command_is_one_line(inputs: Path, tmp_path: Path) -> None:
    out = tmp_path / "out"
    args = sweep_args(inputs, out, "--ladders", str(tmp_path / "nope.yaml"))
    done = subprocess.run(
        [sys.executable, "-m", "ladderjax.cli", *args], capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1 and "nope.yaml: no such file" in done.stderr
    assert not out.exists()


@pytest.mark.parametrize(
    ("extra", "words"),
    [
        ([], ["not empty", "--resume"]),
        (["--resume", "--samples", "8"], ["--resume with other inputs", "n_samples", "8", "4"]),
        (["--resume", "--seeds", "3"], ["inputs.seeds (length)"]),
        (["--resume", "--variant", "stock"], ["inputs.variants (length)"]),
    ],
    ids=["no resume", "other settings", "other seeds", "other variants"],
)
def test_existing_folder_needs_resume_with_the_same_inputs(
    small_sweep: Path,
    inputs: Path,
    capsys: pytest.CaptureFixture[str],
    extra: list[str],
    words: list[str],
) -> None:
    before = files_of(small_sweep)
    capsys.readouterr()
    assert main(sweep_args(inputs, small_sweep, *extra)) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("ladderjax: error:") and "\n" not in err
    for word in words:
        assert word in err, err
    assert files_of(small_sweep) == before


def test_resume_with_other_ladders_fails_naming_the_field(
    small_sweep: Path, inputs: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / "hw.yaml").write_text((inputs / "hw.yaml").read_text())
    (tmp_path / "grid.yaml").write_text(GRID_YAML.replace("0.35", "0.36"))
    before = files_of(small_sweep)
    capsys.readouterr()
    assert main(sweep_args(tmp_path, small_sweep, "--resume")) == 2
    err = capsys.readouterr().err.strip()
    assert "inputs.ladders[1].rung_spacing_m = 0.36 now, 0.35 on disk" in err and "\n" not in err
    assert files_of(small_sweep) == before


def test_resume_of_a_finished_sweep_plans_nothing(
    small_sweep: Path, inputs: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "copy"
    shutil.copytree(small_sweep, out)
    (out / "results.parquet").unlink()
    capsys.readouterr()
    assert main(sweep_args(inputs, out, "--resume", "--chunk", "1")) == 0
    assert f"0 planned now, {N_ROWS} resumed" in capsys.readouterr().out
    pd.testing.assert_frame_equal(
        read_results(out / "results.parquet"), read_results(small_sweep / "results.parquet")
    )


# --- sweep --validate ----------------------------------------------------------------------------

PHYSICS_NAMES = [c.name for c in (*PHYSICS_COLUMNS, *PHYSICS_FAILURE_COLUMNS)]


@pytest.fixture(scope="module")
def validated_sweep(small_sweep: Path, inputs: Path, tmp_path_factory: pytest.TempPathFactory):
    """The small sweep's problems with physics validation: the runner with ``--validate``'s
    spec, planning stubbed by the small sweep's saved plans (planning is tested above), 4
    problems per chunk and 2 rollout threads (plans of different lengths in one batch)."""
    spec = sweep_inputs.tiny_spec(inputs, physics=SweepPhysics())
    out = tmp_path_factory.mktemp("validated") / "out"
    planner = sweep_inputs.StoredPlans(small_sweep, spec)
    run_sweep(spec, out, chunk_size=4, planner=planner, physics_threads=2)
    return out


def test_validated_sweep_physics_columns_equal_validate_plan(
    validated_sweep: Path, small_sweep: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    table = read_results(validated_sweep / "results.parquet")
    pd.testing.assert_frame_equal(table, read_results(validated_sweep / "results.csv"))
    assert list(table.columns[-len(PHYSICS_NAMES) :]) == PHYSICS_NAMES
    # Validation adds columns and changes none of the planning ones.
    plain = read_results(small_sweep / "results.parquet")
    pd.testing.assert_frame_equal(table.drop(columns=PHYSICS_NAMES), plain)
    n_validated = 0
    for row in table.itertuples(index=False):
        assert 0 <= row.physics_completed <= row.n_planned, row.plan_path
        plan = load_plan(validated_sweep / str(row.plan_path))
        if plan.n_planned == 0:
            assert (row.physics_completed, row.physics_success) == (0, False)
            assert (row.physics_reason, row.physics_fell, row.physics_diverged) == (
                NO_PLAN,
                False,
                False,
            )
            assert math.isnan(row.physics_peak_torque_fraction)
            assert (row.physics_failure_mode, row.physics_failure_primitive) == (NO_PLAN, "")
            continue
        n_validated += 1
        oracle = validate_plan(plan)  # alone, with its own variant, default physics settings
        assert row.physics_completed == oracle.primitives_completed, row.plan_path
        got = (row.physics_success, row.physics_reason, row.physics_fell, row.physics_diverged)
        assert got == (oracle.success, oracle.reason, oracle.fell, oracle.diverged)
        failure = (row.physics_failure_mode, row.physics_failure_primitive)
        assert failure == (oracle.failure.mode, oracle.failure.primitive), row.plan_path
        assert row.physics_failure_s == oracle.failure.time_s or (
            math.isnan(row.physics_failure_s) and math.isnan(oracle.failure.time_s)
        )
        assert row.physics_peak_torque_fraction == oracle.peak_torque_fraction
    assert n_validated > 0  # the test compares something
    config = json.loads((validated_sweep / "resolved_config.json").read_text())["config"]
    assert config["inputs"]["validate"] is True
    assert config["inputs"]["physics"]["backend"] == "mujoco"
    assert config["inputs"]["physics"]["settings"]["friction"] == 2.0
    assert config["execution"]["physics_threads"] == 2
    plain_config = json.loads((small_sweep / "resolved_config.json").read_text())["config"]
    assert (plain_config["inputs"]["validate"], plain_config["inputs"]["physics"]) == (False, None)
    # The report of the folder compares planned and completed, with the physics heatmap.
    report = validated_sweep.parent / "report"
    capsys.readouterr()
    assert main(["report", str(validated_sweep), "--out", str(report)]) == 0
    assert (report / "heatmaps_physics.png").stat().st_size > 1_000
    text = (report / "summary.md").read_text()
    assert "## Planned vs completed in physics" in text
    section = text.split("## Planned vs completed in physics")[1].split("##")[0]
    for variant in ("stock", "legpitch+10"):
        rows = table[table["variant"] == variant]
        planned, completed = rows["n_planned"].mean(), rows["physics_completed"].mean()
        cells = next(line for line in section.splitlines() if line.startswith(f"| {variant} |"))
        assert cells.split(" | ")[2:4] == [f"{planned:.2f}", f"{completed:.2f}"], cells


def test_validate_chunk_measures_each_plan_as_if_alone() -> None:
    """A batch runs every plan as long as its longest; each is measured on its own length, so
    its outcome is the one it has alone (the chunk it was planned in does not matter)."""
    data = ROOT / "tests" / "data"
    long, short = load_plan(data / "plan_place_hands"), load_plan(data / "hold_lean_back")
    failed = [PrimitiveStatus(p.name, p.cycle, "failed") for p in short.primitives]
    nothing = dataclasses.replace(short, primitives=failed)  # nothing planned: not rolled out
    outcomes = validate_chunk([short, nothing, long], SweepPhysics(), threads=2)
    assert outcomes[1] is None
    for plan, got in ((short, outcomes[0]), (long, outcomes[2])):
        assert got is not None
        alone = validate_plan(plan)
        assert dataclasses.replace(got, wall_s=0.0) == dataclasses.replace(alone, wall_s=0.0)
    assert outcomes[0] is not None and outcomes[2] is not None
    assert outcomes[0].n_steps < outcomes[2].n_steps  # the batch ran past the short plan


def test_resume_with_other_validate_fails_naming_the_field(
    small_sweep: Path, validated_sweep: Path, inputs: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    for folder, extra, words in (
        (small_sweep, ["--validate"], "inputs.validate = True now, False on disk"),
        (validated_sweep, [], "inputs.validate = False now, True on disk"),
        (
            validated_sweep,
            ["--validate", "--physics-backend", "mjx"],
            "inputs.physics.backend = 'mjx' now, 'mujoco' on disk",
        ),
    ):
        before = files_of(folder)
        capsys.readouterr()
        assert main(sweep_args(inputs, folder, "--resume", *extra)) == 2
        err = capsys.readouterr().err.strip()
        assert err.startswith("ladderjax: error:") and "\n" not in err
        assert words in err and "--validate" in err, err
        assert files_of(folder) == before


def test_resume_of_a_sweep_recorded_before_validate_existed(
    small_sweep: Path, inputs: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A resolved config without ``validate`` and ``physics`` (as written before --validate
    existed) is a sweep without validation."""
    out = tmp_path / "old"
    shutil.copytree(small_sweep, out)
    resolved = out / "resolved_config.json"
    doc = json.loads(resolved.read_text())
    del doc["config"]["inputs"]["validate"], doc["config"]["inputs"]["physics"]
    resolved.write_text(json.dumps(doc))
    capsys.readouterr()
    assert main(sweep_args(inputs, out, "--resume", "--validate")) == 2
    assert "inputs.validate = True now, False on disk" in capsys.readouterr().err
    assert main(sweep_args(inputs, out, "--resume")) == 0
    assert f"0 planned now, {N_ROWS} resumed" in capsys.readouterr().out


def test_resume_of_a_finished_validated_sweep_from_the_command_line(
    validated_sweep: Path, inputs: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "copy"
    shutil.copytree(validated_sweep, out)
    (out / "results.parquet").unlink()
    capsys.readouterr()
    args = sweep_args(inputs, out, "--resume", "--validate", "--physics-threads", "2")
    assert main(args) == 0
    printed = capsys.readouterr().out
    assert f"0 planned now, {N_ROWS} resumed" in printed
    table = read_results(out / "results.parquet")
    n_success = int(table["physics_success"].to_numpy().sum())
    assert f"physics: {n_success} plans completed in full" in printed
    pd.testing.assert_frame_equal(table, read_results(validated_sweep / "results.parquet"))


def test_validated_sweep_resumes_a_lost_chunk(
    small_sweep: Path, validated_sweep: Path, inputs: Path, tmp_path: Path
) -> None:
    """A validated sweep resumed after it lost a chunk (seed 1's, as a sweep killed before
    committing it) plans and validates exactly that chunk's problems: the table equals the
    uninterrupted one, timing aside (planning stubbed by the reference's saved plans)."""
    out = tmp_path / "resumed"
    shutil.copytree(validated_sweep, out)
    for name in ("results.parquet", "results.csv", "chunks/chunk-00001.parquet"):
        (out / name).unlink()
    spec = sweep_inputs.tiny_spec(inputs, physics=SweepPhysics())
    stub = sweep_inputs.StoredPlans(small_sweep, spec)
    result = run_sweep(spec, out, chunk_size=4, resume=True, planner=stub, physics_threads=2)
    assert stub.calls == [[4, 5, 6, 7]]  # seed 1's problems (the sweep is seed-major)
    assert (result.n_planned, result.n_resumed) == (N_ROWS // 2, N_ROWS // 2)
    resumed = read_results(out / "results.parquet")
    reference = read_results(validated_sweep / "results.parquet")
    pd.testing.assert_frame_equal(
        resumed.drop(columns=TIMING_COLUMNS), reference.drop(columns=TIMING_COLUMNS)
    )
