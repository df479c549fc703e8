"""Sweeps: plan every (hardware variant, ladder, seed) of a grid into a results table.

``ladderjax sweep`` runs :func:`run_sweep` on a :class:`SweepSpec` from
:func:`load_sweep` (with ``--validate``, a :class:`SweepPhysics` in it rolls every plan out in
physics); ``ladderjax report`` reads the table it writes. ``--devices`` shards it over local
devices (:func:`select_devices`), ``--backend ray`` runs it as Ray tasks (:func:`run_sweep_ray`).
"""

from .devices import select_devices as select_devices
from .physics import SweepPhysics as SweepPhysics
from .physics import validate_chunk as validate_chunk
from .progress import ProgressBar as ProgressBar
from .progress import SweepProgress as SweepProgress
from .ray_backend import run_sweep_ray as run_sweep_ray
from .rows import result_row as result_row
from .runner import GridPlanner as GridPlanner
from .runner import OutOfMemoryError as OutOfMemoryError
from .runner import SweepResult as SweepResult
from .runner import run_sweep as run_sweep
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
