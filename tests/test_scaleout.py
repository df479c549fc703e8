"""Scale-out of a sweep: sharded over local devices, and as Ray tasks (``ladderjax.sweep``).

What is tested here, on 2 ladders x 2 variants x 1 seed with the tiny inputs of
``tests/sweep_inputs.py`` (4 samples, mount only, one attempt, a time limit that does not bind,
so rows are deterministic); the reference is the session's reference sweep (the local backend
on one device, ``tests/conftest.py``), its rows of seed 0. The sharded sweep and the Ray sweep
from the command line plan for real; the fault tests and the worker processes' sweep plan with
the reference's saved plans (``sweep_inputs.StoredPlans``: their mechanics are under test):

- with ``XLA_FLAGS=--xla_force_host_platform_device_count=4`` (a subprocess), ``--devices all``
  shards the planner's engine over several host devices (3 on a 2-core machine: one intra-op
  thread must stay free, ``ladderjax.sweep.devices``), each device taking the batch (its
  program the one-device program's shape), and the table of the stock variant's 2 problems
  equals the reference's stock rows (timing aside), every plan configuration for configuration,
  bit for bit; MJX rollouts
  sharded over them (5 lanes on 3 devices) give the unsharded trajectories to 1e-9 relative
  and the same outcomes;
- a local Ray cluster (``ray.init(num_cpus=1)``: one worker process, which builds the grid's
  setup once) runs the sweep from the command line (``--backend ray``, one task of the 4
  problems, planned for real): the same table, progress through the same bar;
- a Ray worker killed (SIGKILL) in the middle of a chunk: Ray reruns the chunk, the final table
  equals the reference with no row lost or duplicated; a rerun of a chunk whose rows a dead
  attempt had committed plans and commits nothing;
- local worker processes (``--workers 2``, one problem per chunk, through the command's library
  call): the same table, plans and progress bar, every problem planned once; a worker
  process killed (SIGKILL) in the middle of a sweep stops it with one error naming
  ``--resume``, and the resume ends with the reference table, no row lost or duplicated;
- bad ``--devices`` / Ray flags are one-line errors, and so is ``--backend ray`` without Ray.
"""

from __future__ import annotations

import io
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import sweep_inputs
from sweep_inputs import TIMING_COLUMNS

from ladderjax.cli import main
from ladderjax.planner.plan_file import load_plan
from ladderjax.report.results_file import read_results
from ladderjax.sweep import Execution, ProgressBar, SweepProblem, drive, launch_sweep
from ladderjax.sweep.devices import cpu_device_limit
from ladderjax.sweep.processes import ProcessExecutor, WorkerDied
from ladderjax.sweep.ray_backend import run_sweep_ray
from ladderjax.sweep.store import chunk_path, committed_rows
from ladderjax.sweep.worker import ChunkJob, run_chunk

TINY = (*sweep_inputs.TINY, "--batch", "16", "--seeds", "1", "--device", "cpu")
N_ROWS = 4  # 2 variants x 2 ladders x 1 seed
FORCED_DEVICES = 4


def sweep_args(inputs: Path, out: Path, *extra: str) -> list[str]:
    return sweep_inputs.sweep_args(inputs, out, TINY, *extra)


def untimed(table: pd.DataFrame) -> pd.DataFrame:
    return table.drop(columns=TIMING_COLUMNS)


@pytest.fixture(scope="module")
def inputs(tiny_inputs: Path) -> Path:
    return tiny_inputs


@pytest.fixture(scope="module")
def reference(reference_sweep: Path) -> Path:
    """The session's reference sweep (local backend, one device, 4 problems per chunk; the
    planner compiles there, once); this module's sweeps are its seed 0."""
    return reference_sweep


def reference_table(reference: Path) -> pd.DataFrame:
    """The reference's rows of seed 0 (this module's sweeps), in table order."""
    table = read_results(reference / "results.parquet")
    table = table.query("seed == 0").reset_index(drop=True)
    assert len(table) == N_ROWS
    return table


def seed0_spec(inputs: Path):
    return sweep_inputs.tiny_spec(inputs, seeds=(0,))


def execution_of(folder: Path) -> dict:
    return json.loads((folder / "resolved_config.json").read_text())["config"]["execution"]


