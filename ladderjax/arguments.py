"""The ``ladderjax`` command line's arguments: the parser, its subcommands, flags and defaults.

:mod:`ladderjax.cli` runs the commands; this module only declares them (``args.command`` names
the subcommand).
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import NoReturn

from ladderjax.planner.budget import DEFAULT_ATTEMPTS
from ladderjax.planner.settings import PlannerSettings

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
WAYPOINT_CLEARANCE = PlannerSettings.waypoint_clearance
REPAIR_CLEARANCE = PlannerSettings.repair_clearance


class _Parser(argparse.ArgumentParser):
    """argparse with its errors on one line (its own print the usage first), status 2."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {' '.join(message.split())} (see {self.prog} -h)\n")


def _add_variants_flag(p: argparse.ArgumentParser) -> None:
    """``--variants`` (sweep and seeds)."""
    p.add_argument(
        "--variants",
        type=Path,
        default=None,
        help=f"hardware variants YAML (default {DEFAULT_VARIANTS}: its stock and "
        "legpitch+10_knees-1.5cm variants)",
    )


# validate-grid's flags: (flag, GripProtocol field, default, help). The defaults are the paper's
# (method.md, "Experiments to reproduce"); GripProtocol checks the values.
GRIP_FLAGS: tuple[tuple[str, str, float, str], ...] = (
    ("--strong-finger-nm", "strong_finger_nm", 10.0, "fingers of the strong hand, N m"),
    ("--strong-thumb-nm", "strong_thumb_nm", 20.0, "thumbs of the strong hand, N m"),
    ("--real-finger-nm", "real_finger_nm", 0.8, "fingers of the real hand, N m"),
    ("--real-thumb-nm", "real_thumb_nm", 1.6, "thumbs of the real hand, N m"),
    ("--lo-nm", "lo_nm", 0.0, "lower end of the torque search (assumed to fail), N m"),
    ("--hi-nm", "hi_nm", 10.0, "upper end of the torque search, N m"),
    ("--tol-nm", "tol_nm", 0.05, "search until the bracket is narrower than this, N m"),
    ("--thumb-ratio", "thumb_ratio", 2.0, "thumb / finger limit in the search (real hand: 2)"),
)


# The validation model's servo stiffness (PhysicsSettings.servo_saturation_rad; its default,
# 0.01 rad, is measured: benchmarks/RESULTS.md, "Servo stiffness").
SERVO_HELP = (
    "position error, rad, at which a body joint's servo reaches its torque limit in the "
    "validation model (default 0.01; the robot build's is 0.05)"
)


def _add_servo_saturation(p: argparse.ArgumentParser, flag: str = "--servo-saturation") -> None:
    p.add_argument(flag, type=float, default=None, metavar="RAD", help=SERVO_HELP)


def _add_validate_grid(sub: argparse._SubParsersAction) -> None:
    """``validate-grid RESULTS_DIR``: the paper's physics validation of a sweep's plans."""
    p = sub.add_parser(
        "validate-grid",
        help="the paper's physics validation of a sweep's plans (three grip settings)",
        description=(
            "Roll every planned row of a sweep out in physics at friction 2.0 with a strong "
            "hand (10 N m fingers) and the real hand (0.8 N m fingers, 1.6 N m thumbs), and "
            "find by bisection the finger torque each fully planned climb needs. Writes "
            "RESULTS_DIR/results_grip.parquet and .csv (the table with the grip_* columns) and "
            "RESULTS_DIR/grip_protocol/ (settings, one file per finished row: a rerun resumes)."
        ),
    )
    p.add_argument("results", type=Path, metavar="RESULTS_DIR", help="a sweep's results folder")
    p.add_argument("--friction", type=float, default=2.0, help="friction of every contact")
    for flag, _, default, text in GRIP_FLAGS:
        p.add_argument(flag, type=float, default=default, help=f"{text} (default %(default)s)")
    p.add_argument(
        "--per-round",
        type=int,
        default=1,
        help="torques simulated per search round, as one batch (default 1: bisection)",
    )
    p.add_argument(
        "--search",
        choices=["fully_solved", "planned"],
        default="fully_solved",
        help="rows the torque search runs on: fully planned climbs (default) or every planned "
        "row (the torque its planned prefix needs)",
    )
    p.add_argument("--backend", choices=["mujoco", "mjx"], default="mujoco")
    p.add_argument("--threads", type=int, default=1, help="MuJoCo C rollout threads")
    _add_servo_saturation(p)


