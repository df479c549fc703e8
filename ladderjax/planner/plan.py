"""Plans: the planner's output (saved and read back by :mod:`ladderjax.planner.plan_file`).

A plan holds every configuration of its paths in order (``qpos``), the time of each
(``t_s``), the stance each is feasible at (``stance_id`` into ``stances``), the primitive it
belongs to, and the contact forces and joint torques that hold it (from the equilibrium LP).
``primitives`` says per primitive instance whether it was planned, and for the first failure
which constraint blocked it most. A partial plan (not every primitive planned) keeps the
longest sequence the planner found.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, replace
from typing import Literal

import mujoco
import numpy as np

from ladderjax.errors import SpecError, field_error
from ladderjax.feasibility.holds import NO_GEOM, Stance
from ladderjax.report.table import N_FULL_CYCLE, N_MOUNT

PrimitiveState = Literal["planned", "failed", "not_reached"]


@dataclass(frozen=True)
class PrimitiveStatus:
    """Outcome of one primitive instance.

    Attributes:
        name: Primitive name (``placeHands`` ...).
        cycle: Climbing cycle (0 for the mount and the first cycle).
        state: ``planned``, ``failed`` (the best attempt stopped here) or ``not_reached``.
        stage: Where it failed: ``lift`` (cannot release the limb), ``destination``,
            ``waypoint``, ``path``, ``cutoff`` (the wall-clock limit); empty when planned.
        segment: Of a ``path`` stage, the segment that failed (``lift``, ``swing``, ``land``,
            ``shift``, ``too long``); else empty.
        constraint: The constraint type that rejected most samples at that stage (a
            ``feasibility.check.Reason`` name in lower case, or ``wraps_rung``); empty where
            none did (a cutoff, nothing evaluated) or when planned.
        element: That constraint's most frequent element (``"<geom> / <geom>"``, a joint's
            name), or what stopped the step where there is no constraint (``"time limit"``).
        reasons: Count of rejected samples per constraint at that stage.
        n_configs: Configurations on its paths.
    """

    name: str
    cycle: int
    state: PrimitiveState
    stage: str = ""
    segment: str = ""
    constraint: str = ""
    element: str = ""
    reasons: dict[str, int] = field(default_factory=dict)
    n_configs: int = 0

    @property
    def blocking(self) -> str:
        """``"<constraint>: <element>"`` for people (empty when planned)."""
        return blocking_text(self.constraint, self.element)


def blocking_text(constraint: str, element: str) -> str:
    """``"<constraint>: <element>"``, or whichever of the two is not empty."""
    return ": ".join(part for part in (constraint, element) if part)


@dataclass
class Plan:
    """A (possibly partial) climbing plan of one (ladder, variant) problem.

    Attributes:
        ladder: The ladder spec as a dict; ``variant`` the hardware variant as a dict.
        seed: The planner's seed; ``mode`` ``batched`` or ``sequential``.
        primitives: Status per primitive instance, in order.
        qpos: (T, nq) configurations along the plan.
        t_s: (T,) time of each configuration (retimed at a joint speed limit).
        stance_id: (T,) index into ``stances`` of the stance each is feasible at.
        primitive_id: (T,) index into ``primitives`` (-1 for the start).
        forces_n: (T, 16, 3) contact forces (4 limbs x 4 contact slots).
        torques_nm: (T, 27) body joint torques.
        stances: Stance with a leading axis (S, 4, ...).
        stance_names: (S,) labels of the stances.
        timings: Wall time (s) per part and in total; ``attempts`` restarts used.
        stance_refs: The names of what ``stances`` refer to by index in the planning model:
            ``{"body": (S, 4) body names, "env_geom": (S, 4) world geom names}`` ("" where a
            limb touches nothing). Another build of the scene (a later version of the robot
            model adds or reorders geoms) maps them to its own indices (:func:`stances_in`);
            ``None`` in plans saved before names were kept.
    """

    ladder: dict
    variant: dict
    seed: int
    mode: str
    primitives: list[PrimitiveStatus]
    qpos: np.ndarray
    t_s: np.ndarray
    stance_id: np.ndarray
    primitive_id: np.ndarray
    forces_n: np.ndarray
    torques_nm: np.ndarray
    stances: Stance
    stance_names: list[str]
    timings: dict[str, float]
    attempts: int
    stance_refs: dict[str, list[list[str]]] | None = None

    @property
    def n_planned(self) -> int:
        """Primitive instances planned in sequence from the start."""
        n = 0
        for p in self.primitives:
            if p.state != "planned":
                break
            n += 1
        return n

    @property
    def mounted(self) -> bool:
        """The first 3 primitives (the mount) are planned."""
        return self.n_planned >= N_MOUNT

    @property
    def fully_solved(self) -> bool:
        """All 7 primitives are planned."""
        return self.n_planned >= N_FULL_CYCLE

    def first_failure(self) -> PrimitiveStatus | None:
        """The failed primitive instance, if any."""
        return next((p for p in self.primitives if p.state == "failed"), None)

    def summary(self) -> dict:
        """The JSON summary (no arrays)."""
        fail = self.first_failure()
        return {
            "ladder": self.ladder,
            "variant": self.variant,
            "seed": self.seed,
            "mode": self.mode,
            "n_planned": self.n_planned,
            "mounted": self.mounted,
            "fully_solved": self.fully_solved,
            "blocking": fail.blocking if fail else "",
            "attempts": self.attempts,
            "n_configs": int(self.qpos.shape[0]),
            "duration_s": float(self.t_s[-1]) if self.t_s.size else 0.0,
            "timings": self.timings,
            "primitives": [asdict(p) for p in self.primitives],
            "stance_names": self.stance_names,
            "stance_refs": self.stance_refs,
        }


def stance_refs_of(model: mujoco.MjModel, stances: Stance) -> dict[str, list[list[str]]]:
    """The names of the bodies and world geoms ``stances`` (stacked) index in ``model``."""
    body = [[model.body(int(b)).name for b in row] for row in np.asarray(stances.body_id)]
    geom = [
        [model.geom(int(g)).name if int(g) != NO_GEOM else "" for g in row]
        for row in np.asarray(stances.env_geom)
    ]
    return {"body": body, "env_geom": geom}


def stances_in(plan: Plan, model: mujoco.MjModel) -> Plan:
    """``plan`` with its stances' body and world geom indices those of ``model``, by name.

    A plan keeps indices into the model it was planned in; a physics or viewer model of another
    build (another version of the robot model, another order of geoms) has its own. Plans
    saved without names (``stance_refs`` None), and plans whose indices are already
    ``model``'s, are returned as they are (the same object).

    Raises:
        SpecError: A name the plan refers to is not in ``model``.
    """
    refs = plan.stance_refs
    if refs is None:
        return plan

    def ids(kind: str, names: list[list[str]], old: np.ndarray) -> np.ndarray:
        out = np.array(old, copy=True)
        for s, row in enumerate(names):
            for limb, name in enumerate(row):
                if not name:
                    continue
                found = mujoco.mj_name2id(model, getattr(mujoco.mjtObj, f"mjOBJ_{kind}"), name)
                if found < 0:
                    raise field_error(
                        SpecError, f"plan.stance_refs.{kind.lower()}", name, "a name in the model"
                    )
                out[s, limb] = found
        return out

    body = ids("BODY", refs["body"], plan.stances.body_id)
    geom = ids("GEOM", refs["env_geom"], plan.stances.env_geom)
    same = np.array_equal(body, plan.stances.body_id)
    if same and np.array_equal(geom, plan.stances.env_geom):
        return plan  # the model the plan was made in, or one of the same build
    return replace(plan, stances=plan.stances._replace(body_id=body, env_geom=geom))
