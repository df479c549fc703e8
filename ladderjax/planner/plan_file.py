"""A plan's files: ``.npz`` (arrays) + ``.json`` (summary), written and read back checked.

:func:`save_plan` writes a :class:`~ladderjax.planner.plan.Plan`; :func:`load_plan` reads one
field by field, so that a damaged or hand-edited file is one line naming the field, the value
and what is allowed (a ``ConfigError``), never a traceback from numpy or JSON.
"""

from __future__ import annotations

import json
import math
from dataclasses import fields
from pathlib import Path
from typing import Any

import numpy as np

from ladderjax.config.strict import at_key, from_mapping, short_repr
from ladderjax.errors import ConfigError, field_error
from ladderjax.feasibility.holds import LIMBS, MAX_AXES, MAX_CONTACTS, NO_GEOM, Stance
from ladderjax.ladder.spec import LadderSpec
from ladderjax.planner.plan import Plan, PrimitiveStatus
from ladderjax.report.table import BLOCKING_CONSTRAINTS as _LEGACY_CONSTRAINTS
from ladderjax.robot.names import BODY_JOINTS
from ladderjax.variants.hardware import HardwareVariant

_ARRAYS = ("qpos", "t_s", "stance_id", "primitive_id", "forces_n", "torques_nm")


def save_plan(plan: Plan, path: Path | str) -> tuple[Path, Path]:
    """Write ``path.npz`` and ``path.json``; returns both paths."""
    base = Path(path)
    base.parent.mkdir(parents=True, exist_ok=True)
    npz, js = base.with_suffix(".npz"), base.with_suffix(".json")
    arrays = {name: getattr(plan, name) for name in _ARRAYS}
    arrays |= {f"stance_{k}": np.asarray(v) for k, v in plan.stances._asdict().items()}
    np.savez_compressed(npz, **arrays)
    js.write_text(json.dumps(plan.summary(), indent=1) + "\n")
    return npz, js


_STANCE_FIELDS: dict[str, tuple[str, tuple[int, ...]]] = {
    # field: (kind, shape after the leading (S, 4)); kinds: "f" finite float, "i" int, "b" bool
    "active": ("b", ()),
    "body_id": ("i", ()),
    "point_local_m": ("f", (MAX_CONTACTS, 3)),
    "point_world_m": ("f", (MAX_CONTACTS, 3)),
    "normal": ("f", (MAX_CONTACTS, 3)),
    "mu": ("f", (MAX_CONTACTS,)),
    "contact_mask": ("b", (MAX_CONTACTS,)),
    "grip_group": ("i", (MAX_CONTACTS,)),
    "axis_local": ("f", (MAX_AXES, 3)),
    "axis_world": ("f", (MAX_AXES, 3)),
    "axis_mask": ("b", (MAX_AXES,)),
    "env_geom": ("i", ()),
    "rung_diameter_m": ("f", ()),
}
_KIND_TEXT = {"f": "finite numbers", "i": "integers", "b": "booleans"}
_STATES = ("planned", "failed", "not_reached")


class _Shown(str):
    """A summary of a value, shown as it is (``field_error`` reprs the value it is given)."""

    def __repr__(self) -> str:
        return str(self)


def _bad_plan(where: Path, field: str, value: object, allowed: str) -> ConfigError:
    """One line naming the plan file, the field, (a summary of) the value and what is allowed."""
    simple = isinstance(value, (bool, int, float, type(None), tuple)) or (
        isinstance(value, str) and len(value) <= 80
    )
    shown = value if simple else _Shown(short_repr(value))
    err = field_error(ConfigError, field, shown, allowed, str(where))
    assert isinstance(err, ConfigError)
    return err


def _read_summary(path: Path) -> dict[str, Any]:
    """The JSON summary of a plan file, as a mapping; any reading problem is one line."""
    if not path.is_file():
        raise _bad_plan(path, "plan file", str(path), "an existing .json (saved with its .npz)")
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except UnicodeDecodeError as e:
        raise ConfigError(f"{path}: not UTF-8 text (byte {e.start}); expected plan JSON") from None
    except json.JSONDecodeError as e:
        raise ConfigError(
            f"{path}: not valid JSON at line {e.lineno}, column {e.colno}: {e.msg}"
        ) from None
    except RecursionError:
        raise ConfigError(f"{path}: JSON nested too deeply; expected a plan's JSON") from None
    except OSError as e:
        raise ConfigError(f"{path}: cannot read: {e.strerror or type(e).__name__}") from None
    if not isinstance(doc, dict):
        raise _bad_plan(path, "(document)", doc, "a JSON object (a plan's summary)")
    return doc


