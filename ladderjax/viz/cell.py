"""A heatmap cell's run in rerun: the plan of one (variant, ladder, seed) of a results folder,
recorded beside the plan so that the report links it (:mod:`ladderjax.report.drilldown`).

In a notebook (``notebooks/heatmaps.ipynb`` has it as ``open_cell``)::

    from ladderjax.viz import record_cell
    path = record_cell("runs/default", "stock", 78, 0.20)   # runs/default/plans/...rrd

then ``rerun <path>`` opens it in the viewer.
"""

from __future__ import annotations

from pathlib import Path

from ladderjax.errors import ConfigError, field_error
from ladderjax.models.scene import scene_spec
from ladderjax.physics.model import ladder_from_dict, variant_from_dict
from ladderjax.planner.plan import stances_in
from ladderjax.planner.plan_file import load_plan
from ladderjax.report.drilldown import plan_json, recording_of
from ladderjax.report.results_file import find_row, read_results, results_table_path
from ladderjax.viz.rerun_plan import record_plan


def record_cell(
    results_dir: str | Path,
    variant: str,
    incline_deg: float,
    rung_spacing_m: float,
    seed: int | None = None,
    *,
    out: str | Path | None = None,
    stride: int = 1,
) -> Path:
    """Record the plan of one run of a results folder as a rerun ``.rrd``.

    Args:
        results_dir: The sweep's results folder (its table and the plans it names).
        variant: The run's variant; ``incline_deg`` and ``rung_spacing_m`` its ladder.
        seed: The planner seed (default: the lowest seed of that cell).
        out: The ``.rrd`` to write (default: beside the plan, where the report links it).
        stride: Record every ``stride``-th configuration (see :func:`record_plan`).

    Returns:
        The recording's path.

    Raises:
        ConfigError: No such folder, table or run (one line naming what the table has), or the
            run has no plan file.
        SpecError: The plan does not fit its scene.
    """
    folder = Path(results_dir)
    row = find_row(
        read_results(results_table_path(folder)), variant, incline_deg, rung_spacing_m, seed
    )
    plan_file = plan_json(folder, str(row["plan_path"]))
    if plan_file is None or not plan_file.is_file():
        raise field_error(
            ConfigError, "results.plan_path", str(row["plan_path"]), "an existing plan (.json)"
        )
    plan = load_plan(plan_file)
    scene = scene_spec(ladder_from_dict(plan.ladder), variant_from_dict(plan.variant))
    model = scene.spec.compile()
    path = recording_of(plan_file) if out is None else Path(out)
    return record_plan(stances_in(plan, model), model, path, stride=stride)
