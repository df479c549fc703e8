"""The planner's batched evaluator: IK onto a stance, retraction and the feasibility check for
many samples of many (ladder, variant) problems in one call.

:meth:`Engine.evaluate` takes a :class:`~ladderjax.planner.protocol.Request` (k samples) and
runs it through three jitted, fixed-batch functions (IK, retraction, check), padding the last
chunk, so that the number of compiled programs does not depend on the requests. Samples that
fail only by collision go through the retraction (IK with the penetration residual) and are
checked again, as the paper's Algorithm 1 does. The drivers that feed it many planners'
requests live in :mod:`ladderjax.planner.drivers`; the jitted programs, which engines of one
structure can share, in :mod:`ladderjax.planner.programs`.

With ``devices`` (several local devices), each compiled call shards its sample axis over a 1-D
mesh of them (``jax.sharding.NamedSharding``; the stacked model replicated on every device), each
device taking ``batch`` samples per call (a call: ``batch`` x the device count). Each device then
runs the one-device program's shape: XLA's code for another batch shape rounds differently
(~1e-16 in a pair distance), and the planner's discrete choices (the IK's closest candidate
pairs, the feasible sample it keeps) can turn that into other plans (session 24: a destination's
IK 0.35 rad apart after a top-k near-tie, with 6 rows per device against 16). Padded rows are
copies of a real row whose results are dropped, and no sample's computation involves another's:
on CPU the same requests give bit-identical responses on one and three devices
(``tests/test_scaleout.py``). With one device (or ``None``) nothing is sharded.
On the CPU backend (forced host devices) see :mod:`ladderjax.sweep.devices` for how many devices
a sharded call may span.
"""

from __future__ import annotations

import dataclasses
import functools
import time
from collections.abc import Callable, Sequence
from dataclasses import InitVar, dataclass
from typing import TYPE_CHECKING

import jax
import numpy as np

from ladderjax.feasibility.check import CheckContext, Reason
from ladderjax.feasibility.holds import Stance
from ladderjax.planner.ik import IKContext, IKWeights
from ladderjax.planner.programs import ProgramSpec, build_programs, programs_key
from ladderjax.planner.protocol import (
    N_CONTACT_SLOTS,
    Request,
    Response,
    also_tuple,
    com_shift,
    rows,
    take,
)
from ladderjax.sharding import axis_mesh, replicated_and_split
from ladderjax.variants.stack import StackedModel

if TYPE_CHECKING:
    from jaxlib._jax import Device  # jax.Device, as a type

DEFAULT_WEIGHTS = IKWeights(polish_iters=4, clearance=10.0)
# Retraction: full Gauss-Newton steps on the penetration of environment and self pairs (over
# the candidate pairs, refreshed every 4 of its 12 iterations).
RETRACT_WEIGHTS = IKWeights(collision=1.0, collision_self=True, polish_iters=4, clearance_refresh=4)
# The mesh axis the sample (batch) axis is sharded over.
BATCH_AXIS = "batch"


@dataclass
class ProgramUse:
    """What an engine's calls of one program cost: calls, the real and the padded rows they
    carried (their ratio: how full the batches were), and wall seconds (host to numpy results,
    the device's work included: the results are waited for)."""

    calls: int = 0
    rows: int = 0
    padded_rows: int = 0
    seconds: float = 0.0

    def add(self, rows: int, padded_rows: int, seconds: float) -> None:
        self.calls += 1
        self.rows += rows
        self.padded_rows += padded_rows
        self.seconds += seconds

    def since(self, before: ProgramUse | None) -> ProgramUse:
        """The use after ``before`` (an earlier copy of this one; None: all of it)."""
        if before is None:
            return dataclasses.replace(self)
        return ProgramUse(
            self.calls - before.calls,
            self.rows - before.rows,
            self.padded_rows - before.padded_rows,
            self.seconds - before.seconds,
        )


def _scales(req: Request) -> tuple[np.ndarray, np.ndarray]:
    """(k,) posture and (k,) CoM weight scales of the request's samples: arguments per sample,
    so that requests of different scales share one call."""
    k = req.lane.shape[0]
    return np.full(k, float(req.posture_scale)), np.full(k, float(req.com_scale))


