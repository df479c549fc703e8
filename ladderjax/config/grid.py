"""Ladder grids: a base :class:`LadderSpec` swept over inclination and rung spacing.

Format (``sweeps/paper.yaml``)::

    description: optional free text
    base:                  # optional; any LadderSpec field except the two swept ones
      n_rungs: 8
      rung: {shape: circular, diameter_m: 0.04}
    incline_deg: {start: 70, stop: 90, step: 1}     # a range, stop inclusive ...
    rung_spacing_m: [0.25, 0.30]                    # ... or an explicit list

A range's values are ``start + k * step`` for ``k = 0 .. n`` with ``n = (stop - start) / step``
a whole number (counted in integers, so no float drift accumulates), each rounded to 1e-9:
``{start: 0.20, stop: 0.35, step: 0.01}`` gives exactly 0.2, 0.21, ..., 0.35 (16 values).
"""

from __future__ import annotations

import dataclasses
import math
import os
from collections.abc import Mapping
from dataclasses import dataclass

from ladderjax.config.strict import (
    at_index,
    at_key,
    check_keys,
    convert,
    from_mapping,
    load_yaml,
    one_line,
    short_repr,
)
from ladderjax.errors import ConfigError, SpecError, field_error
from ladderjax.ladder.spec import LadderSpec

AXES = ("incline_deg", "rung_spacing_m")
_TOP_KEYS = ("description", "base", *AXES)
_RANGE_KEYS = ("start", "stop", "step")
_BASE_KEYS = tuple(f.name for f in dataclasses.fields(LadderSpec) if f.name not in AXES)
_MAX_AXIS_VALUES = 100_000
MAX_LADDERS = 100_000  # ladders of one grid (the paper's has 336); each is validated on load
_DECIMALS = 9  # axis values are rounded to 1e-9


@dataclass(frozen=True)
class LadderGrid:
    """A grid of ladders: ``base`` with every (incline, rung spacing) pair.

    Attributes:
        base: The ladder every grid point starts from; its own ``incline_deg`` and
            ``rung_spacing_m`` are replaced by the axes' values.
        incline_deg: Inclinations from horizontal, degrees (non-empty, distinct).
        rung_spacing_m: Rung spacings along the stringers, metres (non-empty, distinct).
        description: Free text from the file.

    Raises:
        ConfigError: ``base`` is not a :class:`LadderSpec`, or an axis is empty, holds a
            non-number or repeats a value.
    """

    base: LadderSpec
    incline_deg: tuple[float, ...]
    rung_spacing_m: tuple[float, ...]
    description: str = ""

    def __post_init__(self) -> None:
        if not isinstance(self.base, LadderSpec):
            raise ConfigError(
                f"base = {short_repr(self.base)} is not allowed; expected a LadderSpec"
            )
        for axis in AXES:
            values = getattr(self, axis)
            ok = isinstance(values, tuple) and len(values) > 0
            ok = ok and all(is_finite_number(v) for v in values) and len(set(values)) == len(values)
            if not ok:
                raise ConfigError(
                    f"{axis} = {short_repr(values)} is not allowed; "
                    "expected a non-empty tuple of distinct numbers"
                )

    @property
    def shape(self) -> tuple[int, int]:
        """``(len(incline_deg), len(rung_spacing_m))``."""
        return (len(self.incline_deg), len(self.rung_spacing_m))

    def ladders(self) -> tuple[LadderSpec, ...]:
        """Every ladder of the grid, incline-major.

        Ladder ``i * len(rung_spacing_m) + j`` has ``incline_deg[i]`` and ``rung_spacing_m[j]``:
        all spacings of the first inclination come first.

        Returns:
            ``len(incline_deg) * len(rung_spacing_m)`` ladders.

        Raises:
            SpecError: A combination is not a valid ladder (e.g. rungs that overlap).
        """
        return tuple(
            dataclasses.replace(self.base, incline_deg=inc, rung_spacing_m=sp)
            for inc in self.incline_deg
            for sp in self.rung_spacing_m
        )