def _add_clearance_flags(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--waypoint-clearance",
        action=argparse.BooleanOptionalAction,
        default=WAYPOINT_CLEARANCE,
        help="the waypoints' IK keeps the robot clear of the ladder and itself, as the "
        "destinations' does (default %(default)s)",
    )
    p.add_argument(
        "--repair-clearance",
        action=argparse.BooleanOptionalAction,
        default=REPAIR_CLEARANCE,
        help="the IK that repairs an infeasible path midpoint keeps the robot clear of the "
        "ladder and itself (default %(default)s)",
    )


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
    p = sub.add_parser("export", help="write the generated MJCF models")
    p.add_argument("--out", type=Path, default=Path("models/mjcf"), help="target folder")
    p.add_argument("--meshes", action="store_true", help="also write STL meshes of the ladders")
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
    _add_clearance_flags(p)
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
    _add_servo_saturation(p)
    p.add_argument("--rrd", type=Path, default=None, help="also write a rerun recording here")
    p.add_argument("--rrd-stride", type=int, default=1, help="record every n-th rollout state")
    _add_validate_grid(sub)
    p = sub.add_parser("report", help="heatmaps, failure attribution and summary.md of a sweep")
    p.add_argument(
        "results",
        type=Path,
        nargs="+",
        metavar="RESULTS_DIR",
        help="sweep folder holding results.parquet (or results.csv), or the file itself; "
        "several are reported as one table (e.g. more seeds of the same sweep: --first-seed), "
        "the plans found from the first",
    )
    p.add_argument("--out", type=Path, default=None, help="report folder (default: beside it)")
    p.add_argument(
        "--baseline",
        default=None,
        help="variant the difference heatmaps subtract (default: stock, when in the table)",
    )
    p.add_argument("--no-difference", action="store_true", help="omit the difference heatmaps")
    p.add_argument("--annotate", action="store_true", help="write each heatmap cell's value")
    p = sub.add_parser(
        "explain",
        help="which constraint blocks one run, and which hardware change relaxes it",
        description=(
            "For one (variant, ladder, seed) row of a results table: the blocking constraint's "
            "margin (or the tightest margins of a planned configuration) at the plan's last "
            "planned configuration and its derivative per hardware parameter by autodiff "
            "through the JAX check, next to a central finite difference of the same margin."
        ),
    )
    p.add_argument(
        "results", type=Path, metavar="RESULTS_DIR", help="sweep folder holding results.parquet"
    )
    p.add_argument("--variant", required=True, help="hardware variant name of the row")
    p.add_argument("--incline", type=float, required=True, help="ladder incline, deg")
    p.add_argument("--spacing", type=float, required=True, help="rung spacing, m")
    p.add_argument("--seed", type=int, default=None, help="planner seed (default: the lowest)")
    p = sub.add_parser(
        "sweep",
        help="plan every (variant, ladder, seed) of a grid into a results table",
        description=(
            "Plan every (hardware variant, ladder, seed) and write OUT/results.parquet and "
            ".csv (one row per problem), the plans and OUT/resolved_config.json. With no "
            "arguments: the embedded default, sweeps/default.yaml (2 ladders) x 2 variants of "
            "configs/hardware.yaml (stock and legpitch+10_knees-1.5cm, the paper's modified "
            "robot), 1 seed, sequential mode, 50 samples, 6 attempts, no wall-clock cutoff, "
            "one worker process per core up to 4 (its seed sets ship with the package). Rows "
            "are committed chunk by chunk; "
            "--resume continues a killed sweep. --validate also rolls every plan out in "
            "physics and adds the physics_* columns (primitives completed in physics ...)."
        ),
    )
    _add_variants_flag(p)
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
        "--seeds", type=int, default=1, help="planner seeds F..F+K-1 (default %(default)s)"
    )
    p.add_argument(
        "--first-seed",
        type=int,
        default=0,
        help="F, the first planner seed (default %(default)s): more seeds of an earlier sweep in "
        "a new folder; `ladderjax report` merges the folders",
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
        "--overlap",
        action="store_true",
        help="batched: the planners in two groups whose engine rounds alternate, the host "
        "advancing one group while the device evaluates the other (the host's Python beside "
        "the device's work; rows do not depend on it)",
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
    _add_clearance_flags(p)
    p.add_argument(
        "--batch",
        type=int,
        default=None,
        help=f"samples per compiled call and device (default {SWEEP_BATCH}; 1 with --mode "
        "sequential)",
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
    _add_servo_saturation(p, "--physics-servo-saturation")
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
    _add_variants_flag(p)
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
    return parser
