"""Grip strength a plan needs: the smallest finger torque limit with which it completes.

Each round validates ``per_round`` finger torques spread inside the current bracket ``[lo, hi]``
(``hi`` completes, ``lo`` does not) as one batch of variants, and shrinks the bracket to the
neighbouring failing / completing pair; ``per_round = 1`` is bisection. The thumb's limit
follows the fingers' at ``thumb_ratio`` (the real hand: 1.6 / 0.8 = 2, method.md); the rest of
the variant is kept. It assumes that a stronger grip never hurts (true of the holds here; a
non-monotone plan is reported by the bracket, which then holds the first change seen).
"""

from __future__ import annotations

import dataclasses
from typing import NamedTuple

import numpy as np

from ladderjax.errors import SpecError, field_error
from ladderjax.physics.model import variant_from_dict
from ladderjax.physics.outcome import Outcome
from ladderjax.physics.settings import Backend, PhysicsSettings
from ladderjax.physics.validate import validate_plans
from ladderjax.planner.plan import Plan
from ladderjax.variants.hardware import HardwareVariant

REAL_THUMB_RATIO = 2.0  # thumb 1.6 N m / fingers 0.8 N m (method.md)


class GripResult(NamedTuple):
    """Outcome of a grip-strength search.

    Attributes:
        min_finger_torque_nm: Smallest finger limit found that completes the plan (the upper
            end of the final bracket), or None if even ``hi_nm`` does not.
        bracket_nm: ``(lo, hi)``: ``lo`` fails (or is the search's lower end), ``hi`` completes.
        tried: ``(finger torque, primitives completed, success)`` of every rollout it ran,
            in order.
        outcome_at_min: The outcome at ``min_finger_torque_nm`` (at ``hi_nm`` if None).
    """

    min_finger_torque_nm: float | None
    bracket_nm: tuple[float, float]
    tried: tuple[tuple[float, int, bool], ...]
    outcome_at_min: Outcome


def _with_grip(variant: HardwareVariant, finger_nm: float, thumb_ratio: float) -> HardwareVariant:
    return dataclasses.replace(
        variant,
        name=f"{variant.name}_grip{finger_nm:.4g}",
        finger_torque_nm=float(finger_nm),
        thumb_torque_nm=float(min(finger_nm * thumb_ratio, 100.0)),
    )


def grip_strength(
    plan: Plan,
    settings: PhysicsSettings | None = None,
    *,
    variant: HardwareVariant | None = None,
    lo_nm: float = 0.0,
    hi_nm: float = 10.0,
    tol_nm: float = 0.05,
    per_round: int = 1,
    thumb_ratio: float = REAL_THUMB_RATIO,
    backend: Backend = "mujoco",
    threads: int = 1,
    at_hi: Outcome | None = None,
) -> GripResult:
    """The smallest finger torque limit (N m) with which ``plan`` completes in physics.

    Args:
        plan: The plan.
        settings: Physics settings.
        variant: Base hardware variant (default: the plan's own); its finger and thumb limits
            are replaced.
        lo_nm: Lower end of the search (assumed to fail; not simulated).
        hi_nm: Upper end (simulated first; if it fails, the search stops).
        tol_nm: Stop when the bracket is narrower than this.
        per_round: Torques simulated per round, as one batch.
        thumb_ratio: Thumb limit / finger limit.
        backend: ``"mujoco"`` or ``"mjx"``; ``threads`` for the MuJoCo C pool.
        at_hi: The plan's outcome at ``hi_nm`` (fingers; thumbs at ``thumb_ratio``) when the
            caller already has it: it is not simulated again (nor listed in ``tried``).

    Returns:
        The search's result.
    """
    if not (0.0 <= lo_nm < hi_nm <= 100.0):
        raise field_error(SpecError, "lo_nm, hi_nm", (lo_nm, hi_nm), "0 <= lo_nm < hi_nm <= 100")
    if not (tol_nm > 0.0):
        raise field_error(SpecError, "tol_nm", tol_nm, "> 0")
    if not (isinstance(per_round, int) and 1 <= per_round <= 256):
        raise field_error(SpecError, "per_round", per_round, "an integer in 1..256")
    base = variant or variant_from_dict(plan.variant)
    tried: list[tuple[float, int, bool]] = []

    def run(torques: list[float]) -> list[Outcome]:
        variants = [_with_grip(base, t, thumb_ratio) for t in torques]
        row = validate_plans([plan], variants, settings, backend=backend, threads=threads)[0]
        tried.extend(
            (t, o.primitives_completed, o.success) for t, o in zip(torques, row, strict=True)
        )
        return row

    (top,) = run([hi_nm]) if at_hi is None else (at_hi,)
    if not top.success:
        return GripResult(None, (lo_nm, hi_nm), tuple(tried), top)
    lo, hi, at_hi = lo_nm, hi_nm, top
    while hi - lo > tol_nm:
        torques = [float(t) for t in np.linspace(lo, hi, per_round + 2)[1:-1]]
        row = run(torques)
        ok = [o.success for o in row]
        first_ok = next((i for i, s in enumerate(ok) if s), None)
        if first_ok is None:
            lo = torques[-1]
        else:
            hi, at_hi = torques[first_ok], row[first_ok]
            if first_ok > 0:
                lo = torques[first_ok - 1]
    return GripResult(hi, (lo, hi), tuple(tried), at_hi)
