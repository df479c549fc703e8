"""The results table of a sweep: one row per (hardware variant, ladder, planner seed).

The sweep runner writes it (parquet or CSV); the report reads it back with
:func:`read_results`, which checks it with :func:`validate_results`. :data:`RESULT_COLUMNS` is
the schema: each column's name, kind and meaning. Extra columns are allowed and kept.

The physics columns (:data:`PHYSICS_COLUMNS`, written by ``ladderjax sweep --validate``) are
optional as a group: a table has all of them or none, so tables of sweeps without physics
validation (and those written before it existed) stay valid. So are the grip protocol's
columns (:data:`GRIP_COLUMNS`, ``ladderjax validate-grid``: the outcome with each grip setting
of :data:`GRIP_SETTINGS` and the finger torque each plan needs), in ``results_grip.parquet``.

A ladder is identified by ``(incline_deg, rung_spacing_m)``; a variant by ``variant`` (its
parameters sit beside it on every row and must agree between its rows).
"""

from __future__ import annotations

from pathlib import Path
from typing import Literal, NamedTuple

import numpy as np
import pandas as pd
from pandas.api import types as pdt

from ladderjax.errors import ConfigError, field_error
from ladderjax.variants.hardware import VARIANT_PARAMETERS

ColumnKind = Literal["str", "float", "int", "bool"]

# Primitive instances of the mount (placeHands, placeLFoot, placeRFoot) and of the first climbing
# cycle (moveLHand, moveRHand, moveLFoot, moveRFoot): the paper's 0-7 scale.
N_MOUNT = 3
N_FULL_CYCLE = 7
PRIMITIVE_NAMES: tuple[str, ...] = (
    "placeHands",
    "placeLFoot",
    "placeRFoot",
    "moveLHand",
    "moveRHand",
    "moveLFoot",
    "moveRFoot",
)
BLOCKING_STAGES: tuple[str, ...] = ("lift", "destination", "waypoint", "path")
BLOCKING_CONSTRAINTS: tuple[str, ...] = (
    "contact",
    "joint_limit",
    "env_collision",
    "self_collision",
    "equilibrium",
    "non_finite",
    "wraps_rung",  # the planner's: every feasible destination has a leg around a rung
)
# A variant's parameters, one float column each, from the variant's own schema.
VARIANT_COLUMNS: tuple[str, ...] = tuple(p.name for p in VARIANT_PARAMETERS)
LADDER_KEY: tuple[str, ...] = ("incline_deg", "rung_spacing_m")
ROW_KEY: tuple[str, ...] = ("variant", *LADDER_KEY, "seed")


class Column(NamedTuple):
    """One column of the results table.

    Attributes:
        name: Column name.
        kind: ``str``, ``float`` (float64), ``int`` (int64) or ``bool``.
        doc: What it holds, with units.
        optional: Part of an optional group (the physics columns): all or none of the group.
    """

    name: str
    kind: ColumnKind
    doc: str
    optional: bool = False


# ``physics_reason`` of a row whose plan has no primitive to execute (nothing was validated).
NO_PLAN = "no plan"

