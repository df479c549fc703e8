"""A results table on disk, checked: :func:`read_results` reads one (parquet or CSV) and checks it
with :func:`validate_results` against the schema of :mod:`ladderjax.report.table`;
:func:`write_results` writes one. A bad table is one line naming the column, the value and what
is allowed (a ``ConfigError``), never a pandas traceback.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pandas as pd
from pandas.api import types as pdt

from ladderjax.errors import ConfigError, field_error
from ladderjax.report.table import (
    BESIDE_GROUPS,
    BLOCKING_CONSTRAINTS,
    BLOCKING_STAGES,
    FAILURE_MODE_COLUMNS,
    FAILURE_UNKNOWN,
    FAILURE_VALUES,
    GRIP_SEARCH_STATES,
    GRIP_SETTINGS,
    MISSING_READS_AS,
    N_FULL_CYCLE,
    N_MOUNT,
    OPTIONAL_GROUPS,
    PHYSICS_FAILURE_COLUMNS,
    PLAN_COLUMNS,
    REJECTED_COLUMNS,
    RESULT_COLUMNS,
    ROW_KEY,
    VARIANT_COLUMNS,
    Column,
    ColumnKind,
    column,
    has_grip,
    has_physics,
)
from ladderjax.variants.hardware import VARIANT_PARAMETERS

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
    **dict.fromkeys(FAILURE_MODE_COLUMNS, FAILURE_VALUES),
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
    | {name for name in MISSING_READS_AS if name.endswith("_failure_s")}
)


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
    for mode, success in FAILURE_MODE_COLUMNS.items():
        if mode in df.columns and success in df.columns:
            known = df[mode].to_numpy() != FAILURE_UNKNOWN
            wrong = known & ((df[mode].to_numpy() == "completed") != df[success].to_numpy())
            if wrong.any():
                i = int(np.argmax(wrong))
                allowed = f"'completed' exactly where {success} (= {bool(df[success].iloc[i])})"
                raise _bad(mode, df[mode].iloc[i], allowed, where)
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
    torque exactly where ``grip_search`` is ``'found'``. Their failure columns
    (:data:`MISSING_READS_AS`, beside or in the group) may be missing (tables written before
    them; the report reads them as ``'unknown'``) and are checked when present: a known
    failure mode, ``'completed'`` exactly on success.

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
            if col.name not in present and col.name not in MISSING_READS_AS:
                together = f" (the {group} columns come together; found {found[0]})"
                allowed = f"{_KIND_DOC[col.kind]}: {col.doc}{together}"
                raise _bad(col.name, "<missing>", allowed, where)
        # A failure column of a table written before it stays missing (it reads as unknown).
        with_group = group_columns + BESIDE_GROUPS.get(group, ())
        columns += tuple(c for c in with_group if c.name in present)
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
            every = (*RESULT_COLUMNS, *PHYSICS_FAILURE_COLUMNS)
            str_columns = [c.name for c in every if c.kind == "str"]
            # '' is a real value of the blocking columns: only numeric columns may read as NaN.
            na_columns = [c.name for c in every if c.kind in ("float", "int")]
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


def merge_results(paths: Sequence[str | Path]) -> pd.DataFrame:
    """Read several results files (e.g. one sweep's seeds 0..K-1 and another's K..) as one table.

    Each row's ``plan_path`` is rebased from its own file's folder onto the first file's, so the
    merged table's plans are found from the first folder, as a single sweep's are.

    Args:
        paths: The files (at least one).

    Returns:
        The validated union of their rows.

    Raises:
        ConfigError: A file as :func:`read_results` rejects it, or a (variant, ladder, seed) in
            two files, or a variant whose parameters differ between them.
    """
    if not paths:
        raise field_error(ConfigError, "results files", "[]", "at least one file")
    base = Path(paths[0]).parent
    tables = []
    for path in paths:
        df = read_results(path).copy()
        folder = Path(path).parent
        if folder.resolve() != base.resolve():
            df["plan_path"] = [
                os.path.relpath(folder / p, base) if p else "" for p in df["plan_path"]
            ]
        tables.append(df)
    where = " + ".join(str(p) for p in paths)
    return validate_results(pd.concat(tables, ignore_index=True), where=where)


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


def results_table_path(results_dir: str | Path) -> Path:
    """The sweep's table in ``results_dir`` (``results.parquet``, else ``results.csv``).

    Raises:
        ConfigError: No such folder, or it holds neither file.
    """
    folder = Path(results_dir)
    if not folder.is_dir():
        raise field_error(
            ConfigError, "RESULTS_DIR", str(results_dir), "an existing sweep results folder"
        )
    for name in ("results.parquet", "results.csv"):
        if (folder / name).is_file():
            return folder / name
    raise field_error(
        ConfigError, "RESULTS_DIR", str(results_dir), "a folder with results.parquet or .csv"
    )


def find_row(
    table: pd.DataFrame, variant: str, incline_deg: float, spacing_m: float, seed: int | None
) -> pd.Series:
    """The table's row of (variant, incline, spacing, seed); seed None = the lowest seed.

    Raises:
        ConfigError: One line naming the flag whose value has no row, and what the table has.
    """
    variants = sorted(set(table["variant"]))
    rows = table[table["variant"] == variant]
    if rows.empty:
        raise field_error(ConfigError, "--variant", variant, f"a variant of the table: {variants}")
    on = np.isclose(rows["incline_deg"].to_numpy(float), incline_deg) & np.isclose(
        rows["rung_spacing_m"].to_numpy(float), spacing_m
    )
    if not on.any():
        pairs = zip(rows["incline_deg"], rows["rung_spacing_m"], strict=True)
        ladders = sorted({(float(a), float(s)) for a, s in pairs})
        shown = ", ".join(f"{a:g}/{s:g}" for a, s in ladders[:12])
        raise field_error(
            ConfigError,
            "--incline/--spacing",
            f"{incline_deg:g}/{spacing_m:g}",
            f"a ladder of variant {variant!r} (incline/spacing: {shown})",
        )
    rows = rows[on]
    seeds = sorted(int(s) for s in rows["seed"])
    pick = seeds[0] if seed is None else seed
    rows = rows[rows["seed"] == pick]
    if rows.empty:
        raise field_error(ConfigError, "--seed", seed, f"a seed of that row: {seeds}")
    return rows.iloc[0]
