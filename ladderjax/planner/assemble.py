"""Plan assembly: the pieces of the planned primitives joined into one :class:`Plan`, timed at
the joint speed limit, with each primitive's status (planned, failed with what blocked it, not
reached)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict

import numpy as np

from ladderjax.feasibility.holds import Stance, stack_stances
from ladderjax.planner.plan import Plan, PrimitiveStatus, stance_refs_of
from ladderjax.planner.protocol import N_CONTACT_SLOTS
from ladderjax.planner.settings import PlannerSettings, Problem
from ladderjax.planner.stages import Failure, Piece
from ladderjax.robot.names import BODY_JOINTS


def assemble_plan(
    problem: Problem,
    s: PlannerSettings,
    mode: str,
    n_done: int,
    pieces: Sequence[Piece],
    stances: list[Stance],
    names: list[str],
    failure: Failure | None,
    attempts: int,
    wall_s: float,
) -> Plan:
    """The plan of the best attempt: its first ``n_done`` primitives' pieces after the start,
    the primitive after them failed with ``failure`` (if any), the rest not reached; times from
    the largest joint step between neighbours at ``s.speed_rad_s``."""
    adr = problem.body_qpos_adr
    q = [problem.q_start]
    stance_id, prim_id = [0], [-1]
    n_act = len(BODY_JOINTS)
    forces, torques = [np.zeros((N_CONTACT_SLOTS, 3))], [np.zeros(n_act)]
    statuses = []
    for i, step in enumerate(problem.steps):
        if i < n_done:
            p = pieces[i]
            q += p.q
            stance_id += p.stance
            prim_id += [i] * len(p.q)
            forces += p.forces
            torques += p.torques
            statuses.append(
                PrimitiveStatus(step.primitive.name, step.cycle, "planned", n_configs=len(p.q))
            )
        elif i == n_done and failure is not None:
            statuses.append(
                PrimitiveStatus(
                    step.primitive.name,
                    step.cycle,
                    "failed",
                    failure.stage,
                    failure.segment,
                    failure.constraint,
                    failure.element,
                    dict(failure.reasons),
                )
            )
        else:
            statuses.append(PrimitiveStatus(step.primitive.name, step.cycle, "not_reached"))
    qs = np.stack(q)
    dq = np.abs(np.diff(qs[:, adr], axis=0)).max(axis=1) if len(q) > 1 else np.zeros(0)
    t_s = np.concatenate([[0.0], np.cumsum(np.maximum(dq / s.speed_rad_s, 0.02))])
    stacked = stack_stances(stances)
    return Plan(
        ladder=asdict(problem.ladder),
        variant=asdict(problem.variant),
        seed=s.seed,
        mode=mode,
        primitives=statuses,
        qpos=qs,
        t_s=t_s,
        stance_id=np.asarray(stance_id, dtype=np.int32),
        primitive_id=np.asarray(prim_id, dtype=np.int32),
        forces_n=np.stack(forces),
        torques_nm=np.stack(torques),
        stances=stacked,
        stance_names=names,
        timings={"wall_s": wall_s},
        attempts=attempts,
        stance_refs=stance_refs_of(problem.model, stacked),
    )