PLAN_COLUMNS: tuple[Column, ...] = (
    Column("variant", "str", "hardware variant name (configs/hardware.yaml)"),
    *(Column(p.name, "float", p.doc) for p in VARIANT_PARAMETERS),
    Column("incline_deg", "float", "ladder inclination from horizontal, deg (90 = vertical)"),
    Column("rung_spacing_m", "float", "ladder rung spacing, m"),
    Column("seed", "int", "planner seed"),
    Column("n_planned", "int", "primitive instances planned in sequence (7 = mount + cycle)"),
    Column("mounted", "bool", "n_planned >= 3"),
    Column("fully_solved", "bool", "n_planned >= 7"),
    Column("plan_time_s", "float", "planner wall time, s"),
    Column("attempts", "int", "planner restarts used"),
    Column("blocking_primitive", "str", "first primitive not planned ('' if none)"),
    Column("blocking_stage", "str", "where it failed: lift/destination/waypoint/path or ''"),
    Column("blocking_constraint", "str", "constraint that blocked it most, or ''"),
    Column("blocking_detail", "str", "its element, e.g. 'Body_RKP_shin0 / ladder_rung2'"),
    *(
        Column(
            f"rejected_{c}",
            "int",
            f"samples of the blocking step whose first failing constraint was {c} (0 if none)",
        )
        for c in BLOCKING_CONSTRAINTS
    ),
    Column("plan_path", "str", "saved plan file, relative to the results folder"),
)
# The per-constraint rejection counts of the blocking step, in BLOCKING_CONSTRAINTS order.
REJECTED_COLUMNS: tuple[str, ...] = tuple(f"rejected_{c}" for c in BLOCKING_CONSTRAINTS)
PHYSICS_COLUMNS: tuple[Column, ...] = (
    Column(
        "physics_completed",
        "int",
        "primitives completed in physics in sequence from the start (<= n_planned; 0 when "
        "not validated)",
        optional=True,
    ),
    Column(
        "physics_success",
        "bool",
        "every planned primitive completed in physics, the whole plan simulated, no fall",
        optional=True,
    ),
    Column(
        "physics_reason",
        "str",
        f"first physics failure ('' on success, {NO_PLAN!r} when nothing was planned to run)",
        optional=True,
    ),
    Column(
        "physics_fell",
        "bool",
        "the torso dropped or tilted past the fall thresholds at some record",
        optional=True,
    ),
    Column(
        "physics_diverged",
        "bool",
        "the simulated state turned non-finite or faster than the divergence threshold",
        optional=True,
    ),
    Column(
        "physics_peak_torque_fraction",
        "float",
        "largest |torque| / limit over the body joints (1 = saturated); NaN when not validated",
        optional=True,
    ),
)
# The grip settings of the paper's physics validation (``ladderjax validate-grid``, method.md
# "Experiments to reproduce"): every planned row rolled out with a very strong hand and with the
# real one; their torques sit in the table beside the outcomes.
GRIP_SETTINGS: dict[str, str] = {
    "strong": "a very strong hand (method.md: 10 N m fingers)",
    "real": "the real hand (method.md: 0.8 N m fingers, 1.6 N m thumbs)",
}
# ``grip_search``: the finger torque a plan needs was found (``grip_needed_nm``), even the
# search's upper end does not complete it, or the row was not searched (not a fully planned climb
# by default, or nothing planned).
GRIP_SEARCH_STATES: tuple[str, ...] = ("found", "above_hi", "not_searched")


def _grip_setting_columns(name: str, doc: str) -> tuple[Column, ...]:
    return (
        Column(f"grip_{name}_finger_nm", "float", f"{doc}: finger torque limit, N m", True),
        Column(f"grip_{name}_thumb_nm", "float", f"{doc}: thumb torque limit, N m", True),
        Column(
            f"grip_{name}_completed",
            "int",
            f"primitives completed in physics with {doc}, in sequence (0 when not rolled out)",
            True,
        ),
        Column(
            f"grip_{name}_success",
            "bool",
            f"every planned primitive completed in physics with {doc}",
            True,
        ),
        Column(
            f"grip_{name}_reason",
            "str",
            f"first physics failure with {doc} ('' on success, {NO_PLAN!r} when not rolled out)",
            True,
        ),
    )