def assert_same_plans(folder: Path, reference: Path) -> None:
    """Every row's plan equals the reference's configuration for configuration."""
    table = read_results(folder / "results.parquet")
    for path in table["plan_path"]:
        got, ref = load_plan(folder / str(path)), load_plan(reference / str(path))
        np.testing.assert_allclose(got.qpos, ref.qpos, rtol=0, atol=1e-9, err_msg=str(path))
        assert [p.state for p in got.primitives] == [p.state for p in ref.primitives]


def assert_same_sweep(folder: Path, reference: Path, chunk: int) -> None:
    """The reference's table (timing aside) and plans, committed in keyed chunks of ``chunk``
    problems (those of a Ray task or a worker process)."""
    pd.testing.assert_frame_equal(
        untimed(read_results(folder / "results.parquet")), untimed(reference_table(reference))
    )
    assert_same_plans(folder, reference)
    assert sorted(p.name for p in (folder / "chunks").iterdir()) == [
        f"chunk-p{i:05d}.parquet" for i in range(0, N_ROWS, chunk)
    ]


# --- local devices -------------------------------------------------------------------------------


def _forced_env() -> dict[str, str]:
    env = dict(os.environ)
    env["XLA_FLAGS"] = (
        f"{env.get('XLA_FLAGS', '')} --xla_force_host_platform_device_count={FORCED_DEVICES}"
    ).strip()
    return env


