"""What the planner is given: its settings and the problems it plans.

:class:`PlannerSettings` is validated once, where it is defined (``__post_init__``): the
``plan`` and ``sweep`` commands, the sweep's spec and the library's callers all rely on it, so
a bad value is one :class:`~ladderjax.errors.ConfigError` naming the field, whoever made it.
:class:`Problem` is one (ladder, variant) planning problem with its seeds, as
:func:`ladderjax.planner.run.build_setup` builds it.
"""

from __future__ import annotations

import math
import zlib
from collections.abc import Mapping
from dataclasses import dataclass
from functools import cached_property

import mujoco
import numpy as np

from ladderjax.errors import ConfigError, field_message
from ladderjax.feasibility.holds import Limb
from ladderjax.ladder.spec import LadderSpec
from ladderjax.planner.budget import DEFAULT_ATTEMPTS
from ladderjax.planner.holdspec import HoldSpec
from ladderjax.planner.primitives import Step
from ladderjax.robot.names import ARM_JOINTS, BODY_JOINTS
from ladderjax.variants.hardware import HardwareVariant


class SettingError(ConfigError):
    """A planner setting outside what is allowed; ``field``, ``value`` and ``allowed`` say
    which, so a command can name its own flag for it."""

    def __init__(self, field: str, value: object, allowed: str) -> None:
        super().__init__(field_message(field, value, allowed))
        self.field, self.value, self.allowed = field, value, allowed


# Integer settings and their least value.
_INT_MIN = {
    "n_samples": 1,
    "rungs": 0,
    "seed": 0,
    "dest_iters": 1,
    "project_iters": 1,
    "max_depth": 0,
    "max_attempts": 1,
    "repair_samples": 0,
    "dest_alternatives": 1,
}
# Real settings: (least value, whether the least value itself is allowed, largest value).
_REAL_RANGE = {
    "joint_radius_rad": (0.0, True, math.inf),
    "root_radius_m": (0.0, True, math.inf),
    "hold_radius_m": (0.0, True, math.inf),
    "foot_hold_range": (0.0, True, 1.0),
    "eps_rad": (0.0, False, math.inf),
    "speed_rad_s": (0.0, False, math.inf),
    "repair_radius_rad": (0.0, True, math.inf),
    "com_shift_frac": (0.0, True, 1.0),
    "com_shift_weight": (0.0, False, math.inf),
    "waypoint_posture": (0.0, False, math.inf),
}
_BOOLS = ("guide_paths", "weight_shift", "waypoint_clearance", "start_seed", "repair_clearance")