GRIP_COLUMNS: tuple[Column, ...] = (
    *(c for name, doc in GRIP_SETTINGS.items() for c in _grip_setting_columns(name, doc)),
    Column(
        "grip_search",
        "str",
        f"bisection of the finger torque the plan needs: one of {list(GRIP_SEARCH_STATES)}",
        True,
    ),
    Column(
        "grip_needed_nm",
        "float",
        "smallest finger torque limit found with which the plan completes (the upper end of "
        "the final bracket; thumbs at the protocol's thumb ratio), N m; NaN unless found",
        True,
    ),
    Column(
        "grip_needed_lo_nm",
        "float",
        "lower end of the final bracket (fails, or is the search's lower end), N m; NaN when "
        "not searched",
        True,
    ),
    Column("grip_rollouts", "int", "rollouts the row took in the grip protocol", True),
)
RESULT_COLUMNS: tuple[Column, ...] = PLAN_COLUMNS + PHYSICS_COLUMNS + GRIP_COLUMNS
# The optional groups: each is all present or all absent.
OPTIONAL_GROUPS: dict[str, tuple[Column, ...]] = {
    "physics": PHYSICS_COLUMNS,
    "grip": GRIP_COLUMNS,
}

_NUMPY_DTYPE: dict[ColumnKind, str] = {
    "str": "str",
    "float": "float64",
    "int": "int64",
    "bool": "bool",
}
_KIND_DOC: dict[ColumnKind, str] = {
    "str": "a column of strings without missing values",
    "float": "a numeric column of finite values",
    "int": "a column of whole numbers",
    "bool": "a column of True/False",
}
_ALLOWED_VALUES: dict[str, tuple[str, ...]] = {
    "blocking_stage": ("", *BLOCKING_STAGES),
    "blocking_constraint": ("", *BLOCKING_CONSTRAINTS),
    "grip_search": GRIP_SEARCH_STATES,
}
# The ladder's ranges (ladderjax.ladder.spec.LadderSpec: incline 45..90 deg, rung spacing in
# (0, 1] m): (low, high, low excluded). Kept here: the report imports nothing of the model.
_RANGES: dict[str, tuple[float, float, bool]] = {
    "incline_deg": (45.0, 90.0, False),
    "rung_spacing_m": (0.0, 1.0, True),
}
# Columns that may hold NaN (a run that never reported a time; a row not validated).
_NAN_ALLOWED = frozenset(
    {"plan_time_s", "physics_peak_torque_fraction", "grip_needed_nm", "grip_needed_lo_nm"}
)


def column(df: pd.DataFrame, name: str) -> pd.Series:
    """Column ``name`` of ``df`` as a Series (typed: ``df[name]`` may also be a frame)."""
    series = df[name]
    assert isinstance(series, pd.Series), name
    return series


def has_physics(df: pd.DataFrame) -> bool:
    """Whether ``df`` has the physics columns (a table of ``sweep --validate``)."""
    return PHYSICS_COLUMNS[0].name in set(map(str, df.columns))


def has_grip(df: pd.DataFrame) -> bool:
    """Whether ``df`` has the grip protocol's columns (a table of ``validate-grid``)."""
    return GRIP_COLUMNS[0].name in set(map(str, df.columns))


def rows_of(df: pd.DataFrame, variant: str) -> pd.DataFrame:
    """The rows of ``df`` whose ``variant`` is ``variant``."""
    return df.loc[column(df, "variant").to_numpy() == variant]


def _bad(column: str, value: object, allowed: str, where: str) -> ConfigError:
    err = field_error(ConfigError, f"results.{column}", value, allowed, where)
    assert isinstance(err, ConfigError)
    return err


def _first_bad(series: pd.Series, mask: np.ndarray) -> object:
    """The first value of ``series`` where ``mask`` holds, as a plain Python value."""
    value = series[mask].iloc[0]
    return value.item() if isinstance(value, np.generic) else value


