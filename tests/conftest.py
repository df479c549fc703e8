"""Shared test setup.

- JAX's persistent compilation cache under ~/.cache, so repeated runs of the suite reuse
  compiled programs.
- The planner's seed sets (mink seeds per ladder and leg geometry, tens of seconds each) come
  from ``tests/data/seeds``, a stored copy of the seed cache
  (:mod:`ladderjax.planner.seed_cache`): each test session works on a temporary copy of it, so
  tests never write into the repository. An entry's key hashes the seed code, so after an
  edit of that code no stored entry matches and the suite computes fresh seeds (slower, never
  stale); ``make test-seeds`` empties ``tests/data/seeds`` and reruns the suite with
  ``LADDERJAX_TEST_SEEDS=update``, which writes the entries the suite uses there. Tests of
  the seed computation itself call it directly or give the cache their own folder.
- The sweep tests' shared inputs and their reference sweep (``tiny_inputs``,
  ``reference_planner``, ``reference_sweep``): the tiny grid of ``tests/sweep_inputs.py``
  planned for real once per session, on one grid planner that the tests planning that grid
  for real in this process share (its engine traced and compiled once); the tests of the
  driver's mechanics plan with the reference's saved plans (``sweep_inputs.StoredPlans``).
- Where the suite's time goes to JAX: the seconds each test (its setup included, so module
  fixtures count toward the first test that builds them) spent tracing, lowering and compiling
  programs in this process (``jax.monitoring``'s compile events; a persistent-cache hit
  compiles nothing), summed in the terminal summary with the tests that cost the most.
  Subprocesses (the CLI, sharded and Ray sweeps) are not counted.
- With pytest-xdist (``pytest -n 2 --dist loadgroup``; ``make test`` runs one process), each
  test file runs whole on one worker (its module fixtures, compiled programs among them, are
  built once), and the files sharing the reference sweep run on the same worker
  (:data:`SHARED_GROUPS`), so no session fixture is built twice.
"""

from __future__ import annotations

import os
import shutil
from collections import defaultdict
from pathlib import Path
from typing import TYPE_CHECKING

import jax
import pytest
import sweep_inputs

from ladderjax.planner import seed_cache

if TYPE_CHECKING:
    from ladderjax.sweep import GridPlanner

jax.config.update("jax_compilation_cache_dir", str(Path.home() / ".cache" / "ladderjax" / "jax"))
# Every program is kept, the small ones too: the suite's ~1000 sub-second compiles (eager ops,
# small oracles) cost ~33 s a run unstored and ~10 s as cache hits (session 29).
jax.config.update("jax_persistent_cache_min_compile_time_secs", 0.0)
# The feasibility check (equilibrium LP, kinematics oracles) runs in float64; enable it for the
# whole session so every test sees the same precision whatever the order.
jax.config.update("jax_enable_x64", True)

SEED_STORE = Path(__file__).parent / "data" / "seeds"
UPDATE_VAR = "LADDERJAX_TEST_SEEDS"
# Test files that share a session fixture costing minutes, run on one xdist worker together.
SHARED_GROUPS = {"test_sweep": "reference_sweep", "test_scaleout": "reference_sweep"}
# The longest files first (``--durations`` of the suite), so that no worker starts one of them
# while the other has nothing left to run; the rest keep their order.
LONGEST_FIRST = (
    "test_scaleout",
    "test_sweep",
    "test_plan_checks",
    "test_planner_search",
    "test_physics",
    "test_planner",
    "test_sensitivity",
)
# JAX's compile events, and seconds per (test, event) in this process (pytest_runtest_logstart).
COMPILE_EVENTS = {
    "/jax/core/compile/jaxpr_trace_duration": "trace",
    "/jax/core/compile/jaxpr_to_mlir_module_duration": "lower",
    "/jax/core/compile/backend_compile_duration": "compile",
}
_COMPILE_S: defaultdict[str, defaultdict[str, float]] = defaultdict(lambda: defaultdict(float))
_CURRENT_TEST = ["(collection)"]
# Backend compile seconds and compiles per (test, function) (the function's name as JAX gives it).
_PROGRAM_S: defaultdict[tuple[str, str], list[float]] = defaultdict(lambda: [0.0, 0])