@pytest.mark.slow
def test_sharded_sweep_equals_the_unsharded_one(
    reference: Path, inputs: Path, tmp_path: Path
) -> None:
    """The stock variant's 2 problems (half the grid: the planning, on forced devices sharing 2
    cores, is most of this test), in one chunk: planned in lockstep, sharing the engine's
    calls, sharded; its rows and plans are the reference's stock rows and plans (a problem's
    plan depends neither on its lane nor on the other problems of its grid)."""
    out = tmp_path / "sharded"
    args = sweep_args(inputs, out, "--chunk", "2", "--variant", "stock")
    cmd = [sys.executable, "-m", "ladderjax.cli", *args]
    done = subprocess.run(cmd, env=_forced_env(), capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, done.stderr[-3000:]
    n_devices = execution_of(out)["devices"]
    assert n_devices == min(FORCED_DEVICES, cpu_device_limit(FORCED_DEVICES)) >= 2
    stock = reference_table(reference).query("variant == 'stock'").reset_index(drop=True)
    assert len(stock) == N_ROWS // 2
    pd.testing.assert_frame_equal(untimed(read_results(out / "results.parquet")), untimed(stock))
    assert_same_plans(out, reference)


MJX_CHECK = r"""
import sys
import jax
import numpy as np
jax.config.update("jax_enable_x64", True)
jax.config.update("jax_compilation_cache_dir", sys.argv[1])
from ladderjax.physics.backend_mjx import sharded_lanes
from ladderjax.physics.settings import PhysicsSettings
from ladderjax.physics.validate import rollout_plans
from ladderjax.planner.plan_file import load_plan
from ladderjax.sweep.devices import select_devices

settings = PhysicsSettings(contacts="pairs", solver_iterations=2, ls_iterations=4, settle_s=0.02,
    end_hold_s=0.0, primitive_duration_s=None, horizon_s=0.06, chunk_steps=20, record_every=5)
plans = [load_plan(p) for p in sys.argv[2:]]
def rollouts():
    return [row[0] for row in rollout_plans(plans, None, settings, backend="mjx")]
def rel(a, b):
    return max(float(np.abs(x.trajectory.qpos - y.trajectory.qpos).max()) for x, y in zip(a, b))
one = rollouts()
devices = select_devices("all")
with sharded_lanes(devices):
    many = rollouts()
assert len(devices) >= 2 and len(plans) % len(devices) != 0, (len(devices), len(plans))
for a, b in zip(one, many, strict=True):
    np.testing.assert_allclose(b.trajectory.qpos, a.trajectory.qpos, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(b.trajectory.ctrl, a.trajectory.ctrl, rtol=1e-9, atol=1e-12)
    ma, mb = a.measure(settings), b.measure(settings)
    assert (ma.success, ma.reason, ma.primitives_completed) == (mb.success, mb.reason,
        mb.primitives_completed)
print("sharded", len(devices), "lanes", len(plans), "steps", one[0].trajectory.n_steps,
      "max |dq|", rel(one, many))
"""


@pytest.mark.slow
def test_sharded_mjx_rollouts_equal_the_unsharded_ones() -> None:
    """MJX lanes sharded over forced host devices (5 lanes over 3 devices: padded to 6) give
    the trajectories and outcomes of one device, to 1e-9 relative. Not bit for bit: the
    per-device program runs 2 lanes where the unsharded one runs 5, and XLA's code for the two
    shapes rounds differently (max |dq| ~ 1e-16 here, printed; 6 lanes on one device gave 5's
    bits exactly)."""
    data = Path(__file__).parent / "data"
    ph, hold = str(data / "plan_place_hands"), str(data / "hold_lean_back")
    plans = [ph, ph, hold, hold, ph]  # not a palindrome: a lane mix-up shows
    import jax

    cache = str(jax.config.jax_compilation_cache_dir)
    done = subprocess.run(
        [sys.executable, "-c", MJX_CHECK, cache, *plans],
        env=_forced_env(),
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    assert "sharded" in done.stdout
    print(done.stdout.strip())


def test_cpu_device_limit_keeps_one_intra_op_thread_free() -> None:
    assert cpu_device_limit(4, cores=2) == 3  # pool of 4 threads: 3 devices at most
    assert cpu_device_limit(2, cores=2) == 1
    assert cpu_device_limit(1, cores=2) == 1
    assert cpu_device_limit(8, cores=16) == 15


@pytest.mark.parametrize(
    ("extra", "words"),
    [
        (["--devices", "0"], ["--devices = '0'", "'all' or an integer >= 1"]),
        (["--devices", "two"], ["--devices = 'two'"]),
        (["--devices", "64"], ["--devices = 64", "1..1"]),
        (["--address", "10.0.0.1:6379"], ["--address = '10.0.0.1:6379'", "--backend ray"]),
        (["--task-gpus", "1"], ["--task-gpus = 1.0", "--backend ray"]),
        (["--backend", "ray", "--task-cpus", "-1"], ["--task-cpus = -1.0", ">= 0"]),
    ],
    ids=["zero", "word", "too many", "address without ray", "gpus without ray", "cpus < 0"],
)
def test_bad_scaleout_flags_are_one_line_errors(
    inputs: Path,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    extra: list[str],
    words: list[str],
) -> None:
    out = tmp_path / "out"
    capsys.readouterr()
    assert main(sweep_args(inputs, out, *extra)) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("ladderjax: error:") and "\n" not in err, err
    for word in words:
        assert word in err, err
    assert not out.exists()


def test_ray_backend_without_ray_is_one_line(
    inputs: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch
) -> None:
    monkeypatch.setitem(sys.modules, "ray", None)  # `import ray` raises ImportError
    out = tmp_path / "out"
    capsys.readouterr()
    assert main(sweep_args(inputs, out, "--backend", "ray")) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "--backend = 'ray'" in err and "ladderjax[ray]" in err, err
    assert not out.exists()


# --- Ray -----------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def ray_cluster():
    """A local Ray cluster of 2 CPUs for the module (workers inherit this environment)."""
    import ray

    # The fault tests' planner stub lives in tests/sweep_inputs.py, which the workers cannot
    # import: it travels by value.
    ray.cloudpickle.register_pickle_by_value(sweep_inputs)
    # One CPU: the tasks run one after another in one worker process, which builds the grid's
    # setup and loads the compiled planner once (a task whose worker died runs in a new one).
    ray.init(num_cpus=1, include_dashboard=False, log_to_driver=False)
    yield ray
    ray.shutdown()


@pytest.mark.slow
def test_ray_sweep_from_the_command_line_equals_the_local_one(
    ray_cluster, reference: Path, inputs: Path, tmp_path: Path, capsys
) -> None:
    """Planned for real in a Ray worker: one task of the 4 problems (a task plans its chunk's
    problems in lockstep, sharing the engine's calls; several tasks, their reruns and commits
    are tested below with the stub)."""
    out = tmp_path / "ray"
    capsys.readouterr()
    assert main(sweep_args(inputs, out, "--backend", "ray", "--chunk", str(N_ROWS))) == 0
    printed = capsys.readouterr()
    assert_same_sweep(out, reference, chunk=N_ROWS)
    assert execution_of(out)["backend"] == "ray"
    # The same progress bar as a local sweep: a line at the start and one per task.
    lines = [line for line in printed.err.splitlines() if " problems " in line]
    assert len(lines) == 2 and f"{N_ROWS}/{N_ROWS} problems" in lines[-1]
    assert "pid" in lines[-1] and f"{N_ROWS} rows ({N_ROWS} planned now" in printed.out


@pytest.mark.slow
def test_killed_ray_worker_reruns_its_chunk_with_no_row_lost_or_duplicated(
    ray_cluster, reference: Path, inputs: Path, tmp_path: Path
) -> None:
    spec = seed0_spec(inputs)
    hooks = tmp_path / "hooks"
    hooks.mkdir()
    # The chunk [2, 3]'s worker is killed once, after it planned the chunk, before it commits.
    stub = sweep_inputs.StoredPlans(reference, spec, hooks, kill=3)
    out = tmp_path / "killed"
    result = run_sweep_ray(spec, out, chunk_size=2, planner=stub, devices=1)
    calls = stub.logged()
    killed_pid = int((hooks / "killed").read_text())
    victim_calls = [pid for indexes, pid in calls if indexes == [2, 3]]
    assert len(victim_calls) == 2 and victim_calls[0] == killed_pid != victim_calls[1]
    assert sorted(tuple(indexes) for indexes, _ in calls) == [(0, 1), (2, 3), (2, 3)]
    assert result.n_rows == result.n_planned == N_ROWS
    rows = committed_rows(out)
    assert rows is not None and len(rows) == N_ROWS  # no row twice, none lost
    pd.testing.assert_frame_equal(read_results(result.results_parquet), reference_table(reference))
    # A rerun of a chunk whose rows a dead attempt had committed plans and commits nothing.
    before = sorted(p.name for p in (out / "chunks").iterdir())
    chunk = (SweepProblem(2, 0, 1, 0), SweepProblem(3, 0, 1, 1))
    assert chunk_path(out, 2).is_file()
    again = sweep_inputs.StoredPlans(reference, spec)
    done = run_chunk(spec, ChunkJob(str(out), chunk, 16, 1, 1, {}, again))
    assert (done.files, done.n_planned) == ((), 0) and again.calls == []
    assert sorted(p.name for p in (out / "chunks").iterdir()) == before


# --- local worker processes ----------------------------------------------------------------------


def test_worker_processes_sweep_equals_the_local_one(
    reference: Path, inputs: Path, tmp_path: Path
) -> None:
    """``--workers 2`` (one problem per chunk): the command's library call runs the chunks in
    two spawned worker processes, each committing its chunks under their keys; every problem
    planned once (planning stubbed by the reference's saved plans, pickled to the workers)."""
    spec = seed0_spec(inputs)
    hooks = tmp_path / "hooks"
    hooks.mkdir()
    out = tmp_path / "workers"
    stream = io.StringIO()
    execution = Execution(chunk=1, workers=2, batch=16, platform="cpu")
    stub = sweep_inputs.StoredPlans(reference, spec, hooks)
    result = launch_sweep(spec, out, execution, planner=stub, progress=ProgressBar(stream))
    assert (result.n_rows, result.n_planned) == (N_ROWS, N_ROWS)
    calls = stub.logged()
    assert sorted(indexes for indexes, _ in calls) == [[i] for i in range(N_ROWS)]
    assert os.getpid() not in {pid for _, pid in calls}  # planned in the workers
    assert_same_sweep(out, reference, chunk=1)
    assert execution_of(out)["workers"] == 2
    lines = [line for line in stream.getvalue().splitlines() if " problems " in line]
    assert len(lines) == 1 + N_ROWS and "worker processes" in lines[0] and "pid" in lines[-1]


def test_a_dead_worker_process_stops_the_sweep_and_the_resume_finishes_it(
    reference: Path, inputs: Path, tmp_path: Path
) -> None:
    spec = seed0_spec(inputs)
    hooks = tmp_path / "hooks"
    hooks.mkdir()
    out = tmp_path / "killed"
    stub = sweep_inputs.StoredPlans(reference, spec, hooks, kill=2)  # its worker dies, once
    with pytest.raises(WorkerDied, match="--resume continues"):
        drive(spec, out, ProcessExecutor(spec, out, Execution(chunk=1, workers=2), stub), 1)
    assert (hooks / "killed").is_file()
    kept = committed_rows(out)
    assert kept is None or len(kept) < N_ROWS
    executor = ProcessExecutor(spec, out, Execution(chunk=1, workers=2), stub)
    result = drive(spec, out, executor, 1, resume=True)
    assert result.n_rows == N_ROWS and result.n_planned + result.n_resumed == N_ROWS
    rows = committed_rows(out)
    assert rows is not None and len(rows) == N_ROWS  # no row twice, none lost
    pd.testing.assert_frame_equal(
        untimed(read_results(result.results_parquet)), untimed(reference_table(reference))
    )
