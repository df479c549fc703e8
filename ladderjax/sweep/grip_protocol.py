"""The paper's physics validation over a sweep's results folder (``ladderjax validate-grid``).

method.md ("Experiments to reproduce"): every planned plan is rolled out at static friction 2.0
with (a) a very strong hand (10 N m fingers) and (b) the real hand (0.8 N m fingers, 1.6 N m
thumbs), and (c) the finger torque that each fully planned climb needs is found by bisection
(:func:`ladderjax.physics.grip.grip_strength`, thumbs at twice the fingers as on the real hand).
Each rollout runs the row's own plan on its own ladder with its own hardware variant, only the
hand's torque limits replaced.

Layout it adds to ``RESULTS_DIR/``::

    grip_protocol/resolved_config.json   the protocol's settings (physics, torques, bisection)
    grip_protocol/rows/<key>.json        one finished row's grip columns, written when done
                                         (with each setting's first failure mode, whose
                                         onset thresholds the resolved config records)
    results_grip.parquet, .csv           the results table with the grip columns joined

A row's file is written (to a temporary name, then renamed) as soon as the row is done, and
names the settings and plan files it was computed from: a rerun skips every row whose file
matches, and redoes those computed with other settings or another plan. The work is bounded by
the bisection's tolerance (each round halves the bracket, ``per_round = 1``), not by time.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import logging
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal, NamedTuple

import pandas as pd

from ladderjax.errors import ConfigError, field_error
from ladderjax.physics.failure import FailureThresholds
from ladderjax.physics.grip import REAL_THUMB_RATIO, grip_strength
from ladderjax.physics.model import variant_from_dict
from ladderjax.physics.outcome import Outcome
from ladderjax.physics.settings import Backend, PhysicsSettings, check_number
from ladderjax.physics.validate import validate_plans
from ladderjax.planner.plan import Plan
from ladderjax.planner.plan_file import load_plan
from ladderjax.provenance import write_resolved
from ladderjax.report.results_file import read_results, results_table_path, write_results
from ladderjax.report.table import GRIP_COLUMNS, GRIP_SETTINGS, NO_PLAN, ROW_KEY, column
from ladderjax.sweep.rows import failure_values
from ladderjax.sweep.store import write_text_atomic
from ladderjax.variants.hardware import HardwareVariant

log = logging.getLogger(__name__)

PROTOCOL_DIR = "grip_protocol"
ROWS_DIR = "rows"
RESOLVED_JSON = "resolved_config.json"
RESULTS_GRIP_PARQUET = "results_grip.parquet"
RESULTS_GRIP_CSV = "results_grip.csv"
COMMAND = "validate-grid"
# Which rows the bisection searches: the paper's fully planned climbs, or every planned row.
GripSearch = Literal["fully_solved", "planned"]
SEARCHES: tuple[str, ...] = ("fully_solved", "planned")
_MAX_TORQUE_NM = 100.0  # a hardware variant's range of finger / thumb limits


@dataclass(frozen=True)
class GripProtocol:
    """The protocol's settings (written beside its results).

    Attributes:
        physics: How plans are executed and judged (default: ``PhysicsSettings()``, friction
            2.0 on every robot contact, method.md).
        strong_finger_nm: Finger torque limit of the strong hand (method.md: 10 N m);
            ``strong_thumb_nm`` its thumbs' (default 20 N m: the search's top, ``hi_nm`` at
            ``thumb_ratio``, so that its rollout is the search's first and is not run twice).
        real_finger_nm: Finger torque limit of the real hand (method.md: 0.8 N m);
            ``real_thumb_nm`` its thumbs' (1.6 N m).
        lo_nm: Lower end of the search (assumed to fail, not simulated).
        hi_nm: Upper end (simulated first; a plan that fails there is ``above_hi``).
        tol_nm: The search stops when its bracket is narrower than this: the work budget,
            :attr:`max_rollouts` per row.
        per_round: Torques simulated per round as one batch (1: bisection).
        thumb_ratio: Thumb limit / finger limit in the search (the real hand: 2).
        search: Rows the search runs on: ``fully_solved`` (the paper's fully planned climbs)
            or ``planned`` (every row with a primitive planned: the torque its prefix needs).
        backend: ``"mujoco"`` (the C engine) or ``"mjx"``.

    Raises:
        ConfigError: A value outside what is allowed (one line naming the field).
    """

    physics: PhysicsSettings = field(default_factory=PhysicsSettings)
    strong_finger_nm: float = 10.0
    strong_thumb_nm: float = 20.0
    real_finger_nm: float = 0.8
    real_thumb_nm: float = 1.6
    lo_nm: float = 0.0
    hi_nm: float = 10.0
    tol_nm: float = 0.05
    per_round: int = 1
    thumb_ratio: float = REAL_THUMB_RATIO
    search: GripSearch = "fully_solved"
    backend: Backend = "mujoco"

    def __post_init__(self) -> None:
        if not isinstance(self.physics, PhysicsSettings):
            raise field_error(
                ConfigError, "physics", type(self.physics).__name__, "PhysicsSettings"
            )
        for name in (
            "strong_finger_nm",
            "strong_thumb_nm",
            "real_finger_nm",
            "real_thumb_nm",
            "lo_nm",
            "hi_nm",
        ):
            check_number(name, getattr(self, name), 0.0, _MAX_TORQUE_NM, ConfigError)
        if not self.lo_nm < self.hi_nm:
            raise field_error(ConfigError, "lo_nm", self.lo_nm, f"< hi_nm ({self.hi_nm:g})")
        check_number("tol_nm", self.tol_nm, 1e-6, _MAX_TORQUE_NM, ConfigError)
        ok = isinstance(self.per_round, int) and not isinstance(self.per_round, bool)
        if not (ok and 1 <= self.per_round <= 256):
            raise field_error(ConfigError, "per_round", self.per_round, "an integer in 1..256")
        check_number("thumb_ratio", self.thumb_ratio, 0.01, 100.0, ConfigError)
        if self.search not in SEARCHES:
            raise field_error(ConfigError, "search", self.search, f"one of {list(SEARCHES)}")
        if self.backend not in ("mujoco", "mjx"):
            raise field_error(ConfigError, "backend", self.backend, "'mujoco' or 'mjx'")

    @property
    def grips(self) -> dict[str, tuple[float, float]]:
        """``(finger, thumb)`` torque limits of each grip setting (:data:`GRIP_SETTINGS`)."""
        return {
            "strong": (self.strong_finger_nm, self.strong_thumb_nm),
            "real": (self.real_finger_nm, self.real_thumb_nm),
        }

    @property
    def search_top(self) -> tuple[float, float]:
        """``(finger, thumb)`` of the search's first rollout (as grip_strength sets them)."""
        return self.hi_nm, min(self.hi_nm * self.thumb_ratio, _MAX_TORQUE_NM)

    @property
    def max_rollouts(self) -> int:
        """Most rollouts one row takes: the two grip settings, the search's top (unless it is
        the strong setting) and ``per_round`` per round until the bracket is under
        ``tol_nm`` (each round divides it by ``per_round + 1``)."""
        span = (self.hi_nm - self.lo_nm) / self.tol_nm
        rounds = max(0, math.ceil(math.log(span) / math.log(self.per_round + 1) - 1e-12))
        top = 0 if self.search_top == self.grips["strong"] else 1
        return len(GRIP_SETTINGS) + top + rounds * self.per_round


class GripProtocolResult(NamedTuple):
    """What :func:`run_grip_protocol` did.

    Attributes:
        table: The results table with the grip columns (as written).
        results_parquet: ``results_grip.parquet``; ``results_csv`` the ``.csv`` beside it.
        resolved: The protocol's resolved settings file.
        n_rows: Rows of the table; ``n_run`` computed now; ``n_resumed`` read from their
            files; the rest had nothing planned (not rolled out).
        n_rollouts: Rollouts run now.
    """

    table: pd.DataFrame
    results_parquet: Path
    results_csv: Path
    resolved: Path
    n_rows: int
    n_run: int
    n_resumed: int
    n_rollouts: int


def _with_grip(variant: HardwareVariant, name: str, finger_nm: float, thumb_nm: float):
    return dataclasses.replace(
        variant,
        name=f"{variant.name}_grip_{name}",
        finger_torque_nm=float(finger_nm),
        thumb_torque_nm=float(thumb_nm),
    )


def _outcome_columns(name: str, torques: tuple[float, float], o: Outcome | None):
    finger, thumb = torques
    return {
        f"grip_{name}_finger_nm": float(finger),
        f"grip_{name}_thumb_nm": float(thumb),
        f"grip_{name}_completed": 0 if o is None else int(o.primitives_completed),
        f"grip_{name}_success": False if o is None else bool(o.success),
        f"grip_{name}_reason": NO_PLAN if o is None else str(o.reason),
        **failure_values(f"grip_{name}", o),
    }


def _search_columns(state: str, needed: float, lo: float, rollouts: int) -> dict[str, Any]:
    return {
        "grip_search": state,
        "grip_needed_nm": float(needed),
        "grip_needed_lo_nm": float(lo),
        "grip_rollouts": int(rollouts),
    }


def grip_columns(
    plan: Plan | None, protocol: GripProtocol, searched: bool, threads: int = 1
) -> dict[str, Any]:
    """The grip columns of one row (:data:`~ladderjax.report.table.GRIP_COLUMNS`).

    Args:
        plan: The row's plan; ``None`` when nothing was planned (not rolled out).
        protocol: The protocol's settings.
        searched: Whether the row gets the bisection (a fully planned climb, or any planned
            row with ``search="planned"``).
        threads: Threads of the MuJoCo C rollout pool.

    Returns:
        Column name -> value. A non-finite rollout is a failure (its outcome says so).
    """
    grips = protocol.grips
    if plan is None:
        out: dict[str, Any] = {}
        for name, torques in grips.items():
            out |= _outcome_columns(name, torques, None)
        return out | _search_columns("not_searched", math.nan, math.nan, 0)
    base = variant_from_dict(plan.variant)
    variants = [_with_grip(base, name, *torques) for name, torques in grips.items()]
    row = validate_plans(
        [plan], variants, protocol.physics, backend=protocol.backend, threads=threads
    )[0]
    out = {}
    for (name, torques), o in zip(grips.items(), row, strict=True):
        out |= _outcome_columns(name, torques, o)
    if not searched:
        return out | _search_columns("not_searched", math.nan, math.nan, len(row))
    strong = dict(zip(grips, row, strict=True))["strong"]
    result = grip_strength(
        plan,
        protocol.physics,
        variant=base,
        lo_nm=protocol.lo_nm,
        hi_nm=protocol.hi_nm,
        tol_nm=protocol.tol_nm,
        per_round=protocol.per_round,
        thumb_ratio=protocol.thumb_ratio,
        backend=protocol.backend,
        threads=threads,
        at_hi=strong if protocol.search_top == grips["strong"] else None,
    )
    rollouts = len(row) + len(result.tried)
    if result.min_finger_torque_nm is None:
        return out | _search_columns("above_hi", math.nan, protocol.hi_nm, rollouts)
    lo, hi = result.bracket_nm
    return out | _search_columns("found", hi, lo, rollouts)


def _digest(value: Any) -> str:
    text = json.dumps(value, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _settings_doc(protocol: GripProtocol) -> dict[str, Any]:
    return json.loads(json.dumps(dataclasses.asdict(protocol), default=str))


def _plan_digest(json_path: Path) -> str:
    """The plan's files (``.json`` and ``.npz``) as one digest."""
    h = hashlib.sha256()
    for path in (json_path, json_path.with_suffix(".npz")):
        h.update(path.read_bytes() if path.is_file() else b"")
    return h.hexdigest()[:16]


def _row_file(rows_dir: Path, key: tuple[Any, ...]) -> Path:
    return rows_dir / f"{_digest(list(key))}.json"


def _read_row(path: Path, key: list[Any], settings: str, plan: str) -> dict[str, Any] | None:
    """The row's stored columns if its file was computed from these settings and plan."""
    try:
        doc = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    if doc.get("key") != key or doc.get("settings") != settings or doc.get("plan") != plan:
        return None
    columns = doc.get("columns")
    names = [c.name for c in GRIP_COLUMNS]
    if not isinstance(columns, dict) or sorted(columns) != sorted(names):
        return None
    return columns


def _write_row(path: Path, doc: Mapping[str, Any]) -> None:
    """Write ``doc`` to a temporary file and rename it into place (never half a file)."""
    write_text_atomic(path, json.dumps(doc, sort_keys=True, allow_nan=True) + "\n")


def run_grip_protocol(
    results_dir: str | Path,
    protocol: GripProtocol | None = None,
    *,
    threads: int = 1,
    progress: Callable[[int, int], None] | None = None,
) -> GripProtocolResult:
    """Run the grip protocol on every row of a sweep's results folder; write the joined table.

    Rows already done with the same settings and plan (``grip_protocol/rows/``) are read, not
    run again. A row with nothing planned is not rolled out (its reasons say :data:`NO_PLAN`).

    Args:
        results_dir: The sweep's results folder (``results.parquet`` or ``.csv`` and the
            plans its ``plan_path`` column names).
        protocol: The settings (default: ``GripProtocol()``, the paper's).
        threads: Threads of the MuJoCo C rollout pool (the results do not depend on it).
        progress: Called with ``(rows done, rows)`` after each row.

    Returns:
        What was done and where it was written.

    Raises:
        ConfigError: No such folder, no results table in it, a bad table, or a row's plan
            file missing.
        SpecError: A plan does not fit its model.
    """
    protocol = protocol or GripProtocol()
    if isinstance(threads, bool) or not isinstance(threads, int) or threads < 1:
        raise field_error(ConfigError, "threads", threads, "an integer >= 1")
    folder = Path(results_dir)
    table = read_results(results_table_path(folder))
    # A table that has the columns already (a joined one given as the sweep's) gets new ones.
    table = table.drop(columns=[c.name for c in GRIP_COLUMNS if c.name in table.columns])
    plan_paths = [folder / p for p in column(table, "plan_path").tolist()]
    n_planned = column(table, "n_planned").to_numpy()
    for path, n in zip(plan_paths, n_planned, strict=True):
        if n > 0 and not path.is_file():
            raise field_error(
                ConfigError, "results.plan_path", str(path), "an existing plan file (.json)"
            )
    out = folder / PROTOCOL_DIR
    rows_dir = out / ROWS_DIR
    rows_dir.mkdir(parents=True, exist_ok=True)
    settings_doc = _settings_doc(protocol)
    # The failure modes' onset thresholds (the outcomes' defaults) name each row's failure.
    failure_doc = dataclasses.asdict(FailureThresholds())
    resolved = write_resolved(
        out / RESOLVED_JSON,
        command=COMMAND,
        results=str(folder),
        protocol=settings_doc,
        failure_thresholds=failure_doc,
        max_rollouts_per_row=protocol.max_rollouts,
        grip_settings=dict(GRIP_SETTINGS),
    )
    settings = _digest({"protocol": settings_doc, "failure_thresholds": failure_doc})
    keys = table[list(ROW_KEY)].itertuples(index=False, name=None)
    solved = column(table, "fully_solved").to_numpy()
    rows: list[dict[str, Any]] = []
    n_run = n_resumed = n_rollouts = 0
    for i, (key, path, n) in enumerate(zip(keys, plan_paths, n_planned, strict=True)):
        searched = bool(n > 0 and (protocol.search == "planned" or solved[i]))
        if n == 0:
            rows.append(grip_columns(None, protocol, False))
        else:
            plain_key = [str(key[0]), float(key[1]), float(key[2]), int(key[3])]
            row_file = _row_file(rows_dir, tuple(plain_key))
            plan_digest = _plan_digest(path)
            done = _read_row(row_file, plain_key, settings, plan_digest)
            if done is None:
                done = grip_columns(load_plan(path), protocol, searched, threads)
                doc = {"key": plain_key, "settings": settings, "plan": plan_digest}
                _write_row(row_file, doc | {"columns": done})
                n_run += 1
                n_rollouts += int(done["grip_rollouts"])
                log.info("%s: %s", plain_key, done)
            else:
                n_resumed += 1
            rows.append(done)
        if progress is not None:
            progress(i + 1, len(table))
    joined = pd.concat([table, pd.DataFrame(rows, columns=[c.name for c in GRIP_COLUMNS])], axis=1)
    parquet = write_results(joined, folder / RESULTS_GRIP_PARQUET)
    csv = write_results(joined, folder / RESULTS_GRIP_CSV)
    return GripProtocolResult(
        table=read_results(parquet),
        results_parquet=parquet,
        results_csv=csv,
        resolved=resolved,
        n_rows=len(table),
        n_run=n_run,
        n_resumed=n_resumed,
        n_rollouts=n_rollouts,
    )
