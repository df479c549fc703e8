"""Ladder specifications: frozen, validated dataclasses (no MuJoCo here).

Frames: the robot starts at the world origin facing +x; the ladder's foot (where the stringers'
centre line meets the ground) is at ``x = foot_distance_m``; the stringers rise in the x-z plane
along ``u = (cos(incline), 0, sin(incline))``, away from the robot. Rungs are parallel to world y.
Rung ``i`` (0 = lowest) has its axis at height ``first_rung_height_m + i * rung_spacing_m *
sin(incline)``: ``rung_spacing_m`` is measured along the stringers (as a ladder's rung spacing
usually is), ``first_rung_height_m`` vertically.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

from ladderjax.errors import SpecError, field_error

RungShape = Literal["circular", "rectangular"]


def _check_range(name: str, value: float, lo: float, hi: float, lo_open: bool = False) -> None:
    is_number = isinstance(value, (int, float)) and not isinstance(value, bool)
    ok = is_number and math.isfinite(value) and (lo < value if lo_open else lo <= value)
    if not (ok and value <= hi):
        lo_txt = f"> {lo}" if lo_open else f">= {lo}"
        raise field_error(SpecError, name, value, f"a number {lo_txt} and <= {hi}")


@dataclass(frozen=True)
class RungSection:
    """Cross-section of a rung.

    Attributes:
        shape: ``"circular"`` (modelled as a capsule: MJX has no cylinder-box collision) or
            ``"rectangular"`` (a box whose faces are level: a step).
        diameter_m: Diameter of a circular rung.
        width_m: Depth (world x) of a rectangular rung.
        height_m: Height (world z) of a rectangular rung.
    """

    shape: RungShape = "circular"
    diameter_m: float = 0.04
    width_m: float = 0.06
    height_m: float = 0.03

    def __post_init__(self) -> None:
        if self.shape not in ("circular", "rectangular"):
            raise field_error(SpecError, "rung.shape", self.shape, "'circular' or 'rectangular'")
        _check_range("rung.diameter_m", self.diameter_m, 0.0, 0.2, lo_open=True)
        _check_range("rung.width_m", self.width_m, 0.0, 0.4, lo_open=True)
        _check_range("rung.height_m", self.height_m, 0.0, 0.2, lo_open=True)

    @property
    def half_depth_m(self) -> float:
        """Half the rung's horizontal extent in x (radius for a circular rung)."""
        return self.diameter_m / 2 if self.shape == "circular" else self.width_m / 2

    @property
    def half_height_m(self) -> float:
        """Half the rung's vertical extent (radius for a circular rung)."""
        return self.diameter_m / 2 if self.shape == "circular" else self.height_m / 2


@dataclass(frozen=True)
class StringerSection:
    """Rectangular cross-section of a stringer (side rail).

    Attributes:
        width_m: Extent across the ladder (world y).
        depth_m: Extent normal to the ladder plane.
    """

    width_m: float = 0.03
    depth_m: float = 0.08

    def __post_init__(self) -> None:
        _check_range("stringer.width_m", self.width_m, 0.0, 0.3, lo_open=True)
        _check_range("stringer.depth_m", self.depth_m, 0.0, 0.5, lo_open=True)


@dataclass(frozen=True)
class LadderSpec:
    """A ladder, as the paper parametrizes it (see the module docstring for frames).

    Attributes:
        incline_deg: Inclination from horizontal; 90 = vertical. Allowed 45..90.
        rung_spacing_m: Distance between neighbouring rung axes, along the stringers.
        n_rungs: Number of rungs. Ladders with the same count share one model structure.
        stringer_width_m: Inner distance between the two stringers.
        rung: Rung cross-section.
        stringer: Stringer cross-section.
        first_rung_height_m: Height of the lowest rung's axis above the ground; ``None`` means
            one rung spacing's height, ``rung_spacing_m * sin(incline)``.
        foot_distance_m: Distance (x) from the robot's start (world origin) to the ladder's foot.
        friction: Sliding friction coefficient of the ladder's surfaces.
        extra_length_m: Stringer length above the top rung.
    """

    incline_deg: float = 75.0
    rung_spacing_m: float = 0.25
    n_rungs: int = 8
    stringer_width_m: float = 0.50
    rung: RungSection = field(default_factory=RungSection)
    stringer: StringerSection = field(default_factory=StringerSection)
    first_rung_height_m: float | None = None
    foot_distance_m: float = 0.35
    friction: float = 0.4
    extra_length_m: float = 0.3

    def __post_init__(self) -> None:
        _check_range("incline_deg", self.incline_deg, 45.0, 90.0)
        _check_range("rung_spacing_m", self.rung_spacing_m, 0.0, 1.0, lo_open=True)
        if (
            isinstance(self.n_rungs, bool)
            or not isinstance(self.n_rungs, int)
            or not (1 <= self.n_rungs <= 100)
        ):
            raise field_error(SpecError, "n_rungs", self.n_rungs, "an integer in 1..100")
        _check_range("stringer_width_m", self.stringer_width_m, 0.1, 2.0)
        if self.first_rung_height_m is not None:
            _check_range("first_rung_height_m", self.first_rung_height_m, 0.0, 2.0, lo_open=True)
        _check_range("foot_distance_m", self.foot_distance_m, 0.0, 5.0)
        _check_range("friction", self.friction, 0.0, 10.0)
        _check_range("extra_length_m", self.extra_length_m, 0.0, 5.0)
        if not isinstance(self.rung, RungSection):
            raise field_error(SpecError, "rung", self.rung, "a RungSection")
        if not isinstance(self.stringer, StringerSection):
            raise field_error(SpecError, "stringer", self.stringer, "a StringerSection")
        gap_m = self.rung_spacing_m - 2 * self.rung.half_height_m / self.sin_incline
        if gap_m <= 0.0:
            min_spacing_m = 2 * self.rung.half_height_m / self.sin_incline
            raise SpecError(
                f"rung_spacing_m = {self.rung_spacing_m!r} is not allowed; rungs of this "
                f"cross-section overlap: expected > {min_spacing_m:.4f}"
            )

    @property
    def incline_rad(self) -> float:
        """Inclination from horizontal in radians."""
        return math.radians(self.incline_deg)

    @property
    def sin_incline(self) -> float:
        """sin(incline)."""
        return math.sin(self.incline_rad)

    @property
    def first_rung_height_resolved_m(self) -> float:
        """Height of the lowest rung axis, with the ``None`` default resolved."""
        if self.first_rung_height_m is None:
            return self.rung_spacing_m * self.sin_incline
        return self.first_rung_height_m

    @property
    def label(self) -> str:
        """Short label, e.g. ``"inc75_sp0.250"``."""
        return f"inc{self.incline_deg:g}_sp{self.rung_spacing_m:.3f}"
