"""A sweep's results folder: resolved config, chunk files, plans, and the final table.

Layout of ``OUT/``::

    resolved_config.json        inputs (ladders, variants, seeds, planner settings), versions
    chunks/chunk-00000.parquet  rows of one chunk, written when the chunk finishes
    chunks/chunk-p00012.parquet rows of a chunk committed by its key (its first problem's index;
                                the Ray backend's workers: a rerun chunk commits once)
    plans/<variant>/<k>_inc<deg>_sp<m>_seed<s>.{npz,json}   k: the ladder's index in the grid
    results.parquet, results.csv  every chunk's rows, in table order (variant, ladder, seed)

Every file that a later run reads is written to a temporary name and renamed into place, so a
crash (even ``SIGKILL``) leaves either the whole file or none of it; temporary files start with
``.`` and are never read as results. A chunk's plans are saved before its rows are committed, so
a committed row's ``plan_path`` always exists.

Several processes (Ray workers, on one machine or sharing the folder over a network file system)
may commit chunks at once: temporary names carry the host, process and a random suffix, and a
chunk file is linked into place only if its name is free (``os.link``), never replacing one, so
no commit overwrites another. A keyed chunk's name is fixed by its problems, so committing it
twice (a task rerun after its worker died past the commit) writes nothing the second time.
"""

from __future__ import annotations

import json
import os
import re
import socket
import uuid
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from ladderjax.errors import ConfigError
from ladderjax.ladder.spec import LadderSpec
from ladderjax.provenance import write_resolved
from ladderjax.report.results_file import validate_results, write_results
from ladderjax.report.table import (
    MISSING_READS_AS,
    PHYSICS_COLUMNS,
    PHYSICS_FAILURE_COLUMNS,
    PLAN_COLUMNS,
    ROW_KEY,
)
from ladderjax.sweep.physics import physics_inputs
from ladderjax.sweep.spec import SweepProblem, SweepSpec, first_difference

RESOLVED_JSON = "resolved_config.json"
CHUNKS_DIR = "chunks"
PLANS_DIR = "plans"
RESULTS_PARQUET = "results.parquet"
RESULTS_CSV = "results.csv"
COMMAND = "sweep"
_CHUNK_RE = re.compile(r"^chunk-(p?)(\d{5,})\.parquet$")
_TMP_PREFIX = "."

RowKey = tuple[str, float, float, int]


def row_key(variant: str, ladder: LadderSpec, seed: int) -> RowKey:
    """The table key ``(variant, incline_deg, rung_spacing_m, seed)`` of a problem."""
    return (variant, float(ladder.incline_deg), float(ladder.rung_spacing_m), int(seed))


def problem_key(spec: SweepSpec, problem: SweepProblem) -> RowKey:
    """The table key of one problem of ``spec`` (:func:`row_key` of its variant, ladder, seed)."""
    variant, ladder = spec.variants[problem.variant_index], spec.ladders[problem.ladder_index]
    return row_key(variant.name, ladder, problem.seed)


def plan_relpath(variant: str, ladder_index: int, ladder: LadderSpec, seed: int) -> str:
    """Where a problem's plan goes, relative to the results folder (the ``.json`` file).

    The name has no dot but the suffix's (``inc75_sp0p250``), since ``save_plan`` replaces the
    suffix of the path it is given; ``ladder_index`` keeps two ladders with one label apart.
    """
    label = ladder.label.replace(".", "p")
    return f"{PLANS_DIR}/{variant}/{ladder_index:03d}_{label}_seed{seed}.json"


def _tmp(path: Path) -> Path:
    unique = f"{socket.gethostname()}-{os.getpid()}-{uuid.uuid4().hex[:8]}"
    return path.with_name(f"{_TMP_PREFIX}{path.name}.tmp{unique}")


def _commit(tmp: Path, path: Path) -> Path:
    """Flush ``tmp`` to disk and rename it to ``path`` (atomic on POSIX)."""
    fd = os.open(tmp, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)
    os.replace(tmp, path)
    return path


def write_text_atomic(path: Path, text: str) -> Path:
    """Write ``text`` to ``path`` through a flushed temporary file renamed into place: a reader
    (or a crash) sees the old file or the new one, never half of one; stray temporaries carry
    the prefix that a resumed sweep cleans up."""
    tmp = _tmp(path)
    tmp.write_text(text)
    return _commit(tmp, path)


def _commit_new(tmp: Path, path: Path) -> bool:
    """Flush ``tmp`` and link it to ``path`` only if ``path`` does not exist (atomic, never
    replacing a file); ``tmp`` is removed. Returns whether ``path`` was created."""
    fd = os.open(tmp, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)
    try:
        os.link(tmp, path)
        return True
    except FileExistsError:
        return False
    finally:
        tmp.unlink()


def _error(out: Path, what: str) -> ConfigError:
    return ConfigError(f"{out}: {what}")


