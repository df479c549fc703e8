"""Command line: ``ladderjax <command> ...`` (thin: parse, make one library call, print).

Commands:
    summary   Build every (variant, ladder) scene, stack them for MJX, print a summary (the
              embedded default job until the sweep exists).
    export    Write the generated MJCF models (``models/mjcf`` in the repository).
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence
from pathlib import Path

from ladderjax.errors import LadderjaxError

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