def _ik_rows(reqs: Sequence[Request]) -> tuple:
    """The IK's per-sample arguments of ``reqs``, their rows joined: lane, stance, goal,
    q_init, q_prior, CoM shift, posture and CoM scales (their ``also`` may differ: the IK
    does not read it)."""
    if len(reqs) == 1:
        r = reqs[0]
        return (r.lane, r.stance, r.goal, r.q_init, r.q_prior, com_shift(r), *_scales(r))
    join = lambda *a: np.concatenate(a)  # noqa: E731
    tree = jax.tree_util.tree_map
    scales = [_scales(r) for r in reqs]
    return (
        np.concatenate([r.lane for r in reqs]),
        tree(join, *(r.stance for r in reqs)),
        tree(join, *(r.goal for r in reqs)),
        np.concatenate([r.q_init for r in reqs]),
        np.concatenate([r.q_prior for r in reqs]),
        np.concatenate([com_shift(r) for r in reqs]),
        np.concatenate([p for p, _ in scales]),
        np.concatenate([c for _, c in scales]),
    )


def _split(values: np.ndarray, sizes: Sequence[int]) -> list[np.ndarray]:
    """``values`` cut into consecutive parts of ``sizes`` rows."""
    return np.split(values, np.cumsum(sizes)[:-1])


