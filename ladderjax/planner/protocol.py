"""The planner's request/response protocol: what a planner coroutine asks the engine to
evaluate and what it gets back.

A :class:`Request` is k samples, each naming its problem's lane of a stacked model, the stance
the IK meets, the stances the result must be feasible at, a soft goal, an initial and a prior
configuration; a :class:`Response` holds their results. A planner is a generator
(:data:`Planner`) that yields requests and receives responses, so a driver
(:mod:`ladderjax.planner.drivers`) decides how they are evaluated by the jitted engine
(:mod:`ladderjax.planner.engine`). Helpers here take rows of requests and join them.
"""

from __future__ import annotations

from collections.abc import Generator
from typing import Literal, NamedTuple

import jax
import numpy as np

from ladderjax.feasibility.holds import LIMBS, MAX_CONTACTS, Stance

RequestMode = Literal["any", "all"]
NOT_EVALUATED = -1


class Request(NamedTuple):
    """k samples to evaluate (numpy, leading axis k).

    Attributes:
        lane: (k,) lane of the stacked model (the problem's ladder and variant).
        stance: Stance (k, ...) the IK meets; the result must be feasible at it.
        also: Stance (k, ...), or a tuple of them: further stances the result must be
            feasible at (None: only ``stance``; checked once, not twice).
        goal: Stance (k, ...) soft goal of the moving limbs (inactive: none).
        q_init: (k, nq) IK start.
        q_prior: (k, nq) posture prior.
        iters: IK iterations (0: check ``q_init`` as it is).
        mode: ``"any"``: the caller needs one feasible sample; ``"all"``: every one.
        retract: Retract samples that fail only by collision.
        clearance: The IK keeps the checked pairs clear inside its least squares
            (``IKWeights.clearance``); off for path projections, whose midpoints must stay
            near the chord between their neighbours (pushed off it, bisection does not
            converge) and are retracted where they collide.
        posture_scale: Factor on the IK's posture and root weights (waypoints: below 1).
        com_shift_m: (k, 2) horizontal shift of the IK's CoM target from the prior's CoM
            (None: 0).
        com_scale: Factor on the IK's CoM weight.
    """

    lane: np.ndarray
    stance: Stance
    also: Stance | tuple[Stance, ...] | None
    goal: Stance
    q_init: np.ndarray
    q_prior: np.ndarray
    iters: int
    mode: RequestMode
    retract: bool = True
    clearance: bool = True
    posture_scale: float = 1.0
    com_shift_m: np.ndarray | None = None
    com_scale: float = 1.0


class Response(NamedTuple):
    """Results of a request (numpy, leading axis k).

    Attributes:
        q: (k, nq) configurations.
        feasible: (k,) feasible at both stances.
        reason: (k,) :class:`Reason` of the first failure (``stance`` first), ``NOT_EVALUATED``
            for samples a sequential runner skipped.
        worst: (k,) index of the worst element of the failing constraint (pair or joint).
        margin: (k,) stability margin at ``stance``.
        forces_n: (k, 16, 3) contact forces at ``stance``.
        torques_nm: (k, n_act) joint torques at ``stance``.
        evaluated: (k,) bool.
        failed_stance: (k,) the first stance the sample fails at (0: ``stance``, i: the
            i-th of ``also``), -1 where feasible or not evaluated.
    """

    q: np.ndarray
    feasible: np.ndarray
    reason: np.ndarray
    worst: np.ndarray
    margin: np.ndarray
    forces_n: np.ndarray
    torques_nm: np.ndarray
    evaluated: np.ndarray
    failed_stance: np.ndarray


# Request fields with a leading sample axis.
SAMPLE_FIELDS = ("lane", "stance", "also", "goal", "q_init", "q_prior", "com_shift_m")
N_CONTACT_SLOTS = len(LIMBS) * MAX_CONTACTS


Planner = Generator[Request, Response, object]


def rows(tree, idx):
    """Rows ``idx`` (indices or a slice) of every array of a pytree (numpy)."""
    return jax.tree_util.tree_map(lambda a: np.asarray(a)[idx], tree)


def com_shift(req: Request) -> np.ndarray:
    """(k, 2) the request's CoM target shifts (zeros if it has none)."""
    if req.com_shift_m is None:
        return np.zeros((req.lane.shape[0], 2))
    return np.asarray(req.com_shift_m, dtype=float)


def also_tuple(also: Stance | tuple[Stance, ...] | None) -> tuple[Stance, ...]:
    """``Request.also`` as a tuple of stances."""
    if also is None:
        return ()
    if isinstance(also, Stance):  # a NamedTuple: test it before the tuple of stances
        return (also,)
    return tuple(also)


def take(req: Request, idx) -> Request:
    """The samples ``idx`` (indices or a slice) of a request."""
    return req._replace(**{f: rows(getattr(req, f), idx) for f in SAMPLE_FIELDS})


def empty_response(q: np.ndarray, n_act: int) -> Response:
    """A response of ``len(q)`` samples none of which was evaluated."""
    k = q.shape[0]
    return Response(
        q=np.array(q, dtype=float),
        feasible=np.zeros(k, dtype=bool),
        reason=np.full(k, NOT_EVALUATED),
        worst=np.full(k, -1),
        margin=np.full(k, -np.inf),
        forces_n=np.zeros((k, N_CONTACT_SLOTS, 3)),
        torques_nm=np.zeros((k, n_act)),
        evaluated=np.zeros(k, dtype=bool),
        failed_stance=np.full(k, -1),
    )


def concat(reqs: list[Request]) -> Request:
    """The samples of ``reqs`` as one request (their flags are those of the first)."""
    if len(reqs) == 1:
        return reqs[0]
    reqs = [r._replace(com_shift_m=com_shift(r)) for r in reqs]
    return reqs[0]._replace(
        **{
            f: jax.tree_util.tree_map(lambda *a: np.concatenate(a), *(getattr(r, f) for r in reqs))
            for f in SAMPLE_FIELDS
        }
    )
