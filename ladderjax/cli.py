"""Command line: ``ladderjax <command> ...`` (thin: parse, make one library call, print).

Commands:
    summary   Build every (variant, ladder) scene, stack them for MJX, print a summary (the
              embedded default job until the sweep exists).
    export    Write the generated MJCF models (``models/mjcf`` in the repository).
    plan      Plan one ladder for one hardware variant; write the plan (.npz + .json) and
              optionally a rerun recording.
    report    Heatmaps, failure attribution and summary.md of a results table.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence
from pathlib import Path

from ladderjax.errors import ConfigError, LadderjaxError, field_error

DEFAULT_VARIANTS = Path("configs/hardware.yaml")
DEFAULT_LADDERS = Path("sweeps/default.yaml")


def _progress(done: int, total: int) -> None:
    if sys.stderr.isatty():
        print(
            f"\r  compiling scenes {done}/{total}",
            end="" if done < total else "\n",
            file=sys.stderr,
        )


def _cmd_summary(args: argparse.Namespace) -> int:
    from ladderjax.config import load_grid, load_hardware
    from ladderjax.export import export_models
    from ladderjax.provenance import write_resolved
    from ladderjax.summary import format_summary, run_summary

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
    from ladderjax.export import ExportSet, export_models

    paths = export_models(args.out, ExportSet(meshes=args.meshes))
    for p in paths:
        print(p)
    return 0


def _cmd_plan(args: argparse.Namespace) -> int:
    import jax

    # The equilibrium LP runs in float64 (set here, in the command, not at import time).
    jax.config.update("jax_enable_x64", True)
    from ladderjax.config import load_hardware
    from ladderjax.ladder.spec import LadderSpec
    from ladderjax.planner.descent import PlannerSettings
    from ladderjax.planner.plan import save_plan
    from ladderjax.planner.run import build_setup, plan_all

    hardware = load_hardware(args.variants)
    variants = [v for v in hardware.variants if v.name == args.variant]
    if not variants:
        names = ", ".join(v.name for v in hardware.variants)
        raise field_error(
            ConfigError, "--variant", args.variant, f"one of {names}", str(args.variants)
        )
    ladder = LadderSpec(incline_deg=args.incline, rung_spacing_m=args.spacing)
    settings = PlannerSettings(
        n_samples=args.samples, time_limit_s=args.time_limit, rungs=args.rungs, seed=args.seed
    )
    try:
        setup = build_setup([ladder], variants, settings, batch=args.batch)
    except ValueError as e:
        raise ConfigError(str(e)) from e
    (plan,) = plan_all(setup, settings, mode=args.mode)
    out = Path(args.out)
    npz, js = save_plan(plan, out / "plan")
    print(
        f"{variants[0].name} on {ladder.label}: {plan.n_planned}/{len(plan.primitives)} "
        f"primitives planned in {plan.timings['wall_s']:.1f} s ({plan.attempts} attempts)"
    )
    for p in plan.primitives:
        extra = f"  [{p.stage}] {p.blocking}" if p.state == "failed" else ""
        print(f"  {p.name:<11} cycle {p.cycle}  {p.state:<11} {p.n_configs:>4} configs{extra}")
    print(f"wrote {npz}, {js}")
    if args.rrd is not None:
        from ladderjax.viz import record_plan

        path = record_plan(plan, setup.problems[0].model, args.rrd, stride=args.rrd_stride)
        print(f"wrote {path}")
    return 0


def _cmd_report(args: argparse.Namespace) -> int:
    from ladderjax.report import write_report

    results = Path(args.results)
    if results.is_dir():
        found = [p for p in (results / "results.parquet", results / "results.csv") if p.is_file()]
        if not found:
            raise field_error(
                ConfigError, "RESULTS_DIR", str(results), "a folder with results.parquet or .csv"
            )
        results = found[0]
    out = args.out if args.out is not None else results.parent / "report"
    paths = write_report(
        results,
        out,
        difference=False if args.no_difference else None,
        baseline=args.baseline,
        annotate=args.annotate,
    )
    for path in paths:
        print(path)
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``ladderjax`` command."""
    parser = argparse.ArgumentParser(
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
    p.add_argument("--time-limit", type=float, default=60.0, help="wall-clock cutoff, s")
    p.add_argument("--mode", choices=["batched", "sequential"], default="batched")
    p.add_argument("--batch", type=int, default=64, help="samples per compiled call")
    p.add_argument("--out", type=Path, default=Path("runs/plan"), help="output folder")
    p.add_argument("--rrd", type=Path, default=None, help="also write a rerun recording here")
    p.add_argument("--rrd-stride", type=int, default=1, help="record every n-th configuration")
    p.set_defaults(func=_cmd_plan)
    p = sub.add_parser("report", help="heatmaps, failure attribution and summary.md of a sweep")
    p.add_argument(
        "results",
        type=Path,
        metavar="RESULTS_DIR",
        help="sweep folder holding results.parquet (or results.csv), or the file itself",
    )
    p.add_argument("--out", type=Path, default=None, help="report folder (default: beside it)")
    p.add_argument("--baseline", default="stock", help="variant the difference heatmaps subtract")
    p.add_argument("--no-difference", action="store_true", help="omit the difference heatmaps")
    p.add_argument("--annotate", action="store_true", help="write each heatmap cell's value")
    p.set_defaults(func=_cmd_report)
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