def load_grid(path: str | os.PathLike[str]) -> LadderGrid:
    """Load a ladder grid (format in the module docstring) and check every ladder in it.

    Args:
        path: The YAML file.

    Returns:
        The grid; every ladder of :meth:`LadderGrid.ladders` is valid.

    Raises:
        ConfigError: The file cannot be read or parsed, has an unknown key (also inside ``base``,
            ``base.rung``, ``base.stringer`` or a range), a value of the wrong type, an empty axis,
            a range with ``step <= 0``, ``stop < start`` or a stop not a whole number of steps
            from start, a repeated axis value, more than :data:`MAX_LADDERS` ladders, or an
            (incline, spacing) pair that is not a valid ladder (the message names both values).
    """
    where = os.fspath(path)
    top = check_keys(load_yaml(path), _TOP_KEYS, where)
    description = convert(str, top.get("description", ""), at_key(where, "description"))
    base_where = at_key(where, "base")
    base_raw = top.get("base", {})
    for axis in AXES:
        if isinstance(base_raw, dict) and axis in base_raw:
            raise ConfigError(
                f"{at_key(base_where, axis)}: not allowed in base; the grid axis {axis!r} "
                "(top level) sets it"
            )
    base = from_mapping(LadderSpec, check_keys(base_raw, _BASE_KEYS, base_where), base_where)
    axes: dict[str, tuple[float, ...]] = {}
    for axis in AXES:
        if axis not in top:
            raise ConfigError(
                f"{where}: missing required key {axis!r} (a list or {{start, stop, step}})"
            )
        axes[axis] = parse_axis(top[axis], at_key(where, axis))
    n_ladders = len(axes["incline_deg"]) * len(axes["rung_spacing_m"])
    if n_ladders > MAX_LADDERS:
        raise ConfigError(
            f"{where}: {len(axes['incline_deg'])} inclines x {len(axes['rung_spacing_m'])} "
            f"spacings = {n_ladders} ladders is not allowed; expected at most {MAX_LADDERS}"
        )
    grid = LadderGrid(
        base=base,
        incline_deg=axes["incline_deg"],
        rung_spacing_m=axes["rung_spacing_m"],
        description=description,
    )
    for inc in grid.incline_deg:
        for sp in grid.rung_spacing_m:
            try:
                dataclasses.replace(base, incline_deg=inc, rung_spacing_m=sp)
            except SpecError as e:
                raise ConfigError(
                    f"{where}: ladder (incline_deg={inc!r}, rung_spacing_m={sp!r}): {one_line(e)}"
                ) from None
    return grid


def axis_range(start: float, stop: float, step: float) -> tuple[float, ...]:
    """``start, start + step, ..., stop`` (inclusive), each rounded to 1e-9.

    Args:
        start: First value.
        stop: Last value; ``stop - start`` must be a whole number of steps (within 1e-6 step).
        step: Increment, > 0.

    Returns:
        The values.

    Raises:
        ConfigError: ``step <= 0``, ``stop < start``, a non-finite bound, a stop that is not a
            whole number of steps from start, or more than 100000 values.
    """
    if not all(math.isfinite(v) for v in (start, stop, step)):
        raise ConfigError(f"start, stop, step = {start!r}, {stop!r}, {step!r}: expected finite")
    if step <= 0:
        raise ConfigError(f"step = {step!r} is not allowed; expected > 0")
    if stop < start:
        raise ConfigError(f"stop = {stop!r} is not allowed; expected >= start ({start!r})")
    steps = (stop - start) / step
    n = round(steps)
    if abs(steps - n) > 1e-6:
        raise ConfigError(
            f"stop = {stop!r} is not allowed; expected start + a whole number of steps "
            f"(e.g. {round(start + math.floor(steps) * step, _DECIMALS)!r})"
        )
    if n + 1 > _MAX_AXIS_VALUES:
        raise ConfigError(
            f"step = {step!r} is not allowed; it gives {n + 1} values (at most {_MAX_AXIS_VALUES})"
        )
    return tuple(round(start + k * step, _DECIMALS) for k in range(n + 1))


