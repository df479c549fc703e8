"""Throughput of the planner's batched evaluator: IK (40 LM iterations) + feasibility check at
two stances, per sample, for the placeHands destination of the stock robot on 75 deg / 0.25 m.

Prints a table (batch, compile s, samples/s) and writes it to the path given as argv[1]
(optional). Compile time is measured apart from execution. Run on a CPU or a GPU (device tool).
"""

from __future__ import annotations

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
    settings = PlannerSettings()
    lines = [f"device: {jax.devices()[0].device_kind}", "batch  compile_s  samples_per_s"]
    for batch in batches:
        setup = build_setup([LadderSpec()], [HardwareVariant()], settings, batch=batch)
        p = setup.problems[0]
        holds = {k: to_hold(p.model, p.ladder, k, h, 0.4) for k, h in p.holds[0].items()}
        land = {k: (touching(h) if k.endswith("hand") else h) for k, h in holds.items()}
        seed = p.seeds[0][0]
        q = perturb(p, problem_rng(p, 0), seed, batch, settings)
        req = request(p, stance_of(holds), (stance_of(land),), free_stance(), q,
                       np.repeat(seed[None], batch, 0), 40, "any", retract=False)  # fmt: skip
        t0 = time.perf_counter()
        setup.engine.evaluate(req)
        compile_s = time.perf_counter() - t0
        t0 = time.perf_counter()
        reps = 3
        for _ in range(reps):
            r = setup.engine.evaluate(req)
        rate = reps * batch / (time.perf_counter() - t0)
        lines.append(
            f"{batch:>5}  {compile_s:9.1f}  {rate:13.0f}  (feasible {int(r.feasible.sum())})"
        )
        print(lines[-1], flush=True)
        if len(sys.argv) > 1:
            with open(sys.argv[1], "w") as f:
                f.write("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
