"""A disk cache of the planner's seed sets (mink seeds per ladder and leg geometry).

Computing a seed set (start pose, stance sequence, mink seeds of every primitive) takes tens
of seconds of one CPU core per (ladder, leg geometry); a sweep of a few hundred ladders spends
minutes on them before planning starts, and a resumed or repeated sweep would spend them again.
:func:`ladderjax.planner.run.build_setup` keeps each seed set here as soon as it is computed
(a killed setup keeps the finished ones) and reuses it on the next run.

An entry's key hashes everything its value depends on: the ladder's spec, the leg geometry,
the rungs to climb, the source files the seed computation imports (the import closure of
:mod:`ladderjax.planner.seed_setup` within the package: an edit of them starts a fresh cache,
so stale seeds are never reused, while an edit of the planner's IK, descent or sweep keeps the
entries) and the robot facts, and the versions of the libraries that compute seeds
(mujoco, mink, qpsolvers, daqp; numpy's build changes them at rounding level only, so machines
with other numpy builds share entries). Entries are
pickles written atomically (temporary file + rename), so concurrent writers of one key and a
process killed mid-write leave either a whole entry or none; an entry that fails to load is
recomputed.

Where: ``$LADDERJAX_SEED_CACHE`` if set (``off`` disables the cache), else
``$XDG_CACHE_HOME/ladderjax/seeds`` or ``~/.cache/ladderjax/seeds``. Behind it, read-only, the
seed sets bundled with the package (``ladderjax/data/seeds``: the default sweep's, so a first run
computes none); their keys follow the same rule, so after a change of the seed code they no
longer match and are recomputed (``make bundled-seeds`` renews them).
"""

from __future__ import annotations

import ast
import functools
import hashlib
import logging
import os
import pickle
import tempfile
import time
from collections.abc import Sequence
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import Any

from ladderjax.ladder.spec import LadderSpec

log = logging.getLogger(__name__)

ENV_VAR = "LADDERJAX_SEED_CACHE"
PACKAGE_DIR = Path(__file__).resolve().parent.parent
# Bump to invalidate every entry without a code change (e.g. a new entry layout).
FORMAT = 3  # 3: entries are seed_setup.SeedSet (with the infeasible seeds' notes)
# Seed sets shipped with the package (those of the default sweep: ``make bundled-seeds``), read
# where the cache folder lacks an entry; a code change leaves them unmatched, never stale.
BUNDLED_DIR = PACKAGE_DIR / "data" / "seeds"
# The modules (relative to the package) whose import closure computes a seed set.
SEED_ROOTS = ("planner/seed_setup.py",)


def default_dir() -> Path | None:
    """The cache folder (``None``: the cache is off); see the module docstring."""
    env = os.environ.get(ENV_VAR)
    if env is not None:
        return None if env.strip().lower() in ("", "off", "0", "none") else Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "ladderjax" / "seeds"


def _version(package: str) -> str:
    try:
        return version(package)
    except PackageNotFoundError:
        return "absent"


def _module_file(package_dir: Path, dotted: str) -> Path | None:
    """The file of module ``dotted`` (``ladderjax.a.b``) in the package, if there is one."""
    parts = dotted.split(".")
    if parts[0] != "ladderjax":
        return None
    base = package_dir.joinpath(*parts[1:])
    for path in (base.with_suffix(".py"), base / "__init__.py"):
        if path.is_file():
            return path
    return None


def seed_sources(package_dir: Path | None = None) -> list[Path]:
    """The package's source files the seed computation imports: the import closure of
    :data:`SEED_ROOTS` (``from ladderjax.x import y`` follows ``x`` and, where it is a
    module, ``x.y``; a package's ``__init__`` only where it is imported as a module), sorted."""
    package_dir = PACKAGE_DIR if package_dir is None else package_dir
    todo = [package_dir / r for r in SEED_ROOTS if (package_dir / r).is_file()]
    seen: set[Path] = set()
    while todo:
        path = todo.pop()
        if path in seen:
            continue
        seen.add(path)
        for node in ast.walk(ast.parse(path.read_bytes(), filename=str(path))):
            names: list[str] = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                names = [node.module] + [f"{node.module}.{a.name}" for a in node.names]
            for name in names:
                found = _module_file(package_dir, name)
                if found is not None and found not in seen:
                    todo.append(found)
    return sorted(seen)


@functools.cache
def code_fingerprint() -> str:
    """Hash of the seed computation's sources (:func:`seed_sources`), the package's data
    files and the libraries seeds come from."""
    h = hashlib.sha256(f"format {FORMAT}\n".encode())
    for name in ("mujoco", "mink", "qpsolvers", "daqp"):
        h.update(f"{name} {_version(name)}\n".encode())
    data = sorted(p for p in PACKAGE_DIR.rglob("*.yaml") if p.is_file())
    for path in [*seed_sources(), *data]:
        h.update(str(path.relative_to(PACKAGE_DIR)).encode())
        h.update(hashlib.sha256(path.read_bytes()).digest())
    return h.hexdigest()


def entry_key(ladder: LadderSpec, legs: tuple[float, float], rungs: int) -> str:
    """The key of one seed set: ``ladder``'s spec, leg geometry, rungs, the code fingerprint."""
    text = f"{ladder!r}|legs={legs!r}|rungs={rungs}|code={code_fingerprint()}"
    return hashlib.sha256(text.encode()).hexdigest()[:32]


def _read(path: Path) -> Any | None:
    try:
        with path.open("rb") as f:
            return pickle.load(f)
    except FileNotFoundError:
        return None
    except Exception as e:  # a truncated or foreign file: recompute it
        log.warning("seed cache: ignoring unreadable %s (%s)", path, e)
        return None


def load(folder: Path | None, key: str) -> Any | None:
    """The entry of ``key`` in ``folder``, else in the package's bundled sets
    (:data:`BUNDLED_DIR`), or ``None`` (no cache, no entry, unreadable entry)."""
    if folder is None:
        return None
    found = _read(folder / f"{key}.pkl")
    if found is None and BUNDLED_DIR.is_dir():
        found = _read(BUNDLED_DIR / f"{key}.pkl")
    return found


LOG_NAME = "infeasible_seeds.log"


def append_log(folder: Path | None, lines: Sequence[str]) -> Path | None:
    """Append ``lines`` (with a UTC time stamp) to the cache's log of seeds that are themselves
    infeasible; the log's path, or ``None`` (no cache, or one that cannot be written)."""
    if folder is None:
        return None
    path = folder / LOG_NAME
    try:
        folder.mkdir(parents=True, exist_ok=True)
        if lines:
            stamp = time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())
            with path.open("a", encoding="utf-8") as f:
                f.writelines(f"{stamp} {line}\n" for line in lines)
    except OSError as e:
        log.warning("seed cache: could not write to %s (%s)", path, e)
        return None
    return path


def store(folder: Path | None, key: str, value: Any) -> None:
    """Write ``value`` as the entry of ``key`` (atomically); a cache that cannot be written
    is logged and skipped, never an error of the run."""
    if folder is None:
        return
    try:
        folder.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=f".{key}.", suffix=".tmp")
        try:
            with os.fdopen(fd, "wb") as f:
                pickle.dump(value, f, protocol=pickle.HIGHEST_PROTOCOL)
            os.replace(tmp, folder / f"{key}.pkl")
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
    except OSError as e:
        log.warning("seed cache: could not write to %s (%s)", folder, e)
