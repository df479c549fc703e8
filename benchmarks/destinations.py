"""Share of each primitive's destination samples that the planner's IK makes feasible.

For every (ladder, variant) problem and every primitive of the sequence, the destination step
is sampled as the planner samples it (``descent.destination_samples`` + ``sample_request``:
``--samples`` holds and IK starts around the mink seed, from the seed holds of the step
before), evaluated in one batch (IK, retraction of collision-only failures, the check at the
new, the landing and the next primitive's lift stance), and counted: feasible samples and the
first failing constraint of the others. Independent of earlier primitives' success, so every
primitive of every ladder is measured.

    python benchmarks/destinations.py --ladders sweeps/paper_subset9.yaml --variants stock
    python benchmarks/destinations.py --incline 80 --spacing 0.25

Prints one row per (variant, ladder, primitive) and a total per primitive; ``--json FILE``
writes the rows.
"""

from __future__ import annotations

import argparse
import json
import time
from collections import Counter
from pathlib import Path

import jax
from problem_args import add_problem_args, problems_of

from ladderjax.feasibility.check import Reason
from ladderjax.planner.holdspec import free_stance
from ladderjax.planner.run import build_setup, warm_up
from ladderjax.planner.settings import PlannerSettings, problem_rng
from ladderjax.planner.stages import destination_samples, sample_request


def main() -> None:
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    add_problem_args(ap, 80.0, 0.25)
    ap.add_argument("--samples", type=int, default=50)
    ap.add_argument("--batch", type=int, default=50)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", type=Path)
    a = ap.parse_args()
    jax.config.update("jax_enable_x64", True)
    cache = Path.home() / ".cache" / "ladderjax" / "jax"
    jax.config.update("jax_compilation_cache_dir", str(cache))
    ladders, variants = problems_of(a)
    settings = PlannerSettings(n_samples=a.samples, seed=a.seed)
    t0 = time.perf_counter()
    setup = build_setup(ladders, variants, settings, batch=a.batch)
    compile_s = warm_up(setup, settings)
    print(f"setup {time.perf_counter() - t0:.1f} s (compile {compile_s:.1f} s)")
    rows = []
    t1 = time.perf_counter()
    for p in setup.problems:
        for i, step in enumerate(p.steps):
            rng = problem_rng(p, a.seed * 1000 + i)
            cur = p.start_holds if i == 0 else p.holds[i - 1]
            dest = destination_samples(p, i, cur, rng, settings)
            req = sample_request(
                p,
                rng,
                settings,
                dest.stances,
                dest.also,
                free_stance(),
                dest.seed_q,
                1.0,
                dest.com_shift_m,
            )
            resp = setup.engine.evaluate(req)
            fails = Counter(Reason(int(r)).name.lower() for r in resp.reason[~resp.feasible])
            rows.append(
                {
                    "variant": p.variant.name,
                    "incline_deg": p.ladder.incline_deg,
                    "spacing_m": p.ladder.rung_spacing_m,
                    "primitive": step.primitive.name,
                    "cycle": step.cycle,
                    "feasible": int(resp.feasible.sum()),
                    "samples": int(resp.feasible.size),
                    "failures": dict(fails),
                    # Balanced at the new and landing stances, only the next lift not yet: the
                    # planner takes these with a weight shift where no sample is feasible.
                    "lift_only": int((resp.failed_stance == 2).sum()),
                    # Feasible samples per seed alternative (sample j uses j % n_alt).
                    "by_seed": [
                        int(resp.feasible[a :: len(p.seeds[i])].sum())
                        for a in range(len(p.seeds[i]))
                    ],
                }
            )
            r = rows[-1]
            print(
                f"{r['variant']:>10} {r['incline_deg']:5.1f} {r['spacing_m']:.3f} "
                f"{r['primitive']:>10} {r['feasible']:3d}/{r['samples']} "
                f"(by seed {r['by_seed']}, +{r['lift_only']} lift-only)  {r['failures']}",
                flush=True,
            )
    eval_s = time.perf_counter() - t1
    print(f"\nevaluated in {eval_s:.1f} s ({setup.engine.samples} samples)")
    print("\nper primitive (all ladders and variants): feasible / samples, ladders with any")
    names = list(dict.fromkeys(r["primitive"] for r in rows))
    for name in names:
        sel = [r for r in rows if r["primitive"] == name]
        ok = sum(r["feasible"] for r in sel)
        n = sum(r["samples"] for r in sel)
        some = sum(r["feasible"] > 0 for r in sel)
        print(f"{name:>10}: {ok:5d}/{n:<5d} ({100 * ok / n:5.1f} %)  {some}/{len(sel)} ladders")
    if a.json is not None:
        a.json.write_text(json.dumps({"rows": rows, "eval_s": eval_s}, indent=1))


if __name__ == "__main__":
    main()
