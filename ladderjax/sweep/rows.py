"""One results-table row per plan, in the schema of :data:`ladderjax.report.table.RESULT_COLUMNS`.

The blocking columns are the first failed primitive's structured status (:class:`PrimitiveStatus`
fields as the planner set them): its name, its stage (lift/destination/waypoint/path; a cutoff has
none), its constraint and its element (``blocking_detail``: a pair of geoms, a joint, or what
stopped a step that no constraint did, e.g. ``"time limit"``).

The physics columns (``sweep --validate``) come from the plan's :class:`Outcome` in physics;
a plan with nothing planned is not run, and its columns say so (:data:`NO_PLAN`).
"""

from __future__ import annotations

import math
from typing import Any

from ladderjax.ladder.spec import LadderSpec
from ladderjax.physics.outcome import Outcome
from ladderjax.planner.plan import Plan, PrimitiveStatus
from ladderjax.report.table import BLOCKING_CONSTRAINTS, BLOCKING_STAGES, NO_PLAN
from ladderjax.variants.hardware import HardwareVariant, parameter_values


def blocking_columns(status: PrimitiveStatus | None) -> dict[str, str]:
    """``blocking_primitive``, ``_stage``, ``_constraint`` and ``_detail`` of a failed status
    (all empty for ``None``: nothing failed)."""
    if status is None:
        return dict.fromkeys(
            ("blocking_primitive", "blocking_stage", "blocking_constraint", "blocking_detail"), ""
        )
    return {
        "blocking_primitive": status.name,
        "blocking_stage": status.stage if status.stage in BLOCKING_STAGES else "",
        "blocking_constraint": status.constraint,
        "blocking_detail": status.element,
    }


def rejected_columns(status: PrimitiveStatus | None) -> dict[str, int]:
    """``rejected_<constraint>``: how many samples of the blocking step each constraint type
    rejected first (zeros when nothing failed or the step evaluated none)."""
    reasons = {} if status is None else status.reasons
    return {f"rejected_{c}": int(reasons.get(c, 0)) for c in BLOCKING_CONSTRAINTS}


def first_not_planned(plan: Plan) -> PrimitiveStatus | None:
    """The failed primitive, else the first one not planned, else ``None``."""
    failed = plan.first_failure()
    if failed is not None:
        return failed
    return next((p for p in plan.primitives if p.state != "planned"), None)


def result_row(
    plan: Plan, variant: HardwareVariant, ladder: LadderSpec, seed: int, plan_path: str
) -> dict[str, Any]:
    """The results-table row of one plan.

    Args:
        plan: The planner's plan of (variant, ladder) with ``seed``.
        variant: Its hardware variant; ``ladder`` its ladder; ``seed`` the planner seed.
        plan_path: Where the plan was saved, relative to the results folder.

    Returns:
        A mapping of every column of ``RESULT_COLUMNS`` to its value.
    """
    n_planned = plan.n_planned
    return {
        "variant": variant.name,
        **parameter_values(variant),
        "incline_deg": float(ladder.incline_deg),
        "rung_spacing_m": float(ladder.rung_spacing_m),
        "seed": int(seed),
        "n_planned": int(n_planned),
        "mounted": bool(plan.mounted),
        "fully_solved": bool(plan.fully_solved),
        "plan_time_s": float(plan.timings.get("wall_s", float("nan"))),
        "attempts": int(plan.attempts),
        **blocking_columns(first_not_planned(plan)),
        **rejected_columns(first_not_planned(plan)),
        "plan_path": plan_path,
    }


def physics_columns(outcome: Outcome | None) -> dict[str, Any]:
    """The physics columns of a row (``PHYSICS_COLUMNS``) from its plan's outcome in physics.

    Args:
        outcome: The outcome of the row's plan (:func:`ladderjax.physics.validate_plan`), or
            ``None`` when the plan had no primitive to execute (not validated).

    Returns:
        ``physics_completed`` (primitives completed in sequence), ``physics_success``,
        ``physics_reason`` (the first failure, ``''`` on success, :data:`NO_PLAN` when not
        validated), ``physics_fell``, ``physics_diverged`` and
        ``physics_peak_torque_fraction`` (|torque| / limit; NaN when not validated) and the
        first failure mode's columns (``physics_failure_mode``, ``_primitive``, ``_s``:
        :func:`failure_values`).
    """
    if outcome is None:
        return {
            "physics_completed": 0,
            "physics_success": False,
            "physics_reason": NO_PLAN,
            "physics_fell": False,
            "physics_diverged": False,
            "physics_peak_torque_fraction": float("nan"),
            **failure_values("physics", None),
        }
    return {
        "physics_completed": int(outcome.primitives_completed),
        "physics_success": bool(outcome.success),
        "physics_reason": str(outcome.reason),
        "physics_fell": bool(outcome.fell),
        "physics_diverged": bool(outcome.diverged),
        "physics_peak_torque_fraction": float(outcome.peak_torque_fraction),
        **failure_values("physics", outcome),
    }


def failure_values(prefix: str, o: Outcome | None) -> dict[str, Any]:
    """``<prefix>_failure_mode``, ``_failure_primitive`` and ``_failure_s`` of a rollout's
    outcome (``Outcome.failure``; :data:`NO_PLAN`, '' and NaN when not rolled out): the failure
    columns of :func:`ladderjax.report.table.failure_columns`."""
    if o is None:
        mode, primitive, time_s = NO_PLAN, "", math.nan
    else:
        mode, primitive, time_s = o.failure.mode, o.failure.primitive, o.failure.time_s
    return {
        f"{prefix}_failure_mode": str(mode),
        f"{prefix}_failure_primitive": str(primitive),
        f"{prefix}_failure_s": float(time_s),
    }
