"""Hardware parameters as directions in the space of ``mjx.Model`` fields.

A hardware parameter θ (a numeric field of :class:`~ladderjax.variants.hardware.HardwareVariant`)
reaches the check only through the compiled model's arrays. Its derivative ``d fields / d θ`` is
taken from the variant's own MjSpec build (:func:`ladderjax.models.scene.scene_spec`, the normal
variant path): the scene is compiled at θ - h, θ and θ + h and the fields that change are
differenced (central; one-sided second order where θ ± h leaves the parameter's range). That
difference is exact when the edit is affine in θ. The edits of :mod:`ladderjax.variants.apply`:

* ``leg_pitch_extra_deg``: ``jnt_range`` (and ``actuator_ctrlrange``) of the 6 leg pitch joints
  ± radians(θ): affine.
* ``shin_thickness_delta_m``: ``geom_size[0]`` and ``geom_pos[0]`` of the 12 shin geoms + θ/2:
  affine (their derived ``geom_rbound`` / ``geom_aabb`` / ``bvh_aabb`` are not, but the check does
  not read them: its distances use sizes and poses only). No mass or inertia changes (the robot's
  bodies carry explicit inertials).
* ``finger_torque_nm``: ``actuator_forcerange`` of the 8 non-thumb finger motors = ±θ: affine
  (the grip cap is linear in it).
* ``joint_torque_scale``: ``actuator_forcerange`` of the body joints x θ: affine.
* ``torso_payload_kg``: ``body_mass`` of the torso and ``body_subtreemass`` of it and its
  ancestors + θ: affine (inertia-derived constants such as ``dof_M0`` change too, unused here).

:func:`field_tangent` measures the affinity (:attr:`FieldTangent.affine_error`: the largest
second difference relative to the first), so a new or changed edit that is not affine shows.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, NamedTuple

import mujoco
import numpy as np
from mujoco import mjx

from ladderjax.errors import SpecError, field_error
from ladderjax.ladder.spec import LadderSpec
from ladderjax.models.scene import scene_spec
from ladderjax.variants.hardware import VARIANT_PARAMETERS, HardwareVariant
from ladderjax.variants.stack import host_model


class HardwareParameter(NamedTuple):
    """A hardware parameter whose margins' sensitivities are computed.

    Attributes:
        name: The :class:`HardwareVariant` field.
        unit: Its unit, for printing (``deg``, ``m``, ``N m``, ``kg``, ``1``).
        step: Finite-difference step h (in ``unit``): small against the parameter's scale, large
            against float64 rounding of the compiled fields.
        label: What it is, in words.
        design_step: A change of it a designer would consider one step (1 deg, 1 cm, ...):
            the unit on which parameters of different units are compared.
    """

    name: str
    unit: str
    step: float
    label: str
    design_step: float


PARAMETERS: dict[str, HardwareParameter] = {
    p.name: p
    for p in (
        HardwareParameter("leg_pitch_extra_deg", "deg", 0.1, "leg pitch range widened", 1.0),
        HardwareParameter("shin_thickness_delta_m", "m", 1e-4, "shin front surface moved", 0.01),
        HardwareParameter("finger_torque_nm", "N m", 0.01, "finger motor torque limit", 0.1),
        HardwareParameter("joint_torque_scale", "1", 0.005, "factor on body joint torques", 0.1),
        HardwareParameter("torso_payload_kg", "kg", 0.05, "extra mass at the torso", 1.0),
    )
}
DEFAULT_PARAMETERS = tuple(PARAMETERS)
_RANGES = {p.name: (p.lo, p.hi) for p in VARIANT_PARAMETERS}


def scene_model(ladder: LadderSpec, variant: HardwareVariant) -> mujoco.MjModel:
    """The compiled scene of (ladder, variant): the normal variant path."""
    return scene_spec(ladder, variant).spec.compile()


def model_fields(model: mjx.Model | Any) -> dict[str, np.ndarray]:
    """The top-level float arrays of an ``mjx.Model`` (host copy), by field name."""
    out: dict[str, np.ndarray] = {}
    for f in dataclasses.fields(model):  # pyright: ignore[reportArgumentType]
        if f.name in ("opt", "stat", "_impl"):
            continue
        value = getattr(model, f.name)
        if isinstance(value, np.ndarray) and value.dtype.kind == "f":
            out[f.name] = value
    return out


def _with(variant: HardwareVariant, name: str, value: float) -> HardwareVariant:
    return dataclasses.replace(variant, **{name: value})


def stencil(name: str, theta: float, h: float) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """Points and weights of a second-order first-derivative stencil at ``theta`` that stays in
    the parameter's range: central ``(θ-h, θ+h)``, else one-sided ``(θ, θ±h, θ±2h)``.

    Raises:
        SpecError: Not even the one-sided stencil fits the range (h too large).
    """
    lo, hi = _RANGES[name]
    if lo <= theta - h and theta + h <= hi:
        return (theta - h, theta + h), (-0.5 / h, 0.5 / h)
    if theta + 2 * h <= hi:
        return (theta, theta + h, theta + 2 * h), (-1.5 / h, 2.0 / h, -0.5 / h)
    if lo <= theta - 2 * h:
        return (theta, theta - h, theta - 2 * h), (1.5 / h, -2.0 / h, 0.5 / h)
    raise field_error(SpecError, f"{name} step", h, f"a step that fits [{lo}, {hi}] at {theta}")


@dataclasses.dataclass(frozen=True)
class FieldTangent:
    """``d fields / d θ`` of one parameter at one variant.

    Attributes:
        parameter: The parameter.
        theta: The value it is taken at (in ``parameter.unit``).
        fields: Per changed ``mjx.Model`` field, its derivative per unit of θ (field's shape).
        affine_error: Per changed field, the largest |second difference| / |first difference|
            of its entries at step h (0 = affine: the field difference is then exact).
    """

    parameter: HardwareParameter
    theta: float
    fields: dict[str, np.ndarray]
    affine_error: dict[str, float]


def field_tangent(
    ladder: LadderSpec, variant: HardwareVariant, name: str, step: float | None = None
) -> FieldTangent:
    """Derivative of the compiled model's fields w.r.t. one hardware parameter.

    Args:
        ladder: The ladder of the scene.
        variant: The variant to differentiate at.
        name: A key of :data:`PARAMETERS`.
        step: Finite-difference step (default the parameter's own).

    Returns:
        The tangent (fields that do not change are left out).

    Raises:
        SpecError: Unknown parameter, or no stencil fits its range.
    """
    if name not in PARAMETERS:
        raise field_error(SpecError, "parameter", name, f"one of {sorted(PARAMETERS)}")
    par = PARAMETERS[name]
    h = par.step if step is None else step
    theta = float(getattr(variant, name))
    points, weights = stencil(name, theta, h)
    # Values on an evenly spaced line through theta for the affinity test: theta - h, theta,
    # theta + h when the central stencil fits, else the one-sided points.
    line = (theta - h, theta, theta + h) if len(points) == 2 else points
    models = {v: model_fields(host_model(scene_model(ladder, _with(variant, name, v)))) for v in
              set(points) | set(line)}  # fmt: skip
    ref = models[line[0]]
    fields: dict[str, np.ndarray] = {}
    affine: dict[str, float] = {}
    for key in ref:
        vals = [models[v][key] for v in line]
        if all(np.array_equal(vals[0], v) for v in vals[1:]):
            continue
        d = sum(w * models[p][key] for p, w in zip(points, weights, strict=True))
        fields[key] = np.asarray(d, dtype=np.float64)
        first = np.abs(vals[2] - vals[0])
        second = np.abs(vals[2] - 2 * vals[1] + vals[0])
        big = first > 0
        worst = float(np.max(second[big] / first[big])) if np.any(big) else 0.0
        affine[key] = math.inf if np.any(second[~big] > 0) else worst
    return FieldTangent(parameter=par, theta=theta, fields=fields, affine_error=affine)