def _coerce(series: pd.Series, col: Column, where: str) -> pd.Series:
    """``series`` converted to the column's kind; raises naming the column if it is not one."""
    dtype = series.dtype
    allowed = _KIND_DOC[col.kind]
    if col.kind == "str":
        if not (pdt.is_string_dtype(dtype) or pdt.is_object_dtype(dtype)):
            raise _bad(col.name, f"<{dtype} column>", allowed, where)
        is_str = series.map(lambda v: isinstance(v, str)).to_numpy(dtype=bool)
        if not is_str.all():
            raise _bad(col.name, _first_bad(series, ~is_str), allowed, where)
        return series.astype(_NUMPY_DTYPE["str"])
    if col.kind == "bool":
        if not pdt.is_bool_dtype(dtype) or bool(series.isna().to_numpy().any()):
            raise _bad(col.name, f"<{dtype} column>", allowed, where)
        return series.astype(_NUMPY_DTYPE["bool"])
    if pdt.is_bool_dtype(dtype) or not pdt.is_numeric_dtype(dtype):
        raise _bad(col.name, f"<{dtype} column>", allowed, where)
    values = series.to_numpy(dtype=np.float64, na_value=np.nan)
    finite = np.isfinite(values) | (np.isnan(values) & (col.name in _NAN_ALLOWED))
    if not finite.all():
        raise _bad(col.name, _first_bad(series, ~finite), allowed, where)
    if col.kind == "int":
        # Whole-valued floats (a column that went through NaN-capable storage) are accepted.
        whole = values == np.round(values)
        if not whole.all():
            raise _bad(col.name, _first_bad(series, ~whole), allowed, where)
        return pd.Series(values.astype(np.int64), index=series.index, name=col.name)
    return pd.Series(values, index=series.index, name=col.name)


def _check_values(df: pd.DataFrame, where: str) -> None:
    """Value rules between and within columns (after the kinds are right)."""
    n_planned = df["n_planned"].to_numpy()
    if (n_planned < 0).any():
        raise _bad("n_planned", int(n_planned.min()), ">= 0", where)
    for flag, n_min in (("mounted", N_MOUNT), ("fully_solved", N_FULL_CYCLE)):
        wrong = df[flag].to_numpy() != (n_planned >= n_min)
        if wrong.any():
            i = int(np.argmax(wrong))
            raise _bad(
                flag,
                bool(df[flag].iloc[i]),
                f"n_planned >= {n_min} (n_planned = {n_planned[i]})",
                where,
            )
    for name in ("plan_time_s", "attempts", "seed", *REJECTED_COLUMNS):
        negative = df[name].to_numpy() < 0
        if negative.any():
            raise _bad(name, _first_bad(column(df, name), negative), ">= 0", where)
    for name, (lo, hi, lo_open) in _RANGES.items():
        values = df[name].to_numpy()
        outside = ((values <= lo) if lo_open else (values < lo)) | (values > hi)
        if outside.any():
            lo_txt = f"> {lo:g}" if lo_open else f">= {lo:g}"
            allowed = f"a number {lo_txt} and <= {hi:g} (a ladder's range)"
            raise _bad(name, _first_bad(column(df, name), outside), allowed, where)
    for p in VARIANT_PARAMETERS:
        values = df[p.name].to_numpy()
        outside = (values < p.lo) | (values > p.hi)
        if outside.any():
            allowed = f"a number in [{p.lo:g}, {p.hi:g}] (a variant's range)"
            raise _bad(p.name, _first_bad(column(df, p.name), outside), allowed, where)
    for name, allowed in _ALLOWED_VALUES.items():
        if name not in df.columns:  # an optional group's column
            continue
        unknown = ~df[name].isin(allowed).to_numpy()
        if unknown.any():
            raise _bad(
                name, _first_bad(column(df, name), unknown), f"one of {list(allowed)}", where
            )
    duplicated = df.duplicated(list(ROW_KEY)).to_numpy()
    if duplicated.any():
        row = df.loc[duplicated, list(ROW_KEY)].iloc[0].tolist()
        raise _bad("(variant, incline_deg, rung_spacing_m, seed)", row, "one row per key", where)
    if has_physics(df):
        _check_physics(df, n_planned, where)
    if has_grip(df):
        _check_grip(df, n_planned, where)
    for name in VARIANT_COLUMNS:
        n_values = df.groupby("variant", sort=False)[name].nunique(dropna=False)
        several = n_values.to_numpy() > 1
        if several.any():
            variant = str(n_values.index[int(np.argmax(several))])
            raise _bad(name, f"several values for variant {variant!r}", "one per variant", where)


