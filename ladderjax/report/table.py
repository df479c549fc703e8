"""The results table of a sweep: one row per (hardware variant, ladder, planner seed).

The sweep runner writes it (parquet or CSV); the report reads it back with
:func:`~ladderjax.report.results_file.read_results`, which checks it against this schema
(:func:`~ladderjax.report.results_file.validate_results`). :data:`RESULT_COLUMNS` is the
schema: each column's name, kind and meaning. Extra columns are allowed and kept.

The physics columns (:data:`PHYSICS_COLUMNS`, written by ``ladderjax sweep --validate``) are
optional as a group: a table has all of them or none, so tables of sweeps without physics
validation (and those written before it existed) stay valid. So are the grip protocol's
columns (:data:`GRIP_COLUMNS`, ``ladderjax validate-grid``: the outcome with each grip setting
of :data:`GRIP_SETTINGS` and the finger torque each plan needs), in ``results_grip.parquet``.

The first failure of each rollout, named (:data:`FAILURE_MODES`), has three columns per rollout:
``<prefix>_failure_mode``, ``_failure_primitive`` and ``_failure_s``: beside the physics columns
(:data:`PHYSICS_FAILURE_COLUMNS`, ``physics_``) and, per grip setting, among the grip columns
(``grip_<setting>_``). Tables written before they existed stay readable: where their group is
present they may be missing, and then read as :data:`FAILURE_UNKNOWN` ('' and NaN;
:data:`MISSING_READS_AS`, :func:`failure_column`).

A ladder is identified by ``(incline_deg, rung_spacing_m)``; a variant by ``variant`` (its
parameters sit beside it on every row and must agree between its rows).
"""

from __future__ import annotations

from typing import Literal, NamedTuple

import pandas as pd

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
# The first failure of a rollout in physics (ladderjax.physics.failure.FAILURE_MODES, the same
# names in the same order; kept here: the report imports nothing of the model).
FAILURE_MODES: tuple[str, ...] = (
    "completed",
    "lower_leg_on_ladder",
    "landed_off_target",
    "foot_slipped",
    "hand_slipped",
    "tipped_back",
    "unstable",
    "other",
)
# The mode of a table written before the failure columns existed.
FAILURE_UNKNOWN = "unknown"
# What a failure-mode column may hold: a mode, unknown, or NO_PLAN (not rolled out).
FAILURE_VALUES: tuple[str, ...] = (*FAILURE_MODES, FAILURE_UNKNOWN, NO_PLAN)


def failure_columns(prefix: str, doc: str, optional: bool = True) -> tuple[Column, ...]:
    """``<prefix>_failure_mode``, ``_failure_primitive``, ``_failure_s`` of one rollout."""
    return (
        Column(
            f"{prefix}_failure_mode",
            "str",
            f"first failure in time {doc}: one of {list(FAILURE_MODES)} ('completed' exactly "
            f"on success; {NO_PLAN!r} when not rolled out, {FAILURE_UNKNOWN!r} in tables "
            "written before the column)",
            optional,
        ),
        Column(
            f"{prefix}_failure_primitive",
            "str",
            f"primitive in whose window it was first seen {doc} ('' on success, not rolled out, "
            "unknown, or outside every primitive's window)",
            optional,
        ),
        Column(
            f"{prefix}_failure_s",
            "float",
            f"simulated time it was first seen {doc}, s (NaN on success, not rolled out, unknown)",
            optional,
        ),
    )


# Beside PHYSICS_COLUMNS (not in the group: a table of ``sweep --validate`` without them reads
# them as unknown).
PHYSICS_FAILURE_COLUMNS: tuple[Column, ...] = failure_columns("physics", "in physics")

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
        *failure_columns(f"grip_{name}", f"with {doc}"),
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
# The optional groups: each is all present or all absent (but MISSING_READS_AS).
OPTIONAL_GROUPS: dict[str, tuple[Column, ...]] = {
    "physics": PHYSICS_COLUMNS,
    "grip": GRIP_COLUMNS,
}
# Columns that come with a group without being in it (checked with it when present).
BESIDE_GROUPS: dict[str, tuple[Column, ...]] = {"physics": PHYSICS_FAILURE_COLUMNS}


def _unknown(col: Column) -> object:
    if col.kind == "float":
        return float("nan")
    return FAILURE_UNKNOWN if col.name.endswith("_failure_mode") else ""


# Failure columns a table of a group may lack (written before them): what they read as.
MISSING_READS_AS: dict[str, object] = {
    c.name: _unknown(c) for c in (*PHYSICS_FAILURE_COLUMNS, *GRIP_COLUMNS) if "_failure_" in c.name
}
# Every failure-mode column, with the success column it must agree with.
FAILURE_MODE_COLUMNS: dict[str, str] = {
    "physics_failure_mode": "physics_success",
    **{f"grip_{name}_failure_mode": f"grip_{name}_success" for name in GRIP_SETTINGS},
}


def column(df: pd.DataFrame, name: str) -> pd.Series:
    """Column ``name`` of ``df`` as a Series (typed: ``df[name]`` may also be a frame)."""
    series = df[name]
    assert isinstance(series, pd.Series), name
    return series


def failure_column(df: pd.DataFrame, name: str) -> pd.Series:
    """Failure column ``name`` of ``df``; where the table has none (written before it), what
    it reads as (:data:`MISSING_READS_AS`: ``'unknown'``, '' or NaN) on every row."""
    if name in set(map(str, df.columns)):
        return column(df, name)
    return pd.Series([MISSING_READS_AS[name]] * len(df), index=df.index, name=name)


def has_physics(df: pd.DataFrame) -> bool:
    """Whether ``df`` has the physics columns (a table of ``sweep --validate``)."""
    return PHYSICS_COLUMNS[0].name in set(map(str, df.columns))


def has_grip(df: pd.DataFrame) -> bool:
    """Whether ``df`` has the grip protocol's columns (a table of ``validate-grid``)."""
    return GRIP_COLUMNS[0].name in set(map(str, df.columns))


def rows_of(df: pd.DataFrame, variant: str) -> pd.DataFrame:
    """The rows of ``df`` whose ``variant`` is ``variant``."""
    return df.loc[column(df, "variant").to_numpy() == variant]


def variant_order(df: pd.DataFrame) -> list[str]:
    """Variant names in order of first appearance in the table."""
    return [str(v) for v in dict.fromkeys(column(df, "variant").tolist())]


def ladder_count(df: pd.DataFrame) -> int:
    """Number of distinct ladders ``(incline_deg, rung_spacing_m)`` in the table."""
    return len(df.drop_duplicates(list(LADDER_KEY)))
