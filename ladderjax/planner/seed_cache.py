"""A disk cache of the planner's seed sets (mink seeds per ladder and leg geometry).

Computing a seed set (start pose, stance sequence, mink seeds of every primitive) takes tens
of seconds of one CPU core per (ladder, leg geometry); a sweep of a few hundred ladders spends
minutes on them before planning starts, and a resumed or repeated sweep would spend them again.
:func:`ladderjax.planner.run.build_setup` keeps each seed set here as soon as it is computed
(a killed setup keeps the finished ones) and reuses it on the next run.

An entry's key hashes everything its value depends on: the ladder's spec, the leg geometry,
the rungs to climb, the package's source files and robot facts (any code change starts a fresh
cache; stale seeds are never reused), and the versions of the libraries that compute seeds
(mujoco, mink, qpsolvers, daqp; numpy's build changes them at rounding level only, so machines
with other numpy builds share entries). Entries are
pickles written atomically (temporary file + rename), so concurrent writers of one key and a
process killed mid-write leave either a whole entry or none; an entry that fails to load is
recomputed.

Where: ``$LADDERJAX_SEED_CACHE`` if set (``off`` disables the cache), else
``$XDG_CACHE_HOME/ladderjax/seeds`` or ``~/.cache/ladderjax/seeds``.
"""

from __future__ import annotations

import functools
import hashlib
import logging
import os
import pickle
import tempfile
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import Any

from ladderjax.ladder.spec import LadderSpec

log = logging.getLogger(__name__)

ENV_VAR = "LADDERJAX_SEED_CACHE"
PACKAGE_DIR = Path(__file__).resolve().parent.parent
# Bump to invalidate every entry without a code change (e.g. a new entry layout).
FORMAT = 1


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


@functools.cache
def code_fingerprint() -> str:
    """Hash of the package's sources and data files and of the libraries seeds come from."""
    h = hashlib.sha256(f"format {FORMAT}\n".encode())
    for name in ("mujoco", "mink", "qpsolvers", "daqp"):
        h.update(f"{name} {_version(name)}\n".encode())
    files = sorted(
        p for p in PACKAGE_DIR.rglob("*") if p.suffix in (".py", ".yaml") and p.is_file()
    )
    for path in files:
        h.update(str(path.relative_to(PACKAGE_DIR)).encode())
        h.update(hashlib.sha256(path.read_bytes()).digest())
    return h.hexdigest()


def entry_key(ladder: LadderSpec, legs: tuple[float, float], rungs: int) -> str:
    """The key of one seed set: ``ladder``'s spec, leg geometry, rungs, the code fingerprint."""
    text = f"{ladder!r}|legs={legs!r}|rungs={rungs}|code={code_fingerprint()}"
    return hashlib.sha256(text.encode()).hexdigest()[:32]


def load(folder: Path | None, key: str) -> Any | None:
    """The entry of ``key`` in ``folder``, or ``None`` (no cache, no entry, unreadable entry)."""
    if folder is None:
        return None
    path = folder / f"{key}.pkl"
    try:
        with path.open("rb") as f:
            return pickle.load(f)
    except FileNotFoundError:
        return None
    except Exception as e:  # a truncated or foreign file: recompute it
        log.warning("seed cache: ignoring unreadable %s (%s)", path, e)
        return None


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
