"""Hardware variants of the Hubo-II+: frozen, validated dataclasses (no MuJoCo here).

A variant is a small typed edit of the stock robot. Every field below is *parametric*: it
changes limits, sizes, positions, force ranges or friction but never the model's structure, so
any set of variants compiles to models of one tree structure that stack into one batched
``mjx.Model`` (see :mod:`ladderjax.variants.stack`). How each field is applied to the MjSpec is
in :mod:`ladderjax.variants.apply`.

This class is the one schema of a variant: its fields' metadata (:func:`parameter`) carry each
parameter's allowed range and the results-table column's doc, so the config loader, the results
table (:data:`VARIANT_PARAMETERS`, :func:`parameter_values`) and the validation below all follow
from it. A new hardware field is one :func:`parameter` here plus its MjSpec edit in ``apply``.
"""

from __future__ import annotations

import dataclasses
import math
import re
from dataclasses import dataclass
from typing import Any, NamedTuple

from ladderjax.errors import SpecError, field_error

_NAME_RE = re.compile(r"^[A-Za-z0-9_.+-]{1,64}$")


class VariantParameter(NamedTuple):
    """One numeric parameter of a variant (a field of :class:`HardwareVariant`).

    Attributes:
        name: The field's (and the results column's) name.
        lo: Smallest allowed value; ``hi`` the largest.
        doc: The results column's meaning, with units.
        optional: ``None`` is allowed (resolved by :func:`parameter_values`).
    """

    name: str
    lo: float
    hi: float
    doc: str
    optional: bool = False


def parameter(default: float, lo: float, hi: float, doc: str, *, optional: bool = False) -> Any:
    """A numeric field of :class:`HardwareVariant`: its default, range [lo, hi] and column doc.

    ``optional``: the field may also be ``None`` (its resolution is the field's own rule).
    """
    meta = {"range": (lo, hi), "doc": doc, "optional": optional}
    return dataclasses.field(default=default, metadata=meta)


def _finite_in(name: str, value: object, lo: float, hi: float) -> None:
    if (
        isinstance(value, bool)
        or not isinstance(value, (int, float))
        or not math.isfinite(value)
        or not (lo <= value <= hi)
    ):
        raise field_error(SpecError, name, value, f"a number in [{lo}, {hi}]")


@dataclass(frozen=True)
class HardwareVariant:
    """One hardware configuration of the robot.

    Attributes:
        name: Identifier used in result tables (letters, digits, ``_.+-``).
        leg_pitch_extra_deg: Widens both ends of the hip, knee and ankle pitch ranges (stock:
            ``leg_pitch_limits_comparison.*.stock``) by this many degrees; +10 reproduces the
            data's ``expanded_10deg`` limits (the paper's variant 1).
        shin_thickness_delta_m: Moves the front surface of the lower leg (shin box and knee
            cap) by this much along the shin's forward axis; -0.015 is the paper's "knees 1.5
            cm thinner" (variant 2). The back of the shin stays where it is.
        finger_torque_nm: Torque limit of each finger motor (index..pinky), N m at the joint.
            The real hand: about 0.8 N m.
        thumb_torque_nm: Torque limit of the thumb motor; ``None`` = same as the fingers. The
            real hand: about 1.6 N m.
        friction: Sliding friction of the robot's contact surfaces (soles, palms, fingers,
            shins). 0.4 for planning as in the paper; 2.0 for its physics validation.
        joint_torque_scale: Multiplies every body joint's torque limit (fingers excluded), to
            ask what stronger or weaker actuators would change.
        torso_payload_kg: Extra point mass at the torso's centre of mass (a backpack, a
            battery): the body's mass and inertia are recompiled, not patched.
    """

    name: str = "stock"
    leg_pitch_extra_deg: float = parameter(
        0.0, -30.0, 30.0, "variant: hip/knee/ankle pitch range widened, deg"
    )
    shin_thickness_delta_m: float = parameter(
        0.0, -0.03, 0.03, "variant: shin front surface moved, m"
    )
    finger_torque_nm: float = parameter(0.8, 0.0, 100.0, "variant: finger motor torque limit, N m")
    thumb_torque_nm: float | None = parameter(
        1.6, 0.0, 100.0, "variant: thumb motor torque limit, N m", optional=True
    )
    friction: float = parameter(0.4, 0.0, 10.0, "variant: friction of the robot's contact surfaces")
    joint_torque_scale: float = parameter(
        1.0, 0.05, 20.0, "variant: factor on every body joint's torque limit"
    )
    torso_payload_kg: float = parameter(0.0, 0.0, 50.0, "variant: extra mass at the torso, kg")

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not _NAME_RE.match(self.name):
            raise field_error(SpecError, "name", self.name, "1-64 characters of [A-Za-z0-9_.+-]")
        for p in VARIANT_PARAMETERS:
            value = getattr(self, p.name)
            if not (p.optional and value is None):
                _finite_in(p.name, value, p.lo, p.hi)

    @property
    def thumb_torque_resolved_nm(self) -> float:
        """The thumb's torque limit with the ``None`` default resolved."""
        return self.finger_torque_nm if self.thumb_torque_nm is None else self.thumb_torque_nm


VARIANT_PARAMETERS: tuple[VariantParameter, ...] = tuple(
    VariantParameter(
        f.name,
        f.metadata["range"][0],
        f.metadata["range"][1],
        f.metadata["doc"],
        f.metadata["optional"],
    )
    for f in dataclasses.fields(HardwareVariant)
    if "range" in f.metadata
)


def parameter_values(variant: HardwareVariant) -> dict[str, float]:
    """Every parameter of ``variant`` as a float, by name (the thumb's ``None`` resolved)."""
    values = {p.name: getattr(variant, p.name) for p in VARIANT_PARAMETERS}
    values["thumb_torque_nm"] = variant.thumb_torque_resolved_nm
    return {k: float(v) for k, v in values.items()}