@dataclass(eq=False)
class Engine:
    """Jitted, fixed-batch evaluation over a stacked model of problems.

    Attributes:
        stacked: The problems' models, one lane each (same structure).
        ctx: Feasibility context of the structure.
        ictx: IK context of the structure.
        batch: Samples per compiled call (requests are chunked and padded to it); with several
            devices, per device (``padded_batch``: ``batch`` x their number), so that every
            device runs the one-device program's shape (module docstring).
        weights: IK weights; ``retract_weights`` those of the retraction.
        retract_iters: Iterations of the retraction.
        devices: Local devices to shard each call's samples over (``None`` or one device:
            JAX's default device, unsharded).
        broad_phase: Check through the broad phase
            (:func:`ladderjax.feasibility.check.check_batch`: the same verdicts, exact pair
            distances only where bounds cannot clear a pair). Off by default until it is
            measured faster where the engine runs (benchmarks/feasibility.py).
        one_solver: Compile the IK with clearance and the retraction as one program (their
            weights its arguments; ``False``: two programs, the reference it is tested
            against). Applies where the two differ only in weights: the IK with clearance and
            no retraction, the retraction without clearance, the same candidate count, the
            candidate pairs (not ``collision_all_pairs``).
        share: Another engine whose programs this one uses where their
            :func:`~ladderjax.planner.programs.programs_key` agree (else this one builds its
            own): a second grid of the same structure then costs no trace and no compile.
            Not kept.
    """

    stacked: StackedModel
    ctx: CheckContext
    ictx: IKContext
    batch: int = 64
    weights: IKWeights = DEFAULT_WEIGHTS
    retract_weights: IKWeights = RETRACT_WEIGHTS
    retract_iters: int = 12
    devices: tuple[Device, ...] | None = None
    broad_phase: bool = False
    one_solver: bool = True
    share: InitVar[Engine | None] = None

    def __post_init__(self, share: Engine | None) -> None:
        mesh = axis_mesh(self.devices, BATCH_AXIS)
        self.n_devices = 1 if mesh is None else mesh.size
        self.padded_batch = self.batch * self.n_devices
        spec = ProgramSpec(
            self.ctx,
            self.ictx,
            self.weights,
            self.retract_weights,
            self.retract_iters,
            self.broad_phase,
            self.one_solver,
        )
        key = programs_key(spec, self.stacked, self.devices)
        if share is not None and share.compiled.key == key:
            self.compiled = share.compiled
        else:
            self.compiled = build_programs(spec, self.stacked, key, mesh)
        model = self.stacked.model
        if mesh is not None:  # the model on every device (replicated), once per engine
            model = jax.device_put(model, replicated_and_split(mesh)[0])
        progs = self.compiled
        self._one = progs.one
        self._ik = functools.partial(progs.ik, model)
        self._ik_plain = functools.partial(progs.ik_plain, model)
        self._retract = functools.partial(progs.retract, model)
        self._check = functools.partial(progs.check, model)
        self.calls = 0
        self.samples = 0
        self.seconds = 0.0
        self.programs_used: dict[str, ProgramUse] = {}

    def on_devices(self, devices: Sequence[Device] | None) -> Engine:
        """The same engine sharding its calls over ``devices`` (compiles anew on first use,
        unless they are this engine's)."""
        devices = None if devices is None else tuple(devices)
        return dataclasses.replace(self, devices=devices, share=self)

    def _chunks(
        self, name: str, fn: Callable, k: int, *arrays, static: Sequence = ()
    ) -> list[np.ndarray]:
        """Run ``fn`` over ``k`` rows in chunks of ``self.padded_batch``, the last one padded
        with copies of its first row (results dropped); numpy results. Counted under ``name``
        in :attr:`programs_used`."""
        outs: list[list[np.ndarray]] = []
        size = self.padded_batch
        use = self.programs_used.setdefault(name, ProgramUse())
        for s in range(0, k, size):
            t0 = time.perf_counter()
            idx = np.arange(s, min(s + size, k))
            pad = np.concatenate([idx, np.full(size - idx.size, idx[0])])
            args = [rows(a, pad) for a in arrays]
            res = fn(*args, *static)
            res = res if isinstance(res, tuple) else (res,)
            outs.append([np.asarray(r)[: idx.size] for r in res])
            self.calls += 1
            use.add(idx.size, size, time.perf_counter() - t0)
        return [np.concatenate(parts) for parts in zip(*outs, strict=True)]

    def _check_many(
        self,
        items: Sequence[tuple[np.ndarray, Stance, Stance | tuple[Stance, ...] | None, np.ndarray]],
    ) -> list[tuple[np.ndarray, ...]]:
        """Per item ``(lane, stance, also, q)``: the check at ``stance`` and every stance of
        ``also``, all items' rows in one evaluation of the check: feasible at all of them; the
        reason and worst element of the first that fails; margin, forces and torques at
        ``stance``; the index of the first stance that fails (-1: none)."""
        lanes, stances, qs, shapes = [], [], [], []
        for lane, stance, also, q in items:
            every = (stance, *also_tuple(also))
            lanes += [lane] * len(every)
            stances += list(every)
            qs += [q] * len(every)
            shapes.append((lane.shape[0], len(every)))
        total = sum(k * n for k, n in shapes)
        if total == 0:
            return [self._empty_check() for _ in items]
        all_stances = jax.tree_util.tree_map(lambda *a: np.concatenate(a), *stances)
        feas, reason, worst, margin, forces, torques = self._chunks(
            "check", self._check, total, np.concatenate(lanes), all_stances, np.concatenate(qs)
        )
        out, s = [], 0
        for k, n in shapes:
            sl = slice(s, s + k * n)
            s += k * n
            feas_by = feas[sl].reshape(n, k)
            ok = np.asarray(feas_by.all(axis=0))
            first = np.argmax(~feas_by, axis=0)  # the first stance that fails (0 if none)
            pick = first * k + np.arange(k)
            out.append(
                (
                    ok,
                    np.where(ok, 0, reason[sl][pick]),
                    np.where(ok, -1, worst[sl][pick]),
                    margin[sl][:k],
                    forces[sl][:k].reshape(k, -1, 3),
                    torques[sl][:k],
                    np.where(ok, -1, first),
                )
            )
        return out

    def _empty_check(self) -> tuple[np.ndarray, ...]:
        """The check's outputs of zero samples."""
        n_act = self.ctx.act_dof.size
        return (
            np.zeros(0, bool), np.zeros(0, int), np.zeros(0, int), np.zeros(0),
            np.zeros((0, N_CONTACT_SLOTS, 3)), np.zeros((0, n_act)), np.zeros(0, int),
        )  # fmt: skip

    def programs(self, req: Request) -> dict[str, Callable[[], object]]:
        """Per compiled function a request of this shape can reach (IK at ``req.iters`` with or
        without clearance, the retraction, the check), a call that compiles it (or loads it
        from JAX's persistent cache) and runs it once on the request; keyed ``ik``,
        ``ik_plain``, ``retract`` (with :attr:`one_solver`, the IK's program: under ``ik``),
        ``check``."""
        k = req.lane.shape[0]
        args = _ik_rows([req])
        out: dict[str, Callable[[], object]] = {}
        if req.iters > 0:
            ik = self._ik_of(req)
            name = "ik" if req.clearance else "ik_plain"
            out[name] = lambda: self._chunks(name, ik, k, *args, static=(req.iters,))
        retract = lambda: self._chunks("retract", self._retract, k, *args)  # noqa: E731
        if not self._one:
            out["retract"] = retract
        elif "ik" not in out:  # one solver: the retraction is the IK's program
            out["ik"] = retract
        out["check"] = lambda: self._chunks(
            "check", self._check, k, req.lane, req.stance, req.q_init
        )
        return out

    def _ik_of(self, req: Request) -> Callable:
        """The IK program of a request: with or without clearance residuals."""
        return self._ik if req.clearance else self._ik_plain

    def evaluate(self, req: Request) -> Response:
        """IK, retraction of collision-only failures, and the check at both stances."""
        return self.evaluate_many([req])[0]

    def evaluate_many(self, reqs: Sequence[Request]) -> list[Response]:
        """:meth:`evaluate` of every request, stage by stage across them, so that requests
        share padded batches: the IK (one evaluation per program and iteration count: with or
        without clearance; the posture and CoM scales are per-sample arguments), the check of
        every request's rows at all its stances (one evaluation), the retraction of every
        collision-only failure (one) and their check (one). Each sample is evaluated on its
        own (``vmap``), so a response does not depend on which requests share the call."""
        t0 = time.perf_counter()
        qs: list[np.ndarray] = [np.asarray(r.q_init) for r in reqs]
        ks = [r.lane.shape[0] for r in reqs]
        ik_groups: dict[tuple, list[int]] = {}
        for j, r in enumerate(reqs):
            if r.iters > 0:
                ik_groups.setdefault((r.clearance, r.iters), []).append(j)
        for (clear, iters), members in ik_groups.items():
            args = _ik_rows([reqs[j] for j in members])
            (q,) = self._chunks(
                "ik" if clear else "ik_plain",
                self._ik if clear else self._ik_plain,
                args[0].shape[0],
                *args,
                static=(iters,),
            )
            for j, part in zip(members, _split(q, [ks[j] for j in members]), strict=True):
                qs[j] = part
        checked = self._check_many(
            [(r.lane, r.stance, r.also, q) for r, q in zip(reqs, qs, strict=True)]
        )
        results = [list(c) for c in checked]
        # The retraction of every collision-only failure, then their check.
        collided: dict[int, np.ndarray] = {}
        for j, (r, c) in enumerate(zip(reqs, checked, strict=True)):
            if r.retract and r.iters > 0:
                idx = np.flatnonzero(np.isin(c[1], [Reason.ENV_COLLISION, Reason.SELF_COLLISION]))
                if idx.size:
                    collided[j] = idx
        subs = {j: take(reqs[j], idx)._replace(q_init=qs[j][idx]) for j, idx in collided.items()}
        q_r: list[np.ndarray] = [np.zeros(0)] * len(reqs)
        if subs:
            args = _ik_rows(list(subs.values()))
            (q,) = self._chunks("retract", self._retract, args[0].shape[0], *args)
            sizes = [sub.lane.shape[0] for sub in subs.values()]
            for j, part in zip(subs, _split(q, sizes), strict=True):
                q_r[j] = part
        rechecked = self._check_many(
            [(subs[j].lane, subs[j].stance, subs[j].also, q_r[j]) for j in collided]
        )
        for j, res_r in zip(collided, rechecked, strict=True):
            idx = collided[j]
            q = np.array(qs[j])
            q[idx] = q_r[j]
            qs[j] = q
            for field, values in zip(results[j], res_r, strict=True):
                field[idx] = values
        out = []
        for k, q, res in zip(ks, qs, results, strict=True):
            *fields, failed = res
            out.append(Response(q, *fields, evaluated=np.ones(k, dtype=bool), failed_stance=failed))
            self.samples += k
        self.seconds += time.perf_counter() - t0
        return out