@dataclass(frozen=True)
class PlannerSettings:
    """Planner parameters (defaults: the paper's where it gives them, else ours).

    Attributes:
        n_samples: Samples per inner sampling step (the paper: 50).
        time_limit_s: Optional wall-clock cutoff per problem (the paper: 60 s); ``None``: none,
            the work budget ``max_attempts`` alone bounds the problem, so the same seed gives
            the same plan on any machine, under any load and for any batch or chunk size.
        rungs: Climbing cycles after mounting (1: all 7 primitives; 2: one more rung).
        seed: Seed of the random draws.
        joint_radius_rad: Perturbation radius of body joints at the last sample.
        root_radius_m: Perturbation radius of the root position at the last sample.
        hold_radius_m: Radius of the hold's shift along its rung at the last sample.
        foot_hold_range: Hold freedom along the foot: a moving foot's rung hold is sampled
            from the ball of the foot up to this fraction of the way to the mid-foot (at the
            last sample; sample 0 keeps the ball), as the method's holds allow.
        dest_iters: IK iterations of destinations and waypoints.
        project_iters: IK iterations of a path midpoint's projection.
        eps_rad: Path resolution: largest joint change between neighbouring configurations.
        max_depth: Largest bisection depth of a path segment.
        speed_rad_s: Joint speed limit used to time the plan.
        max_attempts: The work budget: attempts (restarts from the top) before giving up.
        repair_samples: Perturbations tried around an infeasible path midpoint.
        dest_alternatives: Feasible destination samples of a step tried in turn (closest to
            the seed first) when the waypoints or the path to one fail, before the descent
            restarts from the top (1: the paper's rule, the first failure restarts). They are
            taken from the seed alternatives in turn (the best of each, then the second best).
        start_seed: The configuration a step starts from is one more seed alternative of its
            destination samples (issue 17: seed a stance from the previous stance's solution).
            Off by default, measured: the mink seeds of placeLFoot thread the left knee
            through the ladder under rung 1 (75 deg / 0.25 m: the knee 11-17 cm in front of rung
            1's axis in every feasible destination of two rounds of 50 samples), a posture the
            landing path rarely reaches (it fails there with thigh or shin against rung 1);
            started from the standing leg, the stock robot's IK reaches no contact (16 of 16
            samples, also after 200 iterations), the +10 deg leg-pitch variant passes contacts,
            limits and collisions in 14 of 16 but none balances.
        waypoint_clearance: The waypoints' IK keeps the checked pairs clear inside its least
            squares, as the destinations' does (``--waypoint-clearance``). On by default,
            measured (benchmarks/RESULTS.md, session 20): over the 36-ladder paper subset x
            the stock and the modified robot at the sweep's default budget it planned more
            primitives on 20 of the 72 problems and fewer on 1 (134 primitives against 102;
            mounted 12 against 9, fully solved 4 against 3); without it the hands' approach
            above a steep ladder's rung swings the fingertips into the stringers (placeHands
            failed on 10 of the 12 ladders at 86-90 deg for the stock robot, on none with it).
        repair_clearance: The IK that repairs an infeasible path midpoint (``repair_samples``
            perturbations, :mod:`ladderjax.planner.interp`) keeps the checked pairs clear inside
            its least squares (``--repair-clearance``); the midpoints' projections stay without
            (their neighbours must converge). On by default since session 24, measured
            (benchmarks/RESULTS.md, session 23): on the 10 ladders the paper's modified robot
            mounted but did not climb in docs/design_map it fully solved 6 against 0 and
            planned 57 primitives against 42, fewer on none.
    """

    n_samples: int = 50
    time_limit_s: float | None = None
    rungs: int = 1
    seed: int = 0
    joint_radius_rad: float = 0.3
    root_radius_m: float = 0.03
    hold_radius_m: float = 0.03
    foot_hold_range: float = 1.0
    dest_iters: int = 40
    project_iters: int = 10
    eps_rad: float = 0.05
    max_depth: int = 7
    speed_rad_s: float = 0.5
    max_attempts: int = DEFAULT_ATTEMPTS
    repair_samples: int = 8
    dest_alternatives: int = 4
    repair_radius_rad: float = 0.1
    com_shift_frac: float = 0.8
    com_shift_weight: float = 10.0
    guide_paths: bool = True
    waypoint_posture: float = 0.1
    weight_shift: bool = True
    start_seed: bool = False
    waypoint_clearance: bool = True
    repair_clearance: bool = True

    def __post_init__(self) -> None:
        for name, lo in _INT_MIN.items():
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < lo:
                raise SettingError(name, value, f"an integer >= {lo}")
        for name, (lo, closed, hi) in _REAL_RANGE.items():
            value = getattr(self, name)
            ok = isinstance(value, (int, float)) and not isinstance(value, bool)
            # NaN fails every comparison, so it is never in range; inf is never a setting.
            in_range = ok and math.isfinite(value) and lo <= value <= hi and (closed or value > lo)
            if not in_range:
                bound = f"{'>=' if closed else '>'} {lo:g}"
                top = "" if hi == math.inf else f" and <= {hi:g}"
                raise SettingError(name, value, f"a finite number {bound}{top}")
        for name in _BOOLS:
            if not isinstance(getattr(self, name), bool):
                raise SettingError(name, getattr(self, name), "true or false")
        limit = self.time_limit_s
        if limit is not None and not (
            isinstance(limit, (int, float))
            and not isinstance(limit, bool)
            and math.isfinite(limit)
            and limit > 0
        ):
            raise SettingError(
                "time_limit_s", limit, "a finite number of seconds > 0 (or none: no cutoff)"
            )


@dataclass(frozen=True, eq=False)
class Problem:
    """One (ladder, variant) planning problem.

    Attributes:
        ladder: The ladder; ``variant`` the hardware variant.
        lane: Its lane in the engine's stacked model.
        model: Its compiled scene (host; for hold construction and names).
        steps: The primitive instances to plan.
        holds: For each step, every limb's seed hold at its destination stance.
        start_holds: The holds of the start (feet on the ground).
        seeds: (n_steps, n_alternatives, nq) mink seeds of the destinations (see
            :func:`ladderjax.planner.seeds.primitive_seeds`).
        q_start: (nq,) standing configuration.
    """

    ladder: LadderSpec
    variant: HardwareVariant
    lane: int
    model: mujoco.MjModel
    steps: tuple[Step, ...]
    holds: tuple[Mapping[Limb, HoldSpec], ...]
    start_holds: Mapping[Limb, HoldSpec]
    seeds: np.ndarray
    q_start: np.ndarray

    @cached_property
    def body_qpos_adr(self) -> np.ndarray:
        """(27,) qpos addresses of the body joints (perturbed, compared, timed)."""
        return np.array([self.model.joint(j).qposadr[0] for j in BODY_JOINTS])

    @cached_property
    def arm_qpos_adr(self) -> dict[str, np.ndarray]:
        """qpos addresses of each side's arm joints (``"L"``, ``"R"``)."""
        return {
            side: np.array([self.model.joint(j).qposadr[0] for j in ARM_JOINTS[side]])
            for side in ("L", "R")
        }


def problem_rng(problem: Problem, seed: int) -> np.random.Generator:
    """The problem's random stream: from the seed and the problem's identity, not its lane,
    so a plan does not depend on which other problems share the batch."""
    key = f"{problem.ladder!r}|{problem.variant!r}".encode()
    return np.random.default_rng([seed, zlib.crc32(key)])