def _check_completed(df: pd.DataFrame, prefix: str, n_planned: np.ndarray, where: str) -> None:
    """``<prefix>_completed`` in [0, n_planned], equal to it where ``<prefix>_success``."""
    completed = df[f"{prefix}_completed"].to_numpy()
    for wrong, allowed in (
        (completed < 0, ">= 0"),
        (completed > n_planned, "<= n_planned"),
        (df[f"{prefix}_success"].to_numpy() & (completed != n_planned), "n_planned on success"),
    ):
        if wrong.any():
            i = int(np.argmax(wrong))
            raise _bad(
                f"{prefix}_completed",
                int(completed[i]),
                f"{allowed} (n_planned = {n_planned[i]})",
                where,
            )


def _check_physics(df: pd.DataFrame, n_planned: np.ndarray, where: str) -> None:
    """Value rules of the physics columns: nothing completes that was not planned."""
    _check_completed(df, "physics", n_planned, where)
    peak = df["physics_peak_torque_fraction"].to_numpy()
    negative = peak < 0  # NaN compares False: a row not validated
    if negative.any():
        raise _bad("physics_peak_torque_fraction", float(peak[negative][0]), ">= 0", where)


def _check_grip(df: pd.DataFrame, n_planned: np.ndarray, where: str) -> None:
    """Value rules of the grip columns: per setting as the physics columns, torques >= 0, and
    a torque needed exactly where the search found one, above its bracket's lower end."""
    for name in GRIP_SETTINGS:
        _check_completed(df, f"grip_{name}", n_planned, where)
        for part in ("finger", "thumb"):
            col = f"grip_{name}_{part}_nm"
            negative = df[col].to_numpy() < 0
            if negative.any():
                raise _bad(col, _first_bad(column(df, col), negative), ">= 0", where)
    found = df["grip_search"].to_numpy() == "found"
    needed = df["grip_needed_nm"].to_numpy()
    lo = df["grip_needed_lo_nm"].to_numpy()
    wrong = found != np.isfinite(needed)
    if wrong.any():
        i = int(np.argmax(wrong))
        state = df["grip_search"].iloc[i]
        allowed = "a torque >= 0 where grip_search is 'found', NaN elsewhere"
        raise _bad(
            "grip_needed_nm", float(needed[i]), f"{allowed} (grip_search = {state!r})", where
        )
    with np.errstate(invalid="ignore"):
        wrong = found & ~((lo >= 0) & (lo < needed))
    if wrong.any():
        i = int(np.argmax(wrong))
        allowed = f"in [0, grip_needed_nm) (grip_needed_nm = {needed[i]:g})"
        raise _bad("grip_needed_lo_nm", float(lo[i]), allowed, where)
    negative = df["grip_rollouts"].to_numpy() < 0
    if negative.any():
        raise _bad(
            "grip_rollouts", _first_bad(column(df, "grip_rollouts"), negative), ">= 0", where
        )


