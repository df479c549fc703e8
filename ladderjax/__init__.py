"""ladderjax: can this humanoid climb this ladder, and which hardware change would let it?

Public API, one name per line (``tests/test_api.py`` imports every one).
"""

import contextlib as _contextlib
import importlib as _importlib
import io as _io
from typing import TYPE_CHECKING as _TYPE_CHECKING

# mujoco.mjx prints "Failed to import warp" on stdout when its optional Warp backend is absent;
# import it once here with that line swallowed, so commands print only what they report.
with _contextlib.redirect_stdout(_io.StringIO()):
    import mujoco.mjx as _mjx  # noqa: F401

from .config.grid import LadderGrid as LadderGrid
from .config.grid import load_grid as load_grid
from .config.hardware import HardwareConfig as HardwareConfig
from .config.hardware import load_hardware as load_hardware
from .errors import ConfigError as ConfigError
from .errors import LadderjaxError as LadderjaxError
from .errors import ModelError as ModelError
from .errors import SpecError as SpecError
from .feasibility.check import CheckSettings as CheckSettings
from .feasibility.check import Feasibility as Feasibility
from .feasibility.check import batched_check as batched_check
from .feasibility.check import check as check
from .feasibility.check import make_context as make_context
from .feasibility.holds import Stance as Stance
from .feasibility.holds import foot_on_ground as foot_on_ground
from .feasibility.holds import foot_on_rung as foot_on_rung
from .feasibility.holds import hand_on_rung as hand_on_rung
from .feasibility.holds import make_stance as make_stance
from .feasibility.holds import standing_stance as standing_stance
from .ladder.build import add_ladder as add_ladder
from .ladder.build import ladder_spec as ladder_spec
from .ladder.mesh import export_ladder_mesh as export_ladder_mesh
from .ladder.mesh import ladder_mesh as ladder_mesh
from .ladder.spec import LadderSpec as LadderSpec
from .ladder.spec import RungSection as RungSection
from .ladder.spec import StringerSection as StringerSection
from .models.export import ExportSet as ExportSet
from .models.export import export_models as export_models
from .models.grid import GridModels as GridModels
from .models.grid import compile_grid as compile_grid
from .models.scene import robot_spec as robot_spec
from .models.scene import scene_spec as scene_spec
from .planner.plan import Plan as Plan
from .planner.plan_file import load_plan as load_plan
from .planner.plan_file import save_plan as save_plan
from .planner.run import build_setup as build_setup
from .planner.run import plan_all as plan_all
from .planner.settings import PlannerSettings as PlannerSettings
from .robot.hubo import RobotBuild as RobotBuild
from .robot.hubo import build_hubo_spec as build_hubo_spec
from .variants.apply import apply_variant as apply_variant
from .variants.hardware import HardwareVariant as HardwareVariant
from .variants.stack import StackedModel as StackedModel
from .variants.stack import stack_models as stack_models

# Reports (pandas, matplotlib) and recordings (rerun) load on first use: the planner and the
# checks run without them (e.g. on an accelerator machine that has only JAX).
if _TYPE_CHECKING:
    from .report import read_results as read_results
    from .report import write_report as write_report
    from .report import write_results as write_results
    from .viz import record_plan as record_plan

_LAZY = {
    "read_results": ".report",
    "write_report": ".report",
    "write_results": ".report",
    "record_plan": ".viz",
}


def __getattr__(name: str) -> object:
    if name in _LAZY:
        return getattr(_importlib.import_module(_LAZY[name], __name__), name)
    raise AttributeError(f"module 'ladderjax' has no attribute {name!r}")
