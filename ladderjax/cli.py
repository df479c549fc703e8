"""Command line: ``ladderjax <command> ...`` (thin: parse, make one library call, print).

Commands:
    summary   Build every (variant, ladder) scene, stack them for MJX, print a summary.
    export    Write the generated MJCF models (``models/mjcf`` in the repository).
    plan      Plan one ladder for one hardware variant; write the plan (.npz + .json) and
              optionally a rerun recording.
    report    Heatmaps, failure attribution and summary.md of a results table.
    sweep     Plan every (hardware variant, ladder, seed) of a grid into a results table.
    seeds     Compute a grid's seed sets into the seed cache (ahead of a sweep).
    validate  Roll a plan out in physics and say what happened.

Every command checks its flags and files first: a bad one is one line naming it (status 2).
``python -m ladderjax`` runs the same command line.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, NoReturn

from ladderjax.errors import ConfigError, LadderjaxError, SpecError, field_error
from ladderjax.planner.budget import DEFAULT_ATTEMPTS

if TYPE_CHECKING:
    from ladderjax.planner.settings import PlannerSettings
    from ladderjax.sweep import SweepResult, SweepStart

DEFAULT_VARIANTS = Path("configs/hardware.yaml")
DEFAULT_LADDERS = Path("sweeps/default.yaml")
# The default sweep's planner settings: the paper's 50 samples, sequential mode (the paper's, and
# the fast one on a CPU), a budget of 6 restarts, so that it finishes in minutes on a 2-core CPU
# (README, "Set-up").
SWEEP_SAMPLES = 50
SWEEP_TIME_LIMIT_S = None  # no wall-clock cutoff: --max-attempts is the budget
SWEEP_MAX_ATTEMPTS = 6
SWEEP_MODE = "sequential"
SWEEP_BATCH = 32
# Chunks: in batched mode a chunk's problems share the engine's calls; in sequential mode they
# are planned one after another anyway, so one problem per chunk (work spreads over --workers).
SWEEP_CHUNK = {"batched": 4, "sequential": 1}
PLAN_BATCH = 64


def _progress(done: int, total: int) -> None:
    if sys.stderr.isatty():
        print(
            f"\r  compiling scenes {done}/{total}",
            end="" if done < total else "\n",
            file=sys.stderr,
        )


def _cmd_summary(args: argparse.Namespace) -> int:
    from ladderjax.config import load_grid, load_hardware
    from ladderjax.models.describe import format_summary, run_summary
    from ladderjax.models.export import export_models
    from ladderjax.provenance import write_resolved

    t0 = time.perf_counter()
    hardware = load_hardware(args.variants)
    grid = load_grid(args.ladders)
    summary = run_summary(grid, hardware, progress=_progress)
    text = format_summary(summary)
    print(text)
    if args.out is not None:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        (out / "summary.txt").write_text(text + "\n")
        export_models(out / "mjcf")
        write_resolved(
            out / "resolved_config.json",
            command="summary",
            variants_file=args.variants,
            ladders_file=args.ladders,
            hardware=hardware,
            grid=grid,
        )
        print(f"wrote {out}/summary.txt, {out}/mjcf/, {out}/resolved_config.json")
    print(f"done in {time.perf_counter() - t0:.1f} s")
    return 0


def _cmd_export(args: argparse.Namespace) -> int:
    from ladderjax.models.export import ExportSet, export_models

    paths = export_models(args.out, ExportSet(meshes=args.meshes))
    for p in paths:
        print(p)
    return 0


def _check_at_least(flags: Sequence[tuple[str, int | None, int]]) -> None:
    """Each ``(flag, value, lo)``: an integer flag given (not None) is at least ``lo``."""
    for flag, value, lo in flags:
        if value is not None and value < lo:
            raise field_error(ConfigError, flag, value, f"an integer >= {lo}")


# The planner settings the commands take as flags (ladderjax.planner.settings validates them).
PLANNER_FLAGS = {
    "n_samples": "--samples",
    "time_limit_s": "--time-limit",
    "rungs": "--rungs",
    "seed": "--seed",
    "max_attempts": "--max-attempts",
}


def _planner_settings(args: argparse.Namespace) -> PlannerSettings:
    """The planner settings of the flags (before any setup work); a bad one is a one-line
    error naming its flag."""
    from ladderjax.planner.settings import PlannerSettings, SettingError

    # argparse's attribute of each flag (``--max-attempts`` -> ``max_attempts``); a command
    # without the flag (sweep has no --seed) leaves the setting at its default.
    dests = {
        name: flag.removeprefix("--").replace("-", "_") for name, flag in PLANNER_FLAGS.items()
    }
    given: dict[str, Any] = {
        name: getattr(args, dest) for name, dest in dests.items() if hasattr(args, dest)
    }
    try:
        return PlannerSettings(**given)
    except SettingError as e:
        flag = PLANNER_FLAGS.get(e.field, e.field)
        raise field_error(ConfigError, flag, e.value, e.allowed) from None


def _cmd_plan(args: argparse.Namespace) -> int:
    settings = _planner_settings(args)
    _check_at_least((("--batch", args.batch, 1), ("--rrd-stride", args.rrd_stride, 1)))
    from ladderjax.config import load_hardware
    from ladderjax.ladder.spec import LadderSpec

    try:
        ladder = LadderSpec(incline_deg=args.incline, rung_spacing_m=args.spacing)
    except LadderjaxError as e:
        raise ConfigError(f"--incline/--spacing: {e}") from None
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise field_error(ConfigError, "--out", str(out), "a folder (this is a file)")
    hardware = load_hardware(args.variants)
    variants = [v for v in hardware.variants if v.name == args.variant]
    if not variants:
        names = ", ".join(v.name for v in hardware.variants)
        raise field_error(
            ConfigError, "--variant", args.variant, f"one of {names}", str(args.variants)
        )
    from ladderjax.sweep.launch import configure_jax

    # float64 for the equilibrium LP and the persistent compilation cache, as for a sweep (set
    # here, in the command, not at import time).
    configure_jax(None)
    from ladderjax.planner.plan import save_plan
    from ladderjax.planner.run import build_setup, plan_all

    setup = build_setup([ladder], variants, settings, batch=_batch(args, PLAN_BATCH))
    (plan,) = plan_all(setup, settings, mode=args.mode)
    npz, js = save_plan(plan, out / "plan")
    print(
        f"{variants[0].name} on {ladder.label}: {plan.n_planned}/{len(plan.primitives)} "
        f"primitives planned in {plan.timings['wall_s']:.1f} s ({plan.attempts} attempts)"
    )
    for p in plan.primitives:
        stage = f"{p.stage} ({p.segment})" if p.segment else p.stage
        extra = f"  [{stage}] {p.blocking}" if p.state == "failed" else ""
        print(f"  {p.name:<11} cycle {p.cycle}  {p.state:<11} {p.n_configs:>4} configs{extra}")
    print(f"wrote {npz}, {js}")
    if args.rrd is not None:
        from ladderjax.viz import record_plan

        path = record_plan(plan, setup.problems[0].model, args.rrd, stride=args.rrd_stride)
        print(f"wrote {path}")
    return 0


def _cmd_validate(args: argparse.Namespace) -> int:
    from ladderjax.physics import PhysicsSettings, rollout_plans
    from ladderjax.planner.plan import load_plan

    _check_at_least((("--threads", args.threads, 1), ("--rrd-stride", args.rrd_stride, 1)))
    try:
        settings = PhysicsSettings(friction=args.friction, torque_feedforward=args.feedforward)
    except LadderjaxError as e:
        raise ConfigError(f"--friction: {e}") from None
    path = Path(args.plan)
    if path.is_dir():
        path = path / "plan.json"
    if not path.exists():
        raise field_error(ConfigError, "PLAN", str(args.plan), "a plan .json or its folder")
    plan = load_plan(path)
    # validate_plan's own steps, keeping the rollout for the recording.
    try:
        rows = rollout_plans([plan], None, settings, backend=args.backend, threads=args.threads)
    except SpecError as e:  # the plan does not fit the model (its width, its stance ids)
        raise ConfigError(f"{path}: {e}") from None
    rollout = rows[0][0]
    out = rollout.measure(settings)
    verdict = "completed" if out.success else f"failed: {out.reason}"
    print(
        f"{out.variant}: {out.primitives_completed}/{out.n_primitives} planned primitives "
        f"completed in physics ({out.backend}, {out.simulated_s:.1f} s simulated); {verdict}"
    )
    for p in out.primitives:
        reach = ", ".join(f"{k} {v * 100:.1f} cm" for k, v in p.reach_error_m.items())
        slip = ", ".join(f"{k} {v * 100:.1f} cm" for k, v in p.slip_m.items())
        state = "ok" if p.completed else p.reason
        print(f"  {p.name:<11} cycle {p.cycle}  {state}  reach [{reach}]  slip [{slip}]")
    print(f"  peak |torque| / limit {out.peak_torque_fraction:.2f}; fell {out.fell}")
    if args.rrd is not None:
        from ladderjax.viz import record_rollout

        print(f"wrote {record_rollout(rollout, args.rrd, stride=args.rrd_stride, outcome=out)}")
    return 0 if out.success else 1


def _cmd_report(args: argparse.Namespace) -> int:
    from ladderjax.report import read_results, write_report
    from ladderjax.report.table import variant_order

    results = Path(args.results)
    if results.is_dir():
        found = [p for p in (results / "results.parquet", results / "results.csv") if p.is_file()]
        if not found:
            raise field_error(
                ConfigError, "RESULTS_DIR", str(results), "a folder with results.parquet or .csv"
            )
        results = found[0]
    out = args.out if args.out is not None else results.parent / "report"
    if out.exists() and not out.is_dir():
        raise field_error(ConfigError, "--out", str(out), "a folder (this is a file)")
    # The table is checked (schema, ranges) before anything is written.
    variants = variant_order(read_results(results))
    if args.baseline is not None and args.baseline not in variants:
        raise field_error(
            ConfigError, "--baseline", args.baseline, f"a variant of the table: {variants}"
        )
    paths = write_report(
        results,
        out,
        difference=False if args.no_difference else None,
        baseline="stock" if args.baseline is None else args.baseline,
        annotate=args.annotate,
    )
    for path in paths:
        print(path)
    return 0


def _batch(args: argparse.Namespace, batched_default: int) -> int:
    """``--batch``, or its default: ``batched_default`` in batched mode, 1 in sequential mode
    (which evaluates one sample at a time: a larger batch would only compute padding)."""
    if args.batch is not None:
        return int(args.batch)
    return 1 if args.mode == "sequential" else batched_default


def _check_validate_flags(args: argparse.Namespace) -> None:
    """``--seeds`` >= 1, and the physics flags only with ``--validate``."""
    _check_at_least((("--seeds", args.seeds, 1),))
    for flag, value in (
        ("--physics-backend", args.physics_backend),
        ("--physics-threads", args.physics_threads),
        ("--physics-feedforward", args.physics_feedforward or None),
    ):
        if value is not None and not args.validate:
            raise field_error(ConfigError, flag, value, "it only with --validate")


def _print_start(start: SweepStart) -> None:
    spec = start.spec
    print(
        f"sweep: {len(spec.variants)} variants x {len(spec.ladders)} ladders x "
        f"{len(spec.seeds)} seeds = {spec.n_problems} problems on {start.where} -> {start.out}"
    )


def _print_sweep(result: SweepResult) -> None:
    from ladderjax.report.table import N_MOUNT, column, has_physics, read_results

    table = read_results(result.results_parquet)
    n_full = int(column(table, "fully_solved").to_numpy().sum())
    n_mounted = int(column(table, "mounted").to_numpy().sum())
    print(
        f"{result.n_rows} rows ({result.n_planned} planned now, {result.n_resumed} resumed): "
        f"{n_full} fully solved, {n_mounted} mounted"
    )
    if has_physics(table):
        completed = column(table, "physics_completed").to_numpy()
        n_success = int(column(table, "physics_success").to_numpy().sum())
        print(
            f"physics: {n_success} plans completed in full; primitives completed "
            f"{int(completed.sum())} of {int(column(table, 'n_planned').to_numpy().sum())} "
            f"planned; {int((completed >= N_MOUNT).sum())} mounted in physics"
        )
    print(f"wrote {result.results_parquet}, {result.results_csv}, plans in {result.out}/plans/")
    print(f"done in {result.wall_s:.1f} s")


def _cmd_sweep(args: argparse.Namespace) -> int:
    from ladderjax.physics import PhysicsSettings
    from ladderjax.sweep import (
        DEFAULT_SWEEP_VARIANTS,
        Execution,
        ProgressBar,
        SweepFiles,
        SweepPhysics,
        launch_sweep,
        load_sweep,
    )
    from ladderjax.sweep.devices import parse_devices
    from ladderjax.sweep.execution import parse_workers

    _check_validate_flags(args)
    execution = Execution(
        backend=args.backend,
        chunk=SWEEP_CHUNK[args.mode] if args.chunk is None else args.chunk,
        workers=parse_workers(args.workers),
        window=args.window,
        batch=_batch(args, SWEEP_BATCH),
        platform=args.device,
        devices=parse_devices(args.devices),
        physics_threads=args.physics_threads,
        address=args.address,
        task_cpus=args.task_cpus,
        task_gpus=args.task_gpus,
    )
    settings = _planner_settings(args)
    physics = None
    if args.validate:
        rollout = PhysicsSettings(torque_feedforward=args.physics_feedforward)
        physics = SweepPhysics(rollout, args.physics_backend or "mujoco")
    variants_file = DEFAULT_VARIANTS if args.variants is None else args.variants
    names = args.variant
    if names is None and args.variants is None:
        names = list(DEFAULT_SWEEP_VARIANTS)
    spec = load_sweep(
        variants_file, args.ladders, names, range(args.seeds), settings, args.mode, physics
    )
    bar = ProgressBar()
    try:
        result = launch_sweep(
            spec,
            args.out,
            execution,
            resume=args.resume,
            files=SweepFiles(variants_file, args.ladders),
            progress=bar,
            started=_print_start,
        )
    finally:
        bar.close()
    _print_sweep(result)
    return 0


def _cmd_seeds(args: argparse.Namespace) -> int:
    from ladderjax.planner import seed_cache
    from ladderjax.planner.seed_sets import seed_sets
    from ladderjax.planner.settings import PlannerSettings
    from ladderjax.sweep import DEFAULT_SWEEP_VARIANTS, load_sweep

    _check_at_least([("--rungs", args.rungs, 0), ("--workers", args.workers, 1)])
    settings = PlannerSettings(rungs=args.rungs)
    variants_file = DEFAULT_VARIANTS if args.variants is None else args.variants
    names = args.variant
    if names is None and args.variants is None:
        names = list(DEFAULT_SWEEP_VARIANTS)
    spec = load_sweep(variants_file, args.ladders, names, (0,), settings)
    folder = args.cache if args.cache is not None else seed_cache.default_dir()
    if folder is None:
        raise field_error(
            ConfigError, seed_cache.ENV_VAR, "off", "a folder (or --cache DIR) to keep them in"
        )
    sets = seed_sets(spec.ladders, spec.variants, args.rungs, args.workers, Path(folder))
    print(sets.summary())
    print(f"{len(sets.entries)} seed set(s) in {folder}")
    return 0


class _Parser(argparse.ArgumentParser):
    """argparse with its errors on one line (its own print the usage first), status 2."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {' '.join(message.split())} (see {self.prog} -h)\n")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``ladderjax`` command."""
    parser = _Parser(
        prog="ladderjax",
        description="Can this humanoid climb this ladder, and which hardware change would let it?",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("summary", help="build, stack and describe every (variant, ladder) model")
    p.add_argument("--variants", type=Path, default=DEFAULT_VARIANTS, help="hardware variants YAML")
    p.add_argument("--ladders", type=Path, default=DEFAULT_LADDERS, help="ladder grid YAML")
    p.add_argument("--out", type=Path, default=None, help="folder for the summary and models")
    p.set_defaults(func=_cmd_summary)
    p = sub.add_parser("export", help="write the generated MJCF models")
    p.add_argument("--out", type=Path, default=Path("models/mjcf"), help="target folder")
    p.add_argument("--meshes", action="store_true", help="also write STL meshes of the ladders")
    p.set_defaults(func=_cmd_export)
    p = sub.add_parser("plan", help="plan one ladder for one hardware variant")
    p.add_argument("--incline", type=float, default=75.0, help="ladder incline, deg (45..90)")
    p.add_argument(
        "--spacing", type=float, default=0.25, help="rung spacing along the stringers, m"
    )
    p.add_argument("--variant", default="stock", help="variant name in --variants")
    p.add_argument("--variants", type=Path, default=DEFAULT_VARIANTS, help="hardware variants YAML")
    p.add_argument("--rungs", type=int, default=1, help="climbing cycles after mounting (1: all 7)")
    p.add_argument("--seed", type=int, default=0, help="random seed")
    p.add_argument("--samples", type=int, default=50, help="samples per inner step (paper: 50)")
    p.add_argument(
        "--max-attempts",
        type=int,
        default=DEFAULT_ATTEMPTS,
        help="work budget: restarts from the top (default %(default)s)",
    )
    p.add_argument(
        "--time-limit",
        type=float,
        default=None,
        help="optional wall-clock cutoff, s (default: none; the work budget bounds the run)",
    )
    p.add_argument("--mode", choices=["batched", "sequential"], default="batched")
    p.add_argument(
        "--batch",
        type=int,
        default=None,
        help=f"samples per compiled call (default {PLAN_BATCH}; 1 with --mode sequential)",
    )
    p.add_argument("--out", type=Path, default=Path("runs/plan"), help="output folder")
    p.add_argument("--rrd", type=Path, default=None, help="also write a rerun recording here")
    p.add_argument("--rrd-stride", type=int, default=1, help="record every n-th configuration")
    p.set_defaults(func=_cmd_plan)
    p = sub.add_parser("validate", help="roll a plan out in physics and measure it")
    p.add_argument("plan", help="a plan's .json (or the folder holding plan.json)")
    p.add_argument("--backend", choices=["mujoco", "mjx"], default="mujoco")
    p.add_argument("--friction", type=float, default=2.0, help="friction of every contact")
    p.add_argument("--threads", type=int, default=1, help="MuJoCo C rollout threads")
    p.add_argument(
        "--feedforward",
        action="store_true",
        help="feed the plan's joint torques forward through the servo targets (no sag)",
    )
    p.add_argument("--rrd", type=Path, default=None, help="also write a rerun recording here")
    p.add_argument("--rrd-stride", type=int, default=1, help="record every n-th rollout state")
    p.set_defaults(func=_cmd_validate)
    p = sub.add_parser("report", help="heatmaps, failure attribution and summary.md of a sweep")
    p.add_argument(
        "results",
        type=Path,
        metavar="RESULTS_DIR",
        help="sweep folder holding results.parquet (or results.csv), or the file itself",
    )
    p.add_argument("--out", type=Path, default=None, help="report folder (default: beside it)")
    p.add_argument(
        "--baseline",
        default=None,
        help="variant the difference heatmaps subtract (default: stock, when in the table)",
    )
    p.add_argument("--no-difference", action="store_true", help="omit the difference heatmaps")
    p.add_argument("--annotate", action="store_true", help="write each heatmap cell's value")
    p.set_defaults(func=_cmd_report)
    p = sub.add_parser(
        "sweep",
        help="plan every (variant, ladder, seed) of a grid into a results table",
        description=(
            "Plan every (hardware variant, ladder, seed) and write OUT/results.parquet and "
            ".csv (one row per problem), the plans and OUT/resolved_config.json. With no "
            "arguments: the embedded default, sweeps/default.yaml (4 ladders) x 2 variants of "
            "configs/hardware.yaml (stock and legpitch+10_knees-1.5cm, the paper's modified "
            "robot), 1 seed, sequential mode, 50 samples, 6 attempts, no wall-clock cutoff, "
            "one worker process per core up to 4 (its seed sets ship with the package). Rows "
            "are committed chunk by chunk; "
            "--resume continues a killed sweep. --validate also rolls every plan out in "
            "physics and adds the physics_* columns (primitives completed in physics ...)."
        ),
    )
    p.add_argument(
        "--variants",
        type=Path,
        default=None,
        help=f"hardware variants YAML (default {DEFAULT_VARIANTS}: its stock and "
        "legpitch+10_knees-1.5cm variants)",
    )
    p.add_argument(
        "--variant",
        action="append",
        default=None,
        metavar="NAME",
        help="run this variant (repeatable; default: every variant of --variants, or stock and "
        "legpitch+10_knees-1.5cm when --variants is not given)",
    )
    p.add_argument("--ladders", type=Path, default=DEFAULT_LADDERS, help="ladder grid YAML")
    p.add_argument("--out", type=Path, default=Path("runs/default"), help="results folder")
    p.add_argument(
        "--seeds", type=int, default=1, help="planner seeds 0..K-1 (default %(default)s)"
    )
    p.add_argument(
        "--device", choices=["cpu", "gpu"], default=None, help="JAX device (default: JAX's)"
    )
    p.add_argument("--resume", action="store_true", help="continue the sweep in --out")
    p.add_argument(
        "--chunk",
        type=int,
        default=None,
        help="problems planned and saved together (default: 4 in batched mode, 1 in sequential)",
    )
    p.add_argument(
        "--workers",
        default="auto",
        metavar="auto|N",
        help="local worker processes planning chunks at once (default auto: in sequential mode "
        "on a CPU one per core, at most 4 and at most one per problem; else 1). Rows do not "
        "depend on it",
    )
    p.add_argument(
        "--window",
        type=int,
        default=1,
        help="batched: chunks planned at once in one stream of engine rounds, a finished "
        "problem's place going to the next chunk's (continuous batching; default %(default)s: "
        "one chunk at a time, in lockstep)",
    )
    p.add_argument(
        "--samples",
        type=int,
        default=SWEEP_SAMPLES,
        help="samples per inner step (default %(default)s)",
    )
    p.add_argument(
        "--time-limit",
        type=float,
        default=SWEEP_TIME_LIMIT_S,
        help="optional wall-clock cutoff per problem, s (default: none; --max-attempts is the "
        "budget, so results do not depend on the machine's speed or load)",
    )
    p.add_argument(
        "--rungs", type=int, default=1, help="climbing cycles after mounting (1: all 7 primitives)"
    )
    p.add_argument(
        "--max-attempts",
        type=int,
        default=SWEEP_MAX_ATTEMPTS,
        help="restarts per problem (default %(default)s)",
    )
    p.add_argument(
        "--batch",
        type=int,
        default=None,
        help=f"samples per compiled call (default {SWEEP_BATCH}; 1 with --mode sequential)",
    )
    p.add_argument(
        "--validate",
        action="store_true",
        help="also roll every plan out in physics (its own variant, friction 2.0) and add the "
        "physics_* columns (primitives completed in physics, success, first failure ...)",
    )
    p.add_argument(
        "--physics-backend",
        choices=["mujoco", "mjx"],
        default=None,
        help="physics engine of --validate: mujoco (the C engine, default) or mjx",
    )
    p.add_argument(
        "--physics-threads",
        type=int,
        default=None,
        metavar="N",
        help="MuJoCo C rollout threads of --validate (default: the CPU cores)",
    )
    p.add_argument(
        "--physics-feedforward",
        action="store_true",
        help="--validate with the plans' joint torques fed forward through the servo targets",
    )
    p.add_argument(
        "--devices",
        default="all",
        metavar="all|N",
        help="local devices each batched planning / MJX call shards over (default: all; on "
        "CPU at most the intra-op threads less one, see README)",
    )
    p.add_argument(
        "--mode",
        choices=["batched", "sequential"],
        default=SWEEP_MODE,
        help="batched: a chunk's problems in lockstep, every sample of a step in one call (for "
        "GPUs); sequential: one sample at a time, problem after problem (the paper's way; for "
        "CPUs; default %(default)s). The rows depend on it",
    )
    p.add_argument(
        "--backend",
        choices=["local", "ray"],
        default="local",
        help="local: this process (default); ray: one Ray task per chunk on a Ray cluster",
    )
    p.add_argument(
        "--address",
        default=None,
        metavar="HOST:PORT",
        help="Ray cluster to join (--backend ray; default: RAY_ADDRESS, else a local instance)",
    )
    p.add_argument(
        "--task-cpus",
        type=float,
        default=None,
        metavar="N",
        help="CPUs each Ray task reserves (--backend ray; default 1)",
    )
    p.add_argument(
        "--task-gpus",
        type=float,
        default=None,
        metavar="N",
        help="GPUs each Ray task reserves (--backend ray; default: 1 if the cluster has GPUs)",
    )
    p.set_defaults(func=_cmd_sweep)
    p = sub.add_parser(
        "seeds",
        help="compute a grid's seed sets into the seed cache ahead of a sweep",
        description=(
            "Compute the mink seed sets of every (ladder, leg geometry) of a grid that the seed "
            "cache lacks, in worker processes, and keep them there (e.g. on a many-core host "
            "before a GPU sweep: copy the folder along). Seeds that are themselves infeasible "
            "are listed in the cache's infeasible_seeds.log."
        ),
    )
    p.add_argument(
        "--variants",
        type=Path,
        default=None,
        help=f"hardware variants YAML (default {DEFAULT_VARIANTS}: its stock and "
        "legpitch+10_knees-1.5cm variants)",
    )
    p.add_argument("--variant", action="append", default=None, metavar="NAME", help="as for sweep")
    p.add_argument("--ladders", type=Path, default=DEFAULT_LADDERS, help="ladder grid YAML")
    p.add_argument("--rungs", type=int, default=1, help="climbing cycles after mounting")
    p.add_argument(
        "--workers", type=int, default=None, help="worker processes (default: one per core)"
    )
    p.add_argument(
        "--cache",
        type=Path,
        default=None,
        help="seed cache folder (default: $LADDERJAX_SEED_CACHE or ~/.cache/ladderjax/seeds)",
    )
    p.set_defaults(func=_cmd_seeds)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status (errors print one line, status 2)."""
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args))
    except LadderjaxError as e:
        print(f"ladderjax: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