def _on_duration(event: str, duration_secs: float, **kwargs: str | int) -> None:
    kind = COMPILE_EVENTS.get(event)
    if kind is not None:
        _COMPILE_S[_CURRENT_TEST[0]][kind] += duration_secs
    if kind == "compile":
        entry = _PROGRAM_S[(_CURRENT_TEST[0], str(kwargs.get("fun_name", "?")))]
        entry[0] += duration_secs
        entry[1] += 1


jax.monitoring.register_event_duration_secs_listener(_on_duration)


def pytest_runtest_logstart(nodeid: str, location: tuple) -> None:
    _CURRENT_TEST[0] = nodeid


# The session's seed folder (for the terminal summary, which runs after the fixture's teardown).
_SESSION_SEEDS: list[Path] = []


@pytest.fixture(scope="session", autouse=True)
def stored_seeds(tmp_path_factory: pytest.TempPathFactory):
    """Point the seed cache (of this process and of the CLI subprocesses the tests start) at a
    copy of the stored seed sets, or at the store itself when it is being regenerated."""
    if os.environ.get(UPDATE_VAR) == "update":
        SEED_STORE.mkdir(parents=True, exist_ok=True)
        folder = SEED_STORE
    else:
        folder = tmp_path_factory.mktemp("seeds")
        for entry in SEED_STORE.glob("*.pkl"):
            shutil.copy2(entry, folder / entry.name)
    previous = os.environ.get(seed_cache.ENV_VAR)
    os.environ[seed_cache.ENV_VAR] = str(folder)
    _SESSION_SEEDS.append(folder)
    yield folder
    if previous is None:
        os.environ.pop(seed_cache.ENV_VAR, None)
    else:
        os.environ[seed_cache.ENV_VAR] = previous


@pytest.fixture(scope="session")
def one_lane_engine():
    """An engine of one stock lane of the default 8-rung structure at 16 samples a call. The
    planner tests' setups of that structure (test_plan_checks, test_planner,
    test_planner_search) pass it as ``build_setup(..., share=...)``: they share its programs,
    so the engine is traced once a session, not once a module (~20 s a trace here). Its
    static metadata is unified over their ladders (``with_statics_of``), so that each of them
    can adopt it."""
    from ladderjax.feasibility.check import make_context
    from ladderjax.ladder.spec import LadderSpec
    from ladderjax.models.grid import compile_grid
    from ladderjax.planner.engine import Engine
    from ladderjax.planner.ik import make_ik_context
    from ladderjax.variants.hardware import HardwareVariant
    from ladderjax.variants.stack import with_statics_of

    ladders = [LadderSpec(71.0, 0.22), LadderSpec(90.0, 0.5), LadderSpec(80.0, 0.25)]
    every = compile_grid(ladders, [HardwareVariant()]).stacked
    grid = compile_grid(ladders[:1], [HardwareVariant()])
    ctx = make_context(grid.models[0])
    stacked = with_statics_of(grid.stacked, every)
    return Engine(stacked, ctx, make_ik_context(grid.models[0], ctx), batch=16)