def prepare_dir(out: Path, inputs: Mapping[str, Any], record: Mapping[str, Any], resume: bool):
    """Check the results folder and write the resolved config into it.

    Without ``resume`` the folder must be new or empty. With ``resume`` a folder holding a
    sweep's resolved config must hold the same inputs; a new or empty folder starts afresh.
    Temporary files of a killed run are removed; a folder holding nothing else (a run killed
    while writing its resolved config) counts as empty, with or without ``resume``.

    Args:
        out: The results folder.
        inputs: :func:`ladderjax.sweep.spec.sweep_inputs` of the sweep.
        record: More of the run to record (files, execution choices); not compared.
        resume: Continue the sweep already in ``out``.

    Raises:
        ConfigError: ``out`` is a file; not empty without ``resume``; with ``resume``, holds no
            sweep, an unreadable config or other inputs (the message names the first field that
            differs; ``inputs.validate`` first).
    """
    if out.exists() and not out.is_dir():
        raise _error(out, "--out is a file; expected a folder")
    # A run killed while writing the resolved config leaves only its temporary file: that
    # folder holds nothing (no config, no chunk) and is as good as an empty one.
    entries = sorted(p.name for p in out.iterdir() if not _is_temporary(p)) if out.is_dir() else []
    if not entries:
        _remove_temporary(out)
    resolved = out / RESOLVED_JSON
    if entries and not resume:
        raise _error(
            out,
            f"--out folder is not empty ({len(entries)} entries); continue its sweep with "
            "--resume, or choose a new or empty folder",
        )
    if entries and not resolved.is_file():
        raise _error(out, f"--resume: no {RESOLVED_JSON} here, so it holds no sweep to resume")
    if resolved.is_file():
        _check_same_inputs(resolved, inputs)
        _remove_temporary(out)
        return
    out.mkdir(parents=True, exist_ok=True)
    tmp = _tmp(resolved)
    write_resolved(tmp, command=COMMAND, inputs=dict(inputs), **record)
    _commit(tmp, resolved)


def _check_same_inputs(resolved: Path, inputs: Mapping[str, Any]) -> None:
    try:
        doc = json.loads(resolved.read_text())
        config = doc["config"]
        command, old = config["command"], config["inputs"]
    except (OSError, ValueError, KeyError, TypeError) as e:
        raise ConfigError(f"{resolved}: not a readable sweep config ({type(e).__name__})") from None
    if command != COMMAND:
        raise ConfigError(f"{resolved}: command = {command!r}, not a sweep; use a new --out")
    if isinstance(old, dict):
        # A sweep recorded before physics validation existed ran without it.
        old = {**physics_inputs(None), **old}
    new = json.loads(json.dumps(dict(inputs)))
    # --validate first: a change of it is named as such, not as the physics settings it brings.
    diff = first_difference(_only(old, "validate"), _only(new, "validate"))
    diff = diff or first_difference(old, new)
    if diff is not None:
        path, was, now = diff
        raise ConfigError(
            f"{resolved}: --resume with other inputs: {path} = {now!r} now, {was!r} on disk; "
            "resume with the same grid, variants, seeds, planner settings and --validate "
            "(physics backend and settings), or use a new --out"
        )


def _only(inputs: Any, key: str) -> Any:
    """``{key: inputs[key]}`` of a dict that has ``key``; anything else as it is."""
    return {key: inputs[key]} if isinstance(inputs, dict) and key in inputs else inputs


def _is_temporary(path: Path) -> bool:
    """A file being written (or left by a killed writer): never read as results."""
    return path.name.startswith(_TMP_PREFIX) and ".tmp" in path.name and path.is_file()


def _remove_temporary(out: Path) -> None:
    for folder in (out, out / CHUNKS_DIR):
        if folder.is_dir():
            for p in folder.iterdir():
                if _is_temporary(p):
                    p.unlink()


def _chunk_files(out: Path) -> list[tuple[tuple[bool, int], Path]]:
    """The chunk files, numbered ones first (by number), then keyed ones (by key)."""
    folder = out / CHUNKS_DIR
    if not folder.is_dir():
        return []
    found = [(_CHUNK_RE.match(p.name), p) for p in folder.iterdir()]
    return sorted(((m.group(1) == "p", int(m.group(2))), p) for m, p in found if m is not None)


def chunk_path(out: Path, key: int) -> Path:
    """Where the keyed chunk whose first problem has index ``key`` is committed."""
    return out / CHUNKS_DIR / f"chunk-p{key:05d}.parquet"