def validate_results(df: pd.DataFrame, where: str = "") -> pd.DataFrame:
    """Check a results table against :data:`RESULT_COLUMNS` and return it with exact dtypes.

    Numeric columns are converted (an int column where a float is expected, whole-valued floats
    where an int is expected); anything else that does not fit is an error. Besides the kinds,
    it checks that ``mounted`` and ``fully_solved`` agree with ``n_planned``, that the ladders
    are in a ladder's ranges (incline 45-90 deg, spacing in (0, 1] m), that seeds, times,
    attempts and rejection counts are not negative, that
    ``blocking_stage`` and ``blocking_constraint`` hold known values, that each
    (variant, ladder, seed) has one row, and that a variant's parameters agree between its rows.
    The optional groups (:data:`OPTIONAL_GROUPS`: the physics columns, the grip protocol's)
    are each all present or all absent; when present, ``0 <= physics_completed <= n_planned``
    (equal on ``physics_success``), the same of each grip setting, and ``grip_needed_nm`` is a
    torque exactly where ``grip_search`` is ``'found'``.

    Args:
        df: The table; extra columns are kept as they are.
        where: Where it came from (a file name), prefixed to error messages.

    Returns:
        A copy of ``df`` with every schema column in its kind's dtype, index reset.

    Raises:
        ConfigError: One line naming the first missing or bad column, the value and what is
            allowed.
    """
    if not isinstance(df, pd.DataFrame):
        raise _bad("(table)", type(df).__name__, "a pandas DataFrame", where)
    if len(df) == 0:
        raise _bad("(rows)", 0, "at least one row", where)
    present = set(map(str, df.columns))
    for col in PLAN_COLUMNS:
        if col.name not in present:
            raise _bad(col.name, "<missing>", f"{_KIND_DOC[col.kind]}: {col.doc}", where)
    columns = PLAN_COLUMNS
    for group, group_columns in OPTIONAL_GROUPS.items():
        found = [c.name for c in group_columns if c.name in present]
        if not found:
            continue
        for col in group_columns:
            if col.name not in present:
                together = f" (the {group} columns come together; found {found[0]})"
                allowed = f"{_KIND_DOC[col.kind]}: {col.doc}{together}"
                raise _bad(col.name, "<missing>", allowed, where)
        columns += group_columns
    out = df.reset_index(drop=True)
    for col in columns:
        out[col.name] = _coerce(column(out, col.name), col, where)
    _check_values(out, where)
    return out


def read_results(path: str | Path) -> pd.DataFrame:
    """Read a results table from ``.parquet`` or ``.csv`` (by suffix) and validate it.

    Args:
        path: The file.

    Returns:
        The validated table (see :func:`validate_results`).

    Raises:
        ConfigError: The file is missing, has another suffix, cannot be parsed, or its table
            does not fit the schema.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".parquet", ".csv"):
        raise field_error(ConfigError, "results path", str(path), "a .parquet or .csv file")
    if not path.is_file():
        raise field_error(ConfigError, "results path", str(path), "an existing file")
    try:
        if suffix == ".parquet":
            df = pd.read_parquet(path)
        else:
            str_columns = [c.name for c in RESULT_COLUMNS if c.kind == "str"]
            # '' is a real value of the blocking columns: only numeric columns may read as NaN.
            na_columns = [c.name for c in RESULT_COLUMNS if c.kind in ("float", "int")]
            df = pd.read_csv(
                path,
                dtype=dict.fromkeys(str_columns, "str"),
                keep_default_na=False,
                na_values={c: ["", "nan", "NaN"] for c in na_columns},
            )
    except (OSError, ValueError) as e:
        first_line = str(e).splitlines()[0] if str(e) else type(e).__name__
        raise field_error(
            ConfigError, "results file", str(path), f"a readable table ({first_line})"
        ) from e
    return validate_results(df, where=str(path))


def write_results(df: pd.DataFrame, path: str | Path) -> Path:
    """Validate a results table and write it as ``.parquet`` or ``.csv`` (by suffix).

    Args:
        df: The table.
        path: Target file; its folder is created.

    Returns:
        ``path``.

    Raises:
        ConfigError: The suffix is neither, or the table does not fit the schema.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".parquet", ".csv"):
        raise field_error(ConfigError, "results path", str(path), "a .parquet or .csv file")
    table = validate_results(df)
    path.parent.mkdir(parents=True, exist_ok=True)
    if suffix == ".parquet":
        table.to_parquet(path, index=False)
    else:
        table.to_csv(path, index=False)
    return path


def variant_order(df: pd.DataFrame) -> list[str]:
    """Variant names in order of first appearance in the table."""
    return [str(v) for v in dict.fromkeys(column(df, "variant").tolist())]


def ladder_count(df: pd.DataFrame) -> int:
    """Number of distinct ladders ``(incline_deg, rung_spacing_m)`` in the table."""
    return len(df.drop_duplicates(list(LADDER_KEY)))
