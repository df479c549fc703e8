"""Throughput of the planner's batched evaluator: IK (40 LM iterations) + feasibility check at
two stances, per sample, for the placeHands destination of the stock robot on 75 deg / 0.25 m.

    python benchmarks/planner_engine.py [OUT_FILE] [BATCHES] [RETRACT]

BATCHES: comma-separated batch sizes (default 64,1024); RETRACT: ``retract`` also runs the
retraction of the collided samples (as the planner's destination requests do), ``retract-all``
the same with the retraction's penetration over every pair by autodiff (the reference the
candidate pairs replace, ``IKWeights.collision_all_pairs``), else IK + check.
Prints a table (batch, compile s, seconds per round, samples/s) and writes it to OUT_FILE after
each batch (a batch that runs out of memory is reported and ends the table). Compile time is
measured apart from execution. Run on a CPU or a GPU (device tool): the round time against the
batch says how many problems' samples one engine round can serve at about the same latency.
"""

from __future__ import annotations

import dataclasses
import sys
import time

import jax
import numpy as np

from ladderjax.ladder.spec import LadderSpec
from ladderjax.planner.holdspec import free_stance, stance_of, to_hold, touching
from ladderjax.planner.run import build_setup
from ladderjax.planner.settings import PlannerSettings, problem_rng
from ladderjax.planner.stages import perturb, request
from ladderjax.variants.hardware import HardwareVariant


def main() -> None:
    jax.config.update("jax_enable_x64", True)  # the check runs in float64
    batches = [int(b) for b in (sys.argv[2].split(",") if len(sys.argv) > 2 else ["64", "1024"])]
    mode = sys.argv[3] if len(sys.argv) > 3 else ""
    retract = mode in ("retract", "retract-all")
    settings = PlannerSettings()
    lines = [
        f"device: {jax.devices()[0].device_kind}; retraction: {mode or 'off'}",
        "batch  compile_s  round_s  samples_per_s",
    ]
    for batch in batches:
        setup = build_setup([LadderSpec()], [HardwareVariant()], settings, batch=batch)
        engine = setup.engine
        if mode == "retract-all":
            every_pair = engine.retract_weights._replace(collision_all_pairs=True)
            engine = dataclasses.replace(engine, retract_weights=every_pair)
        p = setup.problems[0]
        holds = {k: to_hold(p.model, p.ladder, k, h, 0.4) for k, h in p.holds[0].items()}
        land = {k: (touching(h) if k.endswith("hand") else h) for k, h in holds.items()}
        seed = p.seeds[0][0]
        q = perturb(p, problem_rng(p, 0), seed, batch, settings)
        req = request(p, stance_of(holds), (stance_of(land),), free_stance(), q,
                       np.repeat(seed[None], batch, 0), 40, "any", retract=retract)  # fmt: skip
        try:
            t0 = time.perf_counter()
            engine.evaluate(req)
            compile_s = time.perf_counter() - t0
            t0 = time.perf_counter()
            reps = 3
            for _ in range(reps):
                r = engine.evaluate(req)
        except Exception as exc:  # out of device memory: report it and end the table
            lines.append(f"{batch:>5}  failed: {type(exc).__name__}: {str(exc)[:200]}")
            print(lines[-1], flush=True)
            _write(lines)
            break
        round_s = (time.perf_counter() - t0) / reps
        lines.append(
            f"{batch:>5}  {compile_s:9.1f}  {round_s:7.3f}  {batch / round_s:13.0f}"
            f"  (feasible {int(r.feasible.sum())})"
        )
        print(lines[-1], flush=True)
        _write(lines)
    print("\n".join(lines))


def _write(lines: list[str]) -> None:
    if len(sys.argv) > 1:
        with open(sys.argv[1], "w") as f:
            f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