def write_chunk(
    out: Path, rows: Sequence[Mapping[str, Any]], key: int | None = None
) -> Path | None:
    """Commit one chunk's rows atomically, never replacing a committed chunk.

    Args:
        out: The results folder.
        rows: The chunk's rows.
        key: ``None``: the next free ``chunks/chunk-NNNNN.parquet``; else the chunk's own
            :func:`chunk_path`, written only if it is not there yet.

    Returns:
        The chunk file, or ``None`` when the keyed chunk was committed before.

    Raises:
        ConfigError: The rows do not fit the results schema.
    """
    physics = bool(rows) and PHYSICS_COLUMNS[0].name in rows[0]
    columns = PLAN_COLUMNS + (PHYSICS_COLUMNS + PHYSICS_FAILURE_COLUMNS if physics else ())
    table = validate_results(pd.DataFrame(list(rows), columns=[c.name for c in columns]))
    folder = out / CHUNKS_DIR
    folder.mkdir(parents=True, exist_ok=True)
    if key is not None:
        path = chunk_path(out, key)
        tmp = _tmp(path)
        table.to_parquet(tmp, index=False)
        return path if _commit_new(tmp, path) else None
    numbers = [n for (keyed, n), _ in _chunk_files(out) if not keyed]
    number = numbers[-1] + 1 if numbers else 0
    while True:  # another process may take a number first: try the next one
        path = folder / f"chunk-{number:05d}.parquet"
        tmp = _tmp(path)
        table.to_parquet(tmp, index=False)
        if _commit_new(tmp, path):
            return path
        number += 1


def committed_rows(out: Path) -> pd.DataFrame | None:
    """Every committed chunk's rows (chunk order), or ``None`` when there is none.

    Raises:
        ConfigError: A chunk file cannot be read or does not fit the schema, or two chunks
            hold the same (variant, ladder, seed).
    """
    files = _chunk_files(out)
    if not files:
        return None
    parts = []
    for _, path in files:
        try:
            parts.append(_with_failure_columns(pd.read_parquet(path)))
        except (OSError, ValueError) as e:
            raise ConfigError(f"{path}: unreadable chunk ({type(e).__name__})") from None
    return validate_results(pd.concat(parts, ignore_index=True), where=str(out / CHUNKS_DIR))


def _with_failure_columns(part: pd.DataFrame) -> pd.DataFrame:
    """A validated chunk committed before the failure modes existed gets their columns as they
    read (``MISSING_READS_AS``: unknown), so it joins the newer chunks of a resumed sweep."""
    if PHYSICS_COLUMNS[0].name not in part.columns:
        return part
    missing = [c.name for c in PHYSICS_FAILURE_COLUMNS if c.name not in part.columns]
    return part.assign(**{name: MISSING_READS_AS[name] for name in missing}) if missing else part


def _keys(rows: pd.DataFrame) -> set[RowKey]:
    return {
        (str(v), float(i), float(s), int(k))
        for v, i, s, k in rows[list(ROW_KEY)].itertuples(index=False, name=None)
    }


def read_keys(path: Path) -> set[RowKey]:
    """The row keys of one chunk file.

    Raises:
        ConfigError: The file cannot be read.
    """
    try:
        return _keys(pd.read_parquet(path, columns=list(ROW_KEY)))
    except (OSError, ValueError) as e:
        raise ConfigError(f"{path}: unreadable chunk ({type(e).__name__})") from None


def done_keys(out: Path) -> set[RowKey]:
    """The row keys of every committed chunk."""
    rows = committed_rows(out)
    return set() if rows is None else _keys(rows)


def assemble_results(out: Path, order: Sequence[RowKey]) -> tuple[Path, Path]:
    """Write ``results.parquet`` and ``results.csv`` from the chunks, rows in ``order``.

    Args:
        out: The results folder.
        order: Every row key of the sweep, in table order.

    Returns:
        The two paths.

    Raises:
        ConfigError: A row of ``order`` is missing from the chunks, or a chunk holds a row
            that is not in it.
    """
    rows = committed_rows(out)
    if rows is None:
        raise _error(out, "no committed chunks to assemble")
    position = {key: i for i, key in enumerate(order)}
    keys = [
        (str(v), float(i), float(s), int(k))
        for v, i, s, k in rows[list(ROW_KEY)].itertuples(index=False, name=None)
    ]
    stray = [k for k in keys if k not in position]
    if stray:
        raise _error(out, f"chunk row {stray[0]} is not part of this sweep")
    if len(keys) != len(order):
        missing = next(k for k in order if k not in set(keys))
        raise _error(out, f"row {missing} is missing; resume the sweep to plan it")
    rows = rows.assign(_order=[position[k] for k in keys]).sort_values("_order")
    table = rows.drop(columns="_order").reset_index(drop=True)
    paths = []
    for name in (RESULTS_PARQUET, RESULTS_CSV):
        path = out / name
        # The temporary name keeps the suffix: write_results picks the format by it.
        tmp = path.with_name(f"{_TMP_PREFIX}{path.stem}.tmp{os.getpid()}{path.suffix}")
        write_results(table, tmp)
        paths.append(_commit(tmp, path))
    return paths[0], paths[1]
