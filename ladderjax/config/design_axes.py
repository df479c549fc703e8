"""Design axes of a hardware config: numeric :class:`HardwareVariant` fields, each a range or a
list of values, expanded into the product of named variants (loaded by
:func:`ladderjax.config.load_hardware`).

Design axes (``configs/design_axes.yaml``), beside or instead of ``variants``::

    defaults:              # the fixed fields of every generated variant
      friction: 0.4
    axes:                  # numeric HardwareVariant fields, each a range or a list
      leg_pitch_extra_deg: {start: 0, stop: 20, step: 5}    # stop inclusive: 0, 5, 10, 15, 20
      shin_thickness_delta_m: [0, -0.01, -0.02, -0.03]      # in the order given
    name_prefix: map       # optional: names map_legpitch+0_knees+0cm, ...
    max_variants: 1000     # the most it may hold: required above AXES_LIMIT (500), at most 10000

The axes expand into their product, after the listed ``variants``: the first axis varies
slowest, each axis's values in its order (a range ascending). Every value is rounded to 1e-9 in
the field's unit; a range's values are ``start + k * step`` for ``k = 0 .. n``, computed per
``k`` (no drift accumulates), with ``stop - start`` a whole number ``n`` of steps (within 1e-6 of
a step), as the ladder grid's axes (:func:`ladderjax.config.axis_range`): ``{start: -0.03, stop:
0, step: 0.01}`` gives exactly -0.03, -0.02, -0.01, 0.0. A value's name part is its label and
the value in the label's unit, signed for the two deltas of the stock robot (``legpitch+10``,
``knees-1.5cm``, ``fingers4Nm``: :data:`NAME_PARTS`), joined by ``_`` (:func:`design_name`).
A field on an axis may not also be in ``defaults``; ``thumb_torque_nm: null`` in ``defaults``
makes the thumb follow a ``finger_torque_nm`` axis. The config records its axes
(:attr:`HardwareConfig.axes`).
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from ladderjax.config.grid import is_finite_number, parse_axis, rounded
from ladderjax.config.strict import (
    at_key,
    convert,
    from_mapping,
    short_repr,
    unknown_key_error,
)
from ladderjax.errors import ConfigError, field_error
from ladderjax.variants.hardware import VARIANT_PARAMETERS, HardwareVariant, VariantParameter

_VARIANT_KEYS = tuple(f.name for f in dataclasses.fields(HardwareVariant))
_RANGE_KEYS = ("start", "stop", "step")
_PARAMETERS = {p.name: p for p in VARIANT_PARAMETERS}
AXIS_FIELDS: tuple[str, ...] = tuple(_PARAMETERS)  # the fields a design axis may vary
AXES_LIMIT = 500  # variants of a file with axes, unless its max_variants allows more
MAX_DESIGN_VARIANTS = 10_000  # the most max_variants may allow
_NAME_MAX = 64  # HardwareVariant.name
_PREFIX_RE = re.compile(r"^[A-Za-z0-9_.+-]{1,32}$")

# A design axis's part of a generated name: label, factor to the shown unit, unit, sign shown.
NAME_PARTS: dict[str, tuple[str, float, str, bool]] = {
    "leg_pitch_extra_deg": ("legpitch", 1.0, "", True),  # legpitch+10 (configs/hardware.yaml)
    "shin_thickness_delta_m": ("knees", 100.0, "cm", True),  # knees-1.5cm
    "finger_torque_nm": ("fingers", 1.0, "Nm", False),  # fingers4Nm
    "thumb_torque_nm": ("thumb", 1.0, "Nm", False),
    "friction": ("friction", 1.0, "", False),
    "joint_torque_scale": ("jointtorque", 1.0, "x", False),
    "torso_payload_kg": ("payload", 1.0, "kg", False),
}


@dataclass(frozen=True)
class DesignAxis:
    """One design axis: a numeric :class:`HardwareVariant` field and its values, in order.

    Raises:
        ConfigError: ``field`` is not one of :data:`AXIS_FIELDS`, or ``values`` is not a
            non-empty tuple of distinct finite numbers.
    """

    field: str
    values: tuple[float, ...]

    def __post_init__(self) -> None:
        if self.field not in _PARAMETERS:
            raise field_error(ConfigError, "axis", self.field, f"one of {', '.join(AXIS_FIELDS)}")
        values = self.values
        ok = isinstance(values, tuple) and len(values) > 0
        ok = ok and all(is_finite_number(v) for v in values) and len(set(values)) == len(values)
        if not ok:
            raise ConfigError(
                f"{self.field} = {short_repr(values)} is not allowed; "
                "expected a non-empty tuple of distinct finite numbers"
            )


def design_name(values: Mapping[str, float], name_prefix: str = "", where: str = "axes") -> str:
    """The generated name of a design point: its axes' parts (:data:`NAME_PARTS`) joined by ``_``.

    Args:
        values: The point's value on each axis, in axis order (field name -> value).
        name_prefix: Put first (``"map"`` gives ``map_legpitch+10_knees-1.5cm``).
        where: Location for messages.

    Returns:
        E.g. ``legpitch+10_knees-1.5cm`` for ``{leg_pitch_extra_deg: 10, shin_thickness_delta_m:
        -0.015}``; distinct values (at 1e-9 in the field's unit) give distinct names.

    Raises:
        ConfigError: The name is longer than a variant name may be (64 characters).
    """
    parts = [name_prefix] if name_prefix else []
    for field, value in values.items():
        label, factor, unit, signed = NAME_PARTS.get(
            field, (field.replace("_", ""), 1.0, "", False)
        )
        text = _number(value * factor)
        parts.append(f"{label}{'+' if signed and not text.startswith('-') else ''}{text}{unit}")
    name = "_".join(parts)
    if len(name) > _NAME_MAX:
        raise ConfigError(
            f"{where}: the generated name {name!r} has {len(name)} characters; expected at most "
            f"{_NAME_MAX} (use fewer axes or a shorter name_prefix)"
        )
    return name


def expand_axes(
    axes: Sequence[DesignAxis],
    defaults: Mapping[str, object] | None = None,
    name_prefix: str = "",
    where: str = "axes",
) -> tuple[HardwareVariant, ...]:
    """Every point of the product of ``axes`` as a named :class:`HardwareVariant`.

    Args:
        axes: The design axes; the first varies slowest.
        defaults: The other fields of every variant (YAML values; checked here).
        name_prefix: Prefix of the generated names (:func:`design_name`).
        where: Location for messages.

    Returns:
        ``prod(len(axis.values))`` variants, in product order.

    Raises:
        ConfigError: A generated name is too long, or a point is not a valid variant (the
            message names it).
    """
    fields = [a.field for a in axes]
    out: list[HardwareVariant] = []
    for point in itertools.product(*(a.values for a in axes)):
        values = dict(zip(fields, point, strict=True))
        name = design_name(values, name_prefix, where)
        out.append(
            from_mapping(
                HardwareVariant, {**(defaults or {}), **values, "name": name}, f"{where} ({name})"
            )
        )
    return tuple(out)


def parse_axes(raw: object, where: str) -> tuple[DesignAxis, ...]:
    """The ``axes:`` mapping of a hardware file, checked (one-line errors naming the key)."""
    if not isinstance(raw, Mapping) or not raw:
        raise ConfigError(
            f"{where} = {short_repr(raw)} is not allowed; expected a non-empty mapping of "
            f"numeric HardwareVariant fields ({', '.join(AXIS_FIELDS)}) to a list of numbers or "
            "{start, stop, step}"
        )
    axes: list[DesignAxis] = []
    for key, spec in raw.items():
        if key not in _PARAMETERS:
            if key in _VARIANT_KEYS:
                raise ConfigError(
                    f"{at_key(where, key)}: not a numeric HardwareVariant field, so not a design "
                    f"axis (axes: {', '.join(AXIS_FIELDS)})"
                )
            raise unknown_key_error(key, AXIS_FIELDS, where)
        axis_where = at_key(where, key)
        axes.append(DesignAxis(key, _axis_values(spec, axis_where, _PARAMETERS[key])))
    return tuple(axes)


def _axis_values(raw: object, where: str, p: VariantParameter) -> tuple[float, ...]:
    allowed = f"a number in [{p.lo:g}, {p.hi:g}] (the range of {p.name})"
    return parse_axis(
        raw, where, bounds=(p.lo, p.hi), allowed=allowed, max_values=MAX_DESIGN_VARIANTS
    )


def parse_name_prefix(raw: object, where: str) -> str:
    """The ``name_prefix:`` of a hardware file, checked."""
    prefix = convert(str, raw, where)
    if prefix and not _PREFIX_RE.match(prefix):
        raise field_error(ConfigError, where, prefix, "1-32 characters of [A-Za-z0-9_.+-]")
    return prefix


def check_count(
    axes: Sequence[DesignAxis], n_listed: int, max_variants: object, where: str
) -> None:
    """Refuse more variants than the file allows (:data:`AXES_LIMIT` unless its
    ``max_variants`` allows more; never over :data:`MAX_DESIGN_VARIANTS`)."""
    sizes = [len(a.values) for a in axes]
    total = n_listed + math.prod(sizes)
    what = " x ".join(str(n) for n in sizes)
    what = f"{what} = {math.prod(sizes)}" if len(sizes) > 1 else what
    what += f" variants from the axes (+ {n_listed} listed)" if n_listed else " variants"
    if total > MAX_DESIGN_VARIANTS:
        raise ConfigError(
            f"{at_key(where, 'axes')}: {what} is not allowed; expected at most "
            f"{MAX_DESIGN_VARIANTS} in one file (use fewer axis values)"
        )
    limit_where = at_key(where, "max_variants")
    if max_variants is None:
        if total > AXES_LIMIT:
            raise ConfigError(
                f"{at_key(where, 'axes')}: {what} is over {AXES_LIMIT}; to run them all, add "
                f"'max_variants: {total}' to the file (at most {MAX_DESIGN_VARIANTS})"
            )
        return
    limit = convert(int, max_variants, limit_where)
    if not 1 <= limit <= MAX_DESIGN_VARIANTS:
        raise field_error(
            ConfigError, limit_where, limit, f"an integer in [1, {MAX_DESIGN_VARIANTS}]"
        )
    if total > limit:
        raise field_error(
            ConfigError,
            limit_where,
            limit,
            f"at least {total} (the file holds {what}), at most {MAX_DESIGN_VARIANTS}",
        )


def _number(value: float) -> str:
    """Shortest text of ``value`` rounded to 1e-9: ``10``, ``-1.5``, ``0.8``."""
    text = repr(rounded(value))
    return text[:-2] if text.endswith(".0") else text
