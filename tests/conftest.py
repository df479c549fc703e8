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
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import jax
import pytest

from ladderjax.planner import seed_cache

jax.config.update("jax_compilation_cache_dir", str(Path.home() / ".cache" / "ladderjax" / "jax"))
jax.config.update("jax_persistent_cache_min_compile_time_secs", 1.0)
# The feasibility check (equilibrium LP, kinematics oracles) runs in float64; enable it for the
# whole session so every test sees the same precision whatever the order.
jax.config.update("jax_enable_x64", True)

SEED_STORE = Path(__file__).parent / "data" / "seeds"
UPDATE_VAR = "LADDERJAX_TEST_SEEDS"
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


def pytest_terminal_summary(terminalreporter, exitstatus, config) -> None:
    """Say when the suite computed seed sets the store lacks (the seed code changed since the
    store was written): they cost tens of seconds each, and ``make test-seeds`` stores them."""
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