def _need(doc: dict[str, Any], key: str, path: Path) -> Any:
    """``doc[key]``, or one line saying the plan lacks it."""
    if key not in doc:
        raise _bad_plan(path, key, "<missing>", "present (a plan written by save_plan)")
    return doc[key]


def _check_int(value: object, path: Path, field: str, lo: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < lo:
        raise _bad_plan(path, field, value, f"an integer >= {lo}")
    return value


def _check_str(value: object, path: Path, field: str) -> str:
    if not isinstance(value, str):
        raise _bad_plan(path, field, value, "a string")
    return value


# Plans saved before the failure fields were structured (2026-12) hold one text, "blocking":
# "<constraint>: <element>", and a stage "path (<segment>)".
_LEGACY_BLOCKING = "blocking"


def _from_legacy(stage: str, blocking: str) -> dict[str, str]:
    """``stage`` (and ``segment``, ``constraint``, ``element`` where a legacy ``blocking`` text
    gives them) of a saved status."""
    out = {"stage": stage}
    head, sep, rest = stage.partition(" (")
    if sep and rest.endswith(")"):
        out.update(stage=head, segment=rest[:-1])
    if blocking:
        constraint, sep, element = blocking.partition(":")
        known = constraint.strip() in _LEGACY_CONSTRAINTS
        out.update(
            constraint=constraint.strip() if known else "",
            element=element.strip() if known else blocking.strip(),
        )
    return out


def _primitive_status(raw: Any, path: Path, field: str) -> PrimitiveStatus:
    """One entry of ``primitives``, checked field by field."""
    if not isinstance(raw, dict):
        raise _bad_plan(path, field, raw, "a JSON object (a primitive's status)")
    known = {f.name for f in fields(PrimitiveStatus)} | {_LEGACY_BLOCKING}
    unknown = sorted(str(k) for k in raw if k not in known)
    if unknown:
        raise _bad_plan(path, f"{field}.{unknown[0]}", "<unknown key>", f"keys of {sorted(known)}")
    name = _check_str(_need(raw, "name", path), path, f"{field}.name")
    cycle = _check_int(_need(raw, "cycle", path), path, f"{field}.cycle", 0)
    state = _need(raw, "state", path)
    if state not in _STATES:
        raise _bad_plan(path, f"{field}.state", state, f"one of {list(_STATES)}")
    text = {
        key: _check_str(raw.get(key, ""), path, f"{field}.{key}")
        for key in ("stage", "segment", "constraint", "element", _LEGACY_BLOCKING)
    }
    text.update(_from_legacy(text.pop("stage"), text.pop(_LEGACY_BLOCKING)))
    reasons = raw.get("reasons", {})
    if not isinstance(reasons, dict):
        raise _bad_plan(path, f"{field}.reasons", reasons, "an object of counts")
    for k, v in reasons.items():
        _check_int(v, path, f"{field}.reasons.{k}", 0)
    n_configs = _check_int(raw.get("n_configs", 0), path, f"{field}.n_configs", 0)
    return PrimitiveStatus(name, cycle, state, **text, reasons=dict(reasons), n_configs=n_configs)


def _names_table(raw: Any, path: Path, field: str, n_rows: int) -> list[list[str]]:
    """``raw``: ``n_rows`` lists of one name per limb (a plan's ``stance_refs`` entry)."""
    ok = isinstance(raw, list) and len(raw) == n_rows
    ok = ok and all(
        isinstance(row, list) and len(row) == len(LIMBS) and all(isinstance(n, str) for n in row)
        for row in raw
    )
    if not ok:
        raise _bad_plan(path, field, raw, f"{n_rows} rows (one per stance) of {len(LIMBS)} names")
    return raw


def _read_arrays(path: Path) -> dict[str, np.ndarray]:
    """Every array of a plan's ``.npz``; a missing, empty or corrupt file is one line."""
    if not path.is_file():
        raise _bad_plan(path, "plan arrays", str(path), "an existing .npz file beside the .json")
    try:
        data = np.load(path, allow_pickle=False)
        if not isinstance(data, np.lib.npyio.NpzFile):
            raise ConfigError(f"{path}: a single array (.npy), not a plan's .npz archive")
        with data:
            return {name: np.asarray(data[name]) for name in data.files}
    except ConfigError:
        raise
    except Exception as e:  # an untrusted file: its readers raise many kinds of error
        # np.load raises whatever its zip/npy readers meet (EOFError, BadZipFile, zlib.error,
        # ValueError, OSError, ...); each means the same thing here.
        # The first sentence only (numpy's pickle refusal goes on to suggest trusting the file).
        reason = " ".join(str(e).split()).split(". ")[0][:100] or type(e).__name__
        raise ConfigError(f"{path}: not a readable plan .npz ({type(e).__name__}: {reason})") from e


def _array(
    arrays: dict[str, np.ndarray], name: str, kind: str, shape: tuple[int | None, ...], path: Path
) -> np.ndarray:
    """``arrays[name]`` checked: present, of ``kind``, of ``shape`` (None: any length), finite."""
    if name not in arrays:
        raise _bad_plan(path, name, "<missing>", f"an array of {_KIND_TEXT[kind]}")
    a = arrays[name]
    dtype_ok = {
        "f": a.dtype.kind in "fiu",
        "i": a.dtype.kind in "iu",
        "b": a.dtype.kind == "b",
    }[kind]
    if not dtype_ok:
        raise _bad_plan(path, f"{name}.dtype", str(a.dtype), f"{_KIND_TEXT[kind]}")
    same = a.ndim == len(shape) and all(
        n is None or n == m for n, m in zip(shape, a.shape, strict=True)
    )
    if not same:
        want = str(tuple("*" if n is None else n for n in shape)).replace("'", "")
        raise _bad_plan(path, f"{name}.shape", tuple(a.shape), f"shape {want}")
    if kind == "f":
        a = a.astype(np.float64)
        bad = ~np.isfinite(a)
        if bad.any():
            at = tuple(int(i) for i in np.argwhere(bad)[0])
            raise _bad_plan(path, f"{name}{list(at)}", float(a[at]), "finite numbers")
    elif kind == "i":
        if a.size and (a.min() < np.iinfo(np.int32).min or a.max() > np.iinfo(np.int32).max):
            raise _bad_plan(path, name, int(a.max()), "32-bit integers")
        a = a.astype(np.int32)
    return a


def _in_range(a: np.ndarray, lo: int, hi: int | None, path: Path, name: str, what: str) -> None:
    """Every entry of ``a`` in ``[lo, hi)`` (``hi`` None: no upper bound)."""
    bad = (a < lo) if hi is None else (a < lo) | (a >= hi)
    if bad.any():
        at = tuple(int(i) for i in np.argwhere(bad)[0])
        allowed = f"{what} >= {lo}" if hi is None else f"{what} in [{lo}, {hi - 1}]"
        raise _bad_plan(path, f"{name}{list(at)}", int(a[at]), allowed)


def _check_primitive_ids(prim: np.ndarray, n_planned: int, path: Path) -> None:
    """The start (-1), then the configurations of primitives 0 .. n_planned - 1 in order."""
    ok = prim[0] == -1 and bool(np.all(np.diff(prim) >= 0)) and bool(np.all(np.diff(prim) <= 1))
    ok = ok and (prim.size == 1 or prim[1] == 0) and int(prim[-1]) == n_planned - 1
    if len(prim) == 1:
        ok = ok and n_planned == 0
    if not ok:
        raise _bad_plan(
            path,
            "primitive_id",
            prim.tolist(),
            f"-1 (the start), then the configurations of the {n_planned} planned primitive(s), "
            "numbered from 0, in order",
        )


def load_plan(path: Path | str) -> Plan:
    """Read a plan written by :func:`save_plan` (either file's path, or their stem).

    Both files are checked before a :class:`Plan` is built, so a plan that loads is one the
    physics, the viewer and the reports can use: the summary's fields and types (a valid ladder
    and hardware variant, primitive statuses, stance names), every array's presence, dtype,
    shape (one row per configuration, one stance row per stance), finite values, times from
    0 strictly increasing, stance and primitive indices in range and in order.

    Raises:
        ConfigError: One line naming the file, the field, the value and what is allowed (a
            missing, empty, truncated or binary file too).
    """
    base = Path(path)
    base = base.with_suffix("") if base.suffix in (".npz", ".json") else base
    js, npz = base.with_suffix(".json"), base.with_suffix(".npz")
    summary = _read_summary(js)
    where = str(js)
    ladder = _need(summary, "ladder", js)
    variant = _need(summary, "variant", js)
    from_mapping(LadderSpec, ladder, at_key(where, "ladder"))
    from_mapping(HardwareVariant, variant, at_key(where, "variant"))
    seed = _check_int(_need(summary, "seed", js), js, "seed", 0)
    mode = _check_str(_need(summary, "mode", js), js, "mode")
    raw_prims = _need(summary, "primitives", js)
    if not isinstance(raw_prims, list):
        raise _bad_plan(js, "primitives", raw_prims, "a list of primitive statuses")
    primitives = [_primitive_status(p, js, f"primitives[{i}]") for i, p in enumerate(raw_prims)]
    names = _need(summary, "stance_names", js)
    if not isinstance(names, list) or not all(isinstance(n, str) for n in names):
        raise _bad_plan(js, "stance_names", names, "a list of strings")
    timings = _need(summary, "timings", js)
    ok = isinstance(timings, dict) and all(
        isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
        for v in timings.values()
    )
    if not ok:
        raise _bad_plan(js, "timings", timings, "an object of finite seconds")
    attempts = _check_int(_need(summary, "attempts", js), js, "attempts", 0)
    arrays = _read_arrays(npz)
    qpos = _array(arrays, "qpos", "f", (None, None), npz)
    n = qpos.shape[0]
    if n < 1 or qpos.shape[1] < 1:
        raise _bad_plan(npz, "qpos.shape", tuple(qpos.shape), "(T >= 1, nq >= 1)")
    t_s = _array(arrays, "t_s", "f", (n,), npz)
    if t_s[0] < 0 or not bool(np.all(np.diff(t_s) > 0)):
        k = 0 if t_s[0] < 0 else int(np.argmax(np.diff(t_s) <= 0)) + 1
        raise _bad_plan(npz, f"t_s[{k}]", float(t_s[k]), "times from >= 0, strictly increasing")
    stance = {
        k: _array(arrays, f"stance_{k}", kind, (None, len(LIMBS), *rest), npz)
        for k, (kind, rest) in _STANCE_FIELDS.items()
    }
    n_stances = stance["active"].shape[0]
    for k, a in stance.items():
        if a.shape[0] != n_stances or n_stances < 1:
            raise _bad_plan(npz, f"stance_{k}.shape", tuple(a.shape), f"({n_stances} >= 1, ...)")
    if len(names) != n_stances:
        raise _bad_plan(js, "stance_names", f"{len(names)} names", f"{n_stances} (one per stance)")
    _in_range(stance["body_id"], 0, None, npz, "stance_body_id", "body ids")
    _in_range(stance["env_geom"], NO_GEOM, None, npz, "stance_env_geom", "geom ids")
    stance_id = _array(arrays, "stance_id", "i", (n,), npz)
    _in_range(stance_id, 0, n_stances, npz, "stance_id", "stance indices")
    primitive_id = _array(arrays, "primitive_id", "i", (n,), npz)
    n_planned = 0
    while n_planned < len(primitives) and primitives[n_planned].state == "planned":
        n_planned += 1
    _check_primitive_ids(primitive_id, n_planned, npz)
    forces_n = _array(arrays, "forces_n", "f", (n, len(LIMBS) * MAX_CONTACTS, 3), npz)
    torques_nm = _array(arrays, "torques_nm", "f", (n, len(BODY_JOINTS)), npz)
    refs = summary.get("stance_refs")
    if refs is not None:
        if not isinstance(refs, dict) or set(refs) != {"body", "env_geom"}:
            raise _bad_plan(js, "stance_refs", refs, "null or {body, env_geom}")
        refs = {k: _names_table(refs[k], js, f"stance_refs.{k}", n_stances) for k in refs}
    return Plan(
        ladder=ladder,
        variant=variant,
        seed=seed,
        mode=mode,
        primitives=primitives,
        qpos=qpos,
        t_s=t_s,
        stance_id=stance_id,
        primitive_id=primitive_id,
        forces_n=forces_n,
        torques_nm=torques_nm,
        stances=Stance(**stance),
        stance_names=names,
        timings=dict(timings),
        attempts=attempts,
        stance_refs=refs,
    )