def parse_axis(
    raw: object,
    where: str,
    *,
    bounds: tuple[float, float] = (-math.inf, math.inf),
    allowed: str = "a finite number",
    max_values: int = _MAX_AXIS_VALUES,
) -> tuple[float, ...]:
    """An axis of a config file: a list of distinct numbers, or a range ``{start, stop, step}``
    (stop inclusive, :func:`axis_range`); every value rounded to 1e-9 (``-0.0`` made 0.0),
    finite and within ``bounds``. The ladder grid's axes and the hardware file's design axes
    (:mod:`ladderjax.config.design_axes`) both read theirs with it.

    Args:
        raw: The YAML value.
        where: Its location, for messages (``grid.yaml: incline_deg``).
        bounds: ``(lo, hi)`` every value must lie in; ``allowed`` says so in the messages.
        max_values: The most values a list may hold (a range: :func:`axis_range`'s limit).

    Returns:
        The values, in order (a range ascending).

    Raises:
        ConfigError: One line naming the key, the value and what is allowed: an empty list, a
            non-number, a value out of bounds or repeated (at 1e-9), a range with an unknown or
            missing key, a non-finite bound, ``step <= 0``, ``stop < start`` or a stop that is
            not a whole number of steps from start.
    """
    lo, hi = bounds
    if isinstance(raw, list):
        if not raw:
            raise ConfigError(f"{where} = [] is not allowed; expected at least one value")
        if len(raw) > max_values:
            raise ConfigError(
                f"{where}: {len(raw)} values is not allowed; expected at most {max_values}"
            )
        first: dict[float, int] = {}
        values: list[float] = []
        for i, item in enumerate(raw):
            item_where = at_index(where, i)
            value = rounded(convert(float, item, item_where))
            if not (math.isfinite(value) and lo <= value <= hi):
                raise field_error(ConfigError, item_where, item, allowed)
            if value in first:
                raise ConfigError(
                    f"{item_where} = {item!r} is not allowed; the value is already given at "
                    f"[{first[value]}] (axis values must be distinct at 1e-9)"
                )
            first[value] = i
            values.append(value)
        return tuple(values)
    if not isinstance(raw, Mapping):
        raise ConfigError(
            f"{where} = {short_repr(raw)} is not allowed; expected a list of numbers or a "
            "mapping {start, stop, step}"
        )
    spec = check_keys(raw, _RANGE_KEYS, where)
    missing = [k for k in _RANGE_KEYS if k not in spec]
    if missing:
        raise ConfigError(
            f"{where}: missing range key(s): {', '.join(missing)} (a range is "
            "{start, stop, step}, stop inclusive)"
        )
    start, stop, step = (convert(float, spec[k], at_key(where, k)) for k in _RANGE_KEYS)
    for key, value in zip(_RANGE_KEYS, (start, stop, step), strict=True):
        if not math.isfinite(value):
            raise field_error(ConfigError, at_key(where, key), value, "a finite number")
    if step <= 0:
        raise field_error(ConfigError, at_key(where, "step"), step, "> 0")
    if stop < start:
        raise field_error(
            ConfigError,
            at_key(where, "stop"),
            stop,
            f">= start ({start!r}); for values downwards list them, e.g. [0, -0.01, -0.02]",
        )
    for key, value in (("start", start), ("stop", stop)):
        if not lo <= value <= hi:
            raise field_error(ConfigError, at_key(where, key), value, allowed)
    try:
        steps = tuple(rounded(v) for v in axis_range(start, stop, step))
    except ConfigError as e:
        raise ConfigError(f"{where}: {one_line(e)}") from None
    for value in steps:  # a stop within 1e-6 step of the grid may put the last value outside
        if not lo <= value <= hi:
            raise ConfigError(
                f"{where}: the range's value {value!r} is not allowed; expected {allowed}"
            )
    return steps


def rounded(value: float) -> float:
    """An axis value: ``value`` rounded to 1e-9, with -0.0 made 0.0 (a range may land on
    -0.0); a non-finite value as it is."""
    return round(value, _DECIMALS) + 0.0 if math.isfinite(value) else value


def is_finite_number(value: object) -> bool:
    """A finite int or float, not a bool."""
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
