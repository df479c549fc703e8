"""Where the planner's host time goes: the planners' Python and the engine's assembly of
requests, apart from the compiled programs.

On one H100 the design map's seeds 1-2 spent 825 s of 1371 s of planning on the host (~6 ms a
request, benchmarks/RESULTS.md, session 27): the engine waited for the planners. This script
plans ``--problems`` problems of one ladder and variant (planner seeds 0.., each its own
problem) in one stream of rounds (:class:`~ladderjax.planner.drivers.Lockstep`, as the sweep's
continuous executor drives them) under ``cProfile``, after a warm-up compile, and prints:

- the wall time split into the engine's program calls (:attr:`Engine.programs_used`: the host
  to numpy results, the device's work included) and the rest (host), per round and per
  request (with ``--overlap``, :class:`~ladderjax.planner.drivers.Overlapped`, the two
  overlap: the "host" is then what the overlap did not hide);
- the host functions that cost the most (own time, the compiled calls excluded), and the
  planner's functions by cumulative time.

    python benchmarks/host_profile.py --problems 6 --batch 16
"""

from __future__ import annotations

import argparse
import cProfile
import dataclasses
import hashlib
import io
import pstats
import time

import jax
import numpy as np

from ladderjax.ladder.spec import LadderSpec
from ladderjax.planner.descent import plan_problem
from ladderjax.planner.drivers import Lockstep, Overlapped
from ladderjax.planner.plan import Plan
from ladderjax.planner.run import build_setup, warm_up
from ladderjax.planner.settings import PlannerSettings
from ladderjax.sweep.launch import configure_jax
from ladderjax.variants.hardware import HardwareVariant


def main() -> None:
    ap = argparse.ArgumentParser(description="The planner's host time, profiled.")
    ap.add_argument("--incline", type=float, default=71.0)
    ap.add_argument("--spacing", type=float, default=0.22)
    ap.add_argument("--problems", type=int, default=6, help="planner seeds 0..N-1")
    ap.add_argument("--samples", type=int, default=50)
    ap.add_argument("--max-attempts", type=int, default=2)
    ap.add_argument("--rungs", type=int, default=1)
    ap.add_argument("--batch", type=int, default=16, help="the tests' batch: their cache")
    ap.add_argument("--overlap", action="store_true", help="drive them on drivers.Overlapped")
    ap.add_argument("--no-profile", action="store_true", help="time without cProfile")
    ap.add_argument("--top", type=int, default=25)
    ap.add_argument("--out", default=None, help="also write the printout here")
    ap.add_argument("--pstats", default=None, help="write the profile here (pstats format)")
    args = ap.parse_args()
    configure_jax(None)  # float64, the persistent compile cache (the tests' programs at 16)

    settings = PlannerSettings(
        n_samples=args.samples, max_attempts=args.max_attempts, rungs=args.rungs, time_limit_s=None
    )
    ladder = LadderSpec(args.incline, args.spacing)
    setup = build_setup([ladder], [HardwareVariant()], settings, batch=args.batch)
    compile_s = warm_up(setup, settings)
    engine = setup.engine
    engine.programs_used.clear()
    (problem,) = setup.problems
    driver = Overlapped(engine) if args.overlap else Lockstep(engine)
    for seed in range(args.problems):
        s = dataclasses.replace(settings, seed=seed)
        driver.add(seed, plan_problem(problem, engine.ctx, s, "batched"))

    profile = cProfile.Profile()
    t0 = time.perf_counter()
    if not args.no_profile:
        profile.enable()
    done: dict[object, object] = {}
    while driver.live:
        done.update(driver.step())
    profile.disable()
    wall = time.perf_counter() - t0
    if isinstance(driver, Overlapped):
        driver.close()

    plans = [done[k] for k in range(args.problems)]
    assert all(isinstance(p, Plan) for p in plans)
    plans = [p for p in plans if isinstance(p, Plan)]
    digest = hashlib.sha256(b"".join(np.asarray(p.qpos).tobytes() for p in plans)).hexdigest()
    program_s = sum(u.seconds for u in engine.programs_used.values())
    host_s = wall - program_s
    lines = [
        f"device {jax.devices()[0].device_kind}; {ladder.label}, {args.problems} problems, "
        f"{args.samples} samples, {args.max_attempts} attempts, batch {args.batch}, "
        f"{'overlapped' if args.overlap else 'lockstep'}"
        f"{'' if args.no_profile else ', under cProfile'}; warm-up {compile_s:.1f} s",
        f"wall {wall:.1f} s: programs {program_s:.1f} s, host {host_s:.1f} s "
        f"({100 * host_s / wall:.0f} %); {driver.rounds} rounds, {driver.requests} requests: "
        f"host {1e3 * host_s / driver.rounds:.1f} ms a round, "
        f"{1e3 * host_s / driver.requests:.2f} ms a request",
        f"plans: primitives {[p.n_planned for p in plans]}, qpos sha256 {digest[:16]} (equal "
        "digests: the same plans)",
        "program   calls   rows  fill     s",
    ]
    for name, u in sorted(engine.programs_used.items()):
        fill = u.rows / max(u.padded_rows, 1)
        lines.append(f"{name:<9} {u.calls:5d} {u.rows:6d}  {fill:4.2f} {u.seconds:6.1f}")
    for sort, title in () if args.no_profile else (("tottime", "own"), ("cumulative", "cum")):
        buf = io.StringIO()
        stats = pstats.Stats(profile, stream=buf).strip_dirs().sort_stats(sort)
        stats.print_stats(args.top)
        lines.append(f"--- by {title} ---")
        lines += [ln for ln in buf.getvalue().splitlines() if ln.strip()][-(args.top + 1) :]
    if args.pstats:
        profile.dump_stats(args.pstats)
    text = "\n".join(lines)
    print(text)
    if args.out:
        with open(args.out, "w") as f:
            f.write(text + "\n")


if __name__ == "__main__":
    main()
