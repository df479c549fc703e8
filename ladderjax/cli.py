"""Command line: ``ladderjax <command> ...`` (thin: parse, make one library call, print).

Commands:
    summary   Build every (variant, ladder) scene, stack them for MJX, print a summary.
    export    Write the generated MJCF models (``models/mjcf`` in the repository).
    plan      Plan one ladder for one hardware variant; write the plan (.npz + .json) and
              optionally a rerun recording.
    report    Heatmaps, failure attribution and summary.md of a results table.
    explain   One run's blocking constraint and its sensitivities to hardware parameters.
    sweep     Plan every (hardware variant, ladder, seed) of a grid into a results table.
    seeds     Compute a grid's seed sets into the seed cache (ahead of a sweep).
    validate  Roll a plan out in physics and say what happened.
    validate-grid  The paper's physics validation of a sweep's plans (three grip settings).

Every command checks its flags and files first: a bad one is one line naming it (status 2).
``python -m ladderjax`` runs the same command line.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ladderjax.arguments import (
    DEFAULT_VARIANTS,
    GRIP_FLAGS,
    PLAN_BATCH,
    SWEEP_BATCH,
    SWEEP_CHUNK,
    build_parser,
)
from ladderjax.errors import ConfigError, LadderjaxError, SpecError, field_error

if TYPE_CHECKING:
    from ladderjax.physics import PhysicsSettings
    from ladderjax.planner.settings import PlannerSettings
    from ladderjax.sweep import SweepResult, SweepStart


# The table ``report`` writes from an unfinished sweep's committed chunks.
PARTIAL_TABLE = "results_partial.csv"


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
    "waypoint_clearance": "--waypoint-clearance",
    "repair_clearance": "--repair-clearance",
}


def planner_settings(args: argparse.Namespace) -> PlannerSettings:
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
    settings = planner_settings(args)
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
    from ladderjax.planner.plan_file import save_plan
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


def _physics_settings(flags: dict[str, str], **fields: object) -> PhysicsSettings:
    """The rollout settings of some flags (a ``None`` keeps the field's default); a value
    out of range is a one-line error naming its flag (``flags``: field -> flag)."""
    from ladderjax.physics import PhysicsSettings

    try:
        return PhysicsSettings(**{k: v for k, v in fields.items() if v is not None})  # type: ignore[arg-type]
    except LadderjaxError as e:
        raise _flag_error(e, flags) from None


def _flag_error(e: LadderjaxError, flags: dict[str, str]) -> LadderjaxError:
    """A settings error as one line naming the command-line flag of its field (``flags``:
    field -> flag; a field not in it keeps its name)."""
    name = getattr(e, "field", "")
    value, allowed = getattr(e, "value", None), getattr(e, "allowed", str(e))
    return field_error(ConfigError, flags.get(name, name), value, allowed)


def _cmd_validate(args: argparse.Namespace) -> int:
    from ladderjax.physics import rollout_plans
    from ladderjax.planner.plan_file import load_plan

    _check_at_least((("--threads", args.threads, 1), ("--rrd-stride", args.rrd_stride, 1)))
    settings = _physics_settings(
        {"friction": "--friction", "servo_saturation_rad": "--servo-saturation"},
        friction=args.friction,
        torque_feedforward=args.feedforward,
        servo_saturation_rad=args.servo_saturation,
    )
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


def _cmd_validate_grid(args: argparse.Namespace) -> int:
    from ladderjax.sweep.grip_protocol import GripProtocol, run_grip_protocol

    _check_at_least((("--threads", args.threads, 1),))
    fields = {name: getattr(args, flag[2:].replace("-", "_")) for flag, name, _, _ in GRIP_FLAGS}
    flags = {name: flag for flag, name, _, _ in GRIP_FLAGS} | {
        "per_round": "--per-round",
        "friction": "--friction",
        "servo_saturation_rad": "--servo-saturation",
    }
    physics = _physics_settings(
        flags, friction=args.friction, servo_saturation_rad=args.servo_saturation
    )
    try:
        protocol = GripProtocol(
            physics, **fields, per_round=args.per_round, search=args.search, backend=args.backend
        )
    except LadderjaxError as e:  # name the flag, not the setting
        raise _flag_error(e, flags) from None

    def progress(done: int, total: int) -> None:
        if sys.stderr.isatty():
            print(f"\r  rows {done}/{total}", end="" if done < total else "\n", file=sys.stderr)

    result = run_grip_protocol(args.results, protocol, threads=args.threads, progress=progress)
    from ladderjax.report.grip import grip_summary, needed_summary

    print(
        f"{result.n_rows} rows ({result.n_run} rolled out now in {result.n_rollouts} rollouts, "
        f"{result.n_resumed} resumed)"
    )
    for r in grip_summary(result.table).itertuples(index=False):
        print(
            f"  {r.variant} {r.grip} ({r.finger_nm} / {r.thumb_nm} N m): mounted "
            f"{r.n_grip_mounted}/{r.n_mounted} planned, fully solved "
            f"{r.n_grip_fully_solved}/{r.n_fully_solved}, completed in full {r.n_grip_success}"
        )
    for r in needed_summary(result.table).itertuples(index=False):
        print(
            f"  {r.variant} torque needed: {r.n_found}/{r.n_searched} searched found "
            f"(median {r.median_needed_nm:.3g} N m), {r.n_above_hi} fail at --hi-nm"
        )
    print(f"wrote {result.results_parquet}, {result.results_csv}, {result.resolved}")
    return 0


def _results_file(results: Path) -> Path:
    """A report's RESULTS_DIR argument as a file: the file itself, or the folder's table (the one
    with validate-grid's columns, unless the sweep's table changed since)."""
    if not results.is_dir():
        return results
    names = ("results_grip.parquet", "results.parquet", "results.csv")
    found = [results / name for name in names if (results / name).is_file()]
    stale = len(found) > 1 and found[0].name == names[0]
    if stale and found[0].stat().st_mtime < found[1].stat().st_mtime:
        print(f"{found[0]} is older than {found[1]}: not used", file=sys.stderr)
        found = found[1:]
    if not found:
        partial = _partial_table(results)
        if partial is None:
            raise field_error(
                ConfigError,
                "RESULTS_DIR",
                str(results),
                "a folder with results.parquet or .csv, or a sweep's committed chunks",
            )
        return partial
    return found[0]


def _partial_table(folder: Path) -> Path | None:
    """The committed rows of an unfinished sweep in ``folder`` (its chunks: a sweep writes its
    table only at the end), written as ``results_partial.csv`` there (anew each time: more
    chunks may have come); ``None`` where it has none."""
    from ladderjax.report import write_results
    from ladderjax.sweep.store import committed_rows

    rows = committed_rows(folder)
    if rows is None:
        return None
    path = write_results(rows.reset_index(drop=True), folder / PARTIAL_TABLE)
    print(
        f"{folder} holds no table yet (an unfinished sweep): its {len(rows)} committed rows "
        f"written to {path}",
        file=sys.stderr,
    )
    return path


def _cmd_report(args: argparse.Namespace) -> int:
    from ladderjax.report import merge_results, write_report
    from ladderjax.report.table import variant_order

    files = [_results_file(Path(r)) for r in args.results]
    results = files[0] if len(files) == 1 else files
    out = args.out if args.out is not None else files[0].parent / "report"
    if out.exists() and not out.is_dir():
        raise field_error(ConfigError, "--out", str(out), "a folder (this is a file)")
    # The table is checked (schema, ranges, one row per problem) before anything is written.
    variants = variant_order(merge_results(files))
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
    _check_at_least((("--seeds", args.seeds, 1), ("--first-seed", args.first_seed, 0)))
    for flag, value in (
        ("--physics-backend", args.physics_backend),
        ("--physics-threads", args.physics_threads),
        ("--physics-feedforward", args.physics_feedforward or None),
        ("--physics-servo-saturation", args.physics_servo_saturation),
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
    from ladderjax.report.results_file import read_results
    from ladderjax.report.table import N_MOUNT, column, has_physics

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
    timing = Path(result.out) / "timing.json"
    # A continuous sweep's, rewritten at each commit: this run's if written since it started.
    if timing.is_file() and timing.stat().st_mtime >= time.time() - result.wall_s - 1.0:
        from ladderjax.sweep.continuous import timing_line

        print(timing_line(json.loads(timing.read_text())))
    print(f"done in {result.wall_s:.1f} s")


def _cmd_sweep(args: argparse.Namespace) -> int:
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
        overlap=args.overlap,
        batch=_batch(args, SWEEP_BATCH),
        platform=args.device,
        devices=parse_devices(args.devices),
        physics_threads=args.physics_threads,
        address=args.address,
        task_cpus=args.task_cpus,
        task_gpus=args.task_gpus,
    )
    settings = planner_settings(args)
    physics = None
    if args.validate:
        rollout = _physics_settings(
            {"servo_saturation_rad": "--physics-servo-saturation"},
            torque_feedforward=args.physics_feedforward,
            servo_saturation_rad=args.physics_servo_saturation,
        )
        physics = SweepPhysics(rollout, args.physics_backend or "mujoco")
    variants_file = DEFAULT_VARIANTS if args.variants is None else args.variants
    names = args.variant
    if names is None and args.variants is None:
        names = list(DEFAULT_SWEEP_VARIANTS)
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    spec = load_sweep(variants_file, args.ladders, names, seeds, settings, args.mode, physics)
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


def _cmd_explain(args: argparse.Namespace) -> int:
    from ladderjax.sweep.launch import configure_jax

    # float64 for the check's LP and the persistent compilation cache (a second explain of the
    # same scene loads the check and its derivative instead of compiling them for minutes).
    configure_jax(None)
    from ladderjax.report.results_file import find_row, read_results, results_table_path
    from ladderjax.sensitivity.explain import explain, format_explanation, load_case, row_text

    folder = Path(args.results)
    table = read_results(results_table_path(folder))  # one-line errors for a bad folder
    row = find_row(table, args.variant, args.incline, args.spacing, args.seed)
    print(format_explanation(explain(load_case(folder, row)), row_text(row)))
    return 0


COMMANDS = {
    "summary": _cmd_summary,
    "export": _cmd_export,
    "plan": _cmd_plan,
    "validate": _cmd_validate,
    "validate-grid": _cmd_validate_grid,
    "report": _cmd_report,
    "explain": _cmd_explain,
    "sweep": _cmd_sweep,
    "seeds": _cmd_seeds,
}


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status (errors print one line, status 2)."""
    args = build_parser().parse_args(argv)
    try:
        return int(COMMANDS[args.command](args))
    except LadderjaxError as e:
        print(f"ladderjax: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
