"""Hardware variant configs: a YAML list of :class:`HardwareVariant` edits of the stock robot,
and design axes expanded into the product of variants.

Format (``configs/hardware.yaml``)::

    description: optional free text
    defaults:              # optional; merged under every variant (a variant's own keys win)
      friction: 0.4
    variants:              # a non-empty list; names unique
      - name: stock
      - name: legpitch+10
        leg_pitch_extra_deg: 10.0

Each variant takes ``name`` (required) and any other :class:`HardwareVariant` field.

Design axes (``axes:``, beside or instead of ``variants``) expand into the product of
variants: :mod:`ladderjax.config.design_axes`.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from ladderjax.config.design_axes import (
    DesignAxis,
    check_count,
    expand_axes,
    parse_axes,
    parse_name_prefix,
)
from ladderjax.config.strict import (
    at_index,
    at_key,
    check_keys,
    convert,
    from_mapping,
    load_yaml,
    short_repr,
)
from ladderjax.errors import ConfigError
from ladderjax.variants.hardware import HardwareVariant

_TOP_KEYS = ("description", "defaults", "variants", "axes", "name_prefix", "max_variants")
_AXES_ONLY_KEYS = ("name_prefix", "max_variants")
_VARIANT_KEYS = tuple(f.name for f in dataclasses.fields(HardwareVariant))
_DEFAULT_KEYS = tuple(k for k in _VARIANT_KEYS if k != "name")
MAX_VARIANTS = 1000  # listed variants of one file (a sweep builds a model per variant and ladder)


@dataclass(frozen=True)
class HardwareConfig:
    """The hardware variants of one study.

    Attributes:
        variants: The variants, in file order (listed ones first, then the axes' product); at
            least one, names unique.
        description: Free text from the file.
        axes: The design axes whose product ends ``variants`` (empty: every variant is listed).
        name_prefix: The prefix of the generated names (``""``: none).

    Raises:
        ConfigError: ``variants`` is empty, holds something other than a
            :class:`HardwareVariant`, or repeats a name; ``axes`` is not a tuple of
            :class:`DesignAxis` of distinct fields whose product fits in ``variants``.
    """

    variants: tuple[HardwareVariant, ...]
    description: str = ""
    axes: tuple[DesignAxis, ...] = ()
    name_prefix: str = ""

    def __post_init__(self) -> None:
        if not isinstance(self.variants, tuple) or not self.variants:
            raise ConfigError(
                f"variants = {short_repr(self.variants)} is not allowed; "
                "expected a non-empty tuple of HardwareVariant"
            )
        seen: set[str] = set()
        for i, variant in enumerate(self.variants):
            if not isinstance(variant, HardwareVariant):
                raise ConfigError(
                    f"variants[{i}] = {short_repr(variant)} is not allowed; "
                    "expected a HardwareVariant"
                )
            if variant.name in seen:
                raise ConfigError(f"variants[{i}].name = {variant.name!r} is given twice")
            seen.add(variant.name)
        if not isinstance(self.description, str):
            raise ConfigError(
                f"description = {short_repr(self.description)} is not allowed; expected a string"
            )
        axes = self.axes
        ok = isinstance(axes, tuple) and all(isinstance(a, DesignAxis) for a in axes)
        ok = ok and len({a.field for a in axes}) == len(axes)
        ok = ok and (not axes or math.prod(len(a.values) for a in axes) <= len(self.variants))
        if not ok:
            raise ConfigError(
                f"axes = {short_repr(axes)} is not allowed; expected a tuple of DesignAxis of "
                "distinct fields whose product is at most the number of variants"
            )
        if not isinstance(self.name_prefix, str):
            raise ConfigError(
                f"name_prefix = {short_repr(self.name_prefix)} is not allowed; expected a string"
            )

    @property
    def names(self) -> tuple[str, ...]:
        """The variants' names, in order."""
        return tuple(v.name for v in self.variants)


def load_hardware(path: str | os.PathLike[str]) -> HardwareConfig:
    """Load a hardware variant config (format in the module docstring).

    Args:
        path: The YAML file.

    Returns:
        The config.

    Raises:
        ConfigError: The file cannot be read or parsed, has an unknown key, a value of the wrong
            type or out of range, neither variants nor axes, more than :data:`MAX_VARIANTS`
            listed variants, a variant without a name, or a repeated name; a bad design axis
            (not a numeric field, also in ``defaults``, an empty or repeating list, a range with
            a missing key, ``step <= 0``, ``stop < start`` or a stop not a whole number of steps
            from start, a value outside the field's range), more than :data:`AXES_LIMIT`
            variants without a ``max_variants`` that allows them, or a generated name that is
            too long or already used.
    """
    where = os.fspath(path)
    top = check_keys(load_yaml(path), _TOP_KEYS, where)
    description = convert(str, top.get("description", ""), at_key(where, "description"))

    defaults_where = at_key(where, "defaults")
    defaults = check_keys(top.get("defaults", {}), _DEFAULT_KEYS, defaults_where)
    from_mapping(HardwareVariant, defaults, defaults_where)  # types and ranges, located here

    if "variants" not in top and "axes" not in top:
        raise ConfigError(
            f"{where}: missing required key 'variants' (a list of variants) or 'axes' (design "
            "axes: fields with a list of values or {start, stop, step})"
        )
    for key in _AXES_ONLY_KEYS:
        if key in top and "axes" not in top:
            raise ConfigError(
                f"{at_key(where, key)}: allowed only with 'axes' (it applies to the variants "
                "the axes generate)"
            )
    variants = _listed_variants(top["variants"], defaults, where) if "variants" in top else []
    if "axes" not in top:
        return HardwareConfig(variants=tuple(variants), description=description)

    axes_where = at_key(where, "axes")
    axes = parse_axes(top["axes"], axes_where)
    for axis in axes:
        if axis.field in defaults:
            raise ConfigError(
                f"{at_key(defaults_where, axis.field)}: not allowed with the design axis "
                f"{axis.field!r} (axes sets it)"
            )
    prefix = parse_name_prefix(top.get("name_prefix", ""), at_key(where, "name_prefix"))
    check_count(axes, len(variants), top.get("max_variants"), where)
    listed = {v.name: i for i, v in enumerate(variants)}
    for variant in expand_axes(axes, defaults, prefix, axes_where):
        if variant.name in listed:
            raise ConfigError(
                f"{axes_where}: the generated name {variant.name!r} is not allowed; it is "
                f"already used by variants[{listed[variant.name]}] (names must be unique; "
                "set name_prefix or rename that variant)"
            )
        variants.append(variant)
    return HardwareConfig(
        variants=tuple(variants), description=description, axes=axes, name_prefix=prefix
    )


def _listed_variants(
    items: object, defaults: Mapping[str, object], where: str
) -> list[HardwareVariant]:
    variants_where = at_key(where, "variants")
    if not isinstance(items, list) or not items:
        raise ConfigError(
            f"{variants_where} = {short_repr(items)} is not allowed; "
            "expected a non-empty list of variants (mappings with a name)"
        )
    if len(items) > MAX_VARIANTS:
        raise ConfigError(
            f"{variants_where}: {len(items)} variants is not allowed; expected at most "
            f"{MAX_VARIANTS}"
        )
    variants: list[HardwareVariant] = []
    first_index: dict[str, int] = {}
    for i, item in enumerate(items):
        item_where = at_index(variants_where, i)
        own = check_keys(item, _VARIANT_KEYS, item_where)
        if "name" not in own:
            raise ConfigError(f"{item_where}: missing required key 'name'")
        variant = from_mapping(HardwareVariant, {**defaults, **own}, item_where)
        if variant.name in first_index:
            raise ConfigError(
                f"{at_key(item_where, 'name')} = {variant.name!r} is not allowed; the name is "
                f"already used by variants[{first_index[variant.name]}] (names must be unique)"
            )
        first_index[variant.name] = i
        variants.append(variant)
    return variants


def variants_by_name(
    cfg: HardwareConfig, names: Sequence[str] | str | None
) -> tuple[HardwareVariant, ...]:
    """Pick variants of ``cfg`` by name, in the order asked.

    Args:
        cfg: The hardware config.
        names: Variant names (a single string is one name); ``None`` picks every variant.

    Returns:
        The variants named.

    Raises:
        ConfigError: ``names`` is empty, repeats a name, or names a variant ``cfg`` lacks (the
            message lists the known names).
    """
    if names is None:
        return cfg.variants
    wanted = (names,) if isinstance(names, str) else tuple(names)
    known: Mapping[str, HardwareVariant] = {v.name: v for v in cfg.variants}
    listing = ", ".join(known)
    if not wanted:
        raise ConfigError(f"no hardware variant names given; known variants: {listing}")
    picked: list[HardwareVariant] = []
    for name in wanted:
        if name not in known:
            close = difflib.get_close_matches(str(name), list(known), n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            raise ConfigError(
                f"hardware variant {short_repr(name)} is unknown{hint} (known variants: {listing})"
            )
        if wanted.count(name) > 1:
            raise ConfigError(f"hardware variant {name!r} is asked for more than once")
        picked.append(known[name])
    return tuple(picked)
