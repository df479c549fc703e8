"""Sensitivities of one configuration's margins to hardware parameters, with finite differences.

:class:`SensitivityEngine` holds one (ladder, variant) scene: its check context, ONE stacked
model of the variant and of every stencil point of every parameter (built through the normal
variant path, so every lane shares MJX's static metadata and each jitted function compiles
once), the normal check (jitted) and the margins' forward derivatives (jitted,
:func:`.margins.margin_tangents`).

A margin is named by a :class:`MarginSpec`: a kind (``stability``, ``env_collision``,
``self_collision``, ``joint_limit``, ``grip_slack``) and optionally a subset of its elements; its
value is the min over that subset. :meth:`SensitivityEngine.sensitivity` returns, per parameter,
the autodiff derivative (at the argmin element, named) and a finite difference of the same
margin: the normal check (:func:`ladderjax.feasibility.check.check`) run on the models built at
the stencil points (central, or one-sided second order at a range bound).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
from mujoco import mjx

from ladderjax.errors import SpecError, field_error
from ladderjax.feasibility.check import CheckContext, Feasibility, check, make_context
from ladderjax.feasibility.equilibrium import grip_cap_from_finger_torque
from ladderjax.feasibility.holds import LIMBS, MAX_CONTACTS, Stance
from ladderjax.ladder.spec import LadderSpec
from ladderjax.sensitivity.margins import (
    N_HANDS,
    MarginValues,
    gripped_hands,
    margin_tangents,
    tangent_batch,
)
from ladderjax.sensitivity.parameters import (
    DEFAULT_PARAMETERS,
    PARAMETERS,
    FieldTangent,
    field_tangent,
    scene_model,
    stencil,
)
from ladderjax.stable_jit import stable_jit
from ladderjax.variants.hardware import HardwareVariant
from ladderjax.variants.stack import stack_models

MarginKind = Literal["stability", "env_collision", "self_collision", "joint_limit", "grip_slack"]
MARGIN_KINDS: tuple[MarginKind, ...] = (
    "stability",
    "env_collision",
    "self_collision",
    "joint_limit",
    "grip_slack",
)
MARGIN_UNITS: dict[MarginKind, str] = {
    "stability": "1",  # t*, a fraction (body-weight units)
    "env_collision": "m",
    "self_collision": "m",
    "joint_limit": "rad",
    "grip_slack": "N",
}
_HANDS = ("left hand", "right hand")


@dataclass(frozen=True)
class MarginSpec:
    """A margin: the min over ``subset`` (indices into the kind's vector; None = all).

    Attributes:
        kind: Which of the check's margins.
        subset: Elements to minimise over (None: every element).
        label: What it is, for printing.
    """

    kind: MarginKind
    subset: tuple[int, ...] | None = None
    label: str = ""


@dataclass(frozen=True)
class Derivative:
    """d margin / d parameter, by autodiff and by a finite difference.

    Attributes:
        parameter: The parameter's name; ``unit`` its unit.
        autodiff: Forward derivative at the argmin element (margin unit per parameter unit).
        finite_difference: Stencil of the same margin (its min over the subset) on models built
            at ``theta`` ± h through the variant path and checked by the normal check.
        step: The step h; ``one_sided`` whether the stencil is one-sided (range bound).
        ipm: For t* only: the derivative through the IPM's iterates (else None).
        affine_error: Largest relative second difference of the fields the parameter changes
            that the check reads (0: the field tangent is exact).
    """

    parameter: str
    unit: str
    autodiff: float
    finite_difference: float
    step: float
    one_sided: bool
    ipm: float | None
    affine_error: float

    @property
    def relative_error(self) -> float:
        """|autodiff − FD| / max(|FD|, |autodiff|) (0 when both are 0)."""
        scale = max(abs(self.finite_difference), abs(self.autodiff))
        return 0.0 if scale == 0 else abs(self.autodiff - self.finite_difference) / scale


@dataclass(frozen=True)
class MarginSensitivity:
    """One margin's value and its derivatives.

    Attributes:
        spec: Which margin.
        unit: Its unit.
        value: Its value (min over the subset).
        element: The argmin element in words (pair, joint, hand, or ``t*``).
        index: Its index into the kind's vector.
        derivatives: Per parameter name.
    """

    spec: MarginSpec
    unit: str
    value: float
    element: str
    index: int
    derivatives: dict[str, Derivative]


# Fields the check reads (the others a parameter changes, e.g. bounding radii or inertia-derived
# solver constants, do not enter any margin: they are left out of the affinity report).
CHECK_FIELDS = frozenset(
    {
        "jnt_range",
        "geom_size",
        "geom_pos",
        "geom_quat",
        "actuator_forcerange",
        "body_mass",
        "body_subtreemass",
        "body_inertia",
        "body_ipos",
        "body_iquat",
        "body_pos",
        "body_quat",
    }
)


def _lane(model: mjx.Model, in_axes: object, i: int) -> mjx.Model:
    return jax.tree_util.tree_map(lambda x, a: x if a is None else x[i], model, in_axes)


def _vectors_from_check(
    ctx: CheckContext, feas: Feasibility, stance: Stance, finger_nm: np.ndarray
) -> dict[MarginKind, np.ndarray]:
    """The margin vectors of the normal check's result (host side)."""
    n_c = len(LIMBS) * MAX_CONTACTS
    forces = np.asarray(feas.equilibrium.forces_n).reshape(n_c, 3)
    normal = np.asarray(stance.normal).reshape(n_c, 3)
    live = (np.asarray(stance.contact_mask) & np.asarray(stance.active)[:, None]).reshape(n_c)
    group = np.asarray(stance.grip_group).reshape(n_c)
    fn = np.sum(forces * normal, axis=1)
    rung_d = np.asarray(stance.rung_diameter_m)[:N_HANDS]
    cap = np.asarray(
        grip_cap_from_finger_torque(
            jnp.asarray(finger_nm), ctx.finger_actuator.shape[1], jnp.asarray(rung_d)
        ),
        float,
    )
    used = np.array([fn[live & (group == g)].sum() for g in range(N_HANDS)])
    return {
        "stability": np.array([float(feas.stability_margin)]),
        "env_collision": np.asarray(feas.env_collision.distance_m, float),
        "self_collision": np.asarray(feas.self_collision.distance_m, float),
        "joint_limit": np.asarray(feas.limits.margin_rad, float),
        "grip_slack": cap - used,
    }


def _vectors_from_values(v: MarginValues) -> dict[MarginKind, np.ndarray]:
    return {
        "stability": np.atleast_1d(np.asarray(v.stability, float)),
        "env_collision": np.asarray(v.env_distance_m, float),
        "self_collision": np.asarray(v.self_distance_m, float),
        "joint_limit": np.asarray(v.joint_margin_rad, float),
        "grip_slack": np.asarray(v.grip_slack_n, float),
    }


def select(vector: np.ndarray, spec: MarginSpec) -> tuple[float, int]:
    """``(min over the spec's subset, its index)`` of a margin vector."""
    idx = np.arange(vector.shape[0]) if spec.subset is None else np.asarray(spec.subset, int)
    if idx.size == 0:
        raise field_error(SpecError, "margin subset", spec.label or spec.kind, "a non-empty set")
    k = int(idx[np.argmin(vector[idx])])
    return float(vector[k]), k


@dataclass(frozen=True, eq=False)
class _Evaluated:
    """Margins of the base sample and at every stencil point (host arrays)."""

    base_check: dict[MarginKind, np.ndarray]
    values: dict[MarginKind, np.ndarray]
    derivs: dict[MarginKind, np.ndarray]  # (P, n)
    ipm: np.ndarray  # (P,)
    converged: bool
    stencil_checks: dict[str, list[dict[MarginKind, np.ndarray]]]


class SensitivityEngine:
    """One scene's check, margins and field tangents, compiled once (module docstring).

    Args:
        ladder: The ladder.
        variant: The hardware variant to differentiate at.
        parameters: Parameter names (keys of :data:`~.parameters.PARAMETERS`).
    """

    def __init__(
        self,
        ladder: LadderSpec,
        variant: HardwareVariant,
        parameters: Sequence[str] = DEFAULT_PARAMETERS,
    ) -> None:
        for name in parameters:
            if name not in PARAMETERS:
                raise field_error(SpecError, "parameter", name, f"one of {sorted(PARAMETERS)}")
        self.ladder = ladder
        self.variant = variant
        self.parameters = tuple(parameters)
        self.mj_model = scene_model(ladder, variant)
        self.ctx = make_context(self.mj_model)
        self.tangents: dict[str, FieldTangent] = {
            p: field_tangent(ladder, variant, p) for p in self.parameters
        }
        # One stack: the variant, then every stencil point of every parameter.
        self.stencils: dict[str, tuple[tuple[float, ...], tuple[float, ...]]] = {}
        models = [self.mj_model]
        self._lanes: dict[str, list[int]] = {}
        for p in self.parameters:
            h = PARAMETERS[p].step
            pts, wts = stencil(p, float(getattr(variant, p)), h)
            self.stencils[p] = (pts, wts)
            self._lanes[p] = []
            for v in pts:
                self._lanes[p].append(len(models))
                models.append(scene_model(ladder, dataclasses.replace(variant, **{p: v})))
        self._finger_hand = [
            np.min(mj.actuator_forcerange[self.ctx.finger_actuator, 1], axis=1) for mj in models
        ]
        self.stacked = stack_models(models)
        self.model = _lane(self.stacked.model, self.stacked.in_axes, 0)
        ctx = self.ctx
        self._check = stable_jit(lambda m, s, q: check(ctx, m, s, q))
        self._tangent_fn = stable_jit(lambda m, s, q, t: margin_tangents(ctx, m, s, q, t))
        self._tangent_batch = tangent_batch(
            [self.tangents[p].fields for p in self.parameters], self.model
        )

    def affine_error(self, parameter: str) -> float:
        """Largest relative second difference of the check-read fields the parameter edits."""
        errs = self.tangents[parameter].affine_error
        return max((e for k, e in errs.items() if k in CHECK_FIELDS), default=0.0)

    def _evaluate(self, stance: Stance, qpos: np.ndarray) -> _Evaluated:
        st = jax.tree_util.tree_map(jnp.asarray, stance)
        q = jnp.asarray(qpos)
        values, derivs = self._tangent_fn(self.model, st, q, self._tangent_batch)
        base = self._check(self.model, st, q)
        stencil_checks: dict[str, list[dict[MarginKind, np.ndarray]]] = {}
        for p in self.parameters:
            rows = []
            for lane in self._lanes[p]:
                m = _lane(self.stacked.model, self.stacked.in_axes, lane)
                rows.append(
                    _vectors_from_check(
                        self.ctx, self._check(m, st, q), stance, self._finger_hand[lane]
                    )
                )
            stencil_checks[p] = rows
        dvec: dict[MarginKind, np.ndarray] = {
            "stability": np.asarray(derivs.stability, float)[:, None],
            "env_collision": np.asarray(derivs.env_distance_m, float),
            "self_collision": np.asarray(derivs.self_distance_m, float),
            "joint_limit": np.asarray(derivs.joint_margin_rad, float),
            "grip_slack": np.asarray(derivs.grip_slack_n, float),
        }
        return _Evaluated(
            base_check=_vectors_from_check(self.ctx, base, stance, self._finger_hand[0]),
            values=_vectors_from_values(values),
            derivs=dvec,
            ipm=np.asarray(derivs.stability_ipm, float),
            converged=bool(values.converged),
            stencil_checks=stencil_checks,
        )

    def element_name(self, kind: MarginKind, index: int) -> str:
        """The element ``index`` of a margin kind in words."""
        mj = self.mj_model
        if kind in ("env_collision", "self_collision"):
            pairs = self.ctx.env_pairs if kind == "env_collision" else self.ctx.self_pairs
            g1, g2 = int(pairs.geom1[index]), int(pairs.geom2[index])
            return f"{mj.geom(g1).name} / {mj.geom(g2).name}"
        if kind == "joint_limit":
            return mj.joint(int(self.ctx.hinge_ids[index])).name
        if kind == "grip_slack":
            return _HANDS[index]
        return "t*"

    def sensitivity(
        self, stance: Stance, qpos: np.ndarray, specs: Sequence[MarginSpec]
    ) -> list[MarginSensitivity]:
        """Values and derivatives (autodiff and FD) of ``specs`` at one sample.

        Args:
            stance: One stance (numpy leaves, no batch axis).
            qpos: (nq,) configuration.
            specs: The margins.

        Returns:
            One :class:`MarginSensitivity` per spec.
        """
        ev = self._evaluate(stance, qpos)
        out = []
        for spec in specs:
            value, k = select(ev.base_check[spec.kind], spec)
            ders = {}
            for i, p in enumerate(self.parameters):
                pts, wts = self.stencils[p]
                fd = sum(
                    w * select(row[spec.kind], spec)[0]
                    for w, row in zip(wts, ev.stencil_checks[p], strict=True)
                )
                ders[p] = Derivative(
                    parameter=p,
                    unit=PARAMETERS[p].unit,
                    autodiff=float(ev.derivs[spec.kind][i, k]),
                    finite_difference=float(fd),
                    step=PARAMETERS[p].step,
                    one_sided=len(pts) != 2,
                    ipm=float(ev.ipm[i]) if spec.kind == "stability" else None,
                    affine_error=self.affine_error(p),
                )
            out.append(
                MarginSensitivity(
                    spec=spec,
                    unit=MARGIN_UNITS[spec.kind],
                    value=value,
                    element=self.element_name(spec.kind, k),
                    index=k,
                    derivatives=ders,
                )
            )
        return out

    def margin_vectors(self, stance: Stance, qpos: np.ndarray) -> dict[MarginKind, np.ndarray]:
        """The normal check's margin vectors at the variant (host arrays)."""
        st = jax.tree_util.tree_map(jnp.asarray, stance)
        feas = self._check(self.model, st, jnp.asarray(qpos))
        return _vectors_from_check(self.ctx, feas, stance, self._finger_hand[0])

    def autodiff_values(self, stance: Stance, qpos: np.ndarray) -> MarginValues:
        """The margins as the forward-derivative function computes them (its primal)."""
        st = jax.tree_util.tree_map(jnp.asarray, stance)
        values, _ = self._tangent_fn(self.model, st, jnp.asarray(qpos), self._tangent_batch)
        return values

    def gripped_subset(self, stance: Stance) -> tuple[int, ...]:
        """Hands with gripped contacts in ``stance`` (grip-slack subset)."""
        return tuple(int(i) for i in np.flatnonzero(gripped_hands(stance)))

    def geom_subset(self, kind: MarginKind, geom_ids: set[int]) -> tuple[int, ...]:
        """Pairs of a collision kind that involve any of ``geom_ids``."""
        pairs = self.ctx.env_pairs if kind == "env_collision" else self.ctx.self_pairs
        hit = np.isin(pairs.geom1, list(geom_ids)) | np.isin(pairs.geom2, list(geom_ids))
        return tuple(int(i) for i in np.flatnonzero(hit))

    def geom_ids(self, names: Sequence[str]) -> set[int]:
        """Ids of named geoms (unknown names are skipped)."""
        out = set()
        for n in names:
            g = mujoco.mj_name2id(self.mj_model, mujoco.mjtObj.mjOBJ_GEOM, n)
            if g >= 0:
                out.add(int(g))
        return out
