"""Sweeps: plan every (hardware variant, ladder, seed) of a grid into a results table.

``ladderjax sweep`` loads a :class:`SweepSpec` (:func:`load_sweep`; with ``--validate``, a
:class:`SweepPhysics` in it rolls every plan out in physics) and an :class:`Execution`, and
makes one call, :func:`launch_sweep`: it configures JAX, chooses the devices
(:func:`select_devices`, ``--devices``) and the executor, records them beside the results and
runs the one driver (:func:`drive`: todo list, chunks, out of memory, progress, table) on the
local executor (:func:`run_sweep`) or the Ray one (:func:`run_sweep_ray`, ``--backend ray``).
``ladderjax report`` reads the table it writes. ``ladderjax validate-grid`` runs the paper's
physics validation (three grip settings) over a finished sweep's folder
(:func:`run_grip_protocol`).
"""

from .chunk import ChunkDone as ChunkDone
from .chunk import OutOfMemory as OutOfMemory
from .devices import select_devices as select_devices
from .driver import Executor as Executor
from .driver import OutOfMemoryError as OutOfMemoryError
from .driver import SweepResult as SweepResult
from .driver import drive as drive
from .execution import Execution as Execution
from .grid_planner import GridPlanner as GridPlanner
from .grip_protocol import GripProtocol as GripProtocol
from .grip_protocol import GripProtocolResult as GripProtocolResult
from .grip_protocol import run_grip_protocol as run_grip_protocol
from .launch import SweepFiles as SweepFiles
from .launch import SweepStart as SweepStart
from .launch import launch_sweep as launch_sweep
from .local import LocalExecutor as LocalExecutor
from .local import run_sweep as run_sweep
from .physics import SweepPhysics as SweepPhysics
from .physics import validate_chunk as validate_chunk
from .processes import ProcessExecutor as ProcessExecutor
from .progress import ProgressBar as ProgressBar
from .progress import SweepProgress as SweepProgress
from .ray_backend import RayExecutor as RayExecutor
from .ray_backend import run_sweep_ray as run_sweep_ray
from .rows import result_row as result_row
from .spec import DEFAULT_SWEEP_VARIANTS as DEFAULT_SWEEP_VARIANTS
from .spec import PAPER_VARIANTS as PAPER_VARIANTS
from .spec import SweepProblem as SweepProblem
from .spec import SweepSpec as SweepSpec
from .spec import load_sweep as load_sweep
from .spec import split_chunks as split_chunks
from .spec import sweep_inputs as sweep_inputs
from .spec import sweep_problems as sweep_problems
from .store import RESOLVED_JSON as RESOLVED_JSON
from .store import RESULTS_CSV as RESULTS_CSV
from .store import RESULTS_PARQUET as RESULTS_PARQUET