@pytest.fixture(scope="session")
def tiny_inputs(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A folder with the tiny sweep's ``hw.yaml`` and ``grid.yaml`` (``tests/sweep_inputs.py``)."""
    return sweep_inputs.write_inputs(tmp_path_factory.mktemp("tiny_inputs"))


@pytest.fixture(scope="session")
def reference_planner(tiny_inputs: Path, stored_seeds: Path) -> GridPlanner:
    """The grid planner of the tiny grid (batched, 16 samples per call, JAX's default device),
    one for the session: every sweep of that grid planned for real in this process plans on
    it, so its engine is traced and compiled once."""
    from ladderjax.sweep import GridPlanner

    return GridPlanner(sweep_inputs.tiny_spec(tiny_inputs), sweep_inputs.REFERENCE_BATCH)


@pytest.fixture(scope="session")
def reference_sweep(
    tiny_inputs: Path, reference_planner: GridPlanner, tmp_path_factory: pytest.TempPathFactory
) -> Path:
    """The reference sweep, planned for real: the tiny grid x 2 seeds, 4 problems per chunk, as
    ``ladderjax sweep --variants hw.yaml --ladders grid.yaml <TINY> --batch 16 --seeds 2
    --chunk 4`` runs it (the command's one library call, :func:`launch_sweep`, with its
    execution and input files) on :func:`reference_planner`. Its results folder; tests copy it
    rather than write into it."""
    from ladderjax.sweep import Execution, SweepFiles, launch_sweep

    out = tmp_path_factory.mktemp("reference") / "out"
    execution = Execution(
        chunk=sweep_inputs.REFERENCE_CHUNK, batch=sweep_inputs.REFERENCE_BATCH, workers="auto"
    )
    launch_sweep(
        sweep_inputs.tiny_spec(tiny_inputs),
        out,
        execution,
        files=SweepFiles(tiny_inputs / "hw.yaml", tiny_inputs / "grid.yaml"),
        planner=reference_planner,
    )
    return out


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """One xdist group per test file (:data:`SHARED_GROUPS` joins files; a no-op without
    ``--dist loadgroup``), and on xdist workers the files of :data:`LONGEST_FIRST` first."""
    if hasattr(config, "workerinput"):  # an xdist worker; one process keeps the file order
        rank = {stem: i for i, stem in enumerate(LONGEST_FIRST)}
        items.sort(key=lambda item: rank.get(item.path.stem, len(rank)))  # stable
    for item in items:
        stem = item.path.stem
        item.add_marker(pytest.mark.xdist_group(SHARED_GROUPS.get(stem, stem)))


def pytest_terminal_summary(terminalreporter, exitstatus, config) -> None:
    """Say when the suite computed seed sets the store lacks (the seed code changed since the
    store was written): they cost tens of seconds each, and ``make test-seeds`` stores them."""
    _report_compile_time(terminalreporter)
    stale = bundled_seeds_missing()
    if stale:
        terminalreporter.write_line(
            f"seeds: {stale} of the default sweep's seed sets are not bundled in "
            "ladderjax/data/seeds (its first run computes them); `make bundled-seeds` renews them"
        )
    if not _SESSION_SEEDS or os.environ.get(UPDATE_VAR) == "update":
        return
    stored = {p.name for p in SEED_STORE.glob("*.pkl")}
    computed = sorted(p.name for p in _SESSION_SEEDS[0].glob("*.pkl") if p.name not in stored)
    if computed:
        terminalreporter.write_line(
            f"seeds: {len(computed)} seed set(s) computed that tests/data/seeds lacks; "
            "`make test-seeds` stores them"
        )


def _report_compile_time(terminalreporter, top: int = 15) -> None:
    """The JAX time of the session (this process) and the tests that spent the most."""
    if not _COMPILE_S:
        return
    totals = {k: sum(t[k] for t in _COMPILE_S.values()) for k in COMPILE_EVENTS.values()}
    terminalreporter.write_line(
        "jax in this process: "
        + ", ".join(f"{k} {v:.1f} s" for k, v in totals.items())
        + f" over {len(_COMPILE_S)} tests; the most:"
    )
    ranked = sorted(_COMPILE_S.items(), key=lambda kv: -sum(kv[1].values()))
    for nodeid, spent in ranked[:top]:
        parts = " + ".join(f"{k} {spent[k]:.1f}" for k in COMPILE_EVENTS.values())
        terminalreporter.write_line(f"  {sum(spent.values()):7.1f} s  ({parts})  {nodeid}")
    terminalreporter.write_line(
        "backend compiles that took the most (seconds, compiles, function, test):"
    )
    for (nodeid, fun), (secs, n) in sorted(_PROGRAM_S.items(), key=lambda kv: -kv[1][0])[:top]:
        terminalreporter.write_line(f"  {secs:7.1f} s  {n:3d}  {fun}  {nodeid}")


def bundled_seeds_missing() -> int:
    """How many of the default sweep's seed sets ``ladderjax/data/seeds`` lacks."""
    from ladderjax.arguments import DEFAULT_LADDERS
    from ladderjax.config import load_grid, load_hardware, variants_by_name
    from ladderjax.planner.seed_sets import set_keys
    from ladderjax.sweep import DEFAULT_SWEEP_VARIANTS

    root = Path(__file__).resolve().parents[1]
    ladders = load_grid(root / DEFAULT_LADDERS).ladders()
    hardware = load_hardware(root / "configs" / "hardware.yaml")
    variants = variants_by_name(hardware, list(DEFAULT_SWEEP_VARIANTS))
    keys = [
        seed_cache.entry_key(ladders[li], legs, 1) for li, legs in set_keys(len(ladders), variants)
    ]
    return sum(not (seed_cache.BUNDLED_DIR / f"{k}.pkl").is_file() for k in keys)
